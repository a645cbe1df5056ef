/* test_spring.c -- Section V: Wahl's formulas over the paper's design space,
 * Table II's consistency, the measured workflow, catalogue input and the
 * optimal selection (checked against brute force). */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <gsl/gsl_rng.h>

#include "somac.h"
#include "testutil.h"

static somac_spring spring(double wire_mm, double outer_mm, double coils)
{
    somac_spring s;
    somac_spring_default(&s);
    s.wire = wire_mm * 1e-3;
    s.outer = outer_mm * 1e-3;
    s.coils = coils;
    return s;
}

/* "d in {0.1, 0.15} mm, outer 1..1.5 mm, c 3..7: k_b from 2.77 to 53.95 e-5". */
START_TEST(paper_range)
{
    double lo = HUGE_VAL, hi = 0;
    for (int w = 0; w < 2; w++)
        for (int k = 0; k <= 50; k++)
            for (int c = 3; c <= 7; c++) {
                somac_spring s = spring(w ? 0.15 : 0.10, 1.0 + 0.01 * k, c);
                somac_spring_props p;
                ck_assert_int_eq(somac_spring_eval(&s, NULL, &p, NULL, 0), SOMAC_OK);
                lo = fmin(lo, p.kb);
                hi = fmax(hi, p.kb);
            }
    ck_assert_msg(fabs(lo * 1e5 - 2.77) <= 0.005, "min %.5f", lo * 1e5);
    ck_assert_msg(fabs(hi * 1e5 - 53.95) <= 0.005, "max %.5f", hi * 1e5);
}
END_TEST

/* The two forms of eq. (16) agree, and k_b <-> k_c round-trips. */
START_TEST(two_forms_and_round_trip)
{
    gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
    for (int i = 0; i < 200; i++) {
        somac_spring s = spring(0.05 + 0.2 * gsl_rng_uniform(g), 1.0 + gsl_rng_uniform(g),
                                1 + 10 * gsl_rng_uniform(g));
        s.E = 1e11 + 2e11 * gsl_rng_uniform(g);
        s.nu = 0.2 + 0.2 * gsl_rng_uniform(g);
        somac_spring_props p;
        ck_assert_int_eq(somac_spring_eval(&s, NULL, &p, NULL, 0), SOMAC_OK);
        double kb2 = somac_spring_kb_from_kc(p.kc, p.D, s.E, s.nu);
        ck_assert_msg(fabs(kb2 - p.kb) <= 1e-12 * p.kb, "%g vs %g", kb2, p.kb);
        double kc2 = somac_spring_kc_from_kb(p.kb, p.D, s.E, s.nu);
        ck_assert(fabs(kc2 - p.kc) <= 1e-12 * p.kc);
        ck_assert(fabs(p.D - (s.outer - s.wire)) < 1e-18 && fabs(p.G - s.E / (2 + 2 * s.nu)) < 1e-3);
    }
    gsl_rng_free(g);
}
END_TEST

/* Table II: e_kb to the printed digits from the printed Tables I and II, and
 * each (k_b*, k_c*) pair implies a mean coil diameter D (eq. 16) that a spring
 * of the paper's grid could have: D + d in [1, 1.5] mm for d = 0.1 or 0.15 mm,
 * with 3..8 active coils (k_c = G d^4 / (8 c D^3)). */
START_TEST(table_two)
{
    const double *kb = somac_paper.table1_kb, *kbs = somac_paper.table2_kb_star,
                 *kcs = somac_paper.table2_kc_star, *ekb = somac_paper.table2_ekb;
    double E = 200e9, nu = 0.3, G = E / (2 + 2 * nu);
    for (int n = 0; n < 6; n++) {
        double e = somac_spring_ekb(kbs[n] * 1e-5, kb[n] * 1e-5) * 100;
        ck_assert_msg(fabs(e - ekb[n]) <= 0.005, "e_kb,%d = %.4f %%, Table II %.2f", n + 1, e, ekb[n]);
        /* D from k_b* = E D^2 / (2 (2G + E)) k_c*: unit k_c gives the factor */
        double D = sqrt(kbs[n] * 1e-5 / somac_spring_kb_from_kc(kcs[n], 1.0, E, nu));
        ck_assert(fabs(somac_spring_kb_from_kc(kcs[n], D, E, nu) - kbs[n] * 1e-5) < 1e-15);
        int plausible = 0;
        for (int w = 0; w < 2; w++) {
            double d = w ? 0.15e-3 : 0.1e-3, c = G * pow(d, 4) / (8 * kcs[n] * D * D * D);
            if (D + d >= 1e-3 && D + d <= 1.5e-3 && c >= 3 && c <= 8)
                plausible = 1;
        }
        ck_assert_msg(plausible, "spring %d: D = %.4f mm fits no spring of the grid", n + 1, D * 1e3);
    }
}
END_TEST

