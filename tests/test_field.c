/* test_field.c -- field sources (include/somac/field.h) against closed forms,
 * published values (magpylib's test vectors) and independent computations:
 * central differences of B for every gradient and for dB/dtheta, dB/dtip;
 * div B = 0 and curl B = 0 (G symmetric, trace-free) outside the sources. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_sf_ellint.h>

#include "somac/field.h"
#include "testutil.h"

#define MU0 (4e-7 * M_PI)

/* private kernels, checked against GSL */
double somac__cel(double kc, double p, double a, double b);
void somac__agm(double kc, double m, double *K, double *sigma);
double somac__cel_agm(double kc, double m, double p, double b, double *K, double *sigma);
/* private (src/field/field_jac.h): the field with the in-plane dG */
int somac__source_eval_dG(const somac_source *s, double theta, const double tip[3], int n,
                          const double (*p)[3], somac_field_value *v, double (*dG)[5][3][3],
                          int *have, char *msg, size_t msglen);
int somac__source_contact(const somac_source *s, double theta, const double tip[3],
                          const double p[3], double r, char *what, size_t len);

static void close_rel(double got, double want, double rel, const char *what)
{
    ck_assert_msg(fabs(got - want) <= rel * fabs(want) + 1e-300,
                  "%s: got %.15g, want %.15g (rel %.3g)", what, got, want,
                  fabs(got - want) / fabs(want));
}

static double norm3(const double v[3])
{
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

static somac_source *loop_source(const double c[3], const double ax[3], double R, double I)
{
    somac_coil k;
    somac_source *s;
    char msg[256];
    somac_coil_loop(&k, c, ax, R, I);
    ck_assert_msg(somac_source_coil(&k, &s, msg, sizeof msg) == 0, "%s", msg);
    return s;
}

static void eval_ok(const somac_source *s, double th, const double *tip, const double p[3],
                    somac_field_value *v)
{
    char msg[256] = "";
    int rc = somac_source_eval_full(s, th, tip, p, v, msg, sizeof msg);
    ck_assert_msg(rc == 0, "%s at (%g, %g, %g): %s", somac_source_name(s), p[0], p[1], p[2], msg);
}

/* The independent checks every source must pass at (theta, tip, p), scale L
 * [m] for the difference steps (the distance to the nearest source):
 *  - G against the 2nd-order central difference of B (h = 1e-5 L);
 *  - G symmetric and trace-free (curl B = 0, div B = 0) to 1e-9 |G|;
 *  - dB/dtheta against the central difference in theta (h = 1e-5);
 *  - dB/dtip against the central difference in the tip, if the source uses it;
 *    and dB/dtip = -G when it reports that it translates with the tip. */
static void check_source(const somac_source *s, double th, const double *tip,
                         const double p[3], double L)
{
    somac_field_value v, a, b;
    eval_ok(s, th, tip, p, &v);
    double gn = 0, bn = norm3(v.B);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            gn = fmax(gn, fabs(v.G[i][j]));
    double h = 1e-5 * L;
    for (int j = 0; j < 3; j++) {
        double q[3] = {p[0], p[1], p[2]};
        q[j] = p[j] + h;
        eval_ok(s, th, tip, q, &a);
        q[j] = p[j] - h;
        eval_ok(s, th, tip, q, &b);
        for (int i = 0; i < 3; i++) {
            double fd = (a.B[i] - b.B[i]) / (2 * h);
            ck_assert_msg(fabs(v.G[i][j] - fd) <= 1e-7 * (gn + bn / L),
                          "%s: G[%d][%d] = %.12g, central difference %.12g", somac_source_name(s),
                          i, j, v.G[i][j], fd);
        }
    }
    double tr = v.G[0][0] + v.G[1][1] + v.G[2][2];
    ck_assert_msg(fabs(tr) <= 1e-9 * gn, "%s: trace G = %g (|G| %g)", somac_source_name(s), tr, gn);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < i; j++)
            ck_assert_msg(fabs(v.G[i][j] - v.G[j][i]) <= 1e-9 * gn, "%s: G[%d][%d] - G[%d][%d] = %g",
                          somac_source_name(s), i, j, j, i, v.G[i][j] - v.G[j][i]);
    double ht = 1e-5;
    eval_ok(s, th + ht, tip, p, &a);
    eval_ok(s, th - ht, tip, p, &b);
    for (int i = 0; i < 3; i++) {
        double fd = (a.B[i] - b.B[i]) / (2 * ht);
        ck_assert_msg(fabs(v.dB_dtheta[i] - fd) <= 1e-7 * (bn + fabs(fd)) + 1e-18,
                      "%s: dB/dtheta[%d] = %.12g, central difference %.12g", somac_source_name(s), i,
                      v.dB_dtheta[i], fd);
    }
    if (somac_source_tip_dependence(s) != SOMAC_TIP_NONE) {
        for (int j = 0; j < 3; j++) {
            double t[3] = {tip[0], tip[1], tip[2]};
            t[j] = tip[j] + h;
            eval_ok(s, th, t, p, &a);
            t[j] = tip[j] - h;
            eval_ok(s, th, t, p, &b);
            for (int i = 0; i < 3; i++) {
                double fd = (a.B[i] - b.B[i]) / (2 * h);
                ck_assert_msg(fabs(v.dB_dtip[i][j] - fd) <= 1e-7 * (gn + bn / L),
                              "%s: dB/dtip[%d][%d] = %.12g, central difference %.12g",
                              somac_source_name(s), i, j, v.dB_dtip[i][j], fd);
                if (somac_source_tip_dependence(s) == SOMAC_TIP_TRANSLATES)
                    ck_assert(v.dB_dtip[i][j] == -v.G[i][j]);
            }
        }
    }
}

/* ------------------------------------------------------------------------ */

START_TEST(cel_against_gsl)
{
    for (double k = 0; k < 0.9999; k += 0.0437) {
        double kc = sqrt(1 - k * k);
        close_rel(somac__cel(kc, 1, 1, 1), gsl_sf_ellint_Kcomp(k, GSL_PREC_DOUBLE), 1e-15, "K");
        close_rel(somac__cel(kc, 1, 1, kc * kc), gsl_sf_ellint_Ecomp(k, GSL_PREC_DOUBLE), 1e-15, "E");
        /* third kind: Pi(n, k) = cel(kc, 1 - n, 1, 1) */
        double n = 0.3;
        close_rel(somac__cel(kc, 1 - n, 1, 1), gsl_sf_ellint_Pcomp(k, -n, GSL_PREC_DOUBLE), 1e-14, "Pi");
    }
}
END_TEST

/* One AGM gives K, and K - E = K m (1/2 + m sigma) without cancellation:
 * against GSL for m from 1e-12 to 0.9999 (the relative error of GSL's own
 * K - E at small m limits the check of (K - E)/m to m >= 1e-3). */
START_TEST(agm_against_gsl)
{
    for (double m = 1e-12; m < 0.9999; m *= 1.37) {
        double k = sqrt(m), kc = sqrt(1 - m), K, sg;
        somac__agm(kc, m, &K, &sg);
        double Kg = gsl_sf_ellint_Kcomp(k, GSL_PREC_DOUBLE), Eg = gsl_sf_ellint_Ecomp(k, GSL_PREC_DOUBLE);
        close_rel(K, Kg, 1e-15, "AGM K");
        close_rel(K - K * m * (0.5 + m * sg), Eg, 1e-15, "AGM E");
        /* the cylinder's shared pass: cel unchanged, K and sigma as the AGM's */
        double K2, sg2, g = 0.37;
        close_rel(somac__cel_agm(kc, m, g * g, g, &K2, &sg2), somac__cel(kc, g * g, 1, g), 1e-15,
                  "cel of the shared pass");
        close_rel(K2, K, 2e-15, "K of the shared pass");
        close_rel(sg2, sg, 1e-13, "sigma of the shared pass");
        if (m >= 1e-3)
            close_rel(K * (0.5 + m * sg), (Kg - Eg) / m, 1e-12, "AGM (K - E)/m");
        else /* K - E = (pi/2) sum_n c_n 2n/(2n-1) m^n, c_n = ((2n-1)!!/(2n)!!)^2 */
            close_rel(K * (0.5 + m * sg),
                      M_PI / 4 * (1 + m * (3.0 / 8 + m * (15.0 / 64 + m * (175.0 / 1024 + m * 2205.0 / 16384)))),
                      1e-14, "AGM (K - E)/m, series");
    }
}
END_TEST

