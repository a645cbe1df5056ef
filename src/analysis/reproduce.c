/* reproduce.c -- the paper's simulation section for one design: Table I,
 * Fig. 5 (pivot errors over gamma), Fig. 6 (|B| and d_p sweeps, efficiency
 * against the non-optimised stiffness), Fig. 7 (forward shapes), Fig. 9 (the
 * advancement toward gamma_max).  The sweep ranges are the paper's, scaled
 * to the design: |B| 35..45 mT around 40 mT, d_p 4..14 cm around 8 cm.
 *
 * Threads: the parts are work items taken in order by nthreads threads (the
 * caller's and nthreads - 1 POSIX threads, in builds with OpenMP; see
 * run_items()): the design's advancements per gamma,
 * the two sweeps (one item: the second reuses the first's buffers), the
 * non-optimised comparison, the
 * gradient study row by row and the forward shapes.  Every item writes only
 * its own slots of the result, from its own contexts (per thread a shallow
 * copy of s that reads s's source, which nothing writes, and the gradient
 * study's contexts, all made before the threads start), and computes what
 * the serial order computes, so the
 * results are the same bits on any thread count.  A gradient row reuses the
 * design's advancement toward its gamma when that is done (a flag), and
 * else solves the same advancement itself: no item waits for another.  A
 * failure is the one the serial order meets first.  progress gets done of
 * total sweep cases of both sweeps, from one thread at a time. */
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#include <pthread.h>
#endif

#include "util/team.h"
#include "io/io_impl.h"
#include "analysis_impl.h"
#include "sweep_impl.h"

void somac_reproduction_free(somac_reproduction *r)
{
    if (!r)
        return;
    free(r->advance);
    free(r->advance_nonopt);
    free(r->nonopt_status);
    free(r->eff);
    free(r->eff_nonopt);
    somac_sweep_free(r->field_sweep);
    somac_sweep_free(r->distance_sweep);
    free(r->shapes);
    free(r->shape_status);
    free(r->grad[0]);
    free(r->grad[1]);
    free(r);
}

static somac_axis axis_of(const char *name, double from, double to, int n)
{
    somac_axis a;
    memset(&a, 0, sizeof a);
    a.key = -1;
    if (strcmp(name, "gamma"))
        a.key = somac__key_lookup(name, strlen(name));
    snprintf(a.name, sizeof a.name, "%s", name);
    a.from = from;
    a.to = to;
    a.n = n;
    a.step = n > 1 ? (to - from) / (n - 1) : 1.0;
    return a;
}

/* The parts of the serial order, in it (a failure reports the first). */
enum { PART_ADVANCE, PART_NONOPT, PART_FIELD, PART_DISTANCE, PART_COILS, PART_EPM, PART_NONE };
#define RANK(part, i) ((part) * 64 + (i)) /* i: the gamma index within the part */

typedef struct job {
    somac *s; /* the caller's: read only while the items run */
    somac_reproduction *r;
    somac_axis gam, sweep_axis[2];
    somac_design grad_design[2];     /* the design in the coil pair, in the EPM */
    double grad_gamma[64];           /* [rad] */
    int grad_open[2];                /* the workers' study contexts are made */
    atomic_int *adv_ready;           /* [ngamma] r->advance[g] is done */
    int reuse;                       /* r->advance[g] and s's k_b are the study's */
    somac_progress_fn progress;
    void *user;
    int done, total;                 /* progress over both sweeps */
    int fail_rank, fail_rc;          /* the first failure in the serial order */
#ifdef _OPENMP
    pthread_mutex_t lock;            /* fail_*, done and the progress calls */
#endif
    char fail_msg[320];              /* (s->err keeps its first 255 bytes) */
} job;

typedef struct worker {
    somac ctx;                 /* a shallow copy of job->s (its source shared) */
    somac__study study[2];     /* the gradient study's contexts per setup */
    somac_source_advance *buf; /* 3, for the gradient rows (on first use) */
    somac__sweep_ws sweep;     /* the sweeps' block buffers, from one to the next */
} worker;

