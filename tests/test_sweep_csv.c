/* test_sweep_csv.c -- the sweep CSV (analysis/sweep_csv.c, issue 15 and 12):
 * every number of a 5213-case sweep (three blocks of rows) reads back bit
 * for bit as the double the sweep holds (in display units); the text is the
 * same on 1, 2 and 3 threads and with the sweep run on 1 or 2; the
 * resolution of a length is ftol times the total length (computed here from
 * the paper's dimensions), solver noise below it (at gamma = 0) is stored
 * and written as 0, and no real value comes near it. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "somac.h"
#include "testutil.h"

/* the paper's design with axis vary (any key) and gamma range gamma */
static somac *setup(const char *vary, const char *gamma, somac_axis *ax, somac_axis *g)
{
    somac_design d;
    somac_design_default(&d);
    somac *s = somac_create(&d);
    ck_assert_ptr_nonnull(s);
    char msg[200];
    ck_assert_int_eq(somac_axis_parse_any(vary, ax, msg, sizeof msg), 0);
    ck_assert_int_eq(somac_gamma_axis_parse(gamma, g, msg, sizeof msg), 0);
    return s;
}

static somac_sweep *run(int nthreads)
{
    somac_axis ax, g;
    somac *s = setup("field.strength=30mT:50mT:0.05mT", "0:90deg:7.5deg", &ax, &g);
    somac_sweep *sw;
    ck_assert_int_eq(somac_sweep_run(s, &ax, 1, &g, nthreads, NULL, NULL, &sw), SOMAC_OK);
    somac_free(s);
    ck_assert_int_eq(sw->ncases, 401 * 13);
    return sw;
}

static char *csv(const somac_sweep *sw, int nthreads)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    ck_assert_ptr_nonnull(f);
    ck_assert_int_eq(somac_sweep_write_csv_threads(sw, f, nthreads), SOMAC_OK);
    fclose(f);
    return buf;
}

/* the next comma- or newline-terminated field of *p as a double, bit for bit */
static void expect(const char **p, double want, char sep)
{
    char *end;
    double got = strtod(*p, &end);
    ck_assert_msg(end != *p && *end == sep, "bad field at '%.30s'", *p);
    ck_assert_msg(memcmp(&got, &want, sizeof got) == 0, "'%.*s' reads back as %a, not %a",
                  (int)(end - *p), *p, got, want);
    *p = end + 1;
}

START_TEST(round_trip)
{
    somac_sweep *sw = run(2);
    /* the resolution: ftol 1e-12 (rad) times N l_s + (N + 1) l_m, the
     * paper's l_s = r_d alpha_d = 2 mm x pi/2 and l_m = 2 mm */
    double L = 6 * 2e-3 * M_PI / 2 + 7 * 2e-3;
    ck_assert_double_eq_tol(sw->zero_length, 1e-12 * L, 1e-26);
    char *text = csv(sw, 2);
    const char *p = text;
    const char *head = "field.strength [mT],gamma [deg],sigma [mm],dmax [mm],shape_error [mm],status\n";
    ck_assert_int_eq(strncmp(p, head, strlen(head)), 0);
    p += strlen(head);
    int zeros = 0;
    for (int i = 0; i < sw->ncases; i++) {
        const somac_sweep_case *c = &sw->cases[i];
        ck_assert_int_eq(c->status, SOMAC_OK);
        expect(&p, c->value[0] * 1e3, ',');
        expect(&p, c->gamma * (180.0 / M_PI), ',');
        const double v[3] = {c->sigma, c->dmax, c->shape_error};
        for (int k = 0; k < 3; k++) {
            expect(&p, v[k] * 1e3, ',');
            /* noise (stored as 0) only where the catheter is straight or
             * is the standard shape; nothing real below the resolution */
            if (v[k] == 0.0) {
                zeros++;
                ck_assert(c->gamma == 0.0 || (k == 2 && fabs(c->value[0] - 40e-3) < 1e-9));
            } else
                ck_assert(fabs(v[k]) > 1e-9);
        }
        ck_assert_int_eq(strncmp(p, "ok\n", 3), 0);
        p += 3;
    }
    ck_assert_int_eq(*p, '\0');
    ck_assert_int_ge(zeros, 401 * 3);
    free(text);
    somac_sweep_free(sw);
}
END_TEST