/* The derivatives of the in-plane gradient block (the third derivatives of
 * the potential, for the equilibrium's Jacobian) against central differences
 * of G (h = 1e-5 L in p and the tip, 1e-5 in theta), along p_y, p_z, theta,
 * tip y, tip z; the field itself is the plain evaluation's, bit for bit;
 * want_have: whether the source has them at p. */
static void check_dG(const somac_source *s, double th, const double *tip, const double p[3],
                     double L, int want_have)
{
    somac_field_value v, w, a, b;
    double dG[5][3][3];
    int have = -1;
    char msg[256] = "";
    const double(*pv)[3] = (const double(*)[3])p;
    ck_assert_msg(somac__source_eval_dG(s, th, tip, 1, pv, &v, &dG, &have, msg, sizeof msg) == 0,
                  "%s", msg);
    ck_assert_msg(have == want_have, "%s at (%g, %g, %g): have %d", somac_source_name(s), p[0],
                  p[1], p[2], have);
    eval_ok(s, th, tip, p, &w);
    ck_assert(memcmp(&v, &w, sizeof v) == 0);
    if (!have)
        return;
    double gn = 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            gn = fmax(gn, fabs(v.G[i][j]));
    for (int k = 0; k < 5; k++) {
        double h = k == 2 ? 1e-5 : 1e-5 * L, pp[3], pm[3], tp[3] = {0, 0, 0}, tm[3] = {0, 0, 0};
        if (k >= 3 && somac_source_tip_dependence(s) == SOMAC_TIP_NONE) {
            for (int i = 1; i < 3; i++)
                for (int j = 1; j < 3; j++)
                    ck_assert(dG[k][i][j] == 0);
            continue;
        }
        memcpy(pp, p, sizeof pp);
        memcpy(pm, p, sizeof pm);
        if (tip) {
            memcpy(tp, tip, sizeof tp);
            memcpy(tm, tip, sizeof tm);
        }
        if (k < 2) {
            pp[1 + k] += h;
            pm[1 + k] -= h;
        } else if (k >= 3) {
            tp[k - 2] += h;
            tm[k - 2] -= h;
        }
        eval_ok(s, th + (k == 2 ? h : 0), tip ? tp : NULL, pp, &a);
        eval_ok(s, th - (k == 2 ? h : 0), tip ? tm : NULL, pm, &b);
        double fd[3][3], sc = 0;
        for (int i = 1; i < 3; i++)
            for (int j = 1; j < 3; j++) {
                fd[i][j] = (a.G[i][j] - b.G[i][j]) / (2 * h);
                sc = fmax(sc, fabs(fd[i][j]));
            }
        for (int i = 1; i < 3; i++)
            for (int j = 1; j < 3; j++)
                ck_assert_msg(fabs(dG[k][i][j] - fd[i][j]) <= 1e-6 * (sc + gn / (k == 2 ? 1 : L)),
                              "%s at (%g, %g, %g), theta %g: dG[%d][%d][%d] = %.12g, central "
                              "difference %.12g", somac_source_name(s), p[0], p[1], p[2], th, k,
                              i, j, dG[k][i][j], fd[i][j]);
    }
}

START_TEST(third_derivatives)
{
    char msg[256];
    /* a loop, across the kernel's branches (axis expansion, series, elliptic) */
    double o[3] = {0, 0, 0}, zax[3] = {0, 0, 1};
    somac_source *s = loop_source(o, zax, 0.03, 2);
    for (double z = -0.05; z <= 0.05; z += 0.025)
        for (double rho = 1e-7; rho < 0.3; rho *= 1.6) {
            double p[3] = {0.6 * rho, -0.8 * rho, z};
            double dw = hypot(rho - 0.03, z);
            if (dw > 1e-3)
                check_dG(s, 0, NULL, p, fmin(dw, 0.01), 1);
        }
    somac_source_free(s);
    /* a tilted loop and a thick coil */
    double c[3] = {0.001, 0.02, -0.01}, ax[3] = {0.2, 1, 0.4};
    s = loop_source(c, ax, 0.03, 4);
    double pts[][3] = {{0.0, 0.05, 0.02}, {0.02, -0.04, 0.1}, {0.0, 0.3, -0.5}, {0.0, 0.02, -0.01}};
    for (int k = 0; k < 4; k++)
        check_dG(s, 0.3, NULL, pts[k], 0.01, 1);
    somac_source_free(s);
    somac_coil k;
    somac_coil_loop(&k, o, ax, 0.04, 10);
    k.r_outer = 0.06;
    k.length = 0.03;
    k.turns = 200;
    ck_assert_int_eq(somac_source_coil(&k, &s, msg, sizeof msg), 0);
    double pk[3] = {0, 0.01, 0.08};
    check_dG(s, 0, NULL, pk, 0.01, 1);
    somac_source_free(s);
    /* the coil pair, turning: on its axis, off it, near a wire */
    double pc[3] = {0, 0, 15e-3};
    ck_assert_int_eq(somac_source_coil_pair(30e-3, 42.8e-3, pc, 0.04, &s, msg, sizeof msg), 0);
    for (double th = -0.4; th < 3.5; th += 0.6) {
        double on[3] = {0, 0.004 * -sin(th), 15e-3 + 0.004 * cos(th)};
        double off[3] = {0, 0.008, 0.03}, wire[3] = {0, 0.03, 0.004};
        double outside[3] = {0.004, 0.008, 0.03}; /* off the plane: the general form */
        check_dG(s, th, NULL, outside, 0.01, 1);
        check_dG(s, th, NULL, on, 0.01, 1);
        check_dG(s, th, NULL, off, 0.01, 1);
        check_dG(s, th, NULL, wire, 0.002, 1);
    }
    check_dG(s, 0, NULL, pc, 0.01, 1);
    /* EPMs (exact cylinder, fixed aim and following the tip; dipole) */
    somac_magnet m = {1.44, 0.05, 0.05, SOMAC_MAGNET_CYLINDER};
    double h, aim[3] = {0, -0.004, 0.008}, tip[3] = {0, 0.002, 0.03};
    ck_assert_int_eq(somac_epm_height(&m, 0.04, &h, msg, sizeof msg), 0);
    somac_source *e[3], *fixed;
    ck_assert_int_eq(somac_source_epm(&m, h, aim, &e[0], msg, sizeof msg), 0);
    ck_assert_int_eq(somac_source_epm(&m, h, NULL, &e[1], msg, sizeof msg), 0);
    somac_magnet md = m;
    md.model = SOMAC_MAGNET_DIPOLE;
    ck_assert_int_eq(somac_source_epm(&md, h, NULL, &e[2], msg, sizeof msg), 0);
    for (int q = 0; q < 3; q++)
        for (double th = 0.1; th < 3.2; th += 0.75) {
            double p1[3] = {0, 0.012, 0.02}, p2[3] = {0, -0.02, 0.0};
            check_dG(e[q], th, q ? tip : NULL, p1, 0.01, 1);
            check_dG(e[q], th, q ? tip : NULL, p2, 0.01, 1);
        }
    /* a fixed cylinder: analytic off its axis, none close to it */
    double cz[3] = {0, 0, 0.05};
    ck_assert_int_eq(somac_source_magnet(&m, cz, zax, &fixed, msg, sizeof msg), 0);
    double offax[3] = {0.01, 0.03, -0.01}, nearax[3] = {0, 0.001, -0.04};
    check_dG(fixed, 0, NULL, offax, 0.01, 1);
    check_dG(fixed, 0, NULL, nearax, 0.01, 0);
    /* a sum adds them; with the near-axis cylinder in it, none */
    somac_source *parts[2] = {s, e[1]}, *sum, *sum2;
    ck_assert_int_eq(somac_source_sum(parts, 2, &sum, msg, sizeof msg), 0);
    double ps[3] = {0, 0.005, 0.02};
    check_dG(sum, 1.1, tip, ps, 0.01, 1);
    somac_source *parts2[2] = {e[0], fixed};
    ck_assert_int_eq(somac_source_sum(parts2, 2, &sum2, msg, sizeof msg), 0);
    check_dG(sum2, 1.1, NULL, nearax, 0.01, 0);
    check_dG(sum2, 1.1, NULL, offax, 0.01, 1);
    somac_source_free(sum); /* owns s and e[1] */
    somac_source_free(sum2); /* owns e[0] and fixed */
    somac_source_free(e[2]);
}
END_TEST