typedef struct item {
    int kind; /* ITEM_* */
    int a, b;
} item;
enum { ITEM_ADVANCE, ITEM_NONOPT, ITEM_SWEEP, ITEM_GRAD, ITEM_SHAPE };

static void job_lock(job *j)
{
#ifdef _OPENMP
    pthread_mutex_lock(&j->lock);
#else
    (void)j;
#endif
}

static void job_unlock(job *j)
{
#ifdef _OPENMP
    pthread_mutex_unlock(&j->lock);
#else
    (void)j;
#endif
}

static void fail_at(job *j, int rank, int rc, const char *msg)
{
    job_lock(j);
    if (rank < j->fail_rank) {
        j->fail_rank = rank;
        j->fail_rc = rc;
        snprintf(j->fail_msg, sizeof j->fail_msg, "%s", msg);
    }
    job_unlock(j);
}

static void sweep_progress(int done, int total, void *user)
{
    (void)done;
    (void)total;
    job *j = user;
    job_lock(j);
    j->progress(++j->done, j->total, j->user);
    job_unlock(j);
}

/* Fig. 5 and the design's efficiency toward gamma index g */
static void run_advance(job *j, somac *x, int g)
{
    somac_reproduction *r = j->r;
    int rc = somac_advance_gamma(x, somac_axis_value(&j->gam, g), &r->advance[g]);
    if (rc != SOMAC_OK) {
        fail_at(j, RANK(PART_ADVANCE, g), rc, somac_errmsg(x));
        return;
    }
    somac_efficiency_of(x, &r->advance[g], &r->eff[g]);
    atomic_store_explicit(&j->adv_ready[g], 1, memory_order_release);
}

/* the non-optimised comparison: its advancements may fail, which is data */
static void run_nonopt(job *j)
{
    somac_reproduction *r = j->r;
    somac *cmp = somac__create_with_kb(&j->s->d, r->kb_nonopt, &j->s->opts);
    if (!cmp) {
        fail_at(j, RANK(PART_NONOPT, 0), SOMAC_ENOMEM, "out of memory");
        return;
    }
    for (int g = 0; g < r->ngamma; g++) {
        r->nonopt_status[g] = somac_advance_gamma(cmp, somac_axis_value(&j->gam, g),
                                                  &r->advance_nonopt[g]);
        if (r->nonopt_status[g] == SOMAC_OK)
            somac_efficiency_of(cmp, &r->advance_nonopt[g], &r->eff_nonopt[g]);
    }
    somac_free(cmp);
}

static void run_item(job *j, worker *w, const item *it)
{
    somac_reproduction *r = j->r;
    switch (it->kind) {
    case ITEM_ADVANCE:
        run_advance(j, &w->ctx, it->a);
        break;
    case ITEM_NONOPT:
        run_nonopt(j);
        break;
    case ITEM_SWEEP: { /* Fig. 6 a-f: both sweeps, one after the other in the
                        * same buffers (page faults of the second's blocks
                        * saved); their standard shapes are the design's
                        * advancements, those done taken from r->advance */
        int ready[64];
        for (int g = 0; g < r->ngamma; g++)
            ready[g] = atomic_load_explicit(&j->adv_ready[g], memory_order_acquire);
        w->sweep.given = r->advance;
        w->sweep.given_ok = ready;
        for (int k = 0; k < 2; k++) {
            somac_sweep **out = k ? &r->distance_sweep : &r->field_sweep;
            int rc = somac__sweep_run_ws(&w->ctx, &j->sweep_axis[k], 1, &j->gam, 1,
                                         j->progress ? sweep_progress : NULL, j, &w->sweep, out);
            if (rc)
                fail_at(j, RANK(PART_FIELD + k, 0), rc, somac_errmsg(&w->ctx));
        }
        w->sweep.given = NULL;
        w->sweep.given_ok = NULL;
        somac__sweep_ws_free(&w->sweep); /* its pages for the items after */
        break;
    }
    case ITEM_GRAD: { /* the gradient study's row b in setup a; the design's
                       * advancement as its uniform model if done, else the
                       * row solves that itself (the same bits) */
        int k = it->a, g = it->b;
        if (!j->grad_open[k])
            break;
        /* on first use: made before the sweeps' blocks, the 760 kB moved
         * the heap's top so that they faulted their pages in on every call */
        if (!w->buf && !(w->buf = malloc(3 * sizeof *w->buf))) {
            fail_at(j, RANK(PART_COILS + k, g), SOMAC_ENOMEM, "out of memory");
            break;
        }
        const somac_advance *uni =
            j->reuse && atomic_load_explicit(&j->adv_ready[g + 1], memory_order_acquire)
                ? &r->advance[g + 1]
                : NULL;
        somac__study_row(&w->study[k], j->grad_gamma[g], uni, w->buf, &r->grad[k][g]);
        break;
    }
    case ITEM_SHAPE: { /* Fig. 7 at length t = it->a, its 6 angles at once (the
                        * continuations from theta = 0 share their first
                        * steps); a branch that ends is recorded, not fatal */
        int k = (it->a - 2) * 6;
        somac__shape_states(&w->ctx, it->a, 6, r->shape_theta, &r->shapes[k],
                            &r->shape_status[k]);
        break;
    }
    }
}

