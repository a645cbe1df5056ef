/* test_push.c -- the frictional push (somac/push.h): friction-free and rigid
 * limits, the stability of the straight ball chain against an independent
 * heavy-column estimate, the energy balance of every increment, the rod force
 * against the whole chain's equilibrium, the regularisation, derivatives,
 * and bad input. */
#include <check.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "push/push_impl.h"
#include "somac.h"

static void setup(somac_design *d, somac_push_opts *o, int kind, double mus, double muk)
{
    somac_design_default(d);
    somac_push_default(o);
    somac_push_table2(d, o);
    o->kind = kind;
    o->mu_s = mus;
    o->mu_k = muk;
    o->steps = 60;
}

static double run(const somac_design *d, const somac_push_opts *o, somac_push_result *r)
{
    ck_assert_int_eq(somac_push_run(d, d->stiffness, o, r), SOMAC_OK);
    ck_assert_int_eq(r->steps_done, o->steps);
    return r->transmission;
}

/* Without friction nothing resists: both catheters move with the rod. */
START_TEST(zero_friction)
{
    for (int kind = 0; kind < 2; kind++) {
        somac_design d;
        somac_push_opts o;
        somac_push_result r;
        setup(&d, &o, kind, 0, 0);
        double T = run(&d, &o, &r);
        ck_assert_msg(fabs(T - 1) < 1e-6, "kind %d: transmission %.9f", kind, T);
        ck_assert(r.max_friction == 0);
        somac_push_free(&r);
    }
}
END_TEST

/* A SO-MAC with springs a million times stiffer is a rigid chain: it
 * transmits the whole push at any friction. */
START_TEST(rigid_chain)
{
    const double mus[] = {0.3, 1.0, 3.0};
    for (int i = 0; i < 3; i++) {
        somac_design d;
        somac_push_opts o;
        somac_push_result r;
        setup(&d, &o, SOMAC_PUSH_DESIGN, mus[i] * 1.2, mus[i]);
        for (int n = 0; n < 6; n++) {
            d.stiffness[n] *= 1e6;
            o.kc[n] *= 1e6;
        }
        double T = run(&d, &o, &r);
        ck_assert_msg(fabs(T - 1) < 1e-6, "mu %g: transmission %.9f", mus[i], T);
        ck_assert(!r.buckled);
        somac_push_free(&r);
    }
}
END_TEST

/* Springs in series: when every magnet slides, spring j carries the kinetic
 * friction of the magnets distal to it, mu_k W_j, and shortens by that over
 * its k_c (less a little: the neighbours' dipole attraction stiffens it).
 * The rod force is the whole chain's friction, mu_k W (its equilibrium). */
START_TEST(series_springs_and_rod_force)
{
    somac_design d;
    somac_push_opts o;
    somac_push_result r;
    setup(&d, &o, SOMAC_PUSH_DESIGN, 0.8, 0.5);
    run(&d, &o, &r);
    double V = M_PI / 4 * 1.5e-3 * 1.5e-3 * 2e-3, w = o.density * V * o.gravity;
    /* neighbours' attraction 6 K / r^4 (coaxial dipoles) softens spring n by
     * its slope 24 K / r^5 at r = l_m + l_s */
    double mm = 1.42 * V / (4e-7 * M_PI), K = 1e-7 * mm * mm, rr = 2e-3 + M_PI * 1e-3;
    double soft = 24 * K / pow(rr, 5), short_sum = 0;
    for (int n = 1; n <= 6; n++) /* spring n carries magnets 1..n (the tip side) */
        short_sum += o.mu_k * n * w / (o.kc[n - 1] - soft);
    double lag = r.proximal[o.steps] - r.distal[o.steps];
    ck_assert_msg(fabs(lag - short_sum) < 0.03 * short_sum, "lag %.4g um, series %.4g um",
                  lag * 1e6, short_sum * 1e6);
    double F = r.force[o.steps], Wt = 6 * w;
    ck_assert_msg(fabs(F - o.mu_k * Wt) < 1e-6 * o.mu_k * Wt, "rod force %.9g N, mu_k W %.9g N",
                  F, o.mu_k * Wt);
    ck_assert(fabs(r.weight - Wt) < 1e-12);
    somac_push_free(&r);
}
END_TEST

/* The straight ball chain under its sliding friction is a heavy column,
 * clamped at the rod and free at the tip: it buckles when the friction per
 * length q = mu w / D reaches 7.837 B / L^3 (Greenhill).  B, the bending
 * stiffness of a chain of touching dipole spheres, is computed here on its
 * own: a uniform arc of curvature kappa with every moment along its tangent,
 * all pairs summed, energy per sphere = B kappa^2 D / 2.  The simulation's
 * threshold (the eigenvalue of the discrete chain with its Hertz contacts)
 * must lie within a factor 1.2 of it (a 33-sphere chain is a discrete,
 * short column; the two agree to about 4 %). */
