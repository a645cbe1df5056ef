/* test_batch.c -- the batch kernel (somac/batch.h) against the scalar path:
 * somac_batch_advance() against somac_advance_gamma() state by state on the
 * test designs (N = 2..32, explicit stiffnesses); forward lanes at many field
 * directions against somac__solve(); designs mixed in one batch
 * (somac_batch_advance_designs); its compact form for the sweep
 * (somac__batch_advance) against it; each lane its own status (a batch mixing
 * contexts that cannot converge with ones that can); bad arguments. */
#include <check.h>
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "somac.h"
#include "testutil.h"
#include "analysis/analysis_impl.h" /* private: problems and the scalar solve */
#include "mc/mc_impl.h"                /* private: somac__tol_scalar */
#include "solve/batch_impl.h"          /* private: somac__batch_sincos */

#define TOL 1e-13

static double worst_angle, worst_pos, worst_torque;

static void close_abs(double got, double want, double tol, const char *what, double *worst)
{
    double e = fabs(got - want);
    if (e > *worst)
        *worst = e;
    ck_assert_msg(e <= tol, "%s: batch %.17g, scalar %.17g", what, got, want);
}

static void check_advance(const somac_design *d, int K)
{
    somac *s = somac_create(d), *s2 = somac_create(d);
    ck_assert_ptr_nonnull(s);
    double *gamma = malloc(sizeof(double) * (size_t)K);
    somac_advance *b = malloc(sizeof *b * (size_t)K);
    static somac_advance a;
    for (int k = 0; k < K; k++)
        gamma[k] = M_PI * k / (K - 1);
    ck_assert_int_eq(somac_batch_advance(s, K, gamma, b), SOMAC_OK);
    double L = somac_design_spring_length(d) + d->magnet_length; /* length scale [m] */
    for (int k = 0; k < K; k++) {
        ck_assert_int_eq(somac_advance_gamma(s2, gamma[k], &a), SOMAC_OK);
        ck_assert_int_eq(b[k].status, SOMAC_OK);
        ck_assert_int_eq(b[k].segments, a.segments);
        for (int t = 2; t <= d->segments; t++) {
            const somac_state *x = &b[k].state[t - 2], *y = &a.state[t - 2];
            ck_assert_int_eq(x->t, y->t);
            ck_assert_int_eq(x->stats.status, SOMAC_OK);
            close_abs(x->theta, y->theta, TOL, "theta", &worst_angle);
            for (int i = 0; i < t; i++)
                close_abs(x->alpha[i], y->alpha[i], TOL, "alpha", &worst_angle);
            /* the state's torques and orientations (somac__batch_states()
             * against somac__fill_state()), torques on the scale |m||B| */
            double T = somac_design_dipole_moment(d) * d->field;
            for (int i = 0; i < t; i++)
                close_abs(x->torque[i], y->torque[i], TOL * T, "torque", &worst_torque);
            for (int i = 0; i <= t; i++)
                close_abs(x->phi[i], y->phi[i], TOL, "phi", &worst_angle);
            for (int i = 0; i <= t; i++) {
                close_abs(x->pos[i][0], y->pos[i][0], TOL * L, "y", &worst_pos);
                close_abs(x->pos[i][1], y->pos[i][1], TOL * L, "z", &worst_pos);
            }
            ck_assert_int_eq(x->contact[0], y->contact[0]);
        }
        close_abs(b[k].sigma, a.sigma, TOL * L, "sigma", &worst_pos);
        close_abs(b[k].dmax, a.dmax, TOL * L, "dmax", &worst_pos);
        close_abs(b[k].target[0], a.target[0], TOL * L, "target y", &worst_pos);
    }
    free(gamma);
    free(b);
    somac_free(s);
    somac_free(s2);
}

START_TEST(advance_matches_scalar)
{
    somac_design d;
    somac_design_default(&d);
    check_advance(&d, 37);
    char msg[256];
    ck_assert_msg(somac_design_load(&d, SOMAC_DATA_DIR "/table2.ini", msg, sizeof msg) == 0, "%s",
                  msg);
    check_advance(&d, 19);
    for (int N = 2; N <= SOMAC_MAX_SEGMENTS; N += N < 8 ? 2 : 8) {
        somac_design_default(&d);
        d.segments = N;
        double reach = (N - 2) * (somac_design_spring_length(&d) + d.magnet_length);
        d.lumen_distance = fmax(d.lumen_distance, reach + 0.03);
        check_advance(&d, N == 32 ? 7 : 19);
    }
    fprintf(stderr, "batch advance vs scalar: largest difference %.3g rad (angles), %.3g m "
            "(positions), %.3g N m (torques)\n", worst_angle, worst_pos, worst_torque);
}
END_TEST

