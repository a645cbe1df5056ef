/* test_field_fast.c -- the field layer's fast paths against the plain ones
 * they replace, bit for bit (src/field/field_impl.h, field_jac.h):
 *  - somac__agm_n(), somac__cel_agm_n() and somac__loop_axi_n() (lanes in
 *    vector registers) against one somac__agm() / somac__cel_agm() /
 *    somac__loop_axi_k() call per lane;
 *  - a source evaluated at many points at once (the AGMs of all points
 *    together) against the same points one call each;
 *  - somac__source_eval_memo() against somac__source_eval_dG(): the same v
 *    from the memo, a new or freed source never matched.
 * The accuracy of the plain paths themselves (closed forms, GSL, central
 * differences) is tests/test_field.c's. */
#include <check.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "field/field_impl.h"
#include "testutil.h"

/* A reproducible uniform number in [0, 1) (xorshift64*). */
static double urand(uint64_t *s)
{
    *s ^= *s >> 12;
    *s ^= *s << 25;
    *s ^= *s >> 27;
    return (double)((*s * 2685821657736338717ULL) >> 11) * 0x1.0p-53;
}

static int same(const void *a, const void *b, size_t n)
{
    return memcmp(a, b, n) == 0;
}

START_TEST(agm_lanes)
{
    uint64_t seed = 0x9e3779b97f4a7c15ULL;
    enum { L = 37 };
    for (int rep = 0; rep < 200; rep++) {
        double kc[L], m[L], K[L], S[L];
        int n = 1 + rep % L;
        for (int l = 0; l < n; l++) {
            /* moduli across the range: m from 1e-12 to 1 - 1e-12 */
            double e = -12 * urand(&seed);
            m[l] = urand(&seed) < 0.5 ? pow(10, e) : 1 - pow(10, e);
            kc[l] = sqrt(1 - m[l]);
        }
        somac__agm_n(n, kc, m, K, S);
        for (int l = 0; l < n; l++) {
            double K1, S1;
            somac__agm(kc[l], m[l], &K1, &S1);
            ck_assert_msg(same(&K[l], &K1, sizeof K1) && same(&S[l], &S1, sizeof S1),
                          "lane %d of %d (m = %.17g): K %.17g / %.17g, sigma %.17g / %.17g", l, n,
                          m[l], K[l], K1, S[l], S1);
        }
    }
}
END_TEST

START_TEST(cel_lanes)
{
    uint64_t seed = 12345;
    enum { L = 37 };
    for (int rep = 0; rep < 200; rep++) {
        double kc[L], m[L], p[L], b[L], c[L], K[L], S[L];
        int n = 1 + rep % L;
        for (int l = 0; l < n; l++) {
            double e = -12 * urand(&seed);
            m[l] = urand(&seed) < 0.5 ? pow(10, e) : 1 - pow(10, e);
            kc[l] = (urand(&seed) < 0.5 ? -1 : 1) * sqrt(1 - m[l]);
            /* the cylinder's p = g^2, b = g with g = (a - rho)/(a + rho) in (-1, 1] */
            double g = 2 * urand(&seed) - 1;
            if (g == 0)
                g = 0.5;
            p[l] = g * g;
            b[l] = g;
        }
        somac__cel_agm_n(n, kc, m, p, b, c, K, S);
        for (int l = 0; l < n; l++) {
            double K1, S1, c1 = somac__cel_agm(kc[l], m[l], p[l], b[l], &K1, &S1);
            ck_assert_msg(same(&c[l], &c1, sizeof c1) && same(&K[l], &K1, sizeof K1)
                              && same(&S[l], &S1, sizeof S1),
                          "lane %d of %d (m = %.17g): cel %.17g / %.17g, K %.17g / %.17g", l, n,
                          m[l], c[l], c1, K[l], K1);
        }
    }
}
END_TEST

/* The loops' jets four lanes at a time against one somac__loop_axi_k() per
 * lane: across the kernel's branches (near the axis, m < 1e-2, the elliptic
 * form), with and without the third derivatives and A_phi/rho. */
