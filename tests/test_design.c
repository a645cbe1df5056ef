/* test_design.c -- the paper's numbers (Table I, p_t, Fig. 5 maxima) and the
 * properties the recursion guarantees for any design. */
#include <check.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_rng.h>

#include "somac.h"
#include "testutil.h"
#include "model/model_impl.h" /* private: the 3-D dipole functions */

#define DEG (M_PI / 180.0)

static somac_stiffness_design sd;
static somac_advance adv;

static somac *make(const somac_design *d)
{
    somac *s = somac_create(d);
    ck_assert_ptr_nonnull(s);
    ck_assert_msg(somac_status_of(s) == SOMAC_OK, "%s", somac_errmsg(s));
    return s;
}

static somac *paper(void)
{
    somac_design d;
    somac_design_default(&d);
    return make(&d);
}

/* Largest |F| of the equilibria of a state, re-evaluated through the API. */
static double state_residual(const somac *s, const somac_state *st, const double *kb)
{
    double F[SOMAC_MAX_SEGMENTS], m = 0;
    ck_assert_int_eq(somac_equilibrium(s, st->t, st->theta, st->alpha, kb, F, NULL), SOMAC_OK);
    for (int i = 0; i < st->t; i++)
        m = fmax(m, fabs(F[i]));
    return m;
}

/* Table I to every printed digit, x 1e-5 N m/rad. */
START_TEST(table_one)
{
    const double *table1 = somac_paper.table1_kb;
    somac *s = paper();
    ck_assert_int_eq(somac_stiffness_design_of(s, &sd), SOMAC_OK);
    ck_assert_int_eq(sd.segments, 6);
    for (int n = 0; n < 6; n++)
        ck_assert_msg(fabs(sd.kb[n] * 1e5 - table1[n]) <= 0.005,
                      "k_b,%d = %.5f, Table I %.2f", n + 1, sd.kb[n] * 1e5, table1[n]);
    /* p_t = (-6 mm, -80 mm): two quarter turns put magnet 1 at
     * (-2 (r_d + l_m/2), 0) facing -z, and p_t is d_p beyond it */
    ck_assert(fabs(sd.target[0] - somac_paper.target[0] * 1e-3) < 1e-15
              && fabs(sd.target[1] - somac_paper.target[1] * 1e-3) < 1e-15);
    /* theta*_2 = gamma_max + beta = 200 deg; every step's alpha_n = alpha_d */
    ck_assert(fabs(sd.step[0].theta - 200 * DEG) < 1e-14);
    for (int n = 2; n <= 6; n++) {
        const somac_state *st = &sd.step[n - 2];
        ck_assert(fabs(st->alpha[n - 1] - M_PI / 2) < 1e-15);
        ck_assert_int_eq(st->stats.status, SOMAC_OK);
        ck_assert_msg(state_residual(s, st, sd.kb) < 1e-11, "step %d residual", n);
    }
    somac_free(s);
}
END_TEST

/* k_b,1 of eq. (10) written out: (|m||B| sin(beta) + t_in + t_eq) / alpha_d,
 * with the interaction from the 3-D dipole functions. */
START_TEST(first_spring_closed_form)
{
    somac *s = paper();
    ck_assert_int_eq(somac_stiffness_design_of(s, &sd), SOMAC_OK);
    double M = somac_design_dipole_moment(somac_get_design(s)), a = M_PI / 2;
    double r[3] = {0, -3e-3, 3e-3}, m1[3] = {0, 0, M}, mn[3] = {0, -M * sin(a), M * cos(a)};
    double B[3], F[3], T[3], arm[3] = {0, 1e-3, 0}, Te[3]; /* s2 - r = -(l_m/2) z_1 */
    somac__dipole_field(m1, r, B);
    somac__cross(mn, B, T);
    somac__dipole_force(m1, mn, r, F);
    somac__cross(F, arm, Te);
    double k1 = (M * 0.040 * sin(20 * DEG) + T[0] + Te[0]) / a;
    ck_assert_msg(fabs(sd.kb[0] - k1) < 1e-12 * k1, "k_b,1 %g vs %g", sd.kb[0], k1);
    somac_free(s);
}
END_TEST