/* K forward lanes per t = 1..tmax, theta = (k - mid) step [deg], against
 * somac__solve() from the same start: the status (and with counts the
 * iterations and evaluations) exactly, the solution to TOL; the largest
 * difference. */
static double forward_vs_scalar(somac *s, const double *kb, int tmax, int K, int mid,
                                double step, int counts, int far, const char *what)
{
    static somac_batch_lane lane[128];
    ck_assert_int_le(K, 128);
    double worst = 0.0;
    for (int t = 1; t <= tmax; t++) {
        for (int k = 0; k < K; k++) {
            /* far: lanes 8..15 (a whole row of 8) and lane 3 (one of a row)
             * 20000 turns on, the start from the angle within the turn */
            double base = (k - mid) * step * M_PI / 180;
            int turns = far && ((k >= 8 && k < 16) || k == 3);
            lane[k] = (somac_batch_lane){.s = s, .kb = kb,
                                         .theta = base + (turns ? 2.0 * M_PI * 20000.0 : 0.0)};
            for (int i = 0; i < t; i++)
                lane[k].x[i] = 0.5 * base / t;
        }
        somac_batch_stage(SOMAC_BATCH_FORWARD, t, K, lane);
        for (int k = 0; k < K; k++) {
            somac__problem p = {.s = s, .kind = SOMAC__FORWARD, .t = t, .kb = kb,
                                .theta = lane[k].theta};
            double x[SOMAC__NMAX];
            somac_stats st;
            for (int i = 0; i < t; i++)
                x[i] = 0.5 * ((k - mid) * step * M_PI / 180) / t;
            int rc = somac__solve(&p, x, &st);
            ck_assert_int_eq(lane[k].stats.status, rc);
            if (counts) {
                ck_assert_int_eq(lane[k].stats.iterations, st.iterations);
                ck_assert_int_eq(lane[k].stats.evaluations, st.evaluations);
            }
            if (rc != SOMAC_OK)
                continue;
            for (int i = 0; i < t; i++)
                close_abs(lane[k].x[i], x[i], TOL, what, &worst);
        }
    }
    return worst;
}

START_TEST(forward_lanes_match_scalar)
{
    somac_design d;
    somac_design_default(&d);
    somac *s = somac_create(&d);
    double kb[SOMAC_MAX_SEGMENTS];
    ck_assert_int_eq(somac_kb(s, kb), SOMAC_OK);
    double worst = forward_vs_scalar(s, kb, d.segments, 41, 20, 3.0, 0, 0, "forward alpha");
    fprintf(stderr, "batch forward vs scalar: largest difference %.3g rad\n", worst);
    somac_free(s);
}
END_TEST

START_TEST(streamed_lanes_match_scalar)
{
    /* the slot stream: K = 1..2W+3 forward lanes whose contexts alternate
     * among the uniform field (two contexts, so the field and bounds are
     * looked up again), a uniform source of another strength and a coil pair
     * (a general source: solved by the scalar path as met), with the
     * structured and with the dense Newton step (somac__newton_dense): every
     * lane's status, iterations, evaluations and solution are the scalar
     * solve's (the counts exactly) */
    somac_design d;
    somac_design_default(&d);
    somac *c[4];
    for (int i = 0; i < 4; i++)
        ck_assert_ptr_nonnull(c[i] = somac_create(&d));
    somac_source *u = NULL, *pair = NULL;
    double ctr[3] = {0, 0, 0};
    ck_assert_int_eq(somac_source_uniform(0.8 * d.field, &u, NULL, 0), SOMAC_OK);
    ck_assert_int_eq(somac_source_coil_pair(60e-3, 90e-3, ctr, d.field, &pair, NULL, 0),
                     SOMAC_OK);
    somac_set_source(c[2], u);
    somac_set_source(c[3], pair);
    double kb[SOMAC_MAX_SEGMENTS];
    ck_assert_int_eq(somac_kb(c[0], kb), SOMAC_OK);
    enum { KMAX = 19 };
    static somac_batch_lane lane[KMAX];
    double worst = 0.0;
    for (int dense = 0; dense <= 1; dense++)
        for (int K = 1; K <= KMAX; K += K < 9 ? 1 : 5)
            for (int t = 2; t <= d.segments; t += 2) {
                somac__newton_dense = dense;
                for (int k = 0; k < K; k++) {
                    lane[k] = (somac_batch_lane){.s = c[(k * 5 + K) % 4], .kb = kb,
                                                 .theta = (10.0 + 13.0 * k) * M_PI / 180};
                    for (int i = 0; i < t; i++)
                        lane[k].x[i] = 0.4 * lane[k].theta / t;
                }
                int rc = somac_batch_stage(SOMAC_BATCH_FORWARD, t, K, lane), first = SOMAC_OK;
                for (int k = 0; k < K; k++) {
                    somac__problem p = {.s = lane[k].s, .kind = SOMAC__FORWARD, .t = t,
                                        .kb = kb, .theta = lane[k].theta};
                    double x[SOMAC__NMAX];
                    somac_stats st;
                    for (int i = 0; i < t; i++)
                        x[i] = 0.4 * lane[k].theta / t;
                    int want = somac__solve(&p, x, &st);
                    if (want != SOMAC_OK && first == SOMAC_OK)
                        first = want;
                    ck_assert_int_eq(lane[k].stats.status, want);
                    ck_assert_int_eq(lane[k].stats.method, st.method);
                    ck_assert_int_eq(lane[k].stats.iterations, st.iterations);
                    ck_assert_int_eq(lane[k].stats.evaluations, st.evaluations);
                    if (want != SOMAC_OK)
                        continue;
                    for (int i = 0; i < t; i++)
                        close_abs(lane[k].x[i], x[i], TOL, "streamed alpha", &worst);
                }
                ck_assert_int_eq(rc, first);
            }
    somac__newton_dense = 0;
    fprintf(stderr, "streamed lanes vs scalar: largest difference %.3g rad\n", worst);
    for (int i = 0; i < 4; i++)
        somac_free(c[i]);
}
END_TEST