START_TEST(threads)
{
    somac_sweep *a = run(1), *b = run(2);
    char *t1 = csv(a, 1), *t2 = csv(a, 2), *t3 = csv(a, 3), *u = csv(b, 0);
    ck_assert_str_eq(t1, t2);
    ck_assert_str_eq(t1, t3);
    ck_assert_str_eq(t1, u);
    free(t1);
    free(t2);
    free(t3);
    free(u);
    somac_sweep_free(a);
    somac_sweep_free(b);
}
END_TEST

/* somac_sweep_run_csv(): the rows formatted as the blocks are solved; the
 * text, the sweep's CSV on 1..3 threads and into memory */
static char *run_csv(const char *vary, const char *gamma, int flags, int nthreads,
                     somac_sweep **out)
{
    somac_axis ax, g;
    somac *s = setup(vary, gamma, &ax, &g);
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    ck_assert_ptr_nonnull(f);
    ck_assert_int_eq(somac_sweep_run_csv(s, &ax, 1, &g, flags, nthreads, NULL, NULL, f, out),
                     SOMAC_OK);
    fclose(f);
    somac_free(s);
    return buf;
}

START_TEST(rows_as_solved)
{
    /* the 5213-case sweep (82 blocks of 64 cases): the same text as the
     * CSV writer's after the run, on any thread count */
    somac_sweep *a = run(1);
    char *want = csv(a, 1);
    for (int nt = 1; nt <= 3; nt++) {
        somac_sweep *b;
        char *got = run_csv("field.strength=30mT:50mT:0.05mT", "0:90deg:7.5deg", 0, nt, &b);
        ck_assert_int_eq(b->ncases, a->ncases);
        ck_assert_str_eq(got, want);
        char *again = csv(b, nt); /* and the sweep it returns writes it again */
        ck_assert_str_eq(again, want);
        free(again);
        free(got);
        somac_sweep_free(b);
    }
    free(want);
    somac_sweep_free(a);
}
END_TEST

START_TEST(rows_with_reasons)
{
    /* a redesign sweep where a magnet diameter above twice the bend radius
     * (2 x 2 mm, the paper's r_d) is invalid: 401 x 4 cases, of which the
     * 100 diameters 4.01..5 mm at 4 gammas fail, each with its quoted
     * reason, through many blocks */
    somac_sweep *b;
    char *t1 = run_csv("magnet.diameter=1mm:5mm:0.01mm", "90deg:180deg:30deg",
                       SOMAC_SWEEP_REDESIGN, 1, &b);
    char *w1 = csv(b, 1);
    ck_assert_str_eq(t1, w1);
    int failed = 0, quoted = 0;
    for (int i = 0; i < b->ncases; i++)
        failed += b->cases[i].status != SOMAC_OK;
    for (const char *p = t1; (p = strstr(p, ",,,\"invalid argument: ")); p++)
        quoted++;
    ck_assert_int_ge(failed, 400); /* more than six blocks */
    ck_assert_int_le(failed, 404);
    ck_assert_int_eq(quoted, failed);
    for (int nt = 2; nt <= 3; nt++) {
        somac_sweep *c;
        char *t = run_csv("magnet.diameter=1mm:5mm:0.01mm", "90deg:180deg:30deg",
                          SOMAC_SWEEP_REDESIGN, nt, &c);
        ck_assert_str_eq(t, t1);
        free(t);
        somac_sweep_free(c);
    }
    free(t1);
    free(w1);
    somac_sweep_free(b);
}
END_TEST

START_TEST(write_error)
{
    /* a failed write (a full device) fails the run, with no sweep */
    FILE *f = fopen("/dev/full", "w");
    if (!f)
        return; /* no /dev/full here */
    somac_axis ax, g;
    somac *s = setup("field.strength=30mT:50mT:0.05mT", "0:90deg:7.5deg", &ax, &g);
    somac_sweep dummy, *sw = &dummy; /* overwritten with NULL */
    ck_assert_int_eq(somac_sweep_run_csv(s, &ax, 1, &g, 0, 2, NULL, NULL, f, &sw), SOMAC_EINVAL);
    ck_assert_ptr_null(sw);
    ck_assert_ptr_nonnull(strstr(somac_errmsg(s), "cannot write"));
    fclose(f);
    somac_free(s);
}
END_TEST

static Suite *suite(void)
{
    Suite *s = suite_create("sweep_csv");
    TCase *tc = tcase_create("csv");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, round_trip);
    tcase_add_test(tc, threads);
    tcase_add_test(tc, rows_as_solved);
    tcase_add_test(tc, rows_with_reasons);
    tcase_add_test(tc, write_error);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    return test_run(suite());
}
