/* test_model.c -- the model against closed forms and independent computations:
 * dipole field, force and torque; the neighbour interaction rebuilt from the
 * paper's eqs. (1), (4), (6), (7) in 3-D; kinematics; analytic Jacobians
 * against central finite differences. */
#include <check.h>
#include <math.h>
#include <stdlib.h>

#include <gsl/gsl_linalg.h>
#include <gsl/gsl_rng.h>

#include "somac.h"
#include "testutil.h"
#include "model/model_impl.h" /* private: chain, interaction, residuals, dense solve */

static somac *paper(void)
{
    somac_design d;
    somac_design_default(&d);
    return somac_create(&d);
}

static void close_rel(double got, double want, double rel, const char *what)
{
    ck_assert_msg(fabs(got - want) <= rel * fabs(want) + 1e-300,
                  "%s: got %.12g, want %.12g", what, got, want);
}

START_TEST(dipole_coaxial)
{
    double m = 3.9937e-3, d = 5e-3, mu = 4e-7 * M_PI;
    double m1[3] = {0, 0, m}, r[3] = {0, 0, d}, B[3], F[3];
    somac__dipole_field(m1, r, B);
    close_rel(B[2], mu * m / (2 * M_PI * d * d * d), 1e-14, "coaxial B_z");
    ck_assert(fabs(B[0]) < 1e-20 && fabs(B[1]) < 1e-20);
    somac__dipole_force(m1, m1, r, F); /* attraction */
    close_rel(F[2], -3 * mu * m * m / (2 * M_PI * pow(d, 4)), 1e-14, "coaxial F_z");
    double m2[3] = {0, m, 0}, T[3];
    somac__cross(m2, B, T);
    close_rel(T[0], mu * m * m / (2 * M_PI * d * d * d), 1e-14, "coaxial torque on y dipole");
}
END_TEST

START_TEST(dipole_side_by_side)
{
    double m = 2e-3, d = 4e-3, mu = 4e-7 * M_PI;
    double m1[3] = {0, 0, m}, r[3] = {0, d, 0}, B[3], F[3];
    somac__dipole_field(m1, r, B);
    close_rel(B[2], -mu * m / (4 * M_PI * d * d * d), 1e-14, "side B_z");
    somac__dipole_force(m1, m1, r, F); /* parallel side by side: repulsion */
    close_rel(F[1], 3 * mu * m * m / (4 * M_PI * pow(d, 4)), 1e-14, "side F_y");
    ck_assert(fabs(F[0]) < 1e-20 && fabs(F[2]) < 1e-20);
    double m2[3] = {0, m, 0}, T[3];
    somac__cross(m2, B, T);
    close_rel(T[0], -mu * m * m / (4 * M_PI * d * d * d), 1e-14, "side torque");
}
END_TEST

/* F = grad (m2 . B1) by central differences at random points. */
START_TEST(dipole_force_is_gradient)
{
    gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
    for (int k = 0; k < 50; k++) {
        double m1[3], m2[3], r[3], F[3];
        for (int i = 0; i < 3; i++) {
            m1[i] = gsl_rng_uniform(g) - 0.5;
            m2[i] = gsl_rng_uniform(g) - 0.5;
            r[i] = 1e-2 * (gsl_rng_uniform(g) - 0.5);
        }
        r[2] += 8e-3;
        somac__dipole_force(m1, m2, r, F);
        for (int i = 0; i < 3; i++) {
            double h = 1e-7, rp[3] = {r[0], r[1], r[2]}, rm[3] = {r[0], r[1], r[2]};
            double Bp[3], Bm[3];
            rp[i] += h;
            rm[i] -= h;
            somac__dipole_field(m1, rp, Bp);
            somac__dipole_field(m1, rm, Bm);
            double up = m2[0] * Bp[0] + m2[1] * Bp[1] + m2[2] * Bp[2];
            double um = m2[0] * Bm[0] + m2[1] * Bm[1] + m2[2] * Bm[2];
            double fd = (up - um) / (2 * h);
            ck_assert_msg(fabs(fd - F[i]) <= 1e-6 * (fabs(F[i]) + 1e-3 * fabs(F[0]) + 1e-12),
                          "F_%d = %g, FD %g", i, F[i], fd);
        }
    }
    gsl_rng_free(g);
}
END_TEST

