/* test_reproduce_threads.c -- somac_reproduce() runs its parts on threads
 * (issue 15): the reproduction must be the same bits on any thread count,
 * and the same bits as its parts computed one by one through the public
 * serial calls (the advancements, the sweeps, the shapes, the gradient study
 * with its own uniform model), also where the gradient study cannot reuse
 * the design's advancements (other solver options, gravity).  Doubles are
 * compared with memcmp: -0 and 0, or two NaNs, that differ fail. */
#define _GNU_SOURCE /* sched_getaffinity(), CPU_SET() */
#include <sched.h>
#include <stdatomic.h>
#include <string.h>

#include "testutil.h"
#include "test_progress.h"
#include "somac.h"

#define SAME(a, b) (memcmp(&(a), &(b), sizeof(a)) == 0)
#define SAME_N(a, b, n) (memcmp((a), (b), sizeof(*(a)) * (size_t)(n)) == 0)

static int same_stats(const somac_stats *a, const somac_stats *b)
{
    return a->status == b->status && a->method == b->method && a->iterations == b->iterations
           && a->evaluations == b->evaluations && SAME(a->residual, b->residual)
           && a->bound == b->bound && SAME(a->bound_value, b->bound_value);
}

static int same_state(const somac_state *a, const somac_state *b)
{
    int t = a->t;
    return a->t == b->t && t >= 0 && t <= SOMAC_MAX_SEGMENTS && SAME(a->theta, b->theta)
           && SAME_N(a->alpha, b->alpha, t) && SAME_N(a->phi, b->phi, t + 1)
           && SAME_N(a->pos, b->pos, t + 1) && SAME_N(a->torque, b->torque, t)
           && a->snaps == b->snaps && SAME(a->contact, b->contact)
           && same_stats(&a->stats, &b->stats);
}

static int same_advance(const somac_advance *a, const somac_advance *b)
{
    if (!(SAME(a->gamma, b->gamma) && a->segments == b->segments && a->status == b->status
          && SAME(a->target, b->target) && SAME(a->sigma, b->sigma) && SAME(a->dmax, b->dmax)))
        return 0;
    for (int t = 2; t <= a->segments; t++)
        if (!same_state(&a->state[t - 2], &b->state[t - 2])
            || !SAME(a->pivot[t - 2], b->pivot[t - 2]))
            return 0;
    return 1;
}

static int same_eff(const somac_efficiency *a, const somac_efficiency *b)
{
    return SAME(a->gamma, b->gamma) && a->lengths == b->lengths && SAME(a->bending, b->bending)
           && SAME(a->propulsion, b->propulsion) && SAME(a->bending_mean, b->bending_mean)
           && SAME(a->bending_sd, b->bending_sd) && SAME(a->propulsion_mean, b->propulsion_mean)
           && SAME(a->propulsion_sd, b->propulsion_sd) && a->bending_defined == b->bending_defined;
}

static int same_row(const somac_gradient_row *a, const somac_gradient_row *b)
{
    return SAME(a->gamma, b->gamma) && a->status == b->status && SAME(a->ratio, b->ratio)
           && SAME(a->sigma, b->sigma) && SAME(a->dmax, b->dmax)
           && SAME(a->sigma_open, b->sigma_open) && SAME(a->dmax_open, b->dmax_open)
           && SAME(a->sigma_uniform, b->sigma_uniform) && SAME(a->shape_comp, b->shape_comp)
           && SAME(a->shape_open, b->shape_open) && SAME(a->tip_comp, b->tip_comp)
           && SAME(a->tip_open, b->tip_open) && SAME(a->out_of_plane, b->out_of_plane)
           && SAME(a->dipole_diff, b->dipole_diff) && !strcmp(a->reason, b->reason);
}