/* Contacts of a ball (a catheter magnet's bounding sphere) with a source's
 * conductors, at points placed from the geometry: the pair's wires cross the
 * bending plane at c -+ (D/2) u -+ R v (v = (0, cos, sin) theta); the EPM's
 * face lies height - radius from its aim point; a coil system names its coil. */
START_TEST(contact_named)
{
    char msg[256], what[160];
    double c[3] = {0, 0, 15e-3}, R = 30e-3, D = 42.8e-3, r = 1.25e-3;
    somac_source *s;
    ck_assert_int_eq(somac_source_coil_pair(R, D, c, 0.04, &s, msg, sizeof msg), 0);
    for (double th = -0.5; th < 3.5; th += 0.7) {
        double u[3] = {0, -sin(th), cos(th)}, v[3] = {0, cos(th), sin(th)};
        for (int k = 0; k < 2; k++)
            for (int side = -1; side <= 1; side += 2) {
                double sg = k ? 1 : -1, near[3], far[3];
                for (int i = 0; i < 3; i++) { /* 1 mm and 1.5 mm out from the wire */
                    double w = c[i] + sg * 0.5 * D * u[i] + side * R * v[i];
                    near[i] = w + 1e-3 * (0.6 * u[i] + 0.8 * side * v[i]);
                    far[i] = w + 1.5e-3 * (0.6 * u[i] + 0.8 * side * v[i]);
                }
                ck_assert_int_eq(somac__source_contact(s, th, NULL, near, r, what, sizeof what), 1);
                char want[32];
                snprintf(want, sizeof want, "against coil %d's wire", k + 1);
                ck_assert_msg(strstr(what, want), "theta %g: %s, want %s", th, what, want);
                ck_assert_int_eq(somac__source_contact(s, th, NULL, far, r, what, sizeof what), 0);
            }
        ck_assert_int_eq(somac__source_contact(s, th, NULL, c, r, what, sizeof what), 0);
    }
    somac_source_free(s);
    /* an EPM 26 mm above its aim point, radius 25 mm: the face is 1 mm away */
    somac_magnet m = {1.44, 0.05, 0.05, SOMAC_MAGNET_CYLINDER};
    double aim[3] = {0, 0.004, 0.02}, beside[3] = {0, 0.004 + 0.03, 0.02};
    ck_assert_int_eq(somac_source_epm(&m, 0.026, aim, &s, msg, sizeof msg), 0);
    ck_assert_int_eq(somac__source_contact(s, 0.3, NULL, aim, r, what, sizeof what), 1);
    ck_assert_msg(strstr(what, "against the EPM"), "%s", what);
    ck_assert_int_eq(somac__source_contact(s, 0.3, NULL, aim, 0.9e-3, what, sizeof what), 0);
    somac_source_free(s);
    /* at the shipped height (63.4 mm) no point of the plane meets it */
    ck_assert_int_eq(somac_source_epm(&m, 0.063437, aim, &s, msg, sizeof msg), 0);
    ck_assert_int_eq(somac__source_contact(s, 0.3, NULL, aim, r, what, sizeof what), 0);
    ck_assert_int_eq(somac__source_contact(s, 2.3, NULL, beside, r, what, sizeof what), 0);
    somac_source_free(s);
    /* a coil system names the coil; a thick coil's winding; a uniform field none */
    somac_coil ring[2];
    double c1[3] = {0, 0, -0.03}, c2[3] = {0, 0, 0.03}, ax[3] = {0, 0, 1};
    somac_coil_loop(&ring[0], c1, ax, 0.02, 10);
    somac_coil_loop(&ring[1], c2, ax, 0.02, 10);
    somac_coil_system_spec sp = {2, ring, {0, 0, 0}, 0.04, 0, {{0}}};
    ck_assert_int_eq(somac_source_coil_system(&sp, &s, msg, sizeof msg), 0);
    double q[3] = {0, 0.0205, 0.0302};
    ck_assert_int_eq(somac__source_contact(s, 0, NULL, q, r, what, sizeof what), 1);
    ck_assert_msg(strstr(what, "against coil 2's wire"), "%s", what);
    somac_source_free(s);
    somac_coil k;
    somac_coil_loop(&k, c2, ax, 0.02, 10);
    k.r_outer = 0.03;
    k.length = 0.01;
    ck_assert_int_eq(somac_source_coil(&k, &s, msg, sizeof msg), 0);
    double qw[3] = {0, 0.025, 0.03 + 0.0055}, qo[3] = {0, 0.025, 0.03 + 0.007};
    ck_assert_int_eq(somac__source_contact(s, 0, NULL, qw, r, what, sizeof what), 1);
    ck_assert_msg(strstr(what, "inside the coil's winding"), "%s", what);
    ck_assert_int_eq(somac__source_contact(s, 0, NULL, qo, r, what, sizeof what), 0);
    somac_source_free(s);
    ck_assert_int_eq(somac_source_uniform(0.04, &s, msg, sizeof msg), 0);
    ck_assert_int_eq(somac__source_contact(s, 0, NULL, c, r, what, sizeof what), 0);
    somac_source_free(s);
}
END_TEST

START_TEST(loop_on_axis)
{
    double c[3] = {0, 0, 0}, ax[3] = {0, 0, 1}, R = 0.03, I = 2.5;
    somac_source *s = loop_source(c, ax, R, I);
    for (double z = -1.0; z <= 1.0; z += 0.0625 * (fabs(z) < 0.1 ? 0.125 : 1)) {
        double p[3] = {0, 0, z}, B[3];
        ck_assert_int_eq(somac_source_eval(s, 0, NULL, p, B, NULL, NULL), 0);
        close_rel(B[2], MU0 * I * R * R / (2 * pow(R * R + z * z, 1.5)), 2e-15, "loop on-axis B_z");
        ck_assert(B[0] == 0 && B[1] == 0);
    }
    somac_source_free(s);
}
END_TEST

/* Near the axis B_rho = -(rho/2) dB_z/dz(axis) + O(rho^3): the series branch
 * and the elliptic branch agree with it and with each other. */