START_TEST(moment_and_lengths)
{
    somac_design d;
    somac_design_default(&d);
    close_rel(somac_design_dipole_moment(&d), 3.9937e-3, 1e-4, "|m| (MODEL.md)");
    close_rel(somac_design_spring_length(&d), M_PI * 1e-3, 1e-15, "l_s");
    close_rel(somac_design_total_length(&d), 32.85e-3, 1e-3, "total length");
}
END_TEST

/* MODEL.md: at alpha = pi/2, t_in,x = -1.044e-5 N m and t_eq,x = +1.566e-5 N m. */
START_TEST(interaction_quarter_turn)
{
    somac *s = paper();
    double tin, teq;
    somac_interaction(s, M_PI / 2, &tin, &teq);
    ck_assert_msg(fabs(tin * 1e5 + 1.044) < 0.0005, "t_in = %g", tin);
    ck_assert_msg(fabs(teq * 1e5 - 1.566) < 0.0005, "t_eq = %g", teq);
    somac_interaction(s, 0.0, &tin, &teq); /* coaxial: no torque */
    ck_assert(fabs(tin) < 1e-20 && fabs(teq) < 1e-20);
    somac_free(s);
}
END_TEST

/* The planar closed form against the paper's formulas evaluated literally in
 * 3-D: r_d,n (eq. 1), s_2n, B (eq. 4), f = (m.grad)B (eq. 6), t_eq = f x
 * (s_2n - r_d,n) (eq. 7).  Derivative against central differences. */
START_TEST(interaction_against_3d)
{
    somac *s = paper();
    double lm = 2e-3, ls = M_PI * 1e-3, M = 3.99375e-3;
    for (double a = 0.05; a < 3.0; a += 0.173) {
        double rn = ls / a;
        double r[3] = {0, -rn * (1 - cos(a)) - lm / 2 * sin(a), lm / 2 * (1 + cos(a)) + rn * sin(a)};
        double s2[3] = {0, -rn * (1 - cos(a)), lm / 2 + rn * sin(a)};
        double m1[3] = {0, 0, M}, mn[3] = {0, -M * sin(a), M * cos(a)};
        double B[3], F[3], T[3], arm[3], Te[3];
        somac__dipole_field(m1, r, B);
        somac__cross(mn, B, T);
        somac__dipole_force(m1, mn, r, F);
        for (int i = 0; i < 3; i++)
            arm[i] = s2[i] - r[i];
        somac__cross(F, arm, Te);
        double tin, teq, dg;
        somac__interaction(s, a, &tin, &teq, &dg);
        close_rel(tin, T[0], 1e-12, "t_in vs 3-D");
        close_rel(teq, Te[0], 1e-12, "t_eq vs 3-D");
        double h = 1e-6, gp, gm, x, y;
        somac__interaction(s, a + h, &x, &y, NULL);
        gp = x + y;
        somac__interaction(s, a - h, &x, &y, NULL);
        gm = x + y;
        ck_assert_msg(fabs((gp - gm) / (2 * h) - dg) <= 1e-6 * fabs(dg) + 1e-12,
                      "dg at %g: %g vs FD %g", a, dg, (gp - gm) / (2 * h));
    }
    somac_free(s);
}
END_TEST

START_TEST(kinematics)
{
    somac *s = paper();
    double yz[2];
    somac_segment_offset(s, 0.0, yz); /* straight: l_m + l_s along z */
    ck_assert(fabs(yz[0]) < 1e-18);
    close_rel(yz[1], 2e-3 + M_PI * 1e-3, 1e-15, "straight offset");
    somac_segment_offset(s, M_PI / 2, yz); /* quarter turn: (-r - l_m/2, l_m/2 + r) */
    close_rel(yz[0], -3e-3, 1e-14, "y at pi/2");
    close_rel(yz[1], 3e-3, 1e-14, "z at pi/2");
    /* the series branch near 0 joins the closed form */
    double a = 1e-2 * (1 - 1e-12), b = 1e-2 * (1 + 1e-12), p[2], q[2];
    somac_segment_offset(s, a, p);
    somac_segment_offset(s, b, q);
    ck_assert(fabs(p[0] - q[0]) < 1e-16 && fabs(p[1] - q[1]) < 1e-16);
    /* two quarter turns: magnet 2 at (-3, 3) mm, magnet 1 at (-6, 0) mm, facing -z */
    somac_state st;
    double al[2] = {M_PI / 2, M_PI / 2};
    ck_assert_int_eq(somac_state_eval(s, 2, 0.0, al, &st), SOMAC_OK);
    close_rel(st.pos[1][0], -3e-3, 1e-14, "p2 y");
    close_rel(st.pos[0][0], -6e-3, 1e-14, "p1 y");
    ck_assert(fabs(st.pos[0][1]) < 1e-17);
    close_rel(st.phi[0], M_PI, 1e-15, "phi_1");
    somac_free(s);
}
END_TEST