static int same_sweep(const somac_sweep *a, const somac_sweep *b)
{
    if (a->ncases != b->ncases || a->nreasons != b->nreasons || a->gamma.n != b->gamma.n
        || !SAME(a->kb, b->kb))
        return 0;
    for (int i = 0; i < a->nreasons; i++)
        if (strcmp(a->reasons[i], b->reasons[i]))
            return 0;
    for (int g = 0; g < a->gamma.n; g++)
        if (a->ref_status[g] != b->ref_status[g])
            return 0;
    for (int c = 0; c < a->ncases; c++) {
        const somac_sweep_case *x = &a->cases[c], *y = &b->cases[c];
        if (!(SAME(x->value, y->value) && SAME(x->gamma, y->gamma) && SAME(x->sigma, y->sigma)
              && SAME(x->dmax, y->dmax) && SAME(x->shape_error, y->shape_error)
              && x->status == y->status && x->reason == y->reason
              && x->segments == y->segments))
            return 0;
    }
    return 1;
}

/* Everything in two reproductions of the same design. */
static void assert_same(const somac_reproduction *a, const somac_reproduction *b)
{
    int N = a->design.segments;
    ck_assert_int_eq(a->design.segments, b->design.segments);
    ck_assert(SAME_N(a->design.kb, b->design.kb, N));
    ck_assert(SAME(a->design.target, b->design.target));
    for (int n = 2; n <= N; n++)
        ck_assert(same_state(&a->design.step[n - 2], &b->design.step[n - 2]));
    ck_assert(SAME_N(a->kb_nonopt, b->kb_nonopt, N));
    ck_assert_int_eq(a->ngamma, b->ngamma);
    for (int g = 0; g < a->ngamma; g++) {
        ck_assert_msg(same_advance(&a->advance[g], &b->advance[g]), "advance %d", g);
        ck_assert_msg(same_eff(&a->eff[g], &b->eff[g]), "efficiency %d", g);
        ck_assert_int_eq(a->nonopt_status[g], b->nonopt_status[g]);
        if (a->nonopt_status[g] == SOMAC_OK) {
            ck_assert_msg(same_advance(&a->advance_nonopt[g], &b->advance_nonopt[g]),
                          "non-optimised advance %d", g);
            ck_assert(same_eff(&a->eff_nonopt[g], &b->eff_nonopt[g]));
        }
    }
    ck_assert(same_sweep(a->field_sweep, b->field_sweep));
    ck_assert(same_sweep(a->distance_sweep, b->distance_sweep));
    ck_assert_int_eq(a->nshape_t, b->nshape_t);
    ck_assert_int_eq(a->nshape_theta, b->nshape_theta);
    ck_assert(SAME(a->shape_theta, b->shape_theta));
    for (int i = 0; i < a->nshape_t * a->nshape_theta; i++) {
        ck_assert_int_eq(a->shape_status[i], b->shape_status[i]);
        ck_assert_msg(same_state(&a->shapes[i], &b->shapes[i]), "shape %d", i);
    }
    ck_assert(SAME(a->sigma_max, b->sigma_max) && SAME(a->dmax_max, b->dmax_max));
    ck_assert(SAME(a->gamma_sigma_max, b->gamma_sigma_max));
    ck_assert(SAME(a->gamma_dmax_max, b->gamma_dmax_max));
    ck_assert_int_eq(a->ngrad, b->ngrad);
    for (int k = 0; k < 2; k++)
        for (int g = 0; g < a->ngrad; g++)
            ck_assert_msg(same_row(&a->grad[k][g], &b->grad[k][g]), "gradient %d row %d", k, g);
}

static somac_reproduction *reproduce(const somac_design *d, const somac_solver_opts *o,
                                     int nthreads)
{
    somac *s = somac_create(d);
    ck_assert_ptr_nonnull(s);
    if (o)
        somac_set_solver(s, o);
    somac_reproduction *r = NULL;
    ck_assert_int_eq(somac_reproduce(s, nthreads, NULL, NULL, &r), SOMAC_OK);
    somac_free(s);
    return r;
}