START_TEST(loop_near_axis)
{
    double c[3] = {0, 0, 0}, ax[3] = {0, 0, 1}, R = 1, I = 1;
    somac_source *s = loop_source(c, ax, R, I);
    for (double z = -0.8; z <= 0.8; z += 0.4)
        for (double rho = 1e-9; rho < 0.02; rho *= 10) {
            double p[3] = {rho, 0, z}, B[3];
            ck_assert_int_eq(somac_source_eval(s, 0, NULL, p, B, NULL, NULL), 0);
            double want = 0.75 * MU0 * I * R * R * z * rho / pow(R * R + z * z, 2.5);
            if (z != 0)
                close_rel(B[0], want, 10 * rho * rho + 1e-13, "B_rho near the axis");
            else
                ck_assert(fabs(B[0]) < 1e-25);
        }
    /* continuity across the series threshold k^2 = 1e-2 (rho ~ 2.5e-3 at z = 0) */
    double lo[3] = {0.0025 * (1 - 1e-9), 0, 0.3}, hi[3] = {0.0025 * (1 + 1e-9), 0, 0.3}, a[3], b[3];
    for (int t = 0; t < 40; t++) {
        lo[0] *= 1.01;
        hi[0] *= 1.01;
        somac_source_eval(s, 0, NULL, lo, a, NULL, NULL);
        somac_source_eval(s, 0, NULL, hi, b, NULL, NULL);
        double fa = a[0] / lo[0], fb = b[0] / hi[0]; /* B_rho / rho, smooth */
        ck_assert_msg(fabs(fa - fb) <= 1e-12 * fabs(fa), "B_rho/rho jumps at rho = %g", lo[0]);
    }
    somac_source_free(s);
}
END_TEST

/* magpylib's published loop test vector: diameter 2 m, 1 A, observer
 * (1, 1, 1) m: H = (0.0496243, 0.0496243, 0.02124542) A/m (printed to 6-7
 * digits). */
START_TEST(loop_magpylib)
{
    double c[3] = {0, 0, 0}, ax[3] = {0, 0, 1}, p[3] = {1, 1, 1}, B[3];
    somac_source *s = loop_source(c, ax, 1, 1);
    ck_assert_int_eq(somac_source_eval(s, 0, NULL, p, B, NULL, NULL), 0);
    close_rel(B[0] / MU0, 0.0496243, 1e-6, "H_x");
    close_rel(B[1] / MU0, 0.0496243, 1e-6, "H_y");
    close_rel(B[2] / MU0, 0.02124542, 5e-7, "H_z");
    somac_source_free(s);
}
END_TEST

/* A small loop far away is a dipole m = I pi R^2 axis; the relative error
 * falls like (R/r)^2. */
START_TEST(loop_far_is_dipole)
{
    double c[3] = {0.01, -0.02, 0.005}, ax[3] = {0.3, -0.5, 0.8}, R = 0.002, I = 3;
    somac_source *s = loop_source(c, ax, R, I);
    double an = norm3(ax), m[3];
    for (int i = 0; i < 3; i++)
        m[i] = I * M_PI * R * R * ax[i] / an;
    double dir[3] = {0.48, 0.6, -0.64}, prev = 0;
    for (double r = 10 * R; r <= 1000 * R; r *= 10) {
        double p[3], d[3], B[3], Bd[3];
        for (int i = 0; i < 3; i++) {
            d[i] = r * dir[i];
            p[i] = c[i] + d[i];
        }
        ck_assert_int_eq(somac_source_eval(s, 0, NULL, p, B, NULL, NULL), 0);
        double dr = r * r * r * r * r, md = m[0] * d[0] + m[1] * d[1] + m[2] * d[2];
        for (int i = 0; i < 3; i++)
            Bd[i] = MU0 / (4 * M_PI) * (3 * md * d[i] - r * r * m[i]) / dr;
        double e[3] = {B[0] - Bd[0], B[1] - Bd[1], B[2] - Bd[2]};
        double rel = norm3(e) / norm3(Bd);
        ck_assert_msg(rel < 3 * (R / r) * (R / r), "r = %g R: dipole error %g", r / R, rel);
        if (prev > 0) /* one decade further: about 100 times smaller */
            ck_assert_msg(rel / prev > 0.005 && rel / prev < 0.02, "ratio %g", rel / prev);
        prev = rel;
    }
    somac_source_free(s);
}
END_TEST

START_TEST(loop_gradients)
{
    double c[3] = {0.001, 0.02, -0.01}, ax[3] = {0.2, 1, 0.4}, R = 0.03;
    somac_source *s = loop_source(c, ax, R, 4);
    double pts[][3] = {{0.001, 0.02, -0.01},   /* centre */
                       {0.0, 0.05, 0.02},      /* near the wire */
                       {0.02, -0.04, 0.1},     /* off axis */
                       {0.3, 0.2, -0.5},       /* far */
                       {0.001 + 0.02 * 0.2, 0.02 + 0.02, -0.01 + 0.02 * 0.4}}; /* on the axis */
    for (int k = 0; k < 5; k++) {
        double q[3] = {pts[k][0] - c[0], pts[k][1] - c[1], pts[k][2] - c[2]};
        check_source(s, 0.3, NULL, pts[k], fmin(norm3(q) + 0.005, 0.01));
    }
    somac_source_free(s);
    /* across the kernel's branches: the axis expansion (rho < 1e-3 of the
     * distance), the series (k^2 < 1e-2) and the elliptic form */
    double o[3] = {0, 0, 0}, zax[3] = {0, 0, 1};
    s = loop_source(o, zax, 0.03, 2);
    for (double z = -0.05; z <= 0.05; z += 0.025)
        for (double rho = 1e-7; rho < 0.3; rho *= 1.6) {
            double p[3] = {0.6 * rho, -0.8 * rho, z};
            double dw = hypot(rho - 0.03, z);
            if (dw > 1e-3)
                check_source(s, 0, NULL, p, fmin(dw, 0.01));
        }
    somac_source_free(s);
}
END_TEST

/* Thick coil: uniform current density J = N I / ((R2 - R1) L); on its axis
 * B_z = (mu0 J / 2) [z1 ln((R2 + sqrt(R2^2 + z1^2)) / (R1 + sqrt(R1^2 + z1^2)))
 *                   - z2 ln(... z2 ...)],  z1 = z + L/2, z2 = z - L/2
 * (the integral of the loop's on-axis field over the winding). */
static double thick_axis(double R1, double R2, double L, double NI, double z)
{
    double J = NI / ((R2 - R1) * L), z1 = z + L / 2, z2 = z - L / 2;
    double t1 = z1 * log((R2 + hypot(R2, z1)) / (R1 + hypot(R1, z1)));
    double t2 = z2 * log((R2 + hypot(R2, z2)) / (R1 + hypot(R1, z2)));
    return 0.5 * MU0 * J * (t1 - t2);
}

START_TEST(thick_coil)
{
    somac_coil k = {{0, 0, 0}, {0, 0, 1}, 0.04, 0.06, 0.03, 200, 1.5, 12, 12};
    somac_source *s;
    char msg[256];
    ck_assert_msg(somac_source_coil(&k, &s, msg, sizeof msg) == 0, "%s", msg);
    double zs[] = {0, 0.01, 0.05, 0.2, -0.12};
    for (int i = 0; i < 5; i++) {
        double p[3] = {0, 0, zs[i]}, B[3];
        ck_assert_int_eq(somac_source_eval(s, 0, NULL, p, B, NULL, NULL), 0);
        close_rel(B[2], thick_axis(0.04, 0.06, 0.03, 300, zs[i]), 1e-10, "thick coil on axis");
    }
    double pts[][3] = {{0.01, 0.02, 0.0}, {0.02, 0.07, 0.05}, {0, 0.1, 0.0}, {0.05, -0.05, -0.09}};
    for (int i = 0; i < 4; i++)
        check_source(s, 0.1, NULL, pts[i], 0.01);
    /* a point in the winding is rejected */
    double in[3] = {0, 0.05, 0.01}, B[3];
    somac_field_value v;
    ck_assert_int_eq(somac_source_eval_full(s, 0, NULL, in, &v, msg, sizeof msg), SOMAC_FIELD_EINVAL);
    ck_assert_msg(strstr(msg, "inside the coil's winding"), "%s", msg);
    ck_assert_int_eq(somac_source_eval(s, 0, NULL, in, B, NULL, NULL), SOMAC_FIELD_EINVAL);
    somac_source_free(s);
}
END_TEST