#define MAX_THREADS 64

typedef struct runner {
    job *j;
    worker *w; /* [nt] */
    const item *items;
    int n;
    atomic_int next; /* the next item to take */
} runner;

static void run_worker(void *arg, int thread)
{
    runner *ru = arg;
    for (int i; (i = atomic_fetch_add_explicit(&ru->next, 1, memory_order_relaxed)) < ru->n;)
        run_item(ru->j, &ru->w[thread], &ru->items[i]);
}

/* Items [0, n) on nt threads, each once, taken in order: the caller's and
 * nt - 1 POSIX threads (somac__team_run(), util/team.c), whose joins sleep
 * (an OpenMP team's threads spin for milliseconds after a region: on this
 * 2-core machine, shared, that made a whole `somac reproduce` process
 * slower on 2 threads than on 1).  A thread that cannot be started leaves
 * its share to the others.  The items' inputs are written before the
 * threads start and their results read after the joins.
 *
 * Each new thread starts on a CPU other than the caller's and then may move
 * anywhere the caller may.  Left to the scheduler, a new thread was queued
 * on the caller's CPU, so the two shared one core until the balancer moved
 * one: in 30 `somac reproduce --no-figures` runs each (2026-12), the second
 * thread took its first item a median 1.45 ms after somac_reproduce() began
 * (0.23-2.4 ms; placed, 0.29, 0.25-0.39 ms), and the items ended at a
 * median 4.9 ms (placed, 2.9 ms). */
static void run_items(job *j, worker *w, int nt, const item *items, int n)
{
    runner ru = {.j = j, .w = w, .items = items, .n = n};
    atomic_init(&ru.next, 0);
    somac__team_run(nt, run_worker, &ru);
}

/* The gradient study's contexts for every worker (made here, before the
 * threads: see somac__study_open()), with the study's k_b: s's when reused,
 * else designed once on a context of the study's own.  A study that cannot
 * be set up fails the reproduction as the serial order would; its rows are
 * not run. */
static void open_studies(job *j, worker *w, int nt)
{
    if (j->r->ngrad < 1)
        return;
    for (int k = 0; k < 2; k++) {
        const somac_design *dg = &j->grad_design[k];
        double kb[SOMAC_MAX_SEGMENTS];
        const double *kbp = j->reuse ? j->s->kb : NULL;
        char why[256], msg[300];
        int rc = SOMAC_OK;
        if (!kbp) { /* a failure here is the rows' (each designs again) */
            somac__study st;
            if ((rc = somac__study_open(dg, NULL, &st, why, sizeof why)) == SOMAC_OK) {
                if (somac_kb(st.s, kb) == SOMAC_OK)
                    kbp = kb;
                somac__study_close(&st);
            }
        }
        for (int t = 0; t < nt && rc == SOMAC_OK; t++)
            rc = somac__study_open(dg, kbp, &w[t].study[k], why, sizeof why);
        if (rc != SOMAC_OK) {
            snprintf(msg, sizeof msg, "gradient study: %s", why);
            fail_at(j, RANK(PART_COILS + k, 0), rc, msg);
            continue;
        }
        j->grad_open[k] = 1;
    }
}

