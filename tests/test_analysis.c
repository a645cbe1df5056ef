/* test_analysis.c -- the paper's Section IV-B/C statements as assertions,
 * thread-count independence, the CSV round trip and bad sweep ranges. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "somac.h"
#include "testutil.h"

#define DEG (M_PI / 180.0)

static somac *paper(void)
{
    somac_design d;
    somac_design_default(&d);
    somac *s = somac_create(&d);
    ck_assert_int_eq(somac_status_of(s), SOMAC_OK);
    return s;
}

static somac_sweep *run(somac *s, const char *vary, int threads)
{
    somac_axis a, g;
    char msg[300];
    ck_assert_msg(somac_axis_parse(vary, &a, msg, sizeof msg) == SOMAC_OK, "%s", msg);
    ck_assert(somac_gamma_axis_parse("0:180deg:10deg", &g, msg, sizeof msg) == SOMAC_OK);
    ck_assert_int_eq(g.n, 19);
    somac_sweep *sw;
    ck_assert_msg(somac_sweep_run(s, &a, 1, &g, threads, NULL, NULL, &sw) == SOMAC_OK, "%s",
                  somac_errmsg(s));
    return sw;
}

static void maxima(const somac_sweep *sw, double *ms, double *md, double *me)
{
    *ms = *md = *me = 0;
    for (int i = 0; i < sw->ncases; i++) {
        ck_assert_int_eq(sw->cases[i].status, SOMAC_OK);
        *ms = fmax(*ms, sw->cases[i].sigma);
        *md = fmax(*md, sw->cases[i].dmax);
        *me = fmax(*me, sw->cases[i].shape_error);
    }
}

/* Fig. 6 (a)-(c): |B| = 35..45 mT: sigma < 0.35 mm, d_max < 0.85 mm, shape < 0.8 mm;
 * the design point (40 mT, 180 deg) has zero pivot error and zero shape error. */
START_TEST(field_sweep)
{
    somac *s = paper();
    somac_sweep *sw = run(s, "field.strength=35mT:45mT:1mT", 0);
    ck_assert_int_eq(sw->axis[0].n, 11);
    ck_assert_int_eq(sw->ncases, 11 * 19);
    double ms, md, me;
    maxima(sw, &ms, &md, &me);
    ck_assert_msg(ms < somac_paper.field_sigma * 1e-3 && md < somac_paper.field_dmax * 1e-3
                  && me < somac_paper.field_shape * 1e-3, "%g %g %g", ms, md, me);
    const somac_sweep_case *dp = &sw->cases[5 * 19 + 18]; /* 40 mT, 180 deg */
    ck_assert(fabs(dp->value[0] - 0.040) < 1e-15 && fabs(dp->gamma - M_PI) < 1e-15);
    ck_assert(dp->sigma < 1e-12 && dp->dmax < 1e-12 && dp->shape_error < 1e-12);
    /* the standard shapes are the design's: zero shape error along 40 mT */
    for (int g = 0; g < 19; g++)
        ck_assert(sw->cases[5 * 19 + g].shape_error < 1e-12);
    /* away from the design the pivot moves: the bound is not met trivially */
    ck_assert(ms > 0.1e-3);
    somac_sweep_free(sw);
    somac_free(s);
}
END_TEST

/* Fig. 6 (d)-(f): d_p = 4..14 cm: sigma < 0.14, d_max < 0.4, shape < 0.35 mm. */
START_TEST(distance_sweep)
{
    somac *s = paper();
    somac_sweep *sw = run(s, "lumen.distance=4cm:14cm:1cm", 0);
    double ms, md, me;
    maxima(sw, &ms, &md, &me);
    ck_assert_msg(ms < somac_paper.distance_sigma * 1e-3 && md < somac_paper.distance_dmax * 1e-3
                  && me < somac_paper.distance_shape * 1e-3, "%g %g %g", ms, md, me);
    ck_assert(sw->cases[4 * 19 + 18].sigma < 1e-12); /* 8 cm, 180 deg */
    somac_sweep_free(sw);
    somac_free(s);
}
END_TEST