START_TEST(loop_lanes)
{
    uint64_t seed = 31337;
    enum { L = 23 };
    for (int rep = 0; rep < 400; rep++) {
        double a = 0.01 + 0.05 * urand(&seed), I = 5 * urand(&seed) - 1;
        double rho[L], z[L], kc[L], m[L], K[L], S[L], Ar[L];
        somac__axi j[L];
        int n = 1 + rep % L, third = rep % 2, war = (rep / 2) % 2;
        for (int l = 0; l < n; l++) {
            double r = urand(&seed);
            rho[l] = r < 0.1 ? 1e-6 * a * urand(&seed) : r < 0.2 ? 1e-3 * a * urand(&seed)
                                                          : 3 * a * urand(&seed);
            z[l] = (urand(&seed) < 0.1 ? 100 : 2) * a * (urand(&seed) - 0.5);
            if (fabs(rho[l] - a) < 1e-3 * a && fabs(z[l]) < 1e-3 * a)
                z[l] = a; /* off the wire */
            /* the modulus as the coil pair forms it */
            double u = (a + rho[l]) * (a + rho[l]) + z[l] * z[l];
            double al2 = (a - rho[l]) * (a - rho[l]) + z[l] * z[l], iu = 1 / u;
            kc[l] = sqrt(al2 * iu);
            m[l] = 4 * a * rho[l] * iu;
        }
        somac__agm_n(n, kc, m, K, S);
        somac__loop_axi_n(a, I, n, rho, z, third, K, S, j, war ? Ar : NULL);
        for (int l = 0; l < n; l++) {
            somac__axi j1;
            double Ks[2] = {K[l], S[l]}, A1;
            somac__loop_axi_k(a, I, rho[l], z[l], third, Ks, &j1, &A1);
            ck_assert_msg(same(&j[l], &j1, sizeof j1),
                          "lane %d of %d (rho %.17g, z %.17g, a %.17g, third %d): f %.17g / %.17g, "
                          "q %.17g / %.17g, r %.17g / %.17g",
                          l, n, rho[l], z[l], a, third, j[l].f, j1.f, j[l].q, j1.q, j[l].r, j1.r);
            if (war)
                ck_assert(same(&Ar[l], &A1, sizeof A1));
        }
    }
}
END_TEST

/* The sources whose evaluation runs its points together, with the paper's
 * setups among them (the coil pair fitted to 42/38/42 mT, the EPM 63.4 mm
 * above the tip, exact and dipole), and a fixed cylinder near whose axis
 * there is no dG. */
enum { NSRC = 5 };
static void make_sources(somac_source *s[NSRC])
{
    char msg[256];
    double pc[3] = {0, 0, 15e-3}, cz[3] = {0, 0, 0.05}, zax[3] = {0, 0.3, 1};
    somac_magnet m = {1.44, 0.05, 0.05, SOMAC_MAGNET_CYLINDER}, md = m;
    md.model = SOMAC_MAGNET_DIPOLE;
    double aim[3] = {0, -0.004, 0.008};
    ck_assert_int_eq(somac_source_coil_pair(30e-3, 42.8e-3, pc, 0.04, &s[0], msg, sizeof msg), 0);
    ck_assert_int_eq(somac_source_epm(&m, 63.437e-3, NULL, &s[1], msg, sizeof msg), 0);
    ck_assert_int_eq(somac_source_epm(&md, 63.437e-3, NULL, &s[2], msg, sizeof msg), 0);
    ck_assert_int_eq(somac_source_epm(&m, 63.437e-3, aim, &s[3], msg, sizeof msg), 0);
    ck_assert_int_eq(somac_source_magnet(&m, cz, zax, &s[4], msg, sizeof msg), 0);
}

static void free_sources(somac_source *s[NSRC])
{
    for (int k = 0; k < NSRC; k++)
        somac_source_free(s[k]);
}

