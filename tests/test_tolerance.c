/* test_tolerance.c -- the tolerance study (issue 14): zero tolerances give the
 * nominal model exactly, one tolerance alone has a first-order Sobol index of
 * 1, results do not depend on the thread count or the split of the work, and
 * bad [tolerance] sections are refused naming file:line:key. */
#include <math.h>
#include <string.h>
#include <unistd.h>

#include "somac.h"
#include "testutil.h"

static void opts(somac_tol_opts *o, long n, long sobol, int threads)
{
    memset(o, 0, sizeof *o);
    o->samples = n;
    o->sobol = sobol;
    o->seed = 12345;
    o->threads = threads;
    o->ngamma = 3;
    o->gamma[0] = 60.0 * M_PI / 180.0;
    o->gamma[1] = 130.0 * M_PI / 180.0;
    o->gamma[2] = M_PI;
}

static somac_tol_study *study(somac *s, const somac_tol_spec *sp, long n, long sobol,
                              int threads)
{
    somac_tol_opts o;
    opts(&o, n, sobol, threads);
    somac_tol_study *st = somac_tol_create(s, sp, &o);
    ck_assert_ptr_nonnull(st);
    ck_assert_msg(somac_tol_status(st) == SOMAC_OK, "%s", somac_tol_errmsg(st));
    ck_assert_int_eq(somac_tol_run(st, 0, somac_tol_items(st)), SOMAC_OK);
    return st;
}

START_TEST(zero_is_nominal)
{
    somac_design d;
    somac_design_default(&d);
    somac *s = somac_create(&d);
    somac_tol_spec sp;
    somac_tol_zero(&sp, d.segments);
    somac_tol_study *st = study(s, &sp, 40, 0, 1);
    ck_assert_int_eq(somac_tol_done(st), 40);
    ck_assert_int_eq(somac_tol_failed(st), 0);
    somac_tol_opts o;
    opts(&o, 1, 0, 1);
    static somac_advance a;
    for (int g = 0; g < o.ngamma; g++) {
        ck_assert_int_eq(somac_advance_gamma(s, o.gamma[g], &a), SOMAC_OK);
        somac_tol_stat x;
        ck_assert_int_eq(somac_tol_stat_of(st, SOMAC_TOLQ_SIGMA, g, 0, &x), SOMAC_OK);
        ck_assert_int_eq(x.n, 40);
        /* exactly the advancement's eqs. (14)-(15) */
        ck_assert(x.mean == a.sigma && x.min == a.sigma && x.max == a.sigma);
        ck_assert(x.sd == 0.0);
        for (int k = 0; k < SOMAC_TOL_NPCT; k++)
            ck_assert(x.pct[k] == a.sigma);
        ck_assert_int_eq(somac_tol_stat_of(st, SOMAC_TOLQ_DMAX, g, 0, &x), SOMAC_OK);
        ck_assert(x.mean == a.dmax && x.max == a.dmax);
        for (int q = SOMAC_TOLQ_TIP; q <= SOMAC_TOLQ_SHAPE; q++) {
            ck_assert_int_eq(somac_tol_stat_of(st, q, g, 0, &x), SOMAC_OK);
            ck_assert(x.mean == 0.0 && x.max == 0.0 && x.sd == 0.0);
            for (int t = 2; t <= d.segments; t++) {
                ck_assert_int_eq(somac_tol_stat_of(st, q, g, t, &x), SOMAC_OK);
                ck_assert(x.max == 0.0);
            }
        }
    }
    /* out-of-range indices */
    somac_tol_stat x;
    ck_assert_int_eq(somac_tol_stat_of(st, SOMAC_TOLQ_SIGMA, 0, 3, &x), SOMAC_EINVAL);
    ck_assert_int_eq(somac_tol_stat_of(st, SOMAC_TOLQ_TIP, 3, 0, &x), SOMAC_EINVAL);
    somac_tol_free(st);
    somac_free(s);
}
END_TEST

/* One tolerance at a time: its first-order and total indices are 1 within
 * their intervals; every other factor is inactive.  24 interval checks are
 * made, so each is at twice the 95 % half-width (4 standard errors, a false
 * alarm about once in 16 000 checks), and the intervals must be narrow (< 0.3)
 * for the check to mean something. */