/* The same numbers on 1 and 2 threads, to the bit. */
START_TEST(threads_agree)
{
    somac *s = paper();
    somac_sweep *a = run(s, "field.strength=36mT:44mT:2mT", 1);
    somac_sweep *b = run(s, "field.strength=36mT:44mT:2mT", 2);
    ck_assert_int_eq(a->ncases, b->ncases);
    ck_assert(memcmp(a->cases, b->cases, sizeof(somac_sweep_case) * (size_t)a->ncases) == 0);
    somac_sweep_free(a);
    somac_sweep_free(b);
    somac_free(s);
}
END_TEST

/* Section IV-C: optimised bending and propulsion efficiency > 0.8 for gamma
 * 30..180 deg; the non-optimised stiffness falls below at large gamma, with a
 * larger spread. */
START_TEST(efficiency)
{
    somac *s = paper();
    double kb[SOMAC_MAX_SEGMENTS], kn[SOMAC_MAX_SEGMENTS];
    ck_assert_int_eq(somac_kb(s, kb), SOMAC_OK);
    somac_nonoptimised_stiffness(6, kb, kn);
    ck_assert(kn[0] == kb[0] && kn[1] == kb[1] && kn[2] == 2 * kb[5] && kn[3] == 2 * kb[5]
              && kn[4] == 4 * kb[5] && kn[5] == 4 * kb[5]);
    somac_design d;
    somac_design_default(&d);
    d.n_stiffness = 6;
    memcpy(d.stiffness, kn, sizeof kn[0] * 6);
    somac *n = somac_create(&d);
    static somac_advance a, b;
    for (int g = 30; g <= 180; g += 10) {
        somac_efficiency ea, eb;
        ck_assert_int_eq(somac_advance_gamma(s, g * DEG, &a), SOMAC_OK);
        ck_assert_int_eq(somac_efficiency_of(s, &a, &ea), SOMAC_OK);
        ck_assert(ea.bending_defined && ea.lengths == 5);
        ck_assert_msg(ea.bending_mean > somac_paper.efficiency_min
                      && ea.propulsion_mean > somac_paper.efficiency_min, "gamma %d: %g %g", g,
                      ea.bending_mean, ea.propulsion_mean);
        ck_assert_int_eq(somac_advance_gamma(n, g * DEG, &b), SOMAC_OK);
        ck_assert_int_eq(somac_efficiency_of(n, &b, &eb), SOMAC_OK);
        ck_assert(eb.bending_mean < ea.bending_mean);
        if (g >= 120) {
            ck_assert(eb.bending_mean < somac_paper.efficiency_min
                      && eb.propulsion_mean < somac_paper.efficiency_min);
            ck_assert(eb.bending_sd > ea.bending_sd && eb.propulsion_sd > ea.propulsion_sd);
        }
    }
    /* independent check of one value: bending efficiency of the t = 6 state at
     * 180 deg, from the angles; propulsion of the first push, from positions */
    somac_efficiency e;
    ck_assert_int_eq(somac_advance_gamma(s, M_PI, &a), SOMAC_OK);
    somac_efficiency_of(s, &a, &e);
    const somac_state *st = &a.state[4];
    double sum = 0;
    for (int i = 0; i < 6; i++)
        sum += st->alpha[i];
    ck_assert(fabs(e.bending[4] - (st->alpha[5] + st->alpha[4]) / sum) < 1e-15);
    double push = M_PI * 1e-3 + 2e-3;
    ck_assert(fabs(e.propulsion[0] + (a.state[1].pos[0][1] - a.state[0].pos[0][1]) / push) < 1e-12);
    /* gamma = 0: straight, every push moves the tip one push along z */
    ck_assert_int_eq(somac_advance_gamma(s, 0.0, &a), SOMAC_OK);
    somac_efficiency_of(s, &a, &e);
    ck_assert(!e.bending_defined);
    ck_assert(fabs(e.propulsion_mean - 1.0) < 1e-12 && e.propulsion_sd < 1e-12);
    somac_free(n);
    somac_free(s);
}
END_TEST