START_TEST(checks_and_bad_springs)
{
    somac_design d;
    somac_design_default(&d);
    somac_spring_props p;
    char msg[300];
    somac_spring s = spring(0.1, 1.3, 5);
    ck_assert_int_eq(somac_spring_eval(&s, &d, &p, msg, sizeof msg), SOMAC_OK);
    ck_assert(p.fits && p.solid_ok && p.index_ok && fabs(p.index - 12) < 1e-12);
    ck_assert(fabs(p.solid - 0.5e-3) < 1e-15);
    s = spring(0.15, 1.6, 25); /* too wide for 1.5 mm magnets, solid 3.75 mm > l_s */
    ck_assert_int_eq(somac_spring_eval(&s, &d, &p, msg, sizeof msg), SOMAC_OK);
    ck_assert(!p.fits && !p.solid_ok && p.index_ok);
    s = spring(0.3, 1.4, 3); /* D/d = 3.67: a warning */
    ck_assert_int_eq(somac_spring_eval(&s, &d, &p, msg, sizeof msg), SOMAC_OK);
    ck_assert(!p.index_ok);
    s = spring(0.1, 1.3, 0);
    ck_assert_int_eq(somac_spring_eval(&s, &d, &p, msg, sizeof msg), SOMAC_EINVAL);
    ck_assert_ptr_nonnull(strstr(msg, "active coils = 0 must be positive"));
    s = spring(0.7, 1.3, 5);
    ck_assert_int_eq(somac_spring_eval(&s, &d, &p, msg, sizeof msg), SOMAC_EINVAL);
    ck_assert_ptr_nonnull(strstr(msg, "too thick"));
    s = spring(0.1, NAN, 5);
    ck_assert_int_eq(somac_spring_eval(&s, &d, &p, msg, sizeof msg), SOMAC_EINVAL);
    s = spring(0.1, 1.3, 5);
    s.nu = 0.7;
    ck_assert_int_eq(somac_spring_eval(&s, &d, &p, msg, sizeof msg), SOMAC_EINVAL);
}
END_TEST

START_TEST(measure)
{
    double dl[5] = {0.50e-3, 0.51e-3, 0.49e-3, 0.50e-3, 0.52e-3}, kc, sd, g = 9.80665;
    char msg[200];
    ck_assert_int_eq(somac_spring_measure(5e-3, g, dl, 5, &kc, &sd, msg, sizeof msg), SOMAC_OK);
    ck_assert(fabs(kc - 5e-3 * g / 0.504e-3) < 1e-9);
    double m = 0, ss = 0;
    for (int i = 0; i < 5; i++)
        m += 5e-3 * g / dl[i] / 5;
    for (int i = 0; i < 5; i++)
        ss += pow(5e-3 * g / dl[i] - m, 2);
    ck_assert(fabs(sd - sqrt(ss / 4)) < 1e-12);
    dl[2] = -1e-3;
    ck_assert_int_eq(somac_spring_measure(5e-3, g, dl, 5, &kc, &sd, msg, sizeof msg), SOMAC_EINVAL);
    ck_assert_ptr_nonnull(strstr(msg, "length change 3"));
    ck_assert_int_eq(somac_spring_measure(0, g, dl, 5, &kc, &sd, msg, sizeof msg), SOMAC_EINVAL);
    ck_assert_int_eq(somac_spring_measure(5e-3, g, dl, 0, &kc, &sd, msg, sizeof msg), SOMAC_EINVAL);
    /* issue 8: 5 g over 1e-303 m is k_c = 4.9e301 N/m: out of range, not a result */
    double tiny = 1e-303;
    kc = sd = -1;
    ck_assert_int_eq(somac_spring_measure(5e-3, g, &tiny, 1, &kc, &sd, msg, sizeof msg),
                     SOMAC_EINVAL);
    ck_assert_msg(strstr(msg, "is out of range (at most 1e12 N/m)") != NULL, "%s", msg);
    ck_assert(kc == -1 && sd == -1);
    /* and a spring of wire 1e-300 mm has no stiffness to report */
    somac_spring sp;
    somac_spring_default(&sp);
    sp.wire = 1e-303;
    sp.outer = 1.3e-3;
    sp.coils = 5;
    somac_spring_props pr;
    ck_assert_int_eq(somac_spring_eval(&sp, NULL, &pr, msg, sizeof msg), SOMAC_EINVAL);
    ck_assert_ptr_nonnull(strstr(msg, "outside the sizes of a spring"));
}
END_TEST

