/* sweep.c -- sensitivity of the steering pivot and the shape to design
 * parameters with the designed stiffnesses held fixed (Section IV-B).
 *
 * For every case (swept values x gamma) the advancement is solved afresh and
 * compared with the standard shape: the base design's advancement toward the
 * same gamma.  Cases are independent; they are solved in fixed blocks of
 * SWEEP_BLOCK by the batch kernel (somac__batch_advance(), the same
 * results as somac_advance_gamma() to 1e-13), each block the same way on any
 * thread, so the results do not depend on the thread count.  The threads
 * (in builds with OpenMP) are the caller's and nthreads - 1 POSIX threads
 * (util/team.c), which take the blocks in order; the cases are read after
 * the joins.  In a fresh process an OpenMP team's second thread took its
 * first block a median 2.4 ms after the region began (0.2-4.0 ms, 21 `somac
 * sweep` runs of 10^5 cases on 2 threads: it was queued on the caller's
 * CPU), a team thread placed on another CPU at its start 0.18 ms
 * (0.14-0.25).
 */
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
#include "somac/batch.h"
#include "sweep_impl.h"

#define MAX_POINTS 100000
#define SWEEP_BLOCK 64 /* cases per batch (fixed ranges: results independent of threads) */

double somac_axis_value(const somac_axis *ax, int i)
{
    return i == ax->n - 1 && ax->n > 1 ? ax->to : ax->from + i * ax->step;
}

/* FROM:TO:STEP of quantity q into ax (name already set). */
static int parse_range(const char *text, somac_quantity q, somac_axis *ax, char *msg,
                       size_t n)
{
    double v[3];
    char sub[300], t[SOMAC_SANITIZE_MAX]; /* the name is echoed user text */
    if (somac_range_parse(text, q, 0.0, v, sub, sizeof sub))
        return somac__msg(msg, n, "%s: %s", somac_sanitize(ax->name, t, sizeof t), sub);
    double cnt = floor((v[1] - v[0]) / v[2] * (1.0 + 1e-12) + 1e-9) + 1.0;
    if (cnt > MAX_POINTS)
        return somac__msg(msg, n, "%s: more than 100000 points",
                          somac_sanitize(ax->name, t, sizeof t));
    ax->from = v[0];
    ax->to = v[0] + (cnt - 1.0) * v[2];
    if (cnt > 1.0 && fabs(ax->to - v[1]) <= 1e-9 * fmax(fabs(v[1]), v[2]))
        ax->to = v[1]; /* hit TO exactly, not by accumulated rounding; a
                        * one-value axis ends where it starts */
    ax->step = v[2];
    ax->n = (int)cnt;
    return SOMAC_OK;
}

static int axis_parse(const char *text, somac_axis *ax, int any, char *msg, size_t n);

int somac_axis_parse(const char *text, somac_axis *ax, char *msg, size_t n)
{
    return axis_parse(text, ax, 0, msg, n);
}

int somac_axis_parse_any(const char *text, somac_axis *ax, char *msg, size_t n)
{
    return axis_parse(text, ax, 1, msg, n);
}