/* CSV: write a sweep, read it back with the units of its header. */
START_TEST(csv_round_trip)
{
    somac *s = paper();
    somac_axis a, b, g;
    char msg[300];
    ck_assert(somac_axis_parse("field.strength=38mT:42mT:2mT", &a, msg, sizeof msg) == 0);
    ck_assert(somac_axis_parse("field.beta=15deg:25deg:5deg", &b, msg, sizeof msg) == 0);
    ck_assert(somac_gamma_axis_parse("60deg:180deg:60deg", &g, msg, sizeof msg) == 0);
    somac_axis ax[2] = {a, b};
    somac_sweep *sw;
    ck_assert_int_eq(somac_sweep_run(s, ax, 2, &g, 0, NULL, NULL, &sw), SOMAC_OK);
    ck_assert_int_eq(sw->ncases, 3 * 3 * 3);
    char path[] = "/tmp/somac-csv-XXXXXX";
    int fd = mkstemp(path);
    ck_assert(fd >= 0);
    FILE *f = fdopen(fd, "w");
    ck_assert_int_eq(somac_sweep_write_csv(sw, f), SOMAC_OK);
    fclose(f);
    somac_csv *c;
    ck_assert_msg(somac_csv_read(path, &c, msg, sizeof msg) == SOMAC_OK, "%s", msg);
    ck_assert_int_eq(somac_csv_rows(c), sw->ncases);
    ck_assert_str_eq(somac_csv_header(c, 0), "field.strength");
    ck_assert_str_eq(somac_csv_unit(c, 0), "mT");
    int cs = somac_csv_find(c, "sigma"), cg = somac_csv_find(c, "gamma");
    int cb = somac_csv_find(c, "field.beta"), ce = somac_csv_find(c, "shape_error");
    ck_assert(cs > 0 && cg > 0 && cb > 0 && ce > 0);
    for (int i = 0; i < sw->ncases; i++) {
        double v[5];
        ck_assert(somac_csv_number(c, i, 0, SOMAC_Q_FIELD, &v[0], msg, sizeof msg) == 0);
        ck_assert(somac_csv_number(c, i, cb, SOMAC_Q_ANGLE, &v[1], msg, sizeof msg) == 0);
        ck_assert(somac_csv_number(c, i, cg, SOMAC_Q_ANGLE, &v[2], msg, sizeof msg) == 0);
        ck_assert(somac_csv_number(c, i, cs, SOMAC_Q_LENGTH, &v[3], msg, sizeof msg) == 0);
        ck_assert(somac_csv_number(c, i, ce, SOMAC_Q_LENGTH, &v[4], msg, sizeof msg) == 0);
        const somac_sweep_case *k = &sw->cases[i];
        double want[5] = {k->value[0], k->value[1], k->gamma, k->sigma, k->shape_error};
        for (int j = 0; j < 5; j++)
            ck_assert_msg(fabs(v[j] - want[j]) <= 1e-11 * fabs(want[j]) + 1e-18,
                          "row %d col %d: %.17g vs %.17g", i, j, v[j], want[j]);
        ck_assert_str_eq(somac_csv_cell(c, i, somac_csv_find(c, "status")), "ok");
    }
    somac_csv_free(c);
    /* bad CSV: a short row, a non-numeric cell, named by line */
    f = fopen(path, "w");
    fputs("# comment\nx [mm],y [mm]\n1,2\n3\n", f);
    fclose(f);
    ck_assert_int_eq(somac_csv_read(path, &c, msg, sizeof msg), SOMAC_EINVAL);
    ck_assert_ptr_nonnull(strstr(msg, ":4: 1 cells, the header has 2"));
    f = fopen(path, "w");
    fputs("x [mm],y [mm]\n1,2\n3,abc\n", f);
    fclose(f);
    ck_assert_int_eq(somac_csv_read(path, &c, msg, sizeof msg), SOMAC_OK);
    double v;
    ck_assert_int_eq(somac_csv_number(c, 0, 1, SOMAC_Q_LENGTH, &v, msg, sizeof msg), SOMAC_OK);
    ck_assert(fabs(v - 2e-3) < 1e-18);
    ck_assert_int_eq(somac_csv_number(c, 1, 1, SOMAC_Q_LENGTH, &v, msg, sizeof msg), SOMAC_EINVAL);
    ck_assert_ptr_nonnull(strstr(msg, ":3: column 'y': 'abc' is not a number"));
    somac_csv_free(c);
    unlink(path);
    somac_sweep_free(sw);
    somac_free(s);
}
END_TEST