/* The selection is the least total relative error with each unit used at
 * most its stock, checked by enumerating every assignment. */
static double best_total;
static void brute(int r, int N, const double *kb, const somac_catalogue_item *it, int n, int *left,
                  double acc)
{
    if (acc >= best_total)
        return;
    if (r == N) {
        best_total = acc;
        return;
    }
    for (int i = 0; i < n; i++)
        if (left[i] > 0) {
            left[i]--;
            brute(r + 1, N, kb, it, n, left, acc + fabs(it[i].kb - kb[r]) / kb[r]);
            left[i]++;
        }
}

START_TEST(selection_is_optimal)
{
    somac_design d;
    somac_design_default(&d);
    gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
    for (int rep = 0; rep < 60; rep++) {
        int N = 2 + (int)gsl_rng_uniform_int(g, 4), n = 2 + (int)gsl_rng_uniform_int(g, 5);
        double kb[8];
        somac_catalogue_item it[8];
        char ids[8][16];
        int choice[8], left[8], tot = 0;
        for (int r = 0; r < N; r++)
            kb[r] = 1e-5 * (1 + 3 * gsl_rng_uniform(g));
        for (int i = 0; i < n; i++) {
            memset(&it[i], 0, sizeof it[i]);
            snprintf(ids[i], sizeof ids[i], "s%d", i);
            it[i].id = ids[i];
            it[i].spring = spring(0.1, 1.2, 5);
            it[i].kb = 1e-5 * (1 + 3 * gsl_rng_uniform(g));
            it[i].stock = (int)gsl_rng_uniform_int(g, 3);
            tot += it[i].stock;
        }
        int rc = somac_select_springs(&d, kb, N, it, n, choice, NULL, 0);
        if (tot < N) {
            ck_assert_int_eq(rc, SOMAC_EDESIGN);
            continue;
        }
        ck_assert_int_eq(rc, SOMAC_OK);
        double got = 0;
        for (int i = 0; i < n; i++)
            left[i] = it[i].stock;
        for (int r = 0; r < N; r++) {
            got += fabs(it[choice[r]].kb - kb[r]) / kb[r];
            ck_assert(--left[choice[r]] >= 0); /* stock respected */
        }
        for (int i = 0; i < n; i++)
            left[i] = it[i].stock;
        best_total = HUGE_VAL;
        brute(0, N, kb, it, n, left, 0);
        ck_assert_msg(fabs(got - best_total) < 1e-12, "rep %d: %g vs optimum %g", rep, got, best_total);
    }
    /* springs that do not fit the magnets are never chosen */
    somac_catalogue_item it[2];
    memset(it, 0, sizeof it);
    it[0].spring = spring(0.1, 1.8, 5); /* wider than 1.5 mm */
    it[0].kb = 1e-5;
    it[0].stock = 5;
    it[1].spring = spring(0.1, 1.2, 5);
    it[1].kb = 3e-5;
    it[1].stock = 1;
    double kb[2] = {1e-5, 1e-5};
    int choice[2];
    char msg[300];
    ck_assert_int_eq(somac_select_springs(&d, kb, 2, it, 2, choice, msg, sizeof msg), SOMAC_EDESIGN);
    ck_assert_ptr_nonnull(strstr(msg, "1 usable springs"));
    gsl_rng_free(g);
}
END_TEST

static char dir[] = "/tmp/somac-spring-XXXXXX";

static const char *write_file(const char *text)
{
    static char path[256];
    snprintf(path, sizeof path, "%s/cat.csv", dir);
    FILE *f = fopen(path, "w");
    fputs(text, f);
    fclose(f);
    return path;
}