static int axis_parse(const char *text, somac_axis *ax, int any, char *msg, size_t n)
{
    const char *eq = strchr(text, '=');
    const char *dot = strchr(text, '.');
    memset(ax, 0, sizeof *ax);
    if (!eq || !dot || dot > eq || (size_t)(eq - text) >= sizeof ax->name) {
        char t[SOMAC_SANITIZE_MAX];
        return somac__msg(msg, n, "'%s': expected SECTION.KEY=FROM:TO:STEP",
                          somac_sanitize(text, t, sizeof t));
    }
    memcpy(ax->name, text, (size_t)(eq - text));
    char t[SOMAC_SANITIZE_MAX]; /* the name is echoed user text */
    somac_sanitize(ax->name, t, sizeof t);
    int k = somac__key_lookup(text, (size_t)(eq - text));
    if (k < 0) {
        int near = somac__key_nearest(ax->name);
        if (near >= 0)
            return somac__msg(msg, n, "%s: unknown key (did you mean %s.%s?)", t,
                              somac__keys[near].section, somac__keys[near].name);
        return somac__msg(msg, n, "%s: unknown key", t);
    }
    const somac__key *key = &somac__keys[k];
    if (key->type != SOMAC__KEY_REAL && !(any && key->type == SOMAC__KEY_COUNT))
        return somac__msg(msg, n, any ? "%s: cannot be swept (only real-valued keys and spring.segments)"
                                      : "%s: cannot be swept with the stiffness held fixed (only real-valued keys; --redesign sweeps spring.segments too)", t);
    ax->key = k;
    int rc = parse_range(eq + 1, key->q, ax, msg, n);
    if (rc)
        return rc;
    /* both ends inside the key's range (which is an interval) */
    somac_design d;
    somac_design_default(&d);
    char sub[200];
    for (int e = 0; e < 2; e++) {
        char val[64];
        snprintf(val, sizeof val, "%.17g", e ? ax->to : ax->from);
        if (somac__key_set(&d, k, val, sub, sizeof sub))
            return somac__msg(msg, n, "%s: %s", t, sub);
    }
    return SOMAC_OK;
}

int somac_gamma_axis_parse(const char *text, somac_axis *ax, char *msg, size_t n)
{
    memset(ax, 0, sizeof *ax);
    ax->key = -1;
    strcpy(ax->name, "gamma");
    int rc = parse_range(text, SOMAC_Q_ANGLE, ax, msg, n);
    if (rc)
        return rc;
    if (ax->from < 0.0 || ax->to > M_PI * (1 + 1e-15))
        return somac__msg(msg, n, "gamma: range must lie within 0..180 deg");
    return SOMAC_OK;
}

void somac_gamma_axis_default(const somac_design *d, somac_axis *ax)
{
    memset(ax, 0, sizeof *ax);
    ax->key = -1;
    strcpy(ax->name, "gamma");
    double gmax = somac_design_gamma_max(d), ten = M_PI / 18.0;
    int steps = (int)ceil(gmax / ten * (1.0 - 1e-12));
    if (steps < 1)
        steps = 1;
    ax->to = gmax;
    ax->step = gmax / steps;
    ax->n = steps + 1;
}

void somac_sweep_free(somac_sweep *sw)
{
    if (sw) {
        for (int i = 0; i < sw->nreasons; i++)
            free(sw->reasons[i]);
        free(sw->reasons);
        free(sw->ref_status);
        free(sw->case_kb);
        free(sw->cases);
        free(sw);
    }
}

/* The index of reason text in sw->reasons (added when new), or -1 when out of
 * memory; called by one thread at a time. */
static int reason_index(somac_sweep *sw, const char *text)
{
    for (int i = 0; i < sw->nreasons; i++)
        if (!strcmp(sw->reasons[i], text))
            return i;
    char **r = realloc(sw->reasons, sizeof *r * (size_t)(sw->nreasons + 1));
    if (!r)
        return -1;
    sw->reasons = r;
    if (!(r[sw->nreasons] = strdup(text)))
        return -1;
    return sw->nreasons++;
}

/* Set *reason to the index of text in sw->reasons and return the stored
 * text (NULL, index -1, when out of memory); one thread at a time. */
static const char *reason_text(somac_sweep *sw, int *reason, const char *text)
{
    *reason = reason_index(sw, text);
    return *reason >= 0 ? sw->reasons[*reason] : NULL;
}

/* Set key k of d to v (SI; integer keys rounded): 0, or nonzero with msg. */
static int set_key(somac_design *d, int k, double v, char *msg, size_t n)
{
    if (somac__keys[k].type == SOMAC__KEY_REAL) {
        *(double *)((char *)d + somac__keys[k].offset) = v;
        return 0;
    }
    char val[64];
    snprintf(val, sizeof val, "%.0f", v);
    return somac__key_set(d, k, val, msg, n);
}