START_TEST(wide_streams_match_scalar)
{
    /* a stream of 64 lanes or more takes the kernel's 16 slots (batch.c,
     * SOMAC__BATCH_WIDE): forward lanes (K = 64 and 97, t = 1..6) against
     * somac__solve(), status, iterations and evaluations exactly, the
     * solution to 1e-13; advancements of 70 and 64 directions (t <= 6, the
     * stages compiled per t, and t = 7, 8) against somac_advance_gamma() */
    somac_design d;
    somac_design_default(&d);
    somac *s = somac_create(&d);
    double kb[SOMAC_MAX_SEGMENTS];
    ck_assert_int_eq(somac_kb(s, kb), SOMAC_OK);
    double worst = 0.0;
    for (int K = 64; K <= 97; K += 97 - 64)
        worst = fmax(worst, forward_vs_scalar(s, kb, d.segments, K, 48, 1.7, 1, 0,
                                              "wide forward alpha"));
    fprintf(stderr, "wide forward lanes vs scalar: largest difference %.3g rad\n", worst);
    somac_free(s);
    check_advance(&d, 70);
    d.segments = 8;
    double reach = (8 - 2) * (somac_design_spring_length(&d) + d.magnet_length);
    d.lumen_distance = fmax(d.lumen_distance, reach + 0.03);
    check_advance(&d, 64);
}
END_TEST

START_TEST(lanes_have_their_own_status)
{
    somac_design d;
    somac_design_default(&d);
    somac *good = somac_create(&d), *bad = somac_create(&d);
    double kb[SOMAC_MAX_SEGMENTS];
    ck_assert_int_eq(somac_kb(good, kb), SOMAC_OK);
    somac_solver_opts o;
    somac_solver_default(&o);
    o.max_iter = 0; /* no Newton step, no fallback: only a start that is a root */
    o.fallback = 0;
    somac_set_solver(bad, &o);
    enum { K = 20 };
    static somac_batch_lane lane[K];
    for (int k = 0; k < K; k++) {
        lane[k] = (somac_batch_lane){.s = k % 3 ? good : bad, .kb = kb, .theta = 1.0};
        lane[k].x[0] = lane[k].x[1] = 0.3;
    }
    int rc = somac_batch_stage(SOMAC_BATCH_FORWARD, 2, K, lane);
    ck_assert_int_eq(rc, SOMAC_ENOCONV);
    for (int k = 0; k < K; k++) {
        ck_assert_int_eq(lane[k].stats.status, k % 3 ? SOMAC_OK : SOMAC_ENOCONV);
        if (k % 3)
            ck_assert_int_gt(lane[k].stats.iterations, 0);
    }
    /* bad arguments: nothing solved */
    ck_assert_int_eq(somac_batch_stage(SOMAC_BATCH_ADVANCE, 1, K, lane), SOMAC_EINVAL);
    ck_assert_int_eq(somac_batch_stage(SOMAC_BATCH_FORWARD, 7, K, lane), SOMAC_EINVAL);
    ck_assert_int_eq(somac_batch_stage(SOMAC_BATCH_FORWARD, 2, -1, lane), SOMAC_EINVAL);
    ck_assert_int_eq(somac_batch_stage(SOMAC_BATCH_FORWARD, 2, 0, NULL), SOMAC_OK);
    double g[2] = {0.5, 4.0};
    static somac_advance out[2];
    ck_assert_int_eq(somac_batch_advance(good, 2, g, out), SOMAC_EINVAL);
    somac_free(good);
    somac_free(bad);
}
END_TEST