/* The gradient study in r (both setups) is somac_gradient_study() of d. */
static void assert_study(const somac_design *d, const somac_reproduction *r)
{
    ck_assert_int_gt(r->ngrad, 0);
    double gg[64];
    for (int g = 0; g < r->ngrad; g++)
        gg[g] = r->grad[0][g].gamma;
    somac_gradient_row *rows = calloc((size_t)r->ngrad, sizeof *rows);
    ck_assert_ptr_nonnull(rows);
    for (int k = 0; k < 2; k++) {
        somac_design dg = *d;
        if (k == 0)
            somac_setup_coils_paper(&dg.source);
        else
            somac_setup_epm_ur5e(&dg.source);
        char why[256];
        ck_assert_int_eq(somac_gradient_study(&dg, r->ngrad, gg, rows, why, sizeof why),
                         SOMAC_OK);
        for (int g = 0; g < r->ngrad; g++)
            ck_assert_msg(same_row(&rows[g], &r->grad[k][g]), "setup %d row %d", k, g);
    }
    free(rows);
}

START_TEST(test_threads_same_bits)
{
    somac_design d;
    somac_design_default(&d);
    somac_reproduction *r1 = reproduce(&d, NULL, 1);
    for (int nt = 2; nt <= 3; nt++) { /* 3: more threads than this machine's cores */
        somac_reproduction *r2 = reproduce(&d, NULL, nt);
        assert_same(r1, r2);
        somac_reproduction_free(r2);
    }
    somac_reproduction_free(r1);
}
END_TEST

/* somac_reproduce() with the caller held to one CPU (no other CPU to start
 * a thread on) and to two, on 2 and 3 threads: the same bits, and the
 * caller's CPUs are as they were (where each thread starts, util/team.c, is
 * not observable here; test_team checks the threads' masks). */
START_TEST(test_threads_caller_cpus)
{
    somac_design d;
    somac_design_default(&d);
    somac_reproduction *r1 = reproduce(&d, NULL, 1);
    cpu_set_t all, one, now;
    ck_assert_int_eq(sched_getaffinity(0, sizeof all, &all), 0);
    int here = sched_getcpu();
    ck_assert_int_ge(here, 0);
    CPU_ZERO(&one);
    CPU_SET(here, &one);
    ck_assert_int_eq(sched_setaffinity(0, sizeof one, &one), 0);
    somac_reproduction *r2 = reproduce(&d, NULL, 2);
    assert_same(r1, r2);
    somac_reproduction_free(r2);
    ck_assert_int_eq(sched_getaffinity(0, sizeof now, &now), 0);
    ck_assert(CPU_EQUAL(&now, &one));
    int other = -1; /* a second CPU of the caller's, if it has one */
    for (int c = 0; c < CPU_SETSIZE && other < 0; c++)
        if (c != here && CPU_ISSET(c, &all))
            other = c;
    if (other >= 0) {
        CPU_SET(other, &one);
        ck_assert_int_eq(sched_setaffinity(0, sizeof one, &one), 0);
        r2 = reproduce(&d, NULL, 3); /* two new threads, both started on the other */
        assert_same(r1, r2);
        somac_reproduction_free(r2);
        ck_assert_int_eq(sched_getaffinity(0, sizeof now, &now), 0);
        ck_assert(CPU_EQUAL(&now, &one));
    }
    ck_assert_int_eq(sched_setaffinity(0, sizeof all, &all), 0);
    somac_reproduction_free(r1);
}
END_TEST

/* The reproduction is its parts, each computed alone by the public serial
 * calls on a fresh context. */