START_TEST(coil_pair)
{
    double c[3] = {0, 0.004, -0.01}, R = 0.05, D = 0.07, strength = 0.04;
    somac_source *s;
    char msg[256];
    ck_assert_msg(somac_source_coil_pair(R, D, c, strength, &s, msg, sizeof msg) == 0, "%s", msg);
    for (double th = -1; th <= 4; th += 0.7) {
        double B[3], u[3] = {0, -sin(th), cos(th)};
        ck_assert_int_eq(somac_source_eval(s, th, NULL, c, B, NULL, NULL), 0);
        close_rel(norm3(B), strength, 1e-13, "|B(c)|");
        for (int i = 0; i < 3; i++)
            ck_assert(fabs(B[i] - strength * u[i]) < 1e-14);
        double p[3] = {0.003, 0.01, 0.015};
        check_source(s, th, NULL, p, 0.01);
    }
    /* the current: two loops' on-axis fields at distance D/2 */
    double I = somac_coil_pair_current(R, D, strength);
    close_rel(2 * MU0 * I * R * R / (2 * pow(R * R + D * D / 4, 1.5)), strength, 1e-15, "pair current");
    somac_source_free(s);
}
END_TEST

/* The pair fit recovers a pair from its own on-axis profile, computed here
 * from the loop's closed form; and a pair of radius 30 mm reproduces the
 * paper's 42/38/42 mT at -15/0/+15 mm exactly (two values, two unknowns). */
START_TEST(coil_pair_fit)
{
    double R = 0.04, D = 0.062, I = 1234;
    double z[7], b[7];
    for (int i = 0; i < 7; i++) {
        z[i] = -0.03 + 0.01 * i;
        double a1 = R * R + (z[i] - D / 2) * (z[i] - D / 2), a2 = R * R + (z[i] + D / 2) * (z[i] + D / 2);
        b[i] = MU0 * I * R * R / 2 * (pow(a1, -1.5) + pow(a2, -1.5));
    }
    double Df, If, rms;
    char msg[256];
    ck_assert_msg(somac_coil_pair_fit(R, z, b, 7, &Df, &If, &rms, msg, sizeof msg) == 0, "%s", msg);
    close_rel(Df, D, 1e-6, "fitted separation");
    close_rel(If, I, 1e-6, "fitted current");
    ck_assert(rms < 1e-9 * b[3]);

    double zp[3] = {-0.015, 0, 0.015}, bp[3] = {0.042, 0.038, 0.042};
    ck_assert_msg(somac_coil_pair_fit(0.03, zp, bp, 3, &Df, &If, &rms, msg, sizeof msg) == 0, "%s", msg);
    ck_assert_msg(rms < 1e-9, "rms %g T", rms);
    /* the near solution: no pair with a smaller separation fits (the ratio
     * B(15 mm)/B(0) of the closed form grows with D up to it) */
    for (double Dt = 0.5 * Df; Dt < 0.999 * Df; Dt += 0.01 * Df) {
        double ratio = (pow(0.03 * 0.03 + (0.015 - Dt / 2) * (0.015 - Dt / 2), -1.5) +
                        pow(0.03 * 0.03 + (0.015 + Dt / 2) * (0.015 + Dt / 2), -1.5)) /
                       (2 * pow(0.03 * 0.03 + Dt * Dt / 4, -1.5));
        ck_assert_msg(ratio < 42.0 / 38, "D = %g m also fits", Dt);
    }
    double c[3] = {0, 0, 0};
    somac_source *s;
    ck_assert_int_eq(somac_source_coil_pair(0.03, Df, c, 0.038, &s, msg, sizeof msg), 0);
    for (int i = 0; i < 3; i++) {
        double p[3] = {0, 0, zp[i]}, B[3];
        somac_source_eval(s, 0, NULL, p, B, NULL, NULL);
        close_rel(norm3(B), bp[i], 1e-7, "42/38/42 profile");
    }
    somac_source_free(s);
    ck_assert_int_eq(somac_coil_pair_fit(0, zp, bp, 3, &Df, &If, &rms, msg, sizeof msg), SOMAC_FIELD_EINVAL);
    ck_assert_int_eq(somac_coil_pair_fit(0.03, zp, bp, 1, &Df, &If, &rms, msg, sizeof msg), SOMAC_FIELD_EINVAL);
}
END_TEST

/* Eight coils on a ring around the workspace (an eight-coil navigation
 * system); the commanded field is reproduced when feasible; tight bounds
 * leave a residual that the least squares reports. */
static void ring_coils(somac_coil *k, double bound)
{
    for (int i = 0; i < 8; i++) {
        double a = 2 * M_PI * i / 8, el = (i % 2 ? 0.5 : -0.5);
        double d[3] = {sin(el), cos(el) * cos(a), cos(el) * sin(a)};
        double c[3] = {0.12 * d[0], 0.12 * d[1], 0.12 * d[2]}, ax[3] = {-d[0], -d[1], -d[2]};
        somac_coil_loop(&k[i], c, ax, 0.04, bound);
        k[i].turns = 300;
    }
}

START_TEST(coil_system)
{
    somac_coil k[8];
    ring_coils(k, 100); /* the unconstrained currents stay below 80 A */
    somac_coil_system_spec sp = {8, k, {0, 0.005, -0.003}, 0.04, 0, {{0}}};
    somac_source *s;
    char msg[256];
    ck_assert_msg(somac_source_coil_system(&sp, &s, msg, sizeof msg) == 0, "%s", msg);
    for (double th = 0; th < 6; th += 0.9) {
        double I[8], res, B[3], u[3] = {0, -sin(th), cos(th)};
        int nb;
        ck_assert_int_eq(somac_coil_system_currents(s, th, I, &res, &nb), 0);
        ck_assert_int_eq(nb, 0);
        ck_assert_msg(res < 1e-9 * 0.04, "residual %g", res);
        ck_assert_int_eq(somac_source_eval(s, th, NULL, sp.aim, B, NULL, NULL), 0);
        for (int i = 0; i < 3; i++)
            ck_assert_msg(fabs(B[i] - 0.04 * u[i]) < 1e-10, "B[%d] = %g", i, B[i]);
        /* B is linear in the currents: the sum of the coils' own fields */
        double Bs[3] = {0, 0, 0};
        for (int c = 0; c < 8; c++) {
            somac_coil one = k[c];
            one.current = I[c];
            somac_source *o;
            ck_assert_int_eq(somac_source_coil(&one, &o, NULL, 0), 0);
            double b[3];
            somac_source_eval(o, 0, NULL, sp.aim, b, NULL, NULL);
            for (int i = 0; i < 3; i++)
                Bs[i] += b[i];
            somac_source_free(o);
        }
        for (int i = 0; i < 3; i++)
            ck_assert(fabs(Bs[i] - B[i]) < 1e-14);
        double p[3] = {0.004, 0.01, 0.02};
        check_source(s, th, NULL, p, 0.02);
    }
    somac_source_free(s);

    /* bounds too tight for 40 mT: currents at the bound, residual > 0 and
     * no smaller than the best achievable with every current at its bound
     * along the commanded direction would allow */
    ring_coils(k, 2);
    ck_assert_int_eq(somac_source_coil_system(&sp, &s, msg, sizeof msg), 0);
    double I[8], res;
    int nb;
    ck_assert_int_eq(somac_coil_system_currents(s, 0.7, I, &res, &nb), 0);
    ck_assert(nb > 0);
    ck_assert_msg(res > 1e-3, "residual %g T", res);
    for (int c = 0; c < 8; c++)
        ck_assert(fabs(I[c]) <= 2 * (1 + 1e-12));
    double B[3];
    somac_source_eval(s, 0.7, NULL, sp.aim, B, NULL, NULL);
    double e[3] = {B[0], B[1] + 0.04 * sin(0.7), B[2] - 0.04 * cos(0.7)};
    close_rel(norm3(e), res, 1e-9, "reported residual = |B(aim) - commanded|");
    /* optimality: no single current change within the bounds lowers it */
    for (int c = 0; c < 8; c++)
        for (int sg = -1; sg <= 1; sg += 2) {
            somac_coil one = k[c];
            double d = 1e-3 * sg;
            if (fabs(I[c] + d) > 2)
                continue;
            one.current = d;
            somac_source *o;
            somac_source_coil(&one, &o, NULL, 0);
            double b[3];
            somac_source_eval(o, 0, NULL, sp.aim, b, NULL, NULL);
            double f[3] = {e[0] + b[0], e[1] + b[1], e[2] + b[2]};
            ck_assert_msg(norm3(f) >= res * (1 - 1e-9), "coil %d could improve", c);
            somac_source_free(o);
        }
    double p[3] = {0.004, 0.01, 0.02};
    check_source(s, 0.7, NULL, p, 0.02);
    somac_source_free(s);

    /* a commanded zero gradient as well */
    ring_coils(k, 1e4);
    sp.gradient_weight = 0.05;
    ck_assert_int_eq(somac_source_coil_system(&sp, &s, msg, sizeof msg), 0);
    ck_assert_int_eq(somac_coil_system_currents(s, 1.1, I, &res, &nb), 0);
    double G[3][3];
    somac_source_eval(s, 1.1, NULL, sp.aim, B, G, NULL);
    ck_assert_msg(res < 1e-8 * 0.04, "residual with gradient %g", res);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            ck_assert_msg(fabs(G[i][j]) < 1e-6, "G[%d][%d] = %g T/m", i, j, G[i][j]);
    check_source(s, 1.1, NULL, p, 0.02);
    somac_source_free(s);
}
END_TEST