START_TEST(designs_mixed_in_one_batch)
{
    /* (design, gamma) pairs: the paper's design, Table II's stiffnesses, N = 16,
     * and a design whose lumen lies within reach (fails alone) */
    somac_design d[4];
    somac_design_default(&d[0]);
    char msg[256];
    somac_design_default(&d[1]);
    ck_assert_msg(somac_design_load(&d[1], SOMAC_DATA_DIR "/table2.ini", msg, sizeof msg) == 0,
                  "%s", msg);
    somac_design_default(&d[2]);
    d[2].segments = 16;
    d[2].lumen_distance = 14 * (somac_design_spring_length(&d[2]) + d[2].magnet_length) + 0.03;
    somac_design_default(&d[3]);
    d[3].lumen_distance = 0.01;
    somac *c[4];
    for (int i = 0; i < 4; i++)
        ck_assert_ptr_nonnull(c[i] = somac_create(&d[i]));
    enum { K = 40 };
    somac *ctx[K];
    double gamma[K];
    static somac_advance out[K], ref;
    for (int k = 0; k < K; k++) {
        ctx[k] = c[(k * 7) % 4];
        gamma[k] = M_PI * (k % 10) / 9;
    }
    ck_assert_int_eq(somac_batch_advance_designs(K, ctx, gamma, out), SOMAC_EDESIGN);
    double worst = 0.0, wp = 0.0;
    for (int k = 0; k < K; k++) {
        int i = (k * 7) % 4;
        somac *s2 = somac_create(&d[i]);
        int rc = somac_advance_gamma(s2, gamma[k], &ref);
        ck_assert_int_eq(out[k].status, rc);
        ck_assert_int_eq(rc, i == 3 ? SOMAC_EDESIGN : SOMAC_OK);
        if (rc == SOMAC_OK) {
            ck_assert_int_eq(out[k].segments, d[i].segments);
            double L = somac_design_spring_length(&d[i]) + d[i].magnet_length;
            for (int t = 2; t <= d[i].segments; t++) {
                close_abs(out[k].state[t - 2].theta, ref.state[t - 2].theta, TOL, "theta",
                          &worst);
                for (int j = 0; j < t; j++)
                    close_abs(out[k].state[t - 2].alpha[j], ref.state[t - 2].alpha[j], TOL,
                              "alpha", &worst);
            }
            close_abs(out[k].sigma, ref.sigma, TOL * L, "sigma", &wp);
        }
        somac_free(s2);
    }
    for (int i = 0; i < 4; i++)
        somac_free(c[i]);
}
END_TEST