int somac_sweep_run(somac *base, const somac_axis *axes, int naxes,
                    const somac_axis *gamma, int nthreads, somac_progress_fn progress,
                    void *user, somac_sweep **out)
{
    return somac_sweep_run_flags(base, axes, naxes, gamma, 0, nthreads, progress, user, out);
}

static int sweep_run(somac *base, const somac_axis *axes, int naxes, const somac_axis *gamma,
                     int flags, int nthreads, somac_progress_fn progress, void *user,
                     FILE *csv, somac__sweep_ws *ws, somac_sweep **out);

int somac__sweep_run_ws(somac *base, const somac_axis *axes, int naxes,
                        const somac_axis *gamma, int nthreads, somac_progress_fn progress,
                        void *user, somac__sweep_ws *ws, somac_sweep **out)
{
    return sweep_run(base, axes, naxes, gamma, 0, nthreads, progress, user, NULL, ws, out);
}

/* a case being solved: its standard shape (NULL: no shape error) and the
 * sum of the shape error's terms over its states so far */
struct somac__sweep_lane {
    const somac_advance *ref;
    double sum;
};

/* somac__batch_advance()'s state callback: the shape error's term of state t
 * (somac_shape_error(), the same sum in the same order) */
static void lane_state(void *user, int k, int t, const somac_state *st)
{
    somac__sweep_lane *ln = &((somac__sweep_lane *)user)[k];
    if (ln->ref)
        ln->sum += somac__shape_rmse(t, st, &ln->ref->state[t - 2]);
}

static void block_free(somac__sweep_ws *b)
{
    free(b->ctx);
    free(b->cp);
    free(b->head);
    free(b->pivot);
    free(b->work.p);
    b->work = (somac__adv_work){0};
    free(b->last);
    free(b->lastp);
    free(b->lane);
    free(b->gen);
    free(b->gam);
    free(b->cs);
    free(b->rs);
}

void somac__sweep_ws_free(somac__sweep_ws *ws)
{
    if (!ws)
        return;
    block_free(ws);
    free(ws->ref);
    memset(ws, 0, sizeof *ws);
}

/* b's block buffers (kept ones, else new): 1 if all are there */
static int block_alloc(somac__sweep_ws *b)
{
    if (!b->ctx)
        b->ctx = malloc(sizeof *b->ctx * SWEEP_BLOCK);
    if (!b->cp)
        b->cp = malloc(sizeof *b->cp * SWEEP_BLOCK);
    if (!b->head)
        b->head = malloc(sizeof *b->head * SWEEP_BLOCK);
    if (!b->pivot)
        b->pivot = malloc(sizeof *b->pivot * SWEEP_BLOCK * SOMAC_MAX_SEGMENTS);
    if (!b->last)
        b->last = malloc(sizeof *b->last * SWEEP_BLOCK);
    if (!b->lastp)
        b->lastp = malloc(sizeof *b->lastp * SWEEP_BLOCK);
    for (int j = 0; b->last && b->lastp && j < SWEEP_BLOCK; j++)
        b->lastp[j] = &b->last[j]; /* case j's one state (overwritten stage by stage) */
    if (!b->lane)
        b->lane = malloc(sizeof *b->lane * SWEEP_BLOCK);
    if (!b->gam)
        b->gam = malloc(sizeof *b->gam * SWEEP_BLOCK);
    if (!b->cs)
        b->cs = malloc(sizeof *b->cs * SWEEP_BLOCK);
    if (!b->rs)
        b->rs = malloc(sizeof *b->rs * SWEEP_BLOCK); /* reason texts for the CSV */
    return b->ctx && b->cp && b->head && b->pivot && b->last && b->lastp && b->lane && b->gam
           && b->cs && b->rs;
}

int somac_sweep_run_flags(somac *base, const somac_axis *axes, int naxes,
                          const somac_axis *gamma, int flags, int nthreads,
                          somac_progress_fn progress, void *user, somac_sweep **out)
{
    return sweep_run(base, axes, naxes, gamma, flags, nthreads, progress, user, NULL, NULL,
                     out);
}