/* gamma = 180 deg: the designed state at every t, pivot fixed at (-3, 3) mm. */
START_TEST(pivot_fixed_at_design_angle)
{
    somac *s = paper();
    double kb[SOMAC_MAX_SEGMENTS];
    ck_assert_int_eq(somac_kb(s, kb), SOMAC_OK);
    ck_assert_int_eq(somac_advance_gamma(s, M_PI, &adv), SOMAC_OK);
    for (int t = 2; t <= 6; t++) {
        const somac_state *st = &adv.state[t - 2];
        ck_assert_msg(fabs(st->alpha[t - 1] - M_PI / 2) < 1e-9, "alpha_%d = %.12g", t,
                      st->alpha[t - 1]);
        ck_assert(fabs(adv.pivot[t - 2][0] + 3e-3) < 1e-12);
        ck_assert(fabs(adv.pivot[t - 2][1] - 3e-3) < 1e-12);
        ck_assert(state_residual(s, st, kb) < 1e-11);
    }
    ck_assert(adv.sigma < 1e-12 && adv.dmax < 1e-12);
    somac_free(s);
}
END_TEST

/* Fig. 5: gamma = 0..180 deg in 10 deg steps.  d_max peaks at 0.3334 mm, the
 * paper's 0.33.  sigma peaks at 0.12496 mm (gamma = 140 deg), which is 0.125
 * to three places; the paper prints 0.13, i.e. 0.1250 rounded half up (its
 * 10-deg maximum; the 1-deg maximum, 0.12533 at 136 deg, rounds to 0.13 at
 * once).  Every state is re-evaluated, and every spring torque is positive,
 * so the signed Hooke law we solve is the paper's |T_n| = k alpha_n there. */
START_TEST(fig5_maxima)
{
    somac *s = paper();
    double kb[SOMAC_MAX_SEGMENTS], smax = 0, dmax = 0, sfine = 0;
    ck_assert_int_eq(somac_kb(s, kb), SOMAC_OK);
    for (int g = 0; g <= 180; g += 10) {
        ck_assert_msg(somac_advance_gamma(s, g * DEG, &adv) == SOMAC_OK, "gamma %d: %s", g,
                      somac_errmsg(s));
        smax = fmax(smax, adv.sigma);
        dmax = fmax(dmax, adv.dmax);
        for (int t = 2; t <= 6; t++) {
            const somac_state *st = &adv.state[t - 2];
            ck_assert(state_residual(s, st, kb) < 1e-11);
            for (int i = 0; i < t && g > 0; i++)
                ck_assert_msg(st->torque[i] > 0, "gamma %d t %d T_%d = %g", g, t, i + 1,
                              st->torque[i]);
            /* alignment: z_1 points at p_t */
            if (t >= 3) {
                double wy = adv.target[0] - st->pos[0][0], wz = adv.target[1] - st->pos[0][1];
                double c = (-sin(st->phi[0]) * wy + cos(st->phi[0]) * wz) / hypot(wy, wz);
                ck_assert(c > 1 - 1e-12);
            } else {
                ck_assert(fabs(st->alpha[0] + st->alpha[1] - g * DEG) < 1e-12);
            }
        }
    }
    ck_assert_msg(fabs(dmax * 1e3 - somac_paper.dmax_max) < 0.005, "max d = %.5f mm", dmax * 1e3);
    ck_assert_msg(fabs(smax * 1e3 - 0.125) < 0.0005, "max sigma = %.5f mm", smax * 1e3);
    for (int g = 130; g <= 142; g++) {
        ck_assert_int_eq(somac_advance_gamma(s, g * DEG, &adv), SOMAC_OK);
        sfine = fmax(sfine, adv.sigma);
    }
    ck_assert_msg(fabs(sfine * 1e3 - somac_paper.sigma_max) < 0.005, "1-deg max sigma = %.5f",
                  sfine * 1e3);
    somac_free(s);
}
END_TEST