/* n points of the catheter's workspace (in the bending plane, or off it),
 * a few of them on or near the pair's axis at theta = 0 (the loops' series
 * and axis branches) or near the fixed magnet's (no dG there). */
static void make_points(uint64_t *seed, int n, double (*p)[3])
{
    for (int i = 0; i < n; i++) {
        double r = urand(seed);
        p[i][0] = r < 0.7 ? 0 : 0.01 * (urand(seed) - 0.5);
        p[i][1] = 0.04 * (urand(seed) - 0.5);
        p[i][2] = 0.04 * (urand(seed) - 0.5);
        if (r > 0.95) {
            p[i][0] = 0;
            p[i][1] = i % 2 ? 0 : 0.3e-3 * (urand(seed) - 0.5);
        } else if (r > 0.9) { /* the fixed magnet's axis: (0, 0.3 t, 0.05 + t) */
            double t = -0.04 - 0.01 * urand(seed);
            p[i][0] = 0;
            p[i][1] = 0.3 * t + 1e-4 * (urand(seed) - 0.5);
            p[i][2] = 0.05 + t;
        }
    }
}

START_TEST(points_together)
{
    somac_source *s[NSRC];
    make_sources(s);
    uint64_t seed = 777;
    enum { NP = 40 };
    for (int rep = 0; rep < 60; rep++) {
        int n = 1 + rep % NP;
        double p[NP][3], tip[3], theta = 4 * urand(&seed) - 0.5;
        make_points(&seed, n, p);
        memcpy(tip, p[0], sizeof tip);
        for (int k = 0; k < NSRC; k++)
            for (int wd = 0; wd < 2; wd++) {
                somac_field_value v[NP], w;
                double dG[NP][5][3][3], d1[5][3][3];
                int have[NP], h1 = -1;
                char msg[256] = "";
                int rc = somac__source_eval_dG(s[k], theta, tip, n, (const double(*)[3])p, v,
                                               wd ? dG : NULL, wd ? have : NULL, msg, sizeof msg);
                ck_assert_msg(rc == 0, "%s: %s", somac_source_name(s[k]), msg);
                for (int i = 0; i < n; i++) {
                    ck_assert_int_eq(somac__source_eval_dG(s[k], theta, tip, 1,
                                                           (const double(*)[3])p[i], &w,
                                                           wd ? &d1 : NULL, wd ? &h1 : NULL,
                                                           NULL, 0),
                                     0);
                    ck_assert_msg(same(&v[i], &w, sizeof w), "%s: point %d of %d, dG %d",
                                  somac_source_name(s[k]), i, n, wd);
                    /* and the plain evaluation of the one point */
                    ck_assert_int_eq(somac_source_eval_full(s[k], theta, tip, p[i], &w, NULL, 0),
                                     0);
                    ck_assert(same(&v[i], &w, sizeof w));
                    if (!wd)
                        continue;
                    ck_assert_int_eq(have[i], h1);
                    if (h1)
                        ck_assert_msg(same(dG[i], d1, sizeof d1), "%s: dG of point %d of %d",
                                      somac_source_name(s[k]), i, n);
                }
            }
    }
    free_sources(s);
}
END_TEST

/* The first point on a wire or inside a magnet is named, whichever the
 * block it falls in. */