START_TEST(catalogue)
{
    somac_catalogue_item *it;
    int n;
    char msg[400];
    const char *p = write_file("# a comment\nid,wire [mm],outer [mm],coils,stock,kc [N/m]\n"
                               "A,0.1,1.3,5,2,\nB,0.15,1.4,4,1,265.93\n");
    ck_assert_msg(somac_catalogue_read(p, &it, &n, msg, sizeof msg) == SOMAC_OK, "%s", msg);
    ck_assert_int_eq(n, 2);
    ck_assert_str_eq(it[0].id, "A");
    ck_assert(it[0].stock == 2 && it[0].kc_measured == 0);
    somac_spring_props pr;
    somac_spring_eval(&it[0].spring, NULL, &pr, NULL, 0);
    ck_assert(fabs(it[0].kb - pr.kb) < 1e-20); /* from the geometry */
    ck_assert(it[1].kc_measured == 265.93 && fabs(it[1].kc - 265.93) < 1e-12);
    ck_assert(fabs(it[1].kb - somac_spring_kb_from_kc(265.93, 1.25e-3, 200e9, 0.3)) < 1e-18);
    ck_assert_int_eq(it[1].line, 4);
    somac_catalogue_free(it);
    /* ids of any length: two that agree in their first 40 characters differ */
    char text[600], id1[80], id2[80];
    memset(id1, 'S', 70);
    id1[70] = '\0';
    memcpy(id2, id1, sizeof id1);
    id1[69] = '1';
    id2[69] = '2';
    snprintf(text, sizeof text, "id,wire [mm],outer [mm],coils\n%s,0.1,1.3,5\n%s,0.1,1.2,5\n",
             id1, id2);
    p = write_file(text);
    ck_assert_msg(somac_catalogue_read(p, &it, &n, msg, sizeof msg) == SOMAC_OK, "%s", msg);
    ck_assert_int_eq(n, 2);
    ck_assert_str_eq(it[0].id, id1);
    ck_assert_str_eq(it[1].id, id2);
    somac_catalogue_free(it);
    static const struct {
        const char *text, *needle;
    } bad[] = {
        {"id,wire [mm],coils\nA,0.1,5\n", "missing column 'outer'"},
        {"id,wire [mm],outer [mm],coils\nA,0.1,abc,5\n", "cat.csv:2: column 'outer': 'abc' is not a number"},
        {"id,wire [mm],outer [mm],coils\nA,0.1,1.3\n", "cat.csv:2: 3 cells, the header has 4"},
        {"id,wire [mm],outer [mm],coils\nA,0.1,1.3,0\n", "cat.csv:2: spring 'A': active coils = 0"},
        {"id,wire [mm],outer [mm],coils\nA,0.8,1.3,5\n", "cat.csv:2: spring 'A': wire diameter 0.8 mm is too thick"},
        {"id,wire [mm],outer [mm],coils,stock\nA,0.1,1.3,5,-1\n", "cat.csv:2: column 'stock': -1 is not a count"},
        {"id,wire [mm],outer [mm],coils\nA,0.1,1.3,5\nA,0.1,1.2,5\n", "cat.csv:3: spring id 'A' already on line 2"},
        /* issue 8: an empty id, absurd sizes, a rate beyond range, glued numbers */
        {"id,wire [mm],outer [mm],coils\n,5,1,7\n", "cat.csv:2: column 'id': empty id"},
        {"id,wire [mm],outer [mm],coils\n,5,1e301,7\n", "cat.csv:2: column 'id': empty id"},
        {"id,wire [mm],outer [mm],coils\nA,5,1e301,7\n", "cat.csv:2: column 'outer': '1e301 mm' is out of range"},
        {"id,wire [mm],outer [mm],coils\nA,1e-300,1.3,7\n", "cat.csv:2: spring 'A': wire 1e-300 mm"},
        {"id,wire [mm],outer [mm],coils,kc [N/mm]\nA,0.1,1.3,7,1e306\n", "cat.csv:2: column 'kc': '1e306 N/mm' is out of range"},
        {"id,wire [mm],outer [mm],coils\nA,0.1,9e300-5,7\n", "cat.csv:2: column 'outer': '9e300-5' is not a number"},
        {"id,wire [mm],outer [mm],coils\nA\x01,0.1,1.3,7\n", "cat.csv:2: column 'id': 'A\\x01' holds a control character"},
        {"id,wire [mm],outer [mm],coils\nA,0.1 mT,1.3,5\n", "column 'wire': unit 'mT' is a magnetic field unit"},
        {"id,wire [mm],outer [mm],coils,kc [N/m]\nA,0.1,1.3,5,-3\n", "column 'kc': must be positive"},
    };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        p = write_file(bad[k].text);
        msg[0] = '\0';
        ck_assert_int_eq(somac_catalogue_read(p, &it, &n, msg, sizeof msg), SOMAC_EINVAL);
        ck_assert_msg(strstr(msg, bad[k].needle) != NULL, "case %zu: '%s' lacks '%s'", k, msg,
                      bad[k].needle);
        ck_assert(it == NULL && n == 0);
    }
    ck_assert_int_eq(somac_catalogue_read("/nonexistent.csv", &it, &n, msg, sizeof msg), SOMAC_EINVAL);
    ck_assert_ptr_nonnull(strstr(msg, "cannot open"));
}
END_TEST