START_TEST(ball_chain_heavy_column)
{
    somac_design d;
    somac_push_opts o;
    setup(&d, &o, SOMAC_PUSH_BALL, 0.5, 0.5);
    double D = o.ball_diameter, V = M_PI / 6 * D * D * D;
    double m = o.ball_remanence * V / (4e-7 * M_PI), K = 1e-7 * m * m;
    /* energy per sphere on an arc of curvature kappa, pairs up to 200 apart */
    double e[3], kap0 = 2.0; /* 1/m: arc radius 0.5 m, a gentle bend */
    for (int s = 0; s < 3; s++) {
        double kap = kap0 * s, phi = 2 * asin(D * kap / 2); /* turn per sphere */
        e[s] = 0;
        for (int k = 1; k <= 200; k++) {
            double r = kap > 0 ? 2 / kap * sin(k * phi / 2) : k * D;
            /* moments at angles 0 and k phi; the chord at k phi / 2 */
            double c = cos(k * phi), a = cos(k * phi / 2);
            e[s] += K / (r * r * r) * (c - 3 * a * a);
        }
    }
    double B = (e[2] - 2 * e[1] + e[0]) / (kap0 * kap0) / D; /* d2e/dk2 = B D */
    ck_assert(B > 0);
    int nb = (int)lround(somac_design_total_length(&d) / D);
    double L = (nb - 1) * D + D / 2, w = o.density * V * o.gravity;
    double mu_heavy = 7.837 * B / (L * L * L) / (w / D);
    double mu_cr;
    ck_assert_int_eq(somac_push_critical_mu(&d, NULL, &o, 20, &mu_cr), SOMAC_OK);
    ck_assert_msg(mu_cr > mu_heavy / 1.2 && mu_cr < 1.2 * mu_heavy,
                  "simulated mu_cr %.4g, heavy column %.4g (B = %.4g N m^2)", mu_cr, mu_heavy, B);
    /* below it the straight state is stable, above it not */
    double lam;
    o.mu_s = o.mu_k = 0.8 * mu_cr;
    ck_assert_int_eq(somac_push_stability(&d, NULL, &o, &lam, NULL, NULL), SOMAC_OK);
    ck_assert(lam > 0);
    o.mu_s = o.mu_k = 1.25 * mu_cr;
    ck_assert_int_eq(somac_push_stability(&d, NULL, &o, &lam, NULL, NULL), SOMAC_OK);
    ck_assert(lam < 0);
}
END_TEST

/* Every increment: the rod's work equals the change of elastic + magnetic
 * energy plus the Coulomb dissipation sum mu N |du|.  The regularisation
 * alone can miss by eps / ds = 1e-9 / 1e-4 = 1e-5 of an increment's
 * dissipation; the tolerance is 10 times that.  Stick-slip (mu_s > mu_k)
 * and rolling spheres included. */
START_TEST(energy_balance)
{
    for (int c = 0; c < 3; c++) {
        somac_design d;
        somac_push_opts o;
        somac_push_result r;
        setup(&d, &o, c ? SOMAC_PUSH_BALL : SOMAC_PUSH_DESIGN, 0.7, 0.5);
        if (c == 2) {
            o.ball_roll = 0.05;
            o.steps = 20;
            o.distance = 2e-3;
        }
        run(&d, &o, &r);
        ck_assert_msg(r.energy_error < 1e-4, "case %d: energy balance %.3g", c, r.energy_error);
        double D = 0;
        for (int k = 1; k <= o.steps; k++)
            D += r.dissipated[k];
        ck_assert(D > 0);
        somac_push_free(&r);
    }
}
END_TEST

/* The friction regularisation eps does not move the result: eps / 10 gives
 * the same transmission to 1e-5. */
START_TEST(regularisation_small)
{
    for (int kind = 0; kind < 2; kind++) {
        somac_design d;
        somac_push_opts o;
        somac_push_result r1, r2;
        setup(&d, &o, kind, 0.6, 0.5);
        double T1 = run(&d, &o, &r1);
        o.eps /= 10;
        double T2 = run(&d, &o, &r2);
        ck_assert_msg(fabs(T1 - T2) < 1e-5, "kind %d: %.8f vs %.8f", kind, T1, T2);
        somac_push_free(&r1);
        somac_push_free(&r2);
    }
}
END_TEST

/* Static friction holds: a push far too small to overcome mu_s ... is not
 * possible with a rigid rod; instead, at the first increment no point that
 * sticks carries more than mu_s N, so the rod force is at most mu_s W. */
START_TEST(static_friction_bound)
{
    somac_design d;
    somac_push_opts o;
    somac_push_result r;
    setup(&d, &o, SOMAC_PUSH_DESIGN, 1.0, 0.4);
    run(&d, &o, &r);
    for (int k = 0; k <= o.steps; k++)
        ck_assert_msg(r.force[k] <= 1.0 * r.weight * (1 + 1e-6), "step %d: %.6g N > mu_s W", k,
                      r.force[k]);
    ck_assert(fabs(r.force[o.steps] - 0.4 * r.weight) < 1e-6 * r.weight);
    somac_push_free(&r);
}
END_TEST