/* The forward solve from theta = 0 reaches the designed states. */
START_TEST(forward_reaches_design_states)
{
    somac *s = paper();
    ck_assert_int_eq(somac_stiffness_design_of(s, &sd), SOMAC_OK);
    double kb[SOMAC_MAX_SEGMENTS];
    somac_kb(s, kb);
    for (int n = 2; n <= 6; n++) {
        const somac_state *want = &sd.step[n - 2];
        somac_state got;
        ck_assert_msg(somac_shape_state(s, want->theta, n, &got) == SOMAC_OK, "%s", somac_errmsg(s));
        for (int i = 0; i < n; i++)
            ck_assert_msg(fabs(got.alpha[i] - want->alpha[i]) < 1e-9, "n %d alpha_%d %g vs %g",
                          n, i + 1, got.alpha[i], want->alpha[i]);
        ck_assert(state_residual(s, &got, kb) < 1e-11);
    }
    /* a negative field direction bends the mirror way */
    somac_state a, b;
    ck_assert_int_eq(somac_shape_state(s, 1.0, 4, &a), SOMAC_OK);
    ck_assert_int_eq(somac_shape_state(s, -1.0, 4, &b), SOMAC_OK);
    for (int i = 0; i < 4; i++)
        ck_assert(fabs(a.alpha[i] + b.alpha[i]) < 1e-12);
    somac_free(s);
}
END_TEST

/* Another design: the recursion's defining property holds -- at gamma_max =
 * 2 alpha_d every state keeps alpha_t = alpha_d and the pivot does not move --
 * and p_t is where two alpha_d turns and d_p put it. */
START_TEST(other_designs)
{
    somac_design d;
    somac_design_default(&d);
    d.remanence = 1.30;
    d.magnet_diameter = 1.0e-3;
    d.magnet_length = 1.5e-3;
    d.bend_radius = 3.0e-3;
    d.design_angle = 60 * DEG;
    d.segments = 5;
    d.field = 0.030;
    d.beta = 30 * DEG;
    d.lumen_distance = 0.050;
    for (int variant = 0; variant < 3; variant++) {
        if (variant == 1) {
            d.segments = 10;
            d.design_angle = 80 * DEG;
        }
        if (variant == 2) {
            d.segments = 2;
        }
        somac *s = make(&d);
        ck_assert_msg(somac_stiffness_design_of(s, &sd) == SOMAC_OK, "%s", somac_errmsg(s));
        double r[2], p1[2], ad = d.design_angle;
        somac_segment_offset(s, ad, r); /* magnet 2 */
        p1[0] = r[0] + cos(ad) * r[0] - sin(ad) * r[1];
        p1[1] = r[1] + sin(ad) * r[0] + cos(ad) * r[1];
        ck_assert(fabs(sd.target[0] - (p1[0] - d.lumen_distance * sin(2 * ad))) < 1e-14);
        ck_assert(fabs(sd.target[1] - (p1[1] + d.lumen_distance * cos(2 * ad))) < 1e-14);
        ck_assert_msg(somac_advance_gamma(s, 2 * ad, &adv) == SOMAC_OK, "%s", somac_errmsg(s));
        for (int t = 2; t <= d.segments; t++)
            ck_assert_msg(fabs(adv.state[t - 2].alpha[t - 1] - ad) < 1e-8, "N %d t %d", d.segments, t);
        ck_assert(adv.sigma < 1e-10 && adv.dmax < 1e-10);
        for (int n = 0; n < d.segments; n++)
            ck_assert(sd.kb[n] > 0 && isfinite(sd.kb[n]));
        somac_free(s);
    }
}
END_TEST

/* An explicit stiffness list is used as given (Table II's springs move the pivot). */
START_TEST(explicit_stiffness)
{
    static const double kstar[6] = {3.96, 13.69, 18.24, 20.94, 21.54, 23.83};
    somac_design d;
    somac_design_default(&d);
    d.n_stiffness = 6;
    for (int i = 0; i < 6; i++)
        d.stiffness[i] = kstar[i] * 1e-5;
    somac *s = make(&d);
    double kb[SOMAC_MAX_SEGMENTS];
    ck_assert_int_eq(somac_kb(s, kb), SOMAC_OK);
    ck_assert(memcmp(kb, d.stiffness, 6 * sizeof(double)) == 0);
    ck_assert_int_eq(somac_advance_gamma(s, M_PI, &adv), SOMAC_OK);
    ck_assert(adv.dmax > 1e-5); /* no longer the designed pivot */
    for (int t = 2; t <= 6; t++)
        ck_assert(state_residual(s, &adv.state[t - 2], kb) < 1e-11);
    somac_free(s);
}
END_TEST