START_TEST(points_together_error)
{
    somac_source *s[NSRC];
    make_sources(s);
    enum { NP = 21 };
    double p[NP][3] = {{0}}, tip[3] = {0, 0, 0};
    for (int i = 0; i < NP; i++) {
        p[i][1] = 1e-3 * i;
        p[i][2] = -2e-3 * i;
    }
    /* coil 1's wire at theta = 0: (y, z) = (+-R, 15 mm - D/2) */
    p[17][1] = 30e-3;
    p[17][2] = 15e-3 - 0.5 * 42.8e-3;
    p[19][1] = -30e-3;
    p[19][2] = p[17][2];
    somac_field_value v[NP];
    char msg[256] = "", want[256];
    ck_assert_int_ne(somac__source_eval_dG(s[0], 0, tip, NP, (const double(*)[3])p, v, NULL, NULL,
                                           msg, sizeof msg),
                     0);
    snprintf(want, sizeof want, "coil pair: the point (%g, %g, %g) m is on coil 1's wire", p[17][0],
             p[17][1], p[17][2]);
    ck_assert_str_eq(msg, want);
    /* the fixed magnet's centre */
    p[18][1] = 0;
    p[18][2] = 0.05;
    ck_assert_int_ne(somac__source_eval_dG(s[4], 0, tip, NP, (const double(*)[3])p, v, NULL, NULL,
                                           msg, sizeof msg),
                     0);
    ck_assert_ptr_nonnull(strstr(msg, "inside the magnet"));
    ck_assert_ptr_nonnull(strstr(msg, "(0, 0, 0.05)"));
    free_sources(s);
}
END_TEST

START_TEST(memo_same_values)
{
    somac_source *s[NSRC];
    make_sources(s);
    uint64_t seed = 4242;
    enum { NP = SOMAC__MEMO_N + 2 };
    for (int rep = 0; rep < 300; rep++) {
        int k = rep % NSRC, n = 1 + rep % NP, wd = (rep / NSRC) % 2;
        double p[NP][3], tip[3], theta = 3 * urand(&seed);
        make_points(&seed, n, p);
        memcpy(tip, p[0], sizeof tip);
        somac_field_value v[NP], w[NP];
        double dG[NP][5][3][3], d2[NP][5][3][3];
        int have[NP], h2[NP];
        /* a first evaluation (with or without dG), then the same points
         * again: without dG from the memo, with dG evaluated */
        ck_assert_int_eq(somac__source_eval_memo(s[k], theta, tip, n, (const double(*)[3])p, v,
                                                 wd ? dG : NULL, wd ? have : NULL, NULL, 0),
                         0);
        ck_assert_int_eq(somac__source_eval_dG(s[k], theta, tip, n, (const double(*)[3])p, w,
                                               wd ? d2 : NULL, wd ? h2 : NULL, NULL, 0),
                         0);
        ck_assert(same(v, w, sizeof v[0] * (size_t)n));
        if (wd) {
            ck_assert(same(have, h2, sizeof have[0] * (size_t)n));
            for (int i = 0; i < n; i++)
                if (have[i])
                    ck_assert(same(dG[i], d2[i], sizeof d2[i]));
        }
        for (int again = 0; again < 2; again++) {
            memset(w, 0xff, sizeof w);
            ck_assert_int_eq(somac__source_eval_memo(s[k], theta, tip, n, (const double(*)[3])p,
                                                     w, NULL, NULL, NULL, 0),
                             0);
            ck_assert(same(v, w, sizeof v[0] * (size_t)n));
        }
        /* with dG: evaluated, the same v and dG as the plain call */
        memset(w, 0xff, sizeof w);
        ck_assert_int_eq(somac__source_eval_memo(s[k], theta, tip, n, (const double(*)[3])p, w,
                                                 d2, h2, NULL, 0),
                         0);
        ck_assert(same(v, w, sizeof v[0] * (size_t)n));
        for (int i = 0; wd && i < n; i++) {
            ck_assert_int_eq(h2[i], have[i]);
            if (h2[i])
                ck_assert(same(dG[i], d2[i], sizeof d2[i]));
        }
        /* a point moved, theta turned, the tip moved (followed by the EPMs
         * at s[1], s[2]): evaluated again, not taken from the memo */
        for (int change = 0; change < 3; change++) {
            double q[NP][3], th = theta, tp[3];
            memcpy(q, p, sizeof q);
            memcpy(tp, tip, sizeof tp);
            if (change == 0)
                q[n - 1][2] += 1e-7;
            else if (change == 1)
                th += 1e-7;
            else
                tp[1] += 1e-7;
            ck_assert_int_eq(somac__source_eval_memo(s[k], th, tp, n, (const double(*)[3])q, w,
                                                     NULL, NULL, NULL, 0),
                             0);
            somac_field_value x[NP];
            ck_assert_int_eq(somac__source_eval_dG(s[k], th, tp, n, (const double(*)[3])q, x, NULL,
                                                   NULL, NULL, 0),
                             0);
            ck_assert(same(w, x, sizeof x[0] * (size_t)n));
        }
    }
    free_sources(s);
}
END_TEST