START_TEST(test_parts_same_bits)
{
    somac_design d;
    somac_design_default(&d);
    somac_reproduction *r = reproduce(&d, NULL, 2);
    somac *s = somac_create(&d);
    ck_assert_ptr_nonnull(s);
    somac_advance *a = malloc(sizeof *a);
    ck_assert_ptr_nonnull(a);
    for (int g = 0; g < r->ngamma; g++) {
        ck_assert_int_eq(somac_advance_gamma(s, r->advance[g].gamma, a), SOMAC_OK);
        somac_advance_denoise(&d, a);
        ck_assert_msg(same_advance(a, &r->advance[g]), "advance %d", g);
    }
    for (int k = 0; k < 2; k++) {
        const somac_sweep *sw = k ? r->distance_sweep : r->field_sweep;
        somac_sweep *alone;
        ck_assert_int_eq(somac_sweep_run(s, &sw->axis[0], 1, &sw->gamma, 1, NULL, NULL, &alone),
                         SOMAC_OK);
        ck_assert(same_sweep(alone, sw));
        somac_sweep_free(alone);
    }
    for (int t = 2; t <= d.segments; t++)
        for (int i = 0; i < r->nshape_theta; i++) {
            somac_state st;
            int k = (t - 2) * r->nshape_theta + i;
            ck_assert_int_eq(somac_shape_state(s, r->shape_theta[i], t, &st), r->shape_status[k]);
            somac_state_denoise(&d, &st);
            ck_assert_msg(same_state(&st, &r->shapes[k]), "shape t = %d, %d", t, i);
        }
    assert_study(&d, r);
    free(a);
    somac_free(s);
    somac_reproduction_free(r);
}
END_TEST

/* Where the design's advancement is not the study's uniform model (another
 * ftol; gravity, which the uniform model leaves out), the study solves its
 * own: still somac_gradient_study()'s rows, on any thread count. */
START_TEST(test_no_reuse_same_bits)
{
    somac_design d;
    somac_design_default(&d);
    somac_solver_opts o;
    somac_solver_default(&o);
    o.ftol = 1e-9;
    for (int c = 0; c < 2; c++) {
        somac_design dc = d;
        if (c == 1) {
            dc.gravity = 9.81; /* NdFeB */
            dc.magnet_density = 7500.0;
        }
        const somac_solver_opts *oc = c == 0 ? &o : NULL;
        somac_reproduction *r1 = reproduce(&dc, oc, 1), *r2 = reproduce(&dc, oc, 2);
        /* the premise: the design's own advancement differs from the study's
         * uniform model (default options, no gravity) */
        somac *u = somac_create(&d);
        somac_advance *a = malloc(sizeof *a);
        ck_assert_ptr_nonnull(u);
        ck_assert_ptr_nonnull(a);
        int differs = 0;
        for (int g = 1; g < r1->ngamma; g++) {
            ck_assert_int_eq(somac_advance_gamma(u, r1->advance[g].gamma, a), SOMAC_OK);
            somac_advance_denoise(&d, a);
            differs |= !same_advance(a, &r1->advance[g]);
        }
        ck_assert_msg(differs, "case %d: the test needs a design whose advancement differs", c);
        assert_same(r1, r2);
        assert_study(&dc, r1);
        free(a);
        somac_free(u);
        somac_reproduction_free(r1);
        somac_reproduction_free(r2);
    }
}
END_TEST

/* progress: done = 1, 2, .. of the cases of both sweeps, one call at a time */
START_TEST(test_progress)
{
    somac_design d;
    somac_design_default(&d);
    somac *s = somac_create(&d);
    ck_assert_ptr_nonnull(s);
    prog p;
    memset(&p, 0, sizeof p);
    atomic_init(&p.inside, 0);
    atomic_init(&p.bad, 0);
    somac_reproduction *r;
    ck_assert_int_eq(somac_reproduce(s, 2, on_progress, &p, &r), SOMAC_OK);
    ck_assert_int_eq(atomic_load(&p.bad), 0);
    ck_assert_int_eq(p.total, r->field_sweep->ncases + r->distance_sweep->ncases);
    ck_assert_int_eq(p.calls, p.total);
    ck_assert_int_eq(p.last, p.total);
    somac_reproduction_free(r);
    somac_free(s);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("reproduce_threads");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 300);
    tcase_add_test(tc, test_threads_same_bits);
    tcase_add_test(tc, test_threads_caller_cpus);
    tcase_add_test(tc, test_parts_same_bits);
    tcase_add_test(tc, test_no_reuse_same_bits);
    tcase_add_test(tc, test_progress);
    suite_add_tcase(s, tc);
    return test_run(s);
}