/* A solver that cannot converge says so and hands out no numbers as results. */
START_TEST(nonconvergence_is_reported)
{
    somac *s = paper();
    somac_solver_opts o;
    somac_solver_default(&o);
    o.max_iter = 1;
    o.fallback = 0;
    somac_set_solver(s, &o);
    ck_assert_int_eq(somac_stiffness_design_of(s, &sd), SOMAC_ENOCONV);
    ck_assert_int_eq(sd.status, SOMAC_ENOCONV);
    ck_assert_ptr_nonnull(strstr(somac_errmsg(s), "did not converge"));
    ck_assert_int_eq(somac_status_of(s), SOMAC_ENOCONV);
    somac_free(s);
    /* out-of-range arguments */
    s = paper();
    ck_assert_int_eq(somac_advance_gamma(s, 4.0, &adv), SOMAC_EINVAL);
    ck_assert_int_eq(somac_advance_gamma(s, NAN, &adv), SOMAC_EINVAL);
    somac_state st;
    ck_assert_int_eq(somac_shape_state(s, 1.0, 7, &st), SOMAC_EINVAL);
    ck_assert_int_eq(somac_shape_state(s, INFINITY, 2, &st), SOMAC_EINVAL);
    /* a branch that ends (the tip folds onto the base) is an error */
    ck_assert_int_eq(somac_shape_state(s, M_PI, 1, &st), SOMAC_ENOCONV);
    ck_assert_ptr_nonnull(strstr(somac_errmsg(s), "no equilibrium"));
    somac_free(s);
    /* an invalid design gives a context that refuses to compute */
    somac_design d;
    somac_design_default(&d);
    d.beta = 95 * DEG;
    s = somac_create(&d);
    ck_assert_int_eq(somac_status_of(s), SOMAC_EINVAL);
    ck_assert_ptr_nonnull(strstr(somac_errmsg(s), "field.beta"));
    ck_assert_int_eq(somac_stiffness_design_of(s, &sd), SOMAC_EINVAL);
    somac_free(s);
}
END_TEST

/* Impossible designs say why: a lumen centre within the catheter's advance,
 * and an equilibrium that exists only with a spring bent backward. */
START_TEST(impossible_designs)
{
    somac_design d;
    somac_design_default(&d);
    /* advance (N - 2)(l_s + l_m) = 4 x 5.1416 mm = 20.57 mm */
    d.lumen_distance = 20e-3;
    somac *s = make(&d);
    ck_assert_int_eq(somac_stiffness_design_of(s, &sd), SOMAC_EDESIGN);
    ck_assert_ptr_nonnull(strstr(somac_errmsg(s), "lies within the catheter's advance"));
    ck_assert_int_eq(somac_advance_gamma(s, 1.0, &adv), SOMAC_EDESIGN);
    somac_free(s);
    d.lumen_distance = 21e-3; /* just beyond: allowed */
    s = make(&d);
    ck_assert_int_ne(somac_stiffness_design_of(s, &sd), SOMAC_EDESIGN);
    somac_free(s);
    /* a steep field lead with tiny magnets: the pivot can only be held with a
     * spring bent backward, which the paper's bounds (alpha >= 0) exclude */
    somac_design_default(&d);
    d.design_angle = 82.8 * DEG;
    d.beta = 80 * DEG;
    d.field = 35.4e-3;
    d.magnet_diameter = 0.66e-3;
    d.magnet_length = 0.71e-3;
    d.bend_radius = 0.80e-3;
    d.lumen_distance = 0.125;
    d.remanence = 1.0;
    s = make(&d);
    int rc = somac_stiffness_design_of(s, &sd);
    ck_assert_msg(rc == SOMAC_EDESIGN && strstr(somac_errmsg(s), "bending backward"), "%d %s", rc,
                  somac_errmsg(s));
    somac_free(s);
}
END_TEST

/* Random designs across the valid ranges: each either solves completely --
 * positive finite k_b, every gamma converged, the pivot fixed at 2 alpha_d --
 * or fails with a reason, and nothing is NaN. */