/* Analytic gradient and Hessian of the energy against central differences. */
START_TEST(derivatives)
{
    for (int kind = 0; kind < 2; kind++) {
        somac_design d;
        somac_push_opts o;
        setup(&d, &o, kind, 0.5, 0.5);
        somac__push_sys sys;
        char msg[256];
        ck_assert_int_eq(somac__push_build(&d, d.stiffness, &o, &sys, msg, sizeof msg), 0);
        int N3 = 3 * sys.n;
        double *q = malloc(sizeof(double) * N3), *g = calloc(N3, sizeof(double));
        double *H = calloc((size_t)N3 * N3, sizeof(double)), *gp = calloc(N3, sizeof(double));
        double *gm = calloc(N3, sizeof(double));
        somac__push_row(&sys, q);
        for (int a = 0; a < N3; a++) /* deterministic, overlapping spheres too */
            q[a] += (a % 3 == 2 ? 0.05 : 0.01 * sys.diameter) * sin(1.7 * a + 0.3);
        somac__push_energy(&sys, q, g, H);
        double eg = 0, sg = 0, eh = 0, sh = 0;
        for (int a = 0; a < N3; a++) {
            double h = a % 3 == 2 ? 1e-6 : 1e-9, keep = q[a];
            memset(gp, 0, sizeof(double) * N3);
            memset(gm, 0, sizeof(double) * N3);
            q[a] = keep + h;
            double ep = somac__push_energy(&sys, q, gp, NULL);
            q[a] = keep - h;
            double em = somac__push_energy(&sys, q, gm, NULL);
            q[a] = keep;
            eg = fmax(eg, fabs((ep - em) / (2 * h) - g[a]));
            sg = fmax(sg, fabs(g[a]));
            for (int b = 0; b < N3; b++) {
                eh = fmax(eh, fabs((gp[b] - gm[b]) / (2 * h) - H[b * N3 + a]));
                sh = fmax(sh, fabs(H[b * N3 + a]));
            }
        }
        ck_assert_msg(eg < 1e-5 * sg, "kind %d: gradient error %.3g of %.3g", kind, eg, sg);
        ck_assert_msg(eh < 1e-5 * sh, "kind %d: Hessian error %.3g of %.3g", kind, eh, sh);
        free(q);
        free(g);
        free(H);
        free(gp);
        free(gm);
    }
}
END_TEST

/* Bad input: one line naming the problem, nothing run. */
START_TEST(bad_input)
{
    somac_design d;
    somac_push_opts o;
    somac_push_result r;
    char msg[256];
    struct {
        double mus, muk, dist;
        const char *word;
    } c[] = {{-0.1, -0.2, 15e-3, "static friction"},
             {0.5, -0.1, 15e-3, "kinetic friction"},
             {0.3, 0.5, 15e-3, "above static"},
             {0.5, 0.4, 0, "distance"},
             {0.5, 0.4, NAN, "distance"}};
    for (size_t i = 0; i < sizeof c / sizeof c[0]; i++) {
        setup(&d, &o, SOMAC_PUSH_DESIGN, c[i].mus, c[i].muk);
        o.distance = c[i].dist;
        ck_assert_int_eq(somac_push_check(&o, msg, sizeof msg), SOMAC_EINVAL);
        ck_assert_msg(strstr(msg, c[i].word) && !strchr(msg, '\n'), "%s", msg);
        ck_assert_int_eq(somac_push_run(&d, d.stiffness, &o, &r), SOMAC_EINVAL);
        ck_assert(strstr(r.msg, c[i].word));
        somac_push_free(&r);
    }
    setup(&d, &o, SOMAC_PUSH_DESIGN, 0.5, 0.4);
    o.steps = 0;
    ck_assert_int_eq(somac_push_check(&o, msg, sizeof msg), SOMAC_EINVAL);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("push");
    TCase *t = tcase_create("push");
    tcase_set_timeout(t, 300);
    tcase_add_test(t, zero_friction);
    tcase_add_test(t, rigid_chain);
    tcase_add_test(t, series_springs_and_rod_force);
    tcase_add_test(t, ball_chain_heavy_column);
    tcase_add_test(t, energy_balance);
    tcase_add_test(t, regularisation_small);
    tcase_add_test(t, static_friction_bound);
    tcase_add_test(t, derivatives);
    tcase_add_test(t, bad_input);
    suite_add_tcase(s, t);
    SRunner *sr = srunner_create(s);
    srunner_run_all(sr, CK_NORMAL);
    int nf = srunner_ntests_failed(sr);
    srunner_free(sr);
    return nf ? EXIT_FAILURE : EXIT_SUCCESS;
}