START_TEST(only_uniform_lanes_batched)
{
    /* contexts in a uniform field of another strength (a uniform source: the
     * fast path with that field's |m||B|), a coil pair and gravity (general:
     * no structure, residual_parts declines and the lane is solved by the
     * scalar path) mixed with the paper's design in one batch */
    somac_design d, dg;
    somac_design_default(&d);
    dg = d;
    dg.gravity = 9.81;
    dg.magnet_density = 7500.0; /* NdFeB [kg/m^3] */
    double c0[3] = {0, 0, 0};
    somac_source *uni = NULL, *pair = NULL;
    ck_assert_int_eq(somac_source_uniform(1.1 * d.field, &uni, NULL, 0), SOMAC_OK);
    ck_assert_int_eq(somac_source_coil_pair(60e-3, 90e-3, c0, d.field, &pair, NULL, 0), SOMAC_OK);
    somac *c[4] = {somac_create(&d), somac_create(&d), somac_create(&d), somac_create(&dg)};
    somac *r[4] = {somac_create(&d), somac_create(&d), somac_create(&d), somac_create(&dg)};
    for (int i = 0; i < 4; i++)
        ck_assert(c[i] && r[i]);
    somac_source *uni2 = NULL, *pair2 = NULL;
    ck_assert_int_eq(somac_source_uniform(1.1 * d.field, &uni2, NULL, 0), SOMAC_OK);
    ck_assert_int_eq(somac_source_coil_pair(60e-3, 90e-3, c0, d.field, &pair2, NULL, 0),
                     SOMAC_OK);
    somac_set_source(c[1], uni);
    somac_set_source(r[1], uni2);
    somac_set_source(c[2], pair);
    somac_set_source(r[2], pair2);
    /* the structured evaluation declines exactly the general fields */
    double kb[SOMAC_MAX_SEGMENTS];
    for (int i = 0; i < 4; i++) {
        ck_assert_int_eq(somac_kb(c[i], kb), SOMAC_OK);
        somac__problem p = {.s = c[i], .kind = SOMAC__FORWARD, .t = d.segments, .kb = kb,
                            .theta = 1.0};
        double x[SOMAC__NMAX] = {0}, F[SOMAC__NMAX];
        somac__jparts jp;
        ck_assert_int_eq(somac__residual_parts(&p, x, F, &jp), (i >= 2 ? 1 : 0));
    }
    enum { K = 24 };
    somac *ctx[K];
    double gamma[K];
    static somac_advance out[K], ref;
    for (int k = 0; k < K; k++) {
        ctx[k] = c[k % 4];
        gamma[k] = M_PI * (k / 4) / 5;
    }
    ck_assert_int_eq(somac_batch_advance_designs(K, ctx, gamma, out), SOMAC_OK);
    double worst = 0.0;
    for (int k = 0; k < K; k++) {
        int i = k % 4;
        ck_assert_int_eq(somac_advance_gamma(r[i], gamma[k], &ref), SOMAC_OK);
        ck_assert_int_eq(out[k].status, SOMAC_OK);
        for (int t = 2; t <= d.segments; t++) {
            const somac_state *x = &out[k].state[t - 2], *y = &ref.state[t - 2];
            if (i >= 2) /* the scalar path itself: identical */
                ck_assert(x->theta == y->theta);
            close_abs(x->theta, y->theta, TOL, "theta", &worst);
            for (int j = 0; j < t; j++) {
                if (i >= 2)
                    ck_assert(x->alpha[j] == y->alpha[j]);
                close_abs(x->alpha[j], y->alpha[j], TOL, "alpha", &worst);
            }
        }
    }
    for (int i = 0; i < 4; i++) {
        somac_free(c[i]);
        somac_free(r[i]);
    }
}
END_TEST

START_TEST(sweep_matches_scalar)
{
    /* somac_sweep_run() (blocks through the batch kernel) against each case
     * solved by somac_advance_gamma() in its own context: 11 fields x 19
     * gammas, 1 and 2 threads */
    somac_design d;
    somac_design_default(&d);
    somac *s = somac_create(&d);
    ck_assert_ptr_nonnull(s);
    somac_axis a, g;
    char msg[300];
    ck_assert(somac_axis_parse("field.strength=35mT:45mT:1mT", &a, msg, sizeof msg) == 0);
    ck_assert(somac_gamma_axis_parse("0:180deg:10deg", &g, msg, sizeof msg) == 0);
    double kb[SOMAC_MAX_SEGMENTS];
    ck_assert_int_eq(somac_kb(s, kb), SOMAC_OK);
    static somac_advance ref[19], adv;
    for (int j = 0; j < g.n; j++)
        ck_assert_int_eq(somac_advance_gamma(s, somac_axis_value(&g, j), &ref[j]), SOMAC_OK);
    double L = somac_design_spring_length(&d) + d.magnet_length, worst = 0.0;
    for (int threads = 1; threads <= 2; threads++) {
        somac_sweep *sw;
        ck_assert_int_eq(somac_sweep_run(s, &a, 1, &g, threads, NULL, NULL, &sw), SOMAC_OK);
        ck_assert_int_eq(sw->ncases, 11 * 19);
        for (int c = 0; c < sw->ncases; c++) {
            const somac_sweep_case *k = &sw->cases[c];
            somac_design dc = d;
            dc.n_stiffness = dc.segments;
            memcpy(dc.stiffness, kb, sizeof(double) * (size_t)dc.segments);
            dc.field = somac_axis_value(&a, c / g.n);
            somac *sc = somac_create(&dc);
            ck_assert_ptr_nonnull(sc);
            ck_assert_int_eq(k->status, somac_advance_gamma(sc, k->gamma, &adv));
            ck_assert_int_eq(k->status, SOMAC_OK);
            /* the sweep stores solver noise, below its length resolution
             * ftol x total length (issue 12), as 0 */
            double z = sw->zero_length, se = somac_shape_error(&adv, &ref[c % g.n]);
            ck_assert(z <= 1e-12 * somac_design_total_length(&d));
            close_abs(k->sigma, fabs(adv.sigma) < z ? 0.0 : adv.sigma, TOL * L, "sigma", &worst);
            close_abs(k->dmax, fabs(adv.dmax) < z ? 0.0 : adv.dmax, TOL * L, "dmax", &worst);
            close_abs(k->shape_error, fabs(se) < z ? 0.0 : se, TOL * L, "shape error", &worst);
            somac_free(sc);
        }
        somac_sweep_free(sw);
    }
    somac_free(s);
}
END_TEST