/* magpylib's published cylinder test vector: polarisation 1 T along z,
 * diameter 1 mm, height 1 mm, observer (1, 2, 3) mm:
 * B = (0.77141782, 1.54283565, 1.10384481) mT. */
START_TEST(cylinder_magpylib)
{
    somac_magnet m = {1.0, 1e-3, 1e-3, SOMAC_MAGNET_CYLINDER};
    double c[3] = {0, 0, 0}, ax[3] = {0, 0, 1}, p[3] = {1e-3, 2e-3, 3e-3}, B[3];
    somac_source *s;
    ck_assert_int_eq(somac_source_magnet(&m, c, ax, &s, NULL, 0), 0);
    ck_assert_int_eq(somac_source_eval(s, 0, NULL, p, B, NULL, NULL), 0);
    close_rel(B[0], 0.77141782e-3, 1e-8, "B_x");
    close_rel(B[1], 1.54283565e-3, 1e-8, "B_y");
    close_rel(B[2], 1.10384481e-3, 1e-8, "B_z");
    check_source(s, 0, NULL, p, 1e-3);
    somac_source_free(s);
}
END_TEST

START_TEST(cylinder_axis_and_far)
{
    double Br = 1.42, D = 0.05, L = 0.05, R = D / 2;
    somac_magnet m = {Br, D, L, SOMAC_MAGNET_CYLINDER};
    double c[3] = {0, 0, 0}, ax[3] = {0, 0, 1};
    somac_source *s;
    ck_assert_int_eq(somac_source_magnet(&m, c, ax, &s, NULL, 0), 0);
    for (double z = L / 2 * 1.001; z < 2; z *= 1.7)
        for (int sg = -1; sg <= 1; sg += 2) {
            double p[3] = {0, 0, sg * z}, B[3], zz = sg * z;
            ck_assert_int_eq(somac_source_eval(s, 0, NULL, p, B, NULL, NULL), 0);
            double want = Br / 2 * ((zz + L / 2) / sqrt(R * R + (zz + L / 2) * (zz + L / 2)) -
                                    (zz - L / 2) / sqrt(R * R + (zz - L / 2) * (zz - L / 2)));
            close_rel(B[2], want, 1e-13 + 1e-16 * pow(z / L, 3), "cylinder on axis");
            close_rel(somac_magnet_axial_field(&m, z), want, 1e-13 + 1e-16 * pow(z / L, 3), "axial field helper");
        }
    /* far away: the dipole |m| = B_r V / mu0; relative error ~ (size/r)^2 */
    somac_magnet md = m;
    md.model = SOMAC_MAGNET_DIPOLE;
    somac_source *d;
    ck_assert_int_eq(somac_source_magnet(&md, c, ax, &d, NULL, 0), 0);
    double dir[3] = {0.36, 0.48, 0.8}, prev = 0;
    for (double r = 0.5; r <= 5.01; r *= sqrt(10)) {
        double p[3] = {r * dir[0], r * dir[1], r * dir[2]}, B[3], Bd[3];
        ck_assert_int_eq(somac_source_eval(s, 0, NULL, p, B, NULL, NULL), 0);
        ck_assert_int_eq(somac_source_eval(d, 0, NULL, p, Bd, NULL, NULL), 0);
        double e[3] = {B[0] - Bd[0], B[1] - Bd[1], B[2] - Bd[2]};
        double rel = norm3(e) / norm3(Bd);
        ck_assert_msg(rel < 0.5 * (L / r) * (L / r), "r = %g m: dipole difference %g", r, rel);
        if (prev > 0)
            ck_assert_msg(rel / prev > 0.07 && rel / prev < 0.13, "ratio %g per half decade", rel / prev);
        prev = rel;
        if (r < 2) /* beyond ~30 sizes the difference of B (the check) loses digits */
            check_source(s, 0, NULL, p, r / 2);
        check_source(d, 0, NULL, p, r / 2);
    }
    /* B_rho (from the loops' vector potential at the two ends) equals
     * Derby & Olbert's form B0 [alpha+ cel(kc+,1,1,-1) - alpha- cel(kc-,1,1,-1)] */
    for (double zz = -0.1; zz <= 0.1; zz += 0.0137)
        for (double rho = 0.001; rho < 0.2; rho *= 1.9) {
            double p[3] = {rho, 0, zz}, B[3];
            if (rho <= R && fabs(zz) <= L / 2)
                continue;
            ck_assert_int_eq(somac_source_eval(s, 0, NULL, p, B, NULL, NULL), 0);
            double zp = zz + L / 2, zm = zz - L / 2, ap = R + rho, am = R - rho;
            double dp = sqrt(zp * zp + ap * ap), dm = sqrt(zm * zm + ap * ap);
            double kp = sqrt(zp * zp + am * am) / dp, km = sqrt(zm * zm + am * am) / dm;
            double want = Br / M_PI * (R / dp * somac__cel(kp, 1, 1, -1) - R / dm * somac__cel(km, 1, 1, -1));
            ck_assert_msg(fabs(B[0] - want) <= 1e-12 * Br, "B_rho %g, Derby & Olbert %g", B[0], want);
        }
    /* gradients near the magnet: beside, above the face, off the edge */
    double pts[][3] = {{0.0, 0.03, 0.0}, {0.001, 0.002, 0.03}, {0.01, 0.02, -0.03}, {0, 0, -0.026}};
    for (int i = 0; i < 4; i++)
        check_source(s, 0, NULL, pts[i], 1e-3);
    somac_source_free(s);
    somac_source_free(d);
}
END_TEST

/* A magnet is its equivalent solenoid: the cylinder's field equals that of a
 * one-layer coil of the same radius and length carrying N I = J L / mu0
 * (a Gauss-Legendre quadrature of loops, independent of Derby & Olbert). */