static const struct {
    const char *text, *needle;
} bad_axes[] = {
    {"field.strength=45mT:35mT:1mT", "FROM (45mT) is greater than TO (35mT)"},
    {"field.strength=35mT:45mT:0mT", "STEP must be positive"},
    {"field.strength=35mT:45mT:-1mT", "STEP must be positive"},
    {"field.colour=1:2:1", "field.colour: unknown key"},
    {"spring.segments=2:6:1", "cannot be swept"},
    {"field.strength=35mT:45mT", "expected FROM:TO:STEP"},
    {"field.strength=35mm:45mT:1mT", "FROM: unit 'mm' is a length unit"},
    {"field.beta=10deg:95deg:5deg", "95 deg is outside (0, 90) deg"},
    {"strength=1:2:1", "expected SECTION.KEY=FROM:TO:STEP"},
    {"field.strength=1mT:1T:1nT", "unknown unit 'nT'"},
    {"field.strength=1uT:1T:1uT", "more than 100000 points"},
};

START_TEST(bad_ranges)
{
    somac_axis a;
    char msg[300] = "";
    ck_assert_int_eq(somac_axis_parse(bad_axes[_i].text, &a, msg, sizeof msg), SOMAC_EINVAL);
    ck_assert_msg(strstr(msg, bad_axes[_i].needle) != NULL, "'%s': '%s'", bad_axes[_i].text, msg);
}
END_TEST

START_TEST(gamma_ranges)
{
    somac_axis g;
    char msg[300];
    ck_assert_int_eq(somac_gamma_axis_parse("0:190deg:10deg", &g, msg, sizeof msg), SOMAC_EINVAL);
    ck_assert_ptr_nonnull(strstr(msg, "within 0..180 deg"));
    ck_assert_int_eq(somac_gamma_axis_parse("0:180deg:7deg", &g, msg, sizeof msg), SOMAC_OK);
    ck_assert_int_eq(g.n, 26); /* 0, 7, ..., 175 */
    ck_assert(fabs(somac_axis_value(&g, 25) - 175 * DEG) < 1e-13);
    ck_assert_int_eq(somac_gamma_axis_parse("0:180deg:10deg", &g, msg, sizeof msg), SOMAC_OK);
    ck_assert(somac_axis_value(&g, 18) == g.to && fabs(g.to - M_PI) < 1e-15);
}
END_TEST

/* somac_efficiency_compare gives, to the bit, what advancing the design and a
 * context with the comparison stiffness gives one gamma at a time. */
START_TEST(efficiency_compare)
{
    somac *s = paper();
    double kb[SOMAC_MAX_SEGMENTS], kn[SOMAC_MAX_SEGMENTS], gam[4] = {0, 60 * DEG, 120 * DEG, M_PI};
    ck_assert_int_eq(somac_kb(s, kb), SOMAC_OK);
    somac_nonoptimised_stiffness(6, kb, kn);
    somac_efficiency ea[4], eb[4];
    int oka[4], okb[4];
    ck_assert_int_eq(somac_efficiency_compare(s, kn, 4, gam, ea, oka, eb, okb), SOMAC_OK);
    somac_design d;
    somac_design_default(&d);
    d.n_stiffness = 6;
    memcpy(d.stiffness, kn, sizeof kn[0] * 6);
    somac *n = somac_create(&d);
    static somac_advance a;
    for (int i = 0; i < 4; i++) {
        somac_efficiency e;
        ck_assert(oka[i] && okb[i]);
        ck_assert_int_eq(somac_advance_gamma(s, gam[i], &a), SOMAC_OK);
        ck_assert_int_eq(somac_efficiency_of(s, &a, &e), SOMAC_OK);
        ck_assert(memcmp(&e, &ea[i], sizeof e) == 0);
        ck_assert_int_eq(somac_advance_gamma(n, gam[i], &a), SOMAC_OK);
        ck_assert_int_eq(somac_efficiency_of(n, &a, &e), SOMAC_OK);
        ck_assert(memcmp(&e, &eb[i], sizeof e) == 0);
    }
    /* a rejected comparison stiffness names itself */
    kn[2] = -1;
    ck_assert_int_eq(somac_efficiency_compare(s, kn, 4, gam, ea, oka, eb, okb), SOMAC_EINVAL);
    ck_assert_ptr_nonnull(strstr(somac_errmsg(s), "comparison stiffness"));
    somac_free(n);
    somac_free(s);
}
END_TEST