/* the states somac__batch_advance() hands to its callback, copied out */
typedef struct seen_states {
    somac_state st[40][SOMAC_MAX_SEGMENTS];
    int next[40]; /* the next t expected, minus 2 */
} seen_states;

static void seen_state(void *user, int k, int t, const somac_state *st)
{
    seen_states *sn = user;
    ck_assert_int_eq(t - 2, sn->next[k]); /* t = 2, 3, .. in order */
    sn->st[k][sn->next[k]++] = *st;
}

/* x and y the same bits, field by field (not their padding) */
static int same_state(const somac_state *x, const somac_state *y)
{
    const somac_stats *a = &x->stats, *b = &y->stats;
#define SAME(f) (!memcmp(&x->f, &y->f, sizeof x->f))
    return x->t == y->t && SAME(theta) && SAME(alpha) && SAME(phi) && SAME(pos) && SAME(torque)
           && x->snaps == y->snaps && SAME(contact) && a->status == b->status
           && a->method == b->method && a->iterations == b->iterations
           && a->evaluations == b->evaluations && !memcmp(&a->residual, &b->residual, sizeof(double))
           && a->bound == b->bound && !memcmp(&a->bound_value, &b->bound_value, sizeof(double));
#undef SAME
}

START_TEST(compact_matches_full)
{
    /* somac__batch_advance() with one state per direction (stride 0, each
     * stage overwriting the last; the sweep's layout), pivots packed, one
     * scratch advancement for the general source and its scratch kept from
     * one call to the next, against somac_batch_advance_designs() (every
     * state in place) on the same designs: the same bits in every header
     * field, pivot and state; the general source's lanes the scalar path's */
    somac_design d[4];
    for (int i = 0; i < 4; i++)
        somac_design_default(&d[i]);
    d[1].segments = 16; /* its tip angles fall below delta: the start from a1^2 / a0 */
    d[1].lumen_distance = 14 * (somac_design_spring_length(&d[1]) + d[1].magnet_length) + 0.03;
    d[2].lumen_distance = 0.01; /* within reach: fails alone */
    double c0[3] = {0, 0, 0};
    enum { K = 40 };
    somac *c[2][4];
    for (int r = 0; r < 2; r++) {
        for (int i = 0; i < 4; i++)
            ck_assert_ptr_nonnull(c[r][i] = somac_create(&d[i]));
        somac_source *pair = NULL;
        ck_assert_int_eq(somac_source_coil_pair(60e-3, 90e-3, c0, d[3].field, &pair, NULL, 0),
                         SOMAC_OK);
        somac_set_source(c[r][3], pair);
    }
    somac *ctx[2][K];
    double gamma[K];
    for (int k = 0; k < K; k++) {
        ctx[0][k] = c[0][(k * 3) % 4];
        ctx[1][k] = c[1][(k * 3) % 4];
        gamma[k] = M_PI * (k % 10) / 9;
    }
    static somac_advance full[K], gen, ref;
    static seen_states sn;
    static double pivot[K * SOMAC_MAX_SEGMENTS][2];
    somac__adv_head head[K];
    somac_state last[K], *lastp[K];
    int want = somac_batch_advance_designs(K, ctx[0], gamma, full);
    ck_assert_int_eq(want, SOMAC_EDESIGN);
    somac__adv_work work = {0};
    for (int call = 0; call < 2; call++) {
        memset(&sn, 0, sizeof sn);
        for (int k = 0, np = 0; k < K; k++) {
            lastp[k] = &last[k];
            head[k].pivot = &pivot[np];
            np += ctx[1][k]->d.segments - 1;
        }
        ck_assert_int_eq(somac__batch_advance(K, ctx[1], gamma, head, lastp, 0, &gen, 0,
                                              seen_state, &sn, &work),
                         want);
        for (int k = 0; k < K; k++) {
            const somac_advance *a = &full[k];
            const somac__adv_head *h = &head[k];
            ck_assert_int_eq(h->status, a->status);
            ck_assert_int_eq(h->status, (k * 3) % 4 == 2 ? SOMAC_EDESIGN : SOMAC_OK);
            if (h->status != SOMAC_OK) {
                ck_assert_int_eq(sn.next[k], 0);
                continue;
            }
            ck_assert(h->gamma == a->gamma && h->segments == a->segments);
            ck_assert(h->target[0] == a->target[0] && h->target[1] == a->target[1]);
            ck_assert(h->sigma == a->sigma && h->dmax == a->dmax);
            ck_assert_int_eq(sn.next[k], a->segments - 1);
            for (int t = 2; t <= a->segments; t++) {
                ck_assert(h->pivot[t - 2][0] == a->pivot[t - 2][0]);
                ck_assert(h->pivot[t - 2][1] == a->pivot[t - 2][1]);
                ck_assert(same_state(&sn.st[k][t - 2], &a->state[t - 2]));
            }
            if ((k * 3) % 4 == 3) { /* the coil pair: the scalar path's bits */
                ck_assert_int_eq(somac_advance_gamma(c[1][3], gamma[k], &ref), SOMAC_OK);
                ck_assert(ref.sigma == h->sigma && ref.dmax == h->dmax);
            }
        }
    }
    free(work.p);
    for (int r = 0; r < 2; r++)
        for (int i = 0; i < 4; i++)
            somac_free(c[r][i]);
}
END_TEST