int somac_sweep_run_csv(somac *base, const somac_axis *axes, int naxes,
                        const somac_axis *gamma, int flags, int nthreads,
                        somac_progress_fn progress, void *user, FILE *csv, somac_sweep **out)
{
    return sweep_run(base, axes, naxes, gamma, flags, nthreads, progress, user, csv, NULL, out);
}

/* One sweep run for its threads (sweep_thread()): the inputs, written
 * before the threads start, the blocks taken in order from next, and what
 * the threads share while they run. */
typedef struct sweep_job {
    somac_sweep *sw;
    const somac_axis *axes, *gamma;
    int naxes, redesign, n0, ng, total, nblocks;
    const somac_design *d0;       /* the base design (its stiffnesses fixed) */
    const somac_solver_opts *opts;
    const somac_advance **refp;   /* [ng] the standard shapes */
    somac__sweep_ws *ws;          /* the caller's block buffers, or NULL */
    somac__csv_sink *sink;        /* or NULL */
    somac_progress_fn progress;
    void *user;
    atomic_int next;              /* the next block to take */
    atomic_int nomem;             /* a thread ran out of memory */
    int done;                     /* cases reported to progress (progress_lock) */
#ifdef _OPENMP
    pthread_mutex_t reason_lock;   /* sw's reasons */
    pthread_mutex_t progress_lock; /* done and the progress calls */
#endif
} sweep_job;

#ifdef _OPENMP
#define job_lock(m) pthread_mutex_lock(m)
#define job_unlock(m) pthread_mutex_unlock(m)
#else /* one thread */
#define job_lock(m) ((void)0)
#define job_unlock(m) ((void)0)
#endif

static const char *reason_locked(sweep_job *r, int *reason, const char *text)
{
    job_lock(&r->reason_lock);
    const char *t = reason_text(r->sw, reason, text);
    job_unlock(&r->reason_lock);
    return t;
}

/* Thread `thread`'s part of the run (somac__team_run(); 0 is the caller's):
 * blocks of cases, taken in order, until none is left. */