/* A source freed and another made in its place (often at the same address,
 * with other numbers) is never answered from the first one's memo. */
START_TEST(memo_new_source)
{
    char msg[256];
    double pc[3] = {0, 0, 15e-3}, p[3][3] = {{0, 0.001, 0.002}, {0, -0.01, 0.0}, {0, 0.004, -0.02}};
    somac_field_value v[3], w[3];
    for (int rep = 0; rep < 20; rep++) {
        somac_source *s;
        double strength = 0.01 + 0.002 * rep;
        ck_assert_int_eq(somac_source_coil_pair(30e-3, 42.8e-3, pc, strength, &s, msg, sizeof msg),
                         0);
        ck_assert_int_eq(somac__source_eval_memo(s, 0.7, NULL, 3, (const double(*)[3])p, v, NULL,
                                                 NULL, NULL, 0),
                         0);
        ck_assert_int_eq(somac__source_eval_dG(s, 0.7, NULL, 3, (const double(*)[3])p, w, NULL,
                                               NULL, NULL, 0),
                         0);
        ck_assert(same(v, w, sizeof v));
        /* B at the centre-side point scales with the strength */
        if (rep)
            ck_assert(v[0].B[2] != 0);
        somac_source_free(s);
    }
}
END_TEST

/* Points beyond SOMAC__MEMO_N and errors pass through: the plain result and
 * the same message. */
START_TEST(memo_pass_through)
{
    somac_source *s[NSRC];
    make_sources(s);
    enum { NP = 3 * SOMAC__MEMO_N };
    double p[NP][3], tip[3] = {0, 0, 0};
    uint64_t seed = 99;
    make_points(&seed, NP, p);
    somac_field_value v[NP], w[NP];
    ck_assert_int_eq(somac__source_eval_memo(s[1], 1.0, tip, NP, (const double(*)[3])p, v, NULL,
                                             NULL, NULL, 0),
                     0);
    ck_assert_int_eq(somac__source_eval_dG(s[1], 1.0, tip, NP, (const double(*)[3])p, w, NULL,
                                           NULL, NULL, 0),
                     0);
    ck_assert(same(v, w, sizeof v));
    double wire[1][3] = {{0, 30e-3, 15e-3 - 0.5 * 42.8e-3}};
    char m1[256] = "", m2[256] = "";
    ck_assert_int_ne(somac__source_eval_memo(s[0], 0, NULL, 1, (const double(*)[3])wire, v, NULL,
                                             NULL, m1, sizeof m1),
                     0);
    ck_assert_int_ne(somac__source_eval_dG(s[0], 0, NULL, 1, (const double(*)[3])wire, v, NULL,
                                           NULL, m2, sizeof m2),
                     0);
    ck_assert_str_eq(m1, m2);
    free_sources(s);
}
END_TEST

static Suite *suite(void)
{
    Suite *s = suite_create("field_fast");
    TCase *t = tcase_create("fast paths");
    tcase_set_timeout(t, 60);
    tcase_add_test(t, agm_lanes);
    tcase_add_test(t, cel_lanes);
    tcase_add_test(t, loop_lanes);
    tcase_add_test(t, points_together);
    tcase_add_test(t, points_together_error);
    tcase_add_test(t, memo_same_values);
    tcase_add_test(t, memo_new_source);
    tcase_add_test(t, memo_pass_through);
    suite_add_tcase(s, t);
    return s;
}

int main(void)
{
    return test_run(suite());
}