START_TEST(random_designs)
{
    gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(g, 20261212);
    int solved = 0;
    for (int rep = 0; rep < 100; rep++) {
        somac_design d;
        somac_design_default(&d);
        d.remanence = 0.8 + 0.7 * gsl_rng_uniform(g);
        d.magnet_diameter = (0.5 + 2.5 * gsl_rng_uniform(g)) * 1e-3;
        d.magnet_length = (0.5 + 3 * gsl_rng_uniform(g)) * 1e-3;
        d.bend_radius = d.magnet_diameter / 2 * (1.05 + 3 * gsl_rng_uniform(g));
        d.design_angle = (30 + 60 * gsl_rng_uniform(g)) * DEG;
        d.segments = 2 + (int)gsl_rng_uniform_int(g, 11);
        d.field = (5 + 95 * gsl_rng_uniform(g)) * 1e-3;
        d.beta = (2 + 80 * gsl_rng_uniform(g)) * DEG;
        d.lumen_distance = (10 + 190 * gsl_rng_uniform(g)) * 1e-3;
        somac *s = make(&d);
        int rc = somac_stiffness_design_of(s, &sd), all = rc == SOMAC_OK;
        for (int k = 0; all && k <= 6; k++) {
            rc = somac_advance_gamma(s, 2 * d.design_angle * k / 6, &adv);
            all = rc == SOMAC_OK;
            if (all)
                ck_assert(isfinite(adv.sigma) && isfinite(adv.dmax));
        }
        if (all) {
            solved++;
            for (int n = 0; n < d.segments; n++)
                ck_assert(sd.kb[n] > 0 && isfinite(sd.kb[n]));
            ck_assert_msg(adv.dmax < 1e-8, "pivot moves %g at gamma_max", adv.dmax);
        } else {
            ck_assert_msg(rc == SOMAC_EDESIGN || rc == SOMAC_ENOCONV, "status %d", rc);
            ck_assert(strlen(somac_errmsg(s)) > 20);
        }
        somac_free(s);
    }
    ck_assert_msg(solved >= 70, "only %d of 100 random designs solved", solved);
    gsl_rng_free(g);
}
END_TEST


/* Issue 8, item 7: a field too weak to steer is a design error.  The
 * criterion, computed here from its definition: |m||B| >= 0.01 mu0 |m|^2 /
 * (4 pi rho^3), rho = l_m + l_s, |m| = B_r V / mu0 -- for the paper's magnets
 * B_min = 0.01 B_r V / (4 pi rho^3). */
START_TEST(weak_field)
{
    somac_design d;
    somac_design_default(&d);
    double r = d.magnet_diameter / 2, V = M_PI * r * r * d.magnet_length;
    double rho = d.magnet_length + d.bend_radius * d.design_angle;
    double bmin = 0.01 * d.remanence * V / (4 * M_PI * rho * rho * rho);
    double fields[] = {1e-102, 1e-110, 1e-300, 1e-9, 0.99 * bmin};
    for (int i = 0; i < 5; i++) {
        d.field = fields[i];
        somac *s = make(&d);
        ck_assert_int_eq(somac_stiffness_design_of(s, &sd), SOMAC_EDESIGN);
        ck_assert_msg(strstr(somac_errmsg(s), "too weak to steer") != NULL, "%s", somac_errmsg(s));
        ck_assert_int_eq(somac_advance_gamma(s, M_PI / 2, &adv), SOMAC_EDESIGN);
        somac_free(s);
    }
    /* explicit stiffnesses do not bypass it */
    d.field = 1e-110;
    d.n_stiffness = d.segments;
    for (int n = 0; n < d.segments; n++)
        d.stiffness[n] = 1e-5 * (n + 1);
    somac *s = make(&d);
    ck_assert_int_eq(somac_advance_gamma(s, M_PI / 2, &adv), SOMAC_EDESIGN);
    somac_free(s);
    /* just above the limit it is not this error (it may fail to converge) */
    d.n_stiffness = 0;
    d.field = 1.01 * bmin;
    s = make(&d);
    int rc = somac_stiffness_design_of(s, &sd);
    ck_assert(rc != SOMAC_OK || (isfinite(sd.kb[0]) && sd.kb[0] > 0));
    ck_assert_ptr_null(strstr(somac_errmsg(s), "too weak"));
    somac_free(s);
}
END_TEST

/* Issue 8, item 7: every solved theta lies in [-90, 270) deg, and the
 * wrapped state is still an equilibrium. */