static void workers_free(worker *w, int nt)
{
    for (int t = 0; w && t < nt; t++) {
        somac__study_close(&w[t].study[0]);
        somac__study_close(&w[t].study[1]);
        free(w[t].buf);
        somac__sweep_ws_free(&w[t].sweep);
    }
    free(w);
}

/* The uniform model the gradient study compares with is s's own when s sees
 * the uniform field d.field without gravity and has the default solver
 * options (then its k_b is the study's too: the stiffness design sees only
 * the design field): the study reuses r->advance and s's k_b. */
static int study_reuses(const somac *s)
{
    somac_solver_opts def;
    memset(&def, 0, sizeof def);
    somac_solver_default(&def);
    return !s->general && s->Bu == s->d.field && s->d.gravity == 0.0
           && !memcmp(&s->opts, &def, sizeof def);
}

int somac_reproduce(somac *s, int nthreads, somac_progress_fn progress, void *user,
                    somac_reproduction **out)
{
    *out = NULL;
    if (!s->valid)
        return SOMAC_EINVAL;
    const somac_design *d = &s->d;
    int N = d->segments, rc, nt = nthreads;
    somac_reproduction *r = calloc(1, sizeof *r);
    job *j = calloc(1, sizeof *j);
#ifdef _OPENMP
    static const pthread_mutex_t unlocked = PTHREAD_MUTEX_INITIALIZER;
    if (j)
        j->lock = unlocked;
#endif
    worker *w = NULL;
    item *items = NULL;
    rc = SOMAC_ENOMEM;
    if (!r || !j)
        goto fail;
    if ((rc = somac_stiffness_design_of(s, &r->design)) != SOMAC_OK)
        goto fail;
    double kb[SOMAC_MAX_SEGMENTS];
    if ((rc = somac_kb(s, kb)) != SOMAC_OK)
        goto fail;

    /* gamma = 0, 10, ... deg up to the largest steering angle */
    double gmax = fmin(M_PI, 2.0 * d->design_angle);
    somac_axis gam = axis_of("gamma", 0.0, 0.0, 1);
    gam.n = (int)floor(gmax / (10.0 * M_PI / 180.0) + 1e-9) + 1;
    gam.step = 10.0 * M_PI / 180.0;
    gam.to = (gam.n - 1) * gam.step;
    r->ngamma = gam.n;
    int ng = gam.n;
    r->advance = calloc((size_t)ng, sizeof *r->advance);
    r->advance_nonopt = calloc((size_t)ng, sizeof *r->advance_nonopt);
    r->nonopt_status = calloc((size_t)ng, sizeof *r->nonopt_status);
    r->eff = calloc((size_t)ng, sizeof *r->eff);
    r->eff_nonopt = calloc((size_t)ng, sizeof *r->eff_nonopt);
    r->nshape_t = N - 1;
    r->nshape_theta = 6;
    r->shapes = calloc((size_t)(N - 1) * 6, sizeof *r->shapes);
    r->shape_status = calloc((size_t)(N - 1) * 6, sizeof *r->shape_status);
    r->ngrad = ng - 1;
    for (int k = 0; k < 2 && r->ngrad > 0; k++)
        r->grad[k] = calloc((size_t)r->ngrad, sizeof *r->grad[k]);
    int nitems = ng + 2 + 2 * r->ngrad + (N - 1);
    items = malloc(sizeof *items * (size_t)nitems);
    j->adv_ready = calloc((size_t)ng, sizeof *j->adv_ready);
    rc = SOMAC_ENOMEM;
    if (!r->advance || !r->advance_nonopt || !r->nonopt_status || !r->eff || !r->eff_nonopt
        || !r->shapes || !r->shape_status || (r->ngrad > 0 && (!r->grad[0] || !r->grad[1]))
        || !items || !j->adv_ready)
        goto fail;
    somac_nonoptimised_stiffness(N, kb, r->kb_nonopt);
    for (int i = 0; i < 6; i++)
        r->shape_theta[i] = (i + 1) * 30.0 * M_PI / 180.0;

    j->s = s;
    j->r = r;
    j->gam = gam;
    j->sweep_axis[0] = axis_of("field.strength", 0.875 * d->field, 1.125 * d->field, 11);
    j->sweep_axis[1] = axis_of("lumen.distance", 0.5 * d->lumen_distance,
                               1.75 * d->lumen_distance, 11);
    j->progress = progress;
    j->user = user;
    j->total = (j->sweep_axis[0].n + j->sweep_axis[1].n) * ng;
    j->fail_rank = RANK(PART_NONE, 0);

    /* the gradient study in the paper's two setups (gamma from 10 deg) */
    for (int g = 1; g < ng; g++)
        j->grad_gamma[g - 1] = somac_axis_value(&gam, g);
    j->reuse = study_reuses(s);
    for (int k = 0; k < 2; k++) {
        j->grad_design[k] = *d;
        if (k == 0)
            somac_setup_coils_paper(&j->grad_design[k].source);
        else
            somac_setup_epm_ur5e(&j->grad_design[k].source);
    }

#ifdef _OPENMP
    if (nt <= 0)
        nt = omp_get_max_threads();
#else
    nt = 1; /* a build without threads */
#endif
    if (nt < 1)
        nt = 1;
    if (nt > nitems)
        nt = nitems;
    if (nt > MAX_THREADS)
        nt = MAX_THREADS;
    rc = SOMAC_ENOMEM;
    if (!(w = calloc((size_t)nt, sizeof *w)))
        goto fail;
    for (int t = 0; t < nt; t++)
        w[t].ctx = *s;
    open_studies(j, w, nt);

    /* what the gradient study reuses first, then the larger items before
     * the smaller (the tail balances): the sweeps, the comparison, the rows
     * (the larger gamma, the longer), the shapes (the same) */
    int n = 0;
    for (int g = ng - 1; g >= 0; g--)
        items[n++] = (item){ITEM_ADVANCE, g, 0};
    items[n++] = (item){ITEM_SWEEP, 0, 0};
    items[n++] = (item){ITEM_NONOPT, 0, 0};
    for (int g = r->ngrad - 1; g >= 0; g--)
        for (int k = 0; k < 2; k++)
            items[n++] = (item){ITEM_GRAD, k, g};
    for (int t = N; t >= 2; t--)
        items[n++] = (item){ITEM_SHAPE, t, 0};
    run_items(j, w, nt, items, n);
    if (j->fail_rank != RANK(PART_NONE, 0))
        goto failed;
    for (int g = 0; g < ng; g++) {
        double gamma = somac_axis_value(&gam, g);
        if (r->advance[g].sigma > r->sigma_max) {
            r->sigma_max = r->advance[g].sigma;
            r->gamma_sigma_max = gamma;
        }
        if (r->advance[g].dmax > r->dmax_max) {
            r->dmax_max = r->advance[g].dmax;
            r->gamma_dmax_max = gamma;
        }
    }

    /* solver noise as 0 in every table (gamma = 0: theta ~ 1.5e-11 deg) */
    for (int g = 0; g < r->ngamma; g++) {
        somac_advance_denoise(d, &r->advance[g]);
        if (r->nonopt_status[g] == SOMAC_OK)
            somac_advance_denoise(d, &r->advance_nonopt[g]);
    }
    for (int i = 0; i < r->nshape_t * r->nshape_theta; i++)
        somac_state_denoise(d, &r->shapes[i]);
    workers_free(w, nt);
    free(items);
    free(j->adv_ready);
#ifdef _OPENMP
    pthread_mutex_destroy(&j->lock);
#endif
    free(j);
    *out = r;
    return somac__ok(s);
failed:
    rc = somac__fail(s, j->fail_rc, "%s", j->fail_msg);
fail:
    if (rc == SOMAC_ENOMEM)
        somac__fail(s, rc, "out of memory");
    workers_free(w, nt);
    free(items);
    if (j) {
        free(j->adv_ready);
#ifdef _OPENMP
        pthread_mutex_destroy(&j->lock);
#endif
    }
    free(j);
    somac_reproduction_free(r);
    return rc;
}