START_TEST(one_factor_index_one)
{
    somac_design d;
    somac_design_default(&d);
    somac *s = somac_create(&d);
    int which[3] = {-1, SOMAC_TOL_FIELD, SOMAC_TOL_PROTRACTOR}; /* -1: spring 3 */
    for (int c = 0; c < 3; c++) {
        somac_tol_spec sp;
        somac_tol_zero(&sp, d.segments);
        int f;
        if (which[c] < 0) {
            sp.kb[2] = (somac_tol){SOMAC_TOL_NORMAL, 1, 0.05};
            f = 2;
        } else {
            sp.param[which[c]] = (somac_tol){SOMAC_TOL_UNIFORM, 0,
                                             which[c] == SOMAC_TOL_FIELD ? 3e-3 : 0.03};
            f = d.segments + which[c];
        }
        somac_tol_study *st = study(s, &sp, 1000, 1000, 2);
        for (int q = 0; q < SOMAC_TOLQ_N; q++) {
            somac_tol_sobol r;
            ck_assert_int_eq(somac_tol_sobol_of(st, q, f, &r), SOMAC_OK);
            ck_assert(r.active);
            ck_assert_int_eq(r.n, 1000);
            ck_assert(r.first_ci > 0.0 && r.first_ci < 0.3 && r.total_ci < 0.3);
            ck_assert_msg(fabs(r.first - 1.0) <= 2.0 * r.first_ci, "case %d q %d: S = %g +- %g",
                          c, q, r.first, r.first_ci);
            ck_assert_msg(fabs(r.total - 1.0) <= 2.0 * r.total_ci, "case %d q %d: ST = %g +- %g",
                          c, q, r.total, r.total_ci);
            for (int k = 0; k < somac_tol_factors(st); k++)
                if (k != f) {
                    ck_assert_int_eq(somac_tol_sobol_of(st, q, k, &r), SOMAC_OK);
                    ck_assert(!r.active && isnan(r.first));
                }
        }
        somac_tol_free(st);
    }
    somac_free(s);
}
END_TEST

/* Bit-identical for 1 and 2 threads and for a strided split (two "ranks"). */
START_TEST(threads_and_split_invariant)
{
    somac_design d;
    somac_design_default(&d);
    somac *s = somac_create(&d);
    somac_tol_spec sp;
    somac_tol_default(&sp, d.segments);
    somac_tol_study *a = study(s, &sp, 100, 30, 1);
    somac_tol_study *b = study(s, &sp, 100, 30, 2);
    ck_assert_int_eq(somac_tol_failed(a), 0);
    ck_assert_uint_eq(somac_tol_raw_size(a), somac_tol_raw_size(b));
    ck_assert(!memcmp(somac_tol_raw(a), somac_tol_raw(b), somac_tol_raw_size(a)));
    /* two halves, merged in the reverse order */
    somac_tol_opts o;
    opts(&o, 100, 30, 1);
    somac_tol_study *r0 = somac_tol_create(s, &sp, &o), *r1 = somac_tol_create(s, &sp, &o);
    ck_assert_int_eq(somac_tol_run_strided(r0, 0, 2), SOMAC_OK);
    ck_assert_int_eq(somac_tol_run_strided(r1, 1, 2), SOMAC_OK);
    somac_tol_merge_raw(somac_tol_raw(r1), somac_tol_raw(r0));
    ck_assert(!memcmp(somac_tol_raw(a), somac_tol_raw(r1), somac_tol_raw_size(a)));
    /* the default set perturbs: sigma varies and tip errors are positive */
    somac_tol_stat x;
    somac_tol_stat_of(a, SOMAC_TOLQ_TIP, -1, 0, &x);
    ck_assert(x.n == 300 && x.mean > 0.0 && x.sd > 0.0 && x.min <= x.pct[0]
              && x.pct[0] <= x.pct[2] && x.pct[2] <= x.pct[4] && x.pct[4] <= x.max);
    somac_tol_free(a);
    somac_tol_free(b);
    somac_tol_free(r0);
    somac_tol_free(r1);
    somac_free(s);
}
END_TEST

static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    ck_assert_ptr_nonnull(f);
    fputs(text, f);
    fclose(f);
}