START_TEST(cylinder_is_solenoid)
{
    double J = 1.2, D = 0.02, L = 0.03;
    somac_magnet m = {J, D, L, SOMAC_MAGNET_CYLINDER};
    double c[3] = {0, 0.001, -0.002}, ax[3] = {0, 0.6, 0.8};
    somac_coil k = {{0, 0.001, -0.002}, {0, 0.6, 0.8}, D / 2, D / 2, L, 1, J * L / MU0, 0, 16};
    somac_source *mag, *sol;
    char msg[256];
    ck_assert_int_eq(somac_source_magnet(&m, c, ax, &mag, msg, sizeof msg), 0);
    ck_assert_msg(somac_source_coil(&k, &sol, msg, sizeof msg) == 0, "%s", msg);
    double pts[][3] = {{0.05, 0.0, 0.0}, {0.0, 0.04, 0.05}, {0.02, -0.06, 0.01}, {0.0, 0.1, 0.12}};
    for (int i = 0; i < 4; i++) {
        somac_field_value a, b;
        eval_ok(mag, 0, NULL, pts[i], &a);
        eval_ok(sol, 0, NULL, pts[i], &b);
        double bn = norm3(a.B), gn = 0;
        for (int r = 0; r < 9; r++)
            gn = fmax(gn, fabs(a.G[r / 3][r % 3]));
        for (int r = 0; r < 3; r++) {
            ck_assert_msg(fabs(a.B[r] - b.B[r]) <= 1e-9 * bn, "B[%d]: magnet %g, solenoid %g", r, a.B[r], b.B[r]);
            for (int q = 0; q < 3; q++)
                ck_assert_msg(fabs(a.G[r][q] - b.G[r][q]) <= 1e-8 * gn, "G[%d][%d]: magnet %g, solenoid %g",
                              r, q, a.G[r][q], b.G[r][q]);
        }
    }
    somac_source_free(mag);
    somac_source_free(sol);
}
END_TEST

/* EPM: straight below it the field points along u(theta) with the magnet's
 * mid-plane magnitude (for the dipole model the closed form
 * mu0 m / (4 pi h^3)); following the tip it is the same field translated;
 * the height helper inverts the mid-plane field. */
START_TEST(epm)
{
    somac_magnet m = {1.45, 0.05, 0.05, SOMAC_MAGNET_CYLINDER};
    double h;
    char msg[256];
    ck_assert_msg(somac_epm_height(&m, 0.04, &h, msg, sizeof msg) == 0, "%s", msg);
    close_rel(somac_magnet_side_field(&m, h), 0.04, 1e-11, "height gives 40 mT");
    /* the same magnet as a fixed source, axis along z: at (h, 0, 0) B = -0.04 z_hat */
    double o[3] = {0, 0, 0}, zax[3] = {0, 0, 1}, ph[3] = {h, 0, 0}, Bf[3];
    somac_source *f;
    ck_assert_int_eq(somac_source_magnet(&m, o, zax, &f, NULL, 0), 0);
    ck_assert_int_eq(somac_source_eval(f, 0, NULL, ph, Bf, NULL, NULL), 0);
    ck_assert(fabs(Bf[2] + 0.04) < 1e-12 && fabs(Bf[0]) < 1e-15 && fabs(Bf[1]) < 1e-15);
    somac_source_free(f);
    double aim[3] = {0, -0.006, 0.02};
    somac_source *s, *t;
    ck_assert_int_eq(somac_source_epm(&m, h, aim, &s, msg, sizeof msg), 0);
    ck_assert_int_eq(somac_source_epm(&m, h, NULL, &t, msg, sizeof msg), 0);
    ck_assert_int_eq(somac_source_tip_dependence(s), SOMAC_TIP_NONE);
    ck_assert_int_eq(somac_source_tip_dependence(t), SOMAC_TIP_TRANSLATES);
    for (double th = 0; th < 6.3; th += 0.5) {
        double B[3], u[3] = {0, -sin(th), cos(th)};
        ck_assert_int_eq(somac_source_eval(s, th, NULL, aim, B, NULL, NULL), 0);
        for (int i = 0; i < 3; i++)
            ck_assert_msg(fabs(B[i] - 0.04 * u[i]) < 1e-12, "below the EPM B[%d] = %g", i, B[i]);
        double tip[3] = {0, 0.01, -0.02}, p[3] = {0, 0.012, -0.015}, q[3], Bt[3];
        for (int i = 0; i < 3; i++)
            q[i] = p[i] - tip[i] + aim[i];
        ck_assert_int_eq(somac_source_eval(t, th, tip, p, Bt, NULL, NULL), 0);
        ck_assert_int_eq(somac_source_eval(s, th, NULL, q, B, NULL, NULL), 0);
        for (int i = 0; i < 3; i++)
            ck_assert(fabs(B[i] - Bt[i]) < 1e-15);
        check_source(s, th, NULL, p, 0.01);
        check_source(t, th, tip, p, 0.01);
    }
    /* dipole model: the height follows from mu0 m / (4 pi h^3) = |B| */
    somac_magnet md = m;
    md.model = SOMAC_MAGNET_DIPOLE;
    ck_assert_int_eq(somac_epm_height(&md, 0.04, &h, msg, sizeof msg), 0);
    close_rel(h, cbrt(1.45 * 0.025 * 0.025 * 0.05 / (4 * 0.04)), 1e-11, "dipole height");
    somac_source *sd;
    ck_assert_int_eq(somac_source_epm(&md, h, NULL, &sd, msg, sizeof msg), 0);
    double tip[3] = {0, 0.01, -0.02}, p[3] = {0, 0.012, -0.015}, B[3];
    ck_assert_int_eq(somac_source_eval(sd, 2.0, tip, tip, B, NULL, NULL), 0);
    close_rel(norm3(B), 0.04, 1e-12, "dipole EPM below");
    check_source(sd, 2.0, tip, p, 0.01);
    ck_assert_int_eq(somac_epm_height(&m, 2.0, &h, msg, sizeof msg), SOMAC_FIELD_EINVAL);
    ck_assert_msg(strstr(msg, "not reached"), "%s", msg);
    somac_source_free(s);
    somac_source_free(t);
    somac_source_free(sd);
}
END_TEST

START_TEST(uniform_and_sum)
{
    somac_source *u, *l, *e, *sum;
    char msg[256];
    ck_assert_int_eq(somac_source_uniform(0.04, &u, msg, sizeof msg), 0);
    for (double th = -3; th < 7; th += 0.37) {
        double p[3] = {0.1, -0.2, 0.3}, B[3], G[3][3], dB[3];
        ck_assert_int_eq(somac_source_eval(u, th, NULL, p, B, G, dB), 0);
        ck_assert(B[0] == 0 && B[1] == 0.04 * -sin(th) && B[2] == 0.04 * cos(th));
        ck_assert(dB[0] == 0 && dB[1] == -0.04 * cos(th) && dB[2] == -0.04 * sin(th));
        for (int i = 0; i < 9; i++)
            ck_assert(G[i / 3][i % 3] == 0);
    }
    double c[3] = {0, 0.05, 0}, ax[3] = {0, 1, 0};
    l = loop_source(c, ax, 0.02, 500);
    somac_magnet m = {1.3, 0.03, 0.02, SOMAC_MAGNET_CYLINDER};
    ck_assert_int_eq(somac_source_epm(&m, 0.08, NULL, &e, msg, sizeof msg), 0);
    somac_source *parts[3] = {u, l, e};
    ck_assert_int_eq(somac_source_sum(parts, 3, &sum, msg, sizeof msg), 0);
    ck_assert_int_eq(somac_source_tip_dependence(sum), SOMAC_TIP_PARTLY);
    double tip[3] = {0, 0.003, 0.01}, p[3] = {0, -0.01, 0.02};
    somac_field_value vs, v[3];
    eval_ok(sum, 0.9, tip, p, &vs);
    for (int k = 0; k < 3; k++)
        eval_ok(parts[k], 0.9, tip, p, &v[k]);
    for (int i = 0; i < 3; i++) {
        ck_assert(fabs(vs.B[i] - (v[0].B[i] + v[1].B[i] + v[2].B[i])) < 1e-16);
        ck_assert(fabs(vs.dB_dtheta[i] - (v[0].dB_dtheta[i] + v[1].dB_dtheta[i] + v[2].dB_dtheta[i])) < 1e-16);
        for (int j = 0; j < 3; j++) {
            ck_assert(fabs(vs.G[i][j] - (v[0].G[i][j] + v[1].G[i][j] + v[2].G[i][j])) < 1e-14);
            ck_assert(vs.dB_dtip[i][j] == v[2].dB_dtip[i][j]);
        }
    }
    check_source(sum, 0.9, tip, p, 0.01);
    ck_assert_str_eq(somac_source_name(sum), "sum");
    somac_source_free(sum); /* frees the parts */
}
END_TEST