/* somac_spring_search against a walk of the same grid here: the same
 * feasible set, sorted by relative error, each passing the maker's checks. */
START_TEST(search_grid)
{
    somac_design d;
    somac_design_default(&d);
    somac_spring base;
    somac_spring_default(&base);
    somac_spring_grid g;
    somac_spring_grid_default(&g);
    double target = 13.37e-5;
    int feasible = 0;
    for (int i = 0; i < 2; i++)
        for (int j = 0; j <= 10; j++)
            for (int c = 3; c <= 7; c++) {
                somac_spring sp = base;
                sp.wire = i ? 0.15e-3 : 0.1e-3;
                sp.outer = 1e-3 + j * 0.05e-3;
                sp.coils = c;
                somac_spring_props p;
                if (somac_spring_eval(&sp, &d, &p, NULL, 0) == SOMAC_OK && p.fits && p.solid_ok)
                    feasible++;
            }
    somac_spring_candidate *cs;
    int n;
    char msg[256];
    ck_assert_int_eq(somac_spring_search(&base, &d, &g, target, &cs, &n, msg, sizeof msg), SOMAC_OK);
    ck_assert_int_eq(n, feasible);
    ck_assert(n > 10);
    for (int i = 0; i < n; i++) {
        ck_assert(cs[i].props.fits && cs[i].props.solid_ok);
        ck_assert(fabs(cs[i].error - fabs(cs[i].props.kb - target) / target) < 1e-15);
        if (i)
            ck_assert(cs[i - 1].error <= cs[i].error);
    }
    somac_spring_candidates_free(cs);
    /* target 0: sorted by k_b, so the ends bound the reachable range */
    ck_assert_int_eq(somac_spring_search(&base, &d, &g, 0, &cs, &n, msg, sizeof msg), SOMAC_OK);
    for (int i = 1; i < n; i++)
        ck_assert(cs[i - 1].props.kb <= cs[i].props.kb);
    somac_spring_candidates_free(cs);
    /* nothing feasible: magnets thinner than any outer diameter of the grid */
    d.magnet_diameter = 0.5e-3;
    ck_assert_int_eq(somac_spring_search(&base, &d, &g, target, &cs, &n, msg, sizeof msg),
                     SOMAC_EDESIGN);
    ck_assert(cs == NULL && n == 0);
    ck_assert_ptr_nonnull(strstr(msg, "no feasible spring"));
    somac_design_default(&d);
    g.coils[2] = 0;
    ck_assert_int_eq(somac_spring_search(&base, &d, &g, target, &cs, &n, msg, sizeof msg),
                     SOMAC_EINVAL);
}
END_TEST

/* The selection cost of the design's own k_b is the advancement's maxima. */
START_TEST(selection_cost)
{
    somac_design d;
    somac_design_default(&d);
    somac *s = somac_create(&d);
    double kb[SOMAC_MAX_SEGMENTS];
    ck_assert_int_eq(somac_kb(s, kb), SOMAC_OK);
    somac_selection_cost c;
    ck_assert_int_eq(somac_selection_cost_of(&d, kb, &c), SOMAC_OK);
    ck_assert_int_eq(c.advanced, 19);
    ck_assert_int_eq(c.failed, 0);
    ck_assert_int_eq(c.efficient, 16);
    static somac_advance a;
    double smax = 0, bmin = HUGE_VAL;
    for (int g = 0; g <= 180; g += 10) {
        ck_assert_int_eq(somac_advance_gamma(s, g * M_PI / 180, &a), SOMAC_OK);
        smax = fmax(smax, a.sigma);
        somac_efficiency e;
        if (g >= 30 && somac_efficiency_of(s, &a, &e) == SOMAC_OK)
            bmin = fmin(bmin, e.bending_mean);
    }
    ck_assert(c.sigma_max == smax && c.bending_min == bmin);
    ck_assert(c.bending_min > somac_paper.efficiency_min);
    somac_free(s);
}
END_TEST

static Suite *suite(void)
{
    Suite *s = suite_create("spring");
    TCase *tc = tcase_create("spring");
    tcase_add_test(tc, paper_range);
    tcase_add_test(tc, two_forms_and_round_trip);
    tcase_add_test(tc, table_two);
    tcase_add_test(tc, checks_and_bad_springs);
    tcase_add_test(tc, measure);
    tcase_add_test(tc, selection_is_optimal);
    tcase_add_test(tc, catalogue);
    tcase_add_test(tc, search_grid);
    tcase_add_test(tc, selection_cost);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    return test_run_in_tmpdir(suite(), dir);
}