static somac_tol_study *tol_run(somac *s, const somac_tol_spec *sp)
{
    somac_tol_opts o;
    memset(&o, 0, sizeof o);
    o.samples = 300;
    o.sobol = 20;
    o.seed = 2024;
    o.threads = 1;
    o.ngamma = 19;
    for (int g = 0; g < o.ngamma; g++)
        o.gamma[g] = g * 10.0 * M_PI / 180.0;
    somac_tol_study *st = somac_tol_create(s, sp, &o);
    ck_assert_ptr_nonnull(st);
    ck_assert_msg(somac_tol_status(st) == SOMAC_OK, "%s", somac_tol_errmsg(st));
    ck_assert_int_eq(somac_tol_run(st, 0, somac_tol_items(st)), SOMAC_OK);
    return st;
}

START_TEST(tolerance_matches_scalar)
{
    /* the tolerance study with the batch kernel against each direction solved
     * alone (somac__tol_scalar), the default tolerances (5x wider, so that
     * some prototypes need the continuation fallback or fail): counts
     * exactly, statistics to 1e-13 L */
    somac_design d;
    somac_design_default(&d);
    somac *s = somac_create(&d);
    ck_assert_ptr_nonnull(s);
    somac_tol_spec sp;
    somac_tol_default(&sp, d.segments);
    for (int n = 0; n < d.segments; n++)
        sp.kb[n].value *= 5.0;
    for (int k = 0; k < SOMAC_TOL_NPARAMS; k++)
        sp.param[k].value *= 5.0;
    somac__tol_scalar = 1;
    somac_tol_study *a = tol_run(s, &sp);
    somac__tol_scalar = 0;
    somac_tol_study *b = tol_run(s, &sp);
    ck_assert_int_eq(somac_tol_done(a), somac_tol_done(b));
    ck_assert_int_eq(somac_tol_failed(a), somac_tol_failed(b));
    ck_assert_int_eq(somac_tol_fallbacks(a), somac_tol_fallbacks(b));
    ck_assert(somac_tol_solves(a) == somac_tol_solves(b));
    double L = somac_design_spring_length(&d) + d.magnet_length, worst = 0.0;
    for (int q = 0; q < SOMAC_TOLQ_N; q++)
        for (int g = 0; g < 19; g++) {
            somac_tol_stat x, y;
            ck_assert_int_eq(somac_tol_stat_of(a, q, g, 0, &x), SOMAC_OK);
            ck_assert_int_eq(somac_tol_stat_of(b, q, g, 0, &y), SOMAC_OK);
            ck_assert_int_eq(x.n, y.n);
            close_abs(y.mean, x.mean, TOL * L, "mean", &worst);
            close_abs(y.sd, x.sd, TOL * L, "sd", &worst);
            close_abs(y.min, x.min, TOL * L, "min", &worst);
            close_abs(y.max, x.max, TOL * L, "max", &worst);
        }
    printf("tolerance study batch vs scalar: %ld of %ld failed, %ld fallbacks; largest "
           "difference %.3g m\n", somac_tol_failed(b), somac_tol_done(b), somac_tol_fallbacks(b),
           worst);
    somac_tol_free(a);
    somac_tol_free(b);
    somac_free(s);
}
END_TEST

/* The kernel's sin and cos (one reduction by pi/2, fdlibm's polynomials)
 * against libm's: within 2 ulp of 1 everywhere, and within 2 ulp of the
 * value itself below pi/4 (no reduction there), on 2 x 10^5 angles up to
 * 1e5 rad (the rows the polynomials take, with and without the reduction),
 * the multiples of pi/2 and their
 * neighbours, and rows past 1e5 (libmvec's); NaN and +-inf give NaN. */