START_TEST(theta_range)
{
    ck_assert(fabs(somac_wrap_theta(2139.6 * DEG) - (2139.6 - 6 * 360) * DEG) < 1e-12);
    ck_assert(fabs(somac_wrap_theta(200 * DEG) - 200 * DEG) < 1e-15);
    ck_assert(fabs(somac_wrap_theta(270 * DEG) + 90 * DEG) < 1e-15);
    ck_assert(fabs(somac_wrap_theta(-90 * DEG) + 90 * DEG) < 1e-15);
    ck_assert(fabs(somac_wrap_theta(-100 * DEG) - 260 * DEG) < 1e-13);
    ck_assert(fabs(somac_wrap_theta(1e6) - (1e6 - 2 * M_PI * floor((1e6 + M_PI / 2) / (2 * M_PI))))
              < 1e-9);
    double fields[] = {0.5e-3, 20e-3, 40e-3, 90e-3}, betas[] = {2 * DEG, 20 * DEG, 60 * DEG};
    int states = 0;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 3; j++) {
            somac_design d;
            somac_design_default(&d);
            d.field = fields[i];
            d.beta = betas[j];
            somac *s = make(&d);
            if (somac_stiffness_design_of(s, &sd) != SOMAC_OK) {
                somac_free(s);
                continue;
            }
            for (int n = 2; n <= d.segments; n++) {
                double th = sd.step[n - 2].theta;
                ck_assert_msg(th >= -M_PI / 2 && th < 1.5 * M_PI, "design theta %g deg", th / DEG);
            }
            for (int k = 0; k <= 18; k++) {
                if (somac_advance_gamma(s, k * 10 * DEG, &adv) != SOMAC_OK)
                    continue;
                for (int t = 2; t <= d.segments; t++) {
                    const somac_state *st = &adv.state[t - 2];
                    ck_assert_msg(st->theta >= -M_PI / 2 && st->theta < 1.5 * M_PI,
                                  "advance theta %g deg", st->theta / DEG);
                    ck_assert(state_residual(s, st, sd.kb) < 1e-9);
                    states++;
                }
            }
            somac_free(s);
        }
    /* of 12 designs x 19 gammas x 5 states: most must have been checked */
    ck_assert_msg(states >= 900, "only %d states checked", states);
    /* a steep lead (beta = 81 deg, alpha_d = 77 deg): theta*_2 = 2 alpha_d + beta = 234 deg
     * and later steps and states turn past 270 deg, so they are reported a turn lower */
    somac_design d;
    somac_design_default(&d);
    d.remanence = 1.2320784970186651;
    d.magnet_diameter = 0.8161448205355555e-3;
    d.magnet_length = 1.1243254716973752e-3;
    d.bend_radius = 0.52379997125220575e-3;
    d.design_angle = 1.3382134740464664;
    d.segments = 5;
    d.field = 0.018074414634611458;
    d.beta = 1.4172820209204364;
    d.lumen_distance = 0.19361737177707256;
    somac *s = make(&d);
    ck_assert_msg(somac_stiffness_design_of(s, &sd) == SOMAC_OK, "%s", somac_errmsg(s));
    ck_assert(fabs(sd.step[0].theta - (2 * d.design_angle + d.beta)) < 1e-9);
    int past = 0;
    for (int n = 2; n <= d.segments; n++) {
        const somac_state *st = &sd.step[n - 2];
        ck_assert(st->theta >= -M_PI / 2 && st->theta < 1.5 * M_PI);
        past += st->theta < 0;
    }
    for (int k = 0; k <= 18; k++) {
        if (somac_advance_gamma(s, 2 * d.design_angle * k / 18, &adv) != SOMAC_OK)
            continue;
        for (int t = 2; t <= d.segments; t++) {
            const somac_state *st = &adv.state[t - 2];
            ck_assert(st->theta >= -M_PI / 2 && st->theta < 1.5 * M_PI);
            ck_assert(state_residual(s, st, sd.kb) < 1e-9);
            past += st->theta < 0 && k > 9;
        }
    }
    ck_assert_msg(past > 0, "no state of this design turned past 270 deg");
    somac_free(s);
}
END_TEST

static Suite *suite(void)
{
    Suite *s = suite_create("design");
    TCase *tc = tcase_create("paper");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, table_one);
    tcase_add_test(tc, first_spring_closed_form);
    tcase_add_test(tc, pivot_fixed_at_design_angle);
    tcase_add_test(tc, fig5_maxima);
    tcase_add_test(tc, forward_reaches_design_states);
    tcase_add_test(tc, other_designs);
    tcase_add_test(tc, explicit_stiffness);
    tcase_add_test(tc, nonconvergence_is_reported);
    tcase_add_test(tc, impossible_designs);
    tcase_add_test(tc, random_designs);
    tcase_add_test(tc, weak_field);
    tcase_add_test(tc, theta_range);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    return test_run(suite());
}