static void sweep_thread(void *arg, int thread)
{
    sweep_job *r = arg;
    somac_sweep *sw = r->sw;
    const somac_axis *axes = r->axes, *gamma = r->gamma;
    const somac_design d0 = *r->d0;
    const somac_solver_opts opts = *r->opts;
    const somac_advance **refp = r->refp;
    somac__sweep_ws *ws = r->ws;
    somac__csv_sink *sink = r->sink;
    somac_progress_fn progress = r->progress;
    void *user = r->user;
    int naxes = r->naxes, redesign = r->redesign, n0 = r->n0, ng = r->ng, total = r->total;
    int nblocks = r->nblocks;
    /* per thread: a block of cases' contexts and advancements, solved
     * side by side by the batch kernel (somac/batch.h); a case in a
     * general source is solved by the scalar path inside it */
    somac__sweep_ws own = {0}, *bw = &own;
    if (ws && thread == 0)
        bw = ws; /* the caller's thread's, kept for its next sweep */
    int ok = block_alloc(bw);
    somac *ctx = bw->ctx;
    somac **cp = bw->cp;
    somac__adv_head *head = bw->head;
    somac__sweep_lane *lane = bw->lane;
    double *gam = bw->gam;
    int *cs = bw->cs;
    const char **rs = bw->rs;
    if (!ok)
        atomic_store_explicit(&r->nomem, 1, memory_order_relaxed);
    for (int b; (b = atomic_fetch_add_explicit(&r->next, 1, memory_order_relaxed)) < nblocks;) {
        int c0 = b * SWEEP_BLOCK, c1 = c0 + SWEEP_BLOCK < total ? c0 + SWEEP_BLOCK : total;
        int L = 0, npivot = 0;
        for (int c = c0; c < c1 && ok; c++) {
            somac_sweep_case *sc = &sw->cases[c];
            int g = c % ng, i0 = (c / ng) % n0, i1 = c / ng / n0;
            somac_design d = d0;
            char why[300] = "";
            sc->reason = -1;
            rs[c - c0] = NULL;
            sc->value[0] = somac_axis_value(&axes[0], i0);
            int bad = set_key(&d, axes[0].key, sc->value[0], why, sizeof why);
            if (naxes == 2) {
                sc->value[1] = somac_axis_value(&axes[1], i1);
                if (!bad)
                    bad = set_key(&d, axes[1].key, sc->value[1], why, sizeof why);
            }
            sc->gamma = somac_axis_value(gamma, g);
            sc->segments = d.segments;
            somac *x = &ctx[L]; /* no allocation per case (but its source) */
            somac__init(x, &d);
            somac_source *src = NULL;
            if (bad)
                x->valid = 0;
            if (x->valid && d.source.kind != SOMAC_SOURCE_UNIFORM) {
                if (somac_source_from_spec(&d.source, d.field, &src, why, sizeof why))
                    x->valid = 0; /* e.g. a swept EPM height inside the magnet */
                else
                    somac_set_source(x, src);
            }
            if (!x->valid) {
                sc->status = SOMAC_EINVAL; /* e.g. bend radius below half the diameter */
                if (!why[0])
                    snprintf(why, sizeof why, "%s", x->err);
            } else {
                x->opts = opts;
                sc->status = SOMAC_OK;
                if (redesign) {
                    double *kb = &sw->case_kb[(size_t)c * SOMAC_MAX_SEGMENTS];
                    sc->status = somac_kb(x, kb);
                    if (sc->status != SOMAC_OK)
                        snprintf(why, sizeof why, "design: %s", x->err);
                }
                if (sc->status == SOMAC_OK && !(sc->gamma >= 0.0 && sc->gamma <= M_PI)) {
                    somac_advance tmp; /* its own error, from the scalar path */
                    sc->status = somac_advance_gamma(x, sc->gamma, &tmp);
                    if (sc->status != SOMAC_OK)
                        snprintf(why, sizeof why, "%s", x->err);
                }
                if (sc->status == SOMAC_OK) { /* solved below, with the block */
                    int with_ref = sw->ref_status[g] == SOMAC_OK && sc->segments == d0.segments;
                    lane[L] = (somac__sweep_lane){with_ref ? refp[g] : NULL, 0.0};
                    if (somac__field_ctx(x).general && !bw->gen
                        && !(bw->gen = malloc(sizeof *bw->gen))) {
                        ok = 0; /* out of memory: the block's rows are missing */
                        atomic_store_explicit(&r->nomem, 1, memory_order_relaxed);
                    }
                    head[L].pivot = &bw->pivot[npivot]; /* packed: N - 1 */
                    npivot += d.segments - 1;
                    cp[L] = x;
                    gam[L] = sc->gamma;
                    cs[L++] = c;
                    continue;
                }
            }
            if (why[0])
                rs[c - c0] = reason_locked(r, &sc->reason, why);
            somac_set_source(x, NULL);
        }
        if (L > 0 && ok)
            somac__batch_advance(L, cp, gam, head, bw->lastp, 0, bw->gen, 0, lane_state,
                                 lane, &bw->work);
        for (int j = 0; j < L; j++) {
            int c = cs[j];
            somac_sweep_case *sc = &sw->cases[c];
            sc->status = ok ? head[j].status : SOMAC_ENOMEM;
            if (ok && sc->status == SOMAC_OK) {
                /* solver noise (e.g. 1e-16 m at gamma = 0) as 0 */
                double z = sw->zero_length;
                sc->sigma = fabs(head[j].sigma) < z ? 0.0 : head[j].sigma;
                sc->dmax = fabs(head[j].dmax) < z ? 0.0 : head[j].dmax;
                sc->shape_error = lane[j].ref ? lane[j].sum / (head[j].segments - 1) : NAN;
                if (fabs(sc->shape_error) < z)
                    sc->shape_error = 0.0;
            } else if (ok) {
                /* the reason: the scalar path again (rare), which
                 * leaves its message on the case's context */
                char why[300];
                somac_advance tmp;
                somac_advance_gamma(cp[j], sc->gamma, &tmp);
                snprintf(why, sizeof why, "%s", cp[j]->err);
                rs[c - c0] = reason_locked(r, &sc->reason, why);
            }
            somac_set_source(cp[j], NULL); /* frees the case's source */
        }
        if (sink)
            somac__csv_block(sink, sw, b, c0, c1, rs, ok);
        if (progress && ok) {
            job_lock(&r->progress_lock);
            for (int c = c0; c < c1; c++)
                progress(++r->done, total, user);
            job_unlock(&r->progress_lock);
        }
    }
    block_free(&own);
}