/* Overlap: three half-turns (each a 2 mm sidestep, r = l_s / pi = 1 mm) put
 * magnet 2 back on the clamped magnet 4 and magnet 1 on magnet 3; the first
 * pair is reported.  A straight chain has no contact. */
START_TEST(contact_flag)
{
    somac *s = paper();
    somac_state st;
    double fold[3] = {M_PI, M_PI, M_PI}, straight[3] = {0, 0, 0};
    ck_assert_int_eq(somac_state_eval(s, 3, 0.0, fold, &st), SOMAC_OK);
    ck_assert(hypot(st.pos[1][0], st.pos[1][1]) < 1e-15); /* magnet 2 at the origin */
    ck_assert(hypot(st.pos[0][0] - st.pos[2][0], st.pos[0][1] - st.pos[2][1]) < 1e-15);
    ck_assert(fabs(st.pos[2][0] + 2e-3) < 1e-15);
    ck_assert_int_eq(st.contact[0], 1);
    ck_assert_int_eq(st.contact[1], 3);
    ck_assert_int_eq(somac_state_eval(s, 3, 0.0, straight, &st), SOMAC_OK);
    ck_assert_int_eq(st.contact[0], 0);
    somac_free(s);
}
END_TEST

/* d p_1 / d alpha against central differences. */
START_TEST(chain_derivative)
{
    somac *s = paper();
    gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
    for (int rep = 0; rep < 20; rep++) {
        int t = 1 + (int)gsl_rng_uniform_int(g, 6);
        double al[8], phi[9], pos[9][2], dp[9][2];
        for (int i = 0; i < t; i++)
            al[i] = 1.6 * gsl_rng_uniform(g) - 0.1;
        somac__chain(s, t, al, phi, pos, dp);
        for (int k = 0; k < t; k++) {
            double h = 1e-7, pp[9][2], pm[9][2], save = al[k];
            al[k] = save + h;
            somac__chain(s, t, al, phi, pp, NULL);
            al[k] = save - h;
            somac__chain(s, t, al, phi, pm, NULL);
            al[k] = save;
            for (int c = 0; c < 2; c++) {
                double fd = (pp[0][c] - pm[0][c]) / (2 * h);
                ck_assert_msg(fabs(fd - dp[k][c]) < 1e-8 * 1e-3 + 1e-6 * fabs(fd),
                              "dp1/dalpha_%d[%d]: %g vs %g", k + 1, c, dp[k][c], fd);
            }
        }
    }
    gsl_rng_free(g);
    somac_free(s);
}
END_TEST

/* Analytic Jacobian of every problem kind vs central differences. */
static void check_jacobian(const somac__problem *p, const double *x)
{
    int n = somac__problem_size(p);
    double F[40], J[40 * 40], Fp[40], Fm[40], xx[40];
    ck_assert_int_eq(somac__residual(p, x, F, J), 0);
    for (int j = 0; j < n; j++) {
        double h = 1e-6;
        for (int i = 0; i < n; i++)
            xx[i] = x[i];
        xx[j] = x[j] + h;
        somac__residual(p, xx, Fp, NULL);
        xx[j] = x[j] - h;
        somac__residual(p, xx, Fm, NULL);
        for (int i = 0; i < n; i++) {
            double fd = (Fp[i] - Fm[i]) / (2 * h);
            ck_assert_msg(fabs(fd - J[i * n + j]) <= 1e-6 * (1 + fabs(fd)),
                          "kind %d t %d: J[%d][%d] = %.10g, FD %.10g", p->kind, p->t, i, j,
                          J[i * n + j], fd);
        }
    }
}