/* The optimiser (issue 12): its best point is re-computed independently
 * here (its own stiffness design and advancement over 0..2 alpha_d), it stays
 * in its bounds, it is no worse than the start and buildable by its bound. */
START_TEST(optimize_best_is_what_it_says)
{
    somac_design d;
    somac_design_default(&d);
    somac_optimize_opts o;
    memset(&o, 0, sizeof o);
    o.free = SOMAC_OPT_BETA;
    o.ekb_max = 10.0; /* every design buildable: the objective alone */
    o.maxeval = 25;
    somac_optimize_result r;
    char msg[200];
    ck_assert_int_eq(somac_optimize(&d, &o, &r, msg, sizeof msg), SOMAC_OK);
    ck_assert(r.found);
    ck_assert_int_ge(r.ntrace, 2);
    ck_assert(r.best.beta >= 5 * M_PI / 180 - 1e-12 && r.best.beta <= 45 * M_PI / 180 + 1e-12);
    ck_assert(r.best_point.sigma_worst <= r.trace[0].sigma_worst);
    ck_assert(r.best_point.ekb_worst <= o.ekb_max);
    /* the start is the design itself: the paper's 10-deg maximum 0.12496 mm */
    ck_assert(fabs(r.trace[0].sigma_worst - 0.12496e-3) < 0.00001e-3);
    somac *s = somac_create(&r.best);
    somac_advance a;
    double worst = 0;
    for (int g = 0; g <= 18; g++) {
        ck_assert_int_eq(somac_advance_gamma(s, g * M_PI / 18, &a), SOMAC_OK);
        worst = fmax(worst, a.sigma);
    }
    ck_assert(fabs(worst - r.best_point.sigma_worst) <= 1e-12);
    somac_free(s);
    somac_optimize_free(&r);
    /* bad options are refused with a reason */
    o.seg_min = 5;
    o.seg_max = 4;
    ck_assert_int_eq(somac_optimize(&d, &o, &r, msg, sizeof msg), SOMAC_EINVAL);
    ck_assert_ptr_nonnull(strstr(msg, "segments"));
}
END_TEST

/* The warm start reaches the state the continuation from 0 reaches (the same
 * branch), and for a small change of theta in fewer iterations. */
START_TEST(shape_warm_start)
{
    somac_design d;
    somac_design_default(&d);
    somac *s = somac_create(&d);
    somac_state a, b, c;
    ck_assert_int_eq(somac_shape_state(s, 120 * M_PI / 180, 6, &a), SOMAC_OK);
    ck_assert_int_eq(somac_shape_state(s, 122 * M_PI / 180, 6, &b), SOMAC_OK);
    ck_assert_int_eq(somac_shape_from(s, &a, 122 * M_PI / 180, &c), SOMAC_OK);
    for (int i = 0; i < 6; i++)
        ck_assert(fabs(b.alpha[i] - c.alpha[i]) < 1e-9);
    ck_assert_int_lt(c.stats.iterations, b.stats.iterations);
    a.t = 0;
    ck_assert_int_eq(somac_shape_from(s, &a, 1.0, &c), SOMAC_EINVAL);
    somac_free(s);
}
END_TEST

static Suite *suite(void)
{
    Suite *s = suite_create("analysis");
    TCase *tc = tcase_create("paper");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, field_sweep);
    tcase_add_test(tc, distance_sweep);
    tcase_add_test(tc, threads_agree);
    tcase_add_test(tc, efficiency);
    tcase_add_test(tc, csv_round_trip);
    tcase_add_loop_test(tc, bad_ranges, 0, (int)(sizeof bad_axes / sizeof bad_axes[0]));
    tcase_add_test(tc, gamma_ranges);
    tcase_add_test(tc, efficiency_compare);
    tcase_add_test(tc, optimize_best_is_what_it_says);
    tcase_add_test(tc, shape_warm_start);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    return test_run(suite());
}