START_TEST(sincos_matches_libm)
{
    enum { N = 200000 + 4 * 2001 + 16 };
    static double a[N], sn[N], cs[N];
    int n = 0;
    unsigned long long u = 88172645463325252ULL; /* xorshift64 */
    for (int i = 0; i < 200000; i++) {
        u ^= u << 13;
        u ^= u >> 7;
        u ^= u << 17;
        double r = (double)(u >> 11) * 0x1p-53; /* [0, 1) */
        /* in blocks (whole rows of 8 alike): |a| <= 1e5, |a| <= 4 and |a| <=
         * pi/4 (the rows without a reduction), the last two log-spread too */
        double scale = pow(10.0, -(double)(i % 7));
        a[n++] = i < 66664     ? (2.0 * r - 1.0) * 1e5
                 : i < 133328 ? (r - 0.5) * 8.0 * scale
                              : (2.0 * r - 1.0) * M_PI_4 * scale;
    }
    for (int k = -1000; k <= 1000; k++) { /* multiples of pi/2 and neighbours */
        double m = k * M_PI_2;
        a[n++] = m;
        a[n++] = nextafter(m, HUGE_VAL);
        a[n++] = nextafter(m, -HUGE_VAL);
        a[n++] = m + 0.5 * M_PI_4;
    }
    /* a row of 8 with one angle past 1e5 (libmvec's row), specials */
    const double special[16] = {1.0, 2e5, -3.0, 0.5, 1e-300, -0.0, 0.0, 7.0,
                                1e5, -1e5, 0.785398163397448, -0.785398163397448,
                                NAN, HUGE_VAL, -HUGE_VAL, 4.0};
    for (int i = 0; i < 16; i++)
        a[n++] = special[i];
    ck_assert_int_eq(n, N);
    somac__batch_sincos(n, a, sn, cs);
    double worst = 0.0;
    for (int i = 0; i < n; i++) {
        if (!isfinite(a[i])) {
            ck_assert_msg(isnan(sn[i]) && isnan(cs[i]), "sincos(%g) = %g, %g", a[i], sn[i],
                          cs[i]);
            continue;
        }
        double es = fabs(sn[i] - sin(a[i])), ec = fabs(cs[i] - cos(a[i]));
        double lim = 2.0 * DBL_EPSILON;
        ck_assert_msg(es <= lim && ec <= lim, "sincos(%.17g): %.17g %.17g, libm %.17g %.17g",
                      a[i], sn[i], cs[i], sin(a[i]), cos(a[i]));
        if (fabs(a[i]) < M_PI_4)
            ck_assert_msg(es <= 2.0 * DBL_EPSILON * fabs(sin(a[i])), "sin(%.17g): %.17g, libm %.17g",
                          a[i], sn[i], sin(a[i]));
        worst = fmax(worst, fmax(es, ec));
    }
    fprintf(stderr, "batch sincos vs libm: largest difference %.3g\n", worst);
}
END_TEST

/* Forward lanes at field directions past 1e5 rad (their theta rows take
 * libmvec's sin and cos) mixed with ordinary ones: each lane as the scalar
 * solve, its counts too. */
START_TEST(far_field_angles_match_scalar)
{
    somac_design d;
    somac_design_default(&d);
    somac *s = somac_create(&d);
    double kb[SOMAC_MAX_SEGMENTS];
    ck_assert_int_eq(somac_kb(s, kb), SOMAC_OK);
    double worst = forward_vs_scalar(s, kb, d.segments, 24, 12, 7.0, 1, 1, "far theta alpha");
    fprintf(stderr, "far field angles vs scalar: largest difference %.3g rad\n", worst);
    somac_free(s);
}
END_TEST

static Suite *suite(void)
{
    Suite *s = suite_create("batch");
    TCase *tc = tcase_create("against_scalar");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, advance_matches_scalar);
    tcase_add_test(tc, forward_lanes_match_scalar);
    tcase_add_test(tc, streamed_lanes_match_scalar);
    tcase_add_test(tc, lanes_have_their_own_status);
    tcase_add_test(tc, designs_mixed_in_one_batch);
    tcase_add_test(tc, only_uniform_lanes_batched);
    tcase_add_test(tc, sweep_matches_scalar);
    tcase_add_test(tc, compact_matches_full);
    tcase_add_test(tc, tolerance_matches_scalar);
    tcase_add_test(tc, wide_streams_match_scalar);
    tcase_add_test(tc, sincos_matches_libm);
    tcase_add_test(tc, far_field_angles_match_scalar);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    return test_run(suite());
}