START_TEST(jacobian_fd)
{
    somac *s = paper();
    double kb[SOMAC_MAX_SEGMENTS];
    ck_assert_int_eq(somac_kb(s, kb), SOMAC_OK);
    gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(g, 7);
    for (int rep = 0; rep < 60; rep++) {
        int t = 2 + (int)gsl_rng_uniform_int(g, 5);
        somac__kind kind = (somac__kind)gsl_rng_uniform_int(g, 3);
        somac__problem p = {.s = s, .kind = kind, .t = t, .kb = kb,
                            .theta = 4 * gsl_rng_uniform(g), .alpha_fix = 1.2,
                            .gamma = 2.0, .target = {-6e-3, -80e-3}};
        double x[40];
        int n = somac__problem_size(&p);
        for (int i = 0; i < n; i++)
            x[i] = 1.5 * gsl_rng_uniform(g) + 0.01;
        if (kind != SOMAC__FORWARD)
            x[0] = 2.5 + 1.5 * gsl_rng_uniform(g);
        check_jacobian(&p, x);
    }
    /* the public residual: t x (t+1) Jacobian */
    for (int rep = 0; rep < 20; rep++) {
        int t = 1 + (int)gsl_rng_uniform_int(g, 6);
        double al[8], F[8], J[8 * 9], Fp[8], Fm[8], th = 3.5 * gsl_rng_uniform(g);
        for (int i = 0; i < t; i++)
            al[i] = 1.5 * gsl_rng_uniform(g);
        ck_assert_int_eq(somac_equilibrium(s, t, th, al, kb, F, J), SOMAC_OK);
        for (int j = 0; j <= t; j++) {
            double h = 1e-6, thp = th, thm = th, ap[8], am[8];
            for (int i = 0; i < t; i++)
                ap[i] = am[i] = al[i];
            if (j == 0) {
                thp += h;
                thm -= h;
            } else {
                ap[j - 1] += h;
                am[j - 1] -= h;
            }
            somac_equilibrium(s, t, thp, ap, kb, Fp, NULL);
            somac_equilibrium(s, t, thm, am, kb, Fm, NULL);
            for (int i = 0; i < t; i++) {
                double fd = (Fp[i] - Fm[i]) / (2 * h);
                ck_assert_msg(fabs(fd - J[i * (t + 1) + j]) <= 1e-6 * (1 + fabs(fd)),
                              "public J[%d][%d]", i, j);
            }
        }
    }
    gsl_rng_free(g);
    somac_free(s);
}
END_TEST

/* The Newton step's small dense solver against GSL's LU. */
START_TEST(dense_solve_vs_gsl)
{
    gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
    for (int rep = 0; rep < 40; rep++) {
        int n = 1 + (int)gsl_rng_uniform_int(g, 33);
        double A[33 * 33], A2[33 * 33], F[33], x[33];
        for (int i = 0; i < n * n; i++)
            A[i] = A2[i] = gsl_rng_uniform(g) - 0.5;
        for (int i = 0; i < n; i++)
            F[i] = gsl_rng_uniform(g) - 0.5;
        ck_assert_int_eq(somac__dense_solve(n, A, F, x), 0);
        gsl_matrix_view M = gsl_matrix_view_array(A2, n, n);
        gsl_permutation *p = gsl_permutation_alloc(n);
        gsl_vector *b = gsl_vector_alloc(n), *y = gsl_vector_alloc(n);
        int sg;
        for (int i = 0; i < n; i++)
            gsl_vector_set(b, i, -F[i]);
        gsl_linalg_LU_decomp(&M.matrix, p, &sg);
        gsl_linalg_LU_solve(&M.matrix, p, b, y);
        for (int i = 0; i < n; i++)
            ck_assert_msg(fabs(x[i] - gsl_vector_get(y, i)) < 1e-9 * (1 + fabs(x[i])),
                          "n %d x_%d %g vs %g", n, i, x[i], gsl_vector_get(y, i));
        gsl_permutation_free(p);
        gsl_vector_free(b);
        gsl_vector_free(y);
    }
    double S[4] = {1, 2, 2, 4}, F[2] = {1, 1}, x[2];
    ck_assert_int_eq(somac__dense_solve(2, S, F, x), -1); /* singular */
    gsl_rng_free(g);
}
END_TEST

static Suite *suite(void)
{
    Suite *s = suite_create("model");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, dipole_coaxial);
    tcase_add_test(tc, dipole_side_by_side);
    tcase_add_test(tc, dipole_force_is_gradient);
    tcase_add_test(tc, moment_and_lengths);
    tcase_add_test(tc, interaction_quarter_turn);
    tcase_add_test(tc, interaction_against_3d);
    tcase_add_test(tc, kinematics);
    tcase_add_test(tc, contact_flag);
    tcase_add_test(tc, chain_derivative);
    tcase_add_test(tc, jacobian_fd);
    tcase_add_test(tc, dense_solve_vs_gsl);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    return test_run(suite());
}