/* The sweep; with csv, each block's rows are formatted right after the
 * block is solved (on the same thread, while the others solve) and written
 * in order (sweep_csv.c). */
static int sweep_run(somac *base, const somac_axis *axes, int naxes, const somac_axis *gamma,
                     int flags, int nthreads, somac_progress_fn progress, void *user,
                     FILE *csv, somac__sweep_ws *ws, somac_sweep **out)
{
    int redesign = (flags & SOMAC_SWEEP_REDESIGN) != 0;
    *out = NULL;
    if (!base->valid)
        return SOMAC_EINVAL;
    if (naxes < 1 || naxes > 2)
        return somac__fail(base, SOMAC_EINVAL, "a sweep takes one or two axes");
    if (gamma->n < 1 || gamma->key != -1)
        return somac__fail(base, SOMAC_EINVAL, "a sweep needs a gamma range");
    for (int a = 0; a < naxes; a++)
        if (axes[a].key < 0 || axes[a].key >= somac__nkeys || axes[a].n < 1
            || (somac__keys[axes[a].key].type != SOMAC__KEY_REAL
                && !(redesign && somac__keys[axes[a].key].type == SOMAC__KEY_COUNT)))
            return somac__fail(base, SOMAC_EINVAL, "sweep axis %d is not a design key", a + 1);
    if (naxes == 2 && axes[0].key == axes[1].key)
        return somac__fail(base, SOMAC_EINVAL, "both sweep axes are %s", axes[0].name);

    somac_sweep *sw = calloc(1, sizeof *sw);
    somac_advance *ref = NULL;         /* standard shapes solved here */
    const somac_advance **refp = NULL; /* [ng] the standard shape toward gamma g */
    somac__csv_sink *sink = NULL;
    int rc = SOMAC_ENOMEM;
    if (!sw)
        goto fail;
    sw->naxes = naxes;
    memcpy(sw->axis, axes, sizeof(somac_axis) * (size_t)naxes);
    sw->gamma = *gamma;
    sw->segments = base->d.segments;
    sw->redesign = redesign;
    sw->zero_length = base->opts.ftol * somac_design_total_length(&base->d);
    int n0 = axes[0].n, n1 = naxes == 2 ? axes[1].n : 1, ng = gamma->n;
    if ((double)n0 * n1 * ng > 1e7) {
        rc = somac__fail(base, SOMAC_EINVAL, "a sweep of %g cases is too large",
                         (double)n0 * n1 * ng);
        goto fail;
    }
    if (redesign && (double)n0 * n1 * ng > 2e5) {
        rc = somac__fail(base, SOMAC_EINVAL, "a redesign sweep of %g cases is too large (at most 200000)",
                         (double)n0 * n1 * ng);
        goto fail;
    }
    sw->ncases = n0 * n1 * ng;
    sw->cases = calloc((size_t)sw->ncases, sizeof *sw->cases);
    sw->ref_status = calloc((size_t)ng, sizeof *sw->ref_status);
    if (ws && ws->nref < ng) { /* the standard shapes: every field read is written below */
        free(ws->ref);
        ws->nref = (ws->ref = malloc(sizeof *ws->ref * (size_t)ng)) ? ng : 0;
    }
    ref = ws ? ws->ref : calloc((size_t)ng, sizeof *ref);
    refp = malloc(sizeof *refp * (size_t)ng);
    if (!sw->cases || !ref || !refp || !sw->ref_status)
        goto fail;
    if (redesign
        && !(sw->case_kb = calloc((size_t)sw->ncases * SOMAC_MAX_SEGMENTS, sizeof(double))))
        goto fail;
    if ((rc = somac_kb(base, sw->kb)) != SOMAC_OK)
        goto fail;
    /* the standard shapes; a gamma whose standard shape fails leaves its
     * cases without a shape error, not the sweep without results */
    for (int g = 0; g < ng; g++)
        if (ws && ws->given && ws->given_ok[g]) { /* the caller's, the same bits */
            sw->ref_status[g] = SOMAC_OK;
            refp[g] = &ws->given[g];
        } else {
            sw->ref_status[g] = somac_advance_gamma(base, somac_axis_value(gamma, g), &ref[g]);
            refp[g] = &ref[g];
        }

    somac_design d0 = base->d;
    if (!redesign) {
        d0.n_stiffness = d0.segments;
        memcpy(d0.stiffness, sw->kb, sizeof(double) * (size_t)d0.segments);
    }
    somac_solver_opts opts = base->opts;
    int total = sw->ncases, nblocks = (total + SWEEP_BLOCK - 1) / SWEEP_BLOCK;
    if (csv && !(sink = somac__csv_open(sw, csv, nblocks))) {
        rc = SOMAC_ENOMEM;
        goto fail;
    }
#ifdef _OPENMP
    /* auto: below ~1000 cases (a few ms of work) starting and parking threads
     * costs more than it saves (measured on a 2-vCPU machine: the paper's
     * 209-case sweep, whole process, 14 ms on one thread, 20 ms on two) */
    if (nthreads <= 0)
        nthreads = total < 1000 ? 1 : omp_get_max_threads();
#endif
    if (nthreads > nblocks) /* a thread per block at most: the others would take none */
        nthreads = nblocks > 0 ? nblocks : 1;
    sweep_job job = {.sw = sw, .axes = axes, .gamma = gamma, .naxes = naxes,
                     .redesign = redesign, .n0 = n0, .ng = ng, .total = total,
                     .nblocks = nblocks, .d0 = &d0, .opts = &opts, .refp = refp, .ws = ws,
                     .sink = sink, .progress = progress, .user = user};
    atomic_init(&job.next, 0);
    atomic_init(&job.nomem, 0);
#ifdef _OPENMP
    static const pthread_mutex_t unlocked = PTHREAD_MUTEX_INITIALIZER;
    job.reason_lock = job.progress_lock = unlocked;
#endif
    /* the cases are read after the joins (which order the threads' writes
     * before them) */
    somac__team_run(nthreads, sweep_thread, &job);
#ifdef _OPENMP
    pthread_mutex_destroy(&job.reason_lock);
    pthread_mutex_destroy(&job.progress_lock);
#endif
    int nomem = atomic_load_explicit(&job.nomem, memory_order_relaxed);
    if (sink) {
        int wr = somac__csv_close(sink);
        sink = NULL;
        if (!nomem && wr != SOMAC_OK) {
            rc = wr == SOMAC_ENOMEM ? wr : somac__fail(base, wr, "cannot write the sweep CSV");
            goto fail;
        }
    }
    if (nomem) {
        rc = SOMAC_ENOMEM;
        goto fail;
    }
    if (!ws)
        free(ref);
    free(refp);
    sw->nthreads = nthreads > 0 ? nthreads : 1;
    *out = sw;
    return somac__ok(base);
fail:
    if (sink)
        somac__csv_close(sink);
    if (!ws)
        free(ref);
    free(refp);
    somac_sweep_free(sw);
    if (rc == SOMAC_ENOMEM)
        somac__fail(base, rc, "out of memory in the sweep");
    return rc;
}