/* The default set: Table II's e_kb RMS, 38-42 mT. */
START_TEST(defaults_and_files)
{
    somac_tol_spec sp;
    somac_tol_default(&sp, 6);
    double e[6] = {3.94, 2.39, 2.51, 1.60, 4.44, 2.85}, s2 = 0;
    for (int i = 0; i < 6; i++)
        s2 += e[i] * e[i] / 1e4;
    ck_assert(fabs(sp.kb[5].value - sqrt(s2 / 6)) < 1e-15 && sp.kb[5].relative);
    ck_assert(sp.param[SOMAC_TOL_FIELD].dist == SOMAC_TOL_UNIFORM
              && fabs(sp.param[SOMAC_TOL_FIELD].value - 2e-3) < 1e-18);

    write_file("tol.ini", "[field]\nstrength = 40 mT\n[tolerance]\n"
                          "stiffness = normal 3.94%, 2.39 %, 2.51%, 1.6%, 4.44%, 2.85%\n"
                          "field = uniform 2 mT\nprotractor = normal 1 deg\n");
    somac_design d;
    somac_design_default(&d);
    char msg[300];
    ck_assert_msg(somac_design_load(&d, "tol.ini", msg, sizeof msg) == SOMAC_OK, "%s", msg);
    int found;
    ck_assert_int_eq(somac_tol_load(&sp, 6, "tol.ini", &found, msg, sizeof msg), SOMAC_OK);
    ck_assert_int_eq(found, 1);
    ck_assert(fabs(sp.kb[1].value - 0.0239) < 1e-15 && sp.kb[1].dist == SOMAC_TOL_NORMAL);
    ck_assert(fabs(sp.param[SOMAC_TOL_PROTRACTOR].value - M_PI / 180) < 1e-15);
    ck_assert_int_eq(sp.param[SOMAC_TOL_REMANENCE].dist, SOMAC_TOL_NONE); /* not given */

    write_file("none.ini", "[field]\nstrength = 40 mT\n");
    somac_tol_default(&sp, 6);
    ck_assert_int_eq(somac_tol_load(&sp, 6, "none.ini", &found, msg, sizeof msg), SOMAC_OK);
    ck_assert_int_eq(found, 0);
    ck_assert_int_eq(sp.kb[0].dist, SOMAC_TOL_NORMAL); /* unchanged */

    static const struct {
        const char *text, *expect;
    } bad[] = {
        {"[tolerance]\nfield = normal\n", "bad.ini:2: tolerance.field: empty value"},
        {"[tolerance]\nfield = gaussian 1 mT\n", "bad.ini:2: tolerance.field: 'gaussian"},
        {"\n[tolerance]\nfield = normal 2 mm\n", "bad.ini:3: tolerance.field:"},
        {"[tolerance]\nprotractor = normal 1 %\n", "bad.ini:2: tolerance.protractor: a relative"},
        {"[tolerance]\nremanence = normal 80 %\n", "bad.ini:2: tolerance.remanence: 80 % is outside"},
        {"[tolerance]\nfield = uniform -1 mT\n", "bad.ini:2: tolerance.field: '-1 mT' is outside"},
        {"[tolerance]\nstiffness = normal 1%, 2%\n", "bad.ini:2: tolerance.stiffness: 2 values"},
        {"[tolerance]\nwobble = normal 1 %\n", "bad.ini:2: tolerance.wobble: unknown key"},
        {"[tolerance]\nfield = normal 1 mT\nfield = normal 2 mT\n",
         "bad.ini:3: tolerance.field: duplicate key (first set on line 2)"},
        {"[tolerance]\nfield = normal 1 mT, 2 mT\n", "bad.ini:2: tolerance.field: one value"},
        {"[tolerance]\n[tolerance]\n", "bad.ini:2: second [tolerance]"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        write_file("bad.ini", bad[i].text);
        somac_tol_default(&sp, 6);
        somac_tol_spec before = sp;
        msg[0] = '\0';
        ck_assert_int_eq(somac_tol_load(&sp, 6, "bad.ini", &found, msg, sizeof msg),
                         SOMAC_EINVAL);
        ck_assert_msg(!strncmp(msg, bad[i].expect, strlen(bad[i].expect)),
                      "case %zu: '%s' does not start with '%s'", i, msg, bad[i].expect);
        ck_assert(!memcmp(&sp, &before, sizeof sp));
    }
}
END_TEST

static Suite *suite(void)
{
    Suite *s = suite_create("tolerance");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 300);
    tcase_add_test(tc, zero_is_nominal);
    tcase_add_test(tc, one_factor_index_one);
    tcase_add_test(tc, threads_and_split_invariant);
    tcase_add_test(tc, defaults_and_files);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    char tmpl[] = "/tmp/somac_tol_XXXXXX";
    if (!mkdtemp(tmpl) || chdir(tmpl))
        return EXIT_FAILURE;
    int rc = test_run(suite());
    unlink("tol.ini");
    unlink("none.ini");
    unlink("bad.ini");
    if (chdir("/") || rmdir(tmpl))
        fprintf(stderr, "could not remove %s\n", tmpl);
    return rc;
}