/* Concurrent evaluation of one const source gives what serial evaluation
 * gives (no hidden state in the sources). */
START_TEST(concurrent_eval)
{
    somac_source *parts[3], *sum;
    double c[3] = {0, 0.05, 0}, ax[3] = {0, 1, 0}, pc[3] = {0, 0, 0};
    parts[0] = loop_source(c, ax, 0.02, 500);
    somac_magnet m = {1.3, 0.03, 0.02, SOMAC_MAGNET_CYLINDER};
    ck_assert_int_eq(somac_source_epm(&m, 0.08, NULL, &parts[1], NULL, 0), 0);
    ck_assert_int_eq(somac_source_coil_pair(0.03, 0.05, pc, 0.04, &parts[2], NULL, 0), 0);
    ck_assert_int_eq(somac_source_sum(parts, 3, &sum, NULL, 0), 0);
    enum { NP = 256 };
    static double ser[NP][12], par[NP][12];
    double tip[3] = {0, 0.004, 0.01};
    for (int pass = 0; pass < 2; pass++) {
        double (*out)[12] = pass ? par : ser;
#pragma omp parallel for if (pass)
        for (int i = 0; i < NP; i++) {
            double p[3] = {0.001 * (i % 7), 0.0001 * i - 0.01, 0.02 - 0.00013 * i}, G[3][3];
            somac_source_eval(sum, 0.01 * i, tip, p, out[i], G, out[i] + 3);
            memcpy(out[i] + 6, G[1], 6 * sizeof(double));
        }
    }
    ck_assert(memcmp(ser, par, sizeof ser) == 0);
    somac_source_free(sum);
}
END_TEST

/* Every bad input gets a status and a one-line message naming it. */
static void bad(int rc, const char *msg, const char *want)
{
    ck_assert_int_eq(rc, SOMAC_FIELD_EINVAL);
    ck_assert_msg(strstr(msg, want), "message '%s' lacks '%s'", msg, want);
    ck_assert_msg(!strchr(msg, '\n'), "message '%s' is not one line", msg);
}

START_TEST(bad_input)
{
    char msg[256];
    somac_source *s = (somac_source *)&msg; /* must be reset to NULL */
    double c[3] = {0, 0, 0}, ax[3] = {0, 0, 1}, zero[3] = {0, 0, 0};
    somac_coil k;
    somac_coil_loop(&k, c, ax, 0, 1);
    bad(somac_source_coil(&k, &s, msg, sizeof msg), msg, "radius must be positive");
    ck_assert_ptr_null(s);
    somac_coil_loop(&k, c, ax, -0.01, 1);
    bad(somac_source_coil(&k, &s, msg, sizeof msg), msg, "radius must be positive");
    somac_coil_loop(&k, c, zero, 0.01, 1);
    bad(somac_source_coil(&k, &s, msg, sizeof msg), msg, "axis");
    somac_coil_loop(&k, c, ax, 0.01, NAN);
    bad(somac_source_coil(&k, &s, msg, sizeof msg), msg, "current is not finite");
    bad(somac_source_uniform(INFINITY, &s, msg, sizeof msg), msg, "strength");
    bad(somac_source_coil_pair(0, 0.1, c, 0.04, &s, msg, sizeof msg), msg, "radius must be positive");
    double off[3] = {0.01, 0, 0};
    bad(somac_source_coil_pair(0.05, 0.1, off, 0.04, &s, msg, sizeof msg), msg, "bending plane");
    somac_magnet m = {1.4, 0.05, -0.05, SOMAC_MAGNET_CYLINDER};
    bad(somac_source_epm(&m, 0.1, NULL, &s, msg, sizeof msg), msg, "length must be positive");
    m.length = 0.05;
    bad(somac_source_epm(&m, 0.02, NULL, &s, msg, sizeof msg), msg, "must exceed the magnet's radius");
    bad(somac_source_epm(&m, 0.1, off, &s, msg, sizeof msg), msg, "aim point must lie in the bending plane");
    somac_coil ring[1];
    somac_coil_loop(&ring[0], c, ax, 0.05, 10);
    somac_coil_system_spec sp = {1, ring, {0.02, 0, 0}, 0.04, 0, {{0}}};
    bad(somac_source_coil_system(&sp, &s, msg, sizeof msg), msg, "aim point must lie in the bending plane");
    sp.aim[0] = 0;
    sp.aim[1] = 0.05; /* on the wire */
    bad(somac_source_coil_system(&sp, &s, msg, sizeof msg), msg, "on the loop's wire");
    sp.n = 0;
    bad(somac_source_coil_system(&sp, &s, msg, sizeof msg), msg, "coils");
    bad(somac_source_sum(NULL, 0, &s, msg, sizeof msg), msg, "at least one source");

    /* points: on a wire, inside a magnet, not finite; a missing tip */
    somac_field_value v;
    somac_source *l = loop_source(c, ax, 0.05, 1);
    double wire[3] = {0.03, 0.04, 0}, nanp[3] = {0, NAN, 0};
    bad(somac_source_eval_full(l, 0, NULL, wire, &v, msg, sizeof msg), msg, "on the loop's wire");
    bad(somac_source_eval_full(l, 0, NULL, nanp, &v, msg, sizeof msg), msg, "not finite");
    bad(somac_source_eval_full(l, NAN, NULL, c, &v, msg, sizeof msg), msg, "theta is not finite");
    somac_source_free(l);
    ck_assert_int_eq(somac_source_magnet(&m, c, ax, &s, msg, sizeof msg), 0);
    double inside[3] = {0.01, 0.01, 0.02}, face[3] = {0, 0, 0.025};
    bad(somac_source_eval_full(s, 0, NULL, inside, &v, msg, sizeof msg), msg, "inside the magnet");
    bad(somac_source_eval_full(s, 0, NULL, face, &v, msg, sizeof msg), msg, "inside the magnet");
    somac_source_free(s);
    ck_assert_int_eq(somac_source_epm(&m, 0.1, NULL, &s, msg, sizeof msg), 0);
    bad(somac_source_eval_full(s, 0, NULL, c, &v, msg, sizeof msg), msg, "tip is missing");
    double tip[3] = {0, 0, 0}, below_in[3] = {0.1, 0, 0};
    bad(somac_source_eval_full(s, 0, tip, below_in, &v, msg, sizeof msg), msg, "inside the magnet");
    somac_source_free(s);
}
END_TEST

static Suite *suite(void)
{
    Suite *s = suite_create("field");
    TCase *t = tcase_create("sources");
    tcase_set_timeout(t, 60);
    tcase_add_test(t, cel_against_gsl);
    tcase_add_test(t, loop_on_axis);
    tcase_add_test(t, loop_near_axis);
    tcase_add_test(t, agm_against_gsl);
    tcase_add_test(t, third_derivatives);
    tcase_add_test(t, contact_named);
    tcase_add_test(t, loop_magpylib);
    tcase_add_test(t, loop_far_is_dipole);
    tcase_add_test(t, loop_gradients);
    tcase_add_test(t, thick_coil);
    tcase_add_test(t, coil_pair);
    tcase_add_test(t, coil_pair_fit);
    tcase_add_test(t, coil_system);
    tcase_add_test(t, cylinder_magpylib);
    tcase_add_test(t, cylinder_axis_and_far);
    tcase_add_test(t, cylinder_is_solenoid);
    tcase_add_test(t, epm);
    tcase_add_test(t, uniform_and_sum);
    tcase_add_test(t, concurrent_eval);
    tcase_add_test(t, bad_input);
    suite_add_tcase(s, t);
    return s;
}

int main(void)
{
    return test_run(suite());
}
