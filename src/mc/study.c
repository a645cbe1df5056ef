/* study.c -- the tolerance study (issue 14): the nominal advancement, the
 * work items (blocks of samples) run on OpenMP threads, and the accessors.
 *
 * Sample j is the prototype drawn from stream A.  For j < sobol it is also a
 * base sample of the Sobol estimators: the prototype from stream B and, for
 * every active factor f, A with f's draws taken from B (Saltelli 2010).
 * Every evaluation warm-starts each state from the nominal solution; the
 * workspace is allocated once per thread per call, nothing per sample.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <omp.h>

#include "mc_impl.h"

static somac_tol_study *fail(somac_tol_study *st, int status, const char *fmt, const char *m)
{
    st->status = status;
    snprintf(st->err, sizeof st->err, fmt, m);
    return st;
}

int somac__tol_active(const somac_tol_study *st, int f)
{
    const somac_tol *t = f < st->N ? &st->sp.kb[f] : &st->sp.param[f - st->N];
    return t->dist != SOMAC_TOL_NONE && t->value != 0.0;
}

/* J^-1 of the forward problem at the nominal state (g, t = l + 2), column by
 * column; left zero (no predictor) if singular. */
static void nominal_jinv(somac_tol_study *st, somac *s, int g, int l)
{
    int t = l + 2;
    somac__problem p = {.s = s, .kind = SOMAC__FORWARD, .t = t, .kb = st->kb,
                        .theta = st->theta[g][l]};
    double F[SOMAC__NMAX], J[SOMAC__NMAX * SOMAC__NMAX], A[SOMAC__NMAX * SOMAC__NMAX];
    double e[SOMAC__NMAX], col[SOMAC__NMAX];
    double *Ji = st->jinv + ((size_t)g * st->L + l) * SOMAC__NMAX * SOMAC__NMAX;
    if (somac__residual(&p, st->alpha[g][l], F, J) != 0)
        return;
    for (int k = 0; k < t; k++) {
        memcpy(A, J, sizeof(double) * (size_t)(t * t));
        for (int i = 0; i < t; i++)
            e[i] = i == k ? -1.0 : 0.0; /* solves A col = e_k */
        if (somac__dense_solve(t, A, e, col) != 0) {
            memset(Ji, 0, sizeof(double) * (size_t)(t * t));
            return;
        }
        for (int i = 0; i < t; i++)
            Ji[i * t + k] = col[i];
    }
}

somac_tol_study *somac_tol_create(somac *s, const somac_tol_spec *sp, const somac_tol_opts *o)
{
    somac_tol_study *st = calloc(1, sizeof *st);
    if (!st)
        return NULL;
    st->d = *somac_get_design(s);
    st->sp = *sp;
    st->o = *o;
    int N = st->N = st->d.segments, L = st->L = N - 1, G = st->G = o->ngamma;
    if (sp->segments != N)
        return fail(st, SOMAC_EINVAL, "%s", "tolerance spec and design differ in N");
    if (G < 1 || G > SOMAC_TOL_MAX_GAMMA)
        return fail(st, SOMAC_EINVAL, "%s", "1..64 directions gamma");
    if (o->samples < 1 || o->sobol < 0 || o->sobol > o->samples || o->sobol > (1L << 20))
        return fail(st, SOMAC_EINVAL, "%s",
                    "samples must be >= 1 and 0 <= sobol <= min(samples, 2^20)");
    int rc = somac_kb(s, st->kb);
    if (rc != SOMAC_OK)
        return fail(st, rc, "%s", somac_errmsg(s));
    st->nf = N + SOMAC_TOL_NPARAMS;
    for (int f = 0; f < st->nf; f++)
        st->fdim[f] = 1;
    st->fdim[N + SOMAC_TOL_PROTRACTOR] = G * L;
    st->fdim[N + SOMAC_TOL_BASE_POSITION] = 2;
    st->fdim[N + SOMAC_TOL_MEASUREMENT] = 2 * G * L * (N + 1);
    for (int f = 0; f < st->nf; f++) {
        st->foff[f] = st->D;
        st->D += st->fdim[f];
    }
    st->nr = G * (4 + 2 * L) + 4;
    st->nq = (G + 1) * (4 + 2 * L);
    st->theta = calloc((size_t)G, sizeof *st->theta);
    st->alpha = calloc((size_t)G, sizeof *st->alpha);
    st->pos = calloc((size_t)G, sizeof *st->pos);
    st->nomr = calloc((size_t)st->nr, sizeof *st->nomr);
    st->jinv = calloc((size_t)G * (size_t)L * SOMAC__NMAX * SOMAC__NMAX, sizeof *st->jinv);
    st->shift = calloc((size_t)st->nq, sizeof *st->shift);
    size_t oh, oy, os;
    st->rawsize = somac__tol_raw_layout(st->nq, st->nf, &oh, &oy, &os);
    st->raw = aligned_alloc(16, st->rawsize);
    if (!st->theta || !st->alpha || !st->pos || !st->nomr || !st->jinv || !st->shift
        || !st->raw) {
        somac_tol_free(st);
        return NULL;
    }
    somac__tol_raw_init(st->raw, st->nq, st->nf);
    /* the nominal advancement toward each gamma */
    somac_advance *adv = malloc(sizeof *adv);
    if (!adv) {
        somac_tol_free(st);
        return NULL;
    }
    for (int g = 0; g < G; g++) {
        rc = somac_advance_gamma(s, o->gamma[g], adv);
        if (rc != SOMAC_OK) {
            char m[200];
            snprintf(m, sizeof m, "nominal advancement toward %.4g deg: %.150s",
                     o->gamma[g] * 180.0 / M_PI, somac_errmsg(s));
            free(adv);
            return fail(st, rc, "%s", m);
        }
        for (int l = 0; l < L; l++) {
            const somac_state *z = &adv->state[l];
            st->theta[g][l] = z->theta;
            memcpy(st->alpha[g][l], z->alpha, sizeof(double) * (size_t)(l + 2));
            memcpy(st->pos[g][l], z->pos, sizeof(double) * 2 * (size_t)(l + 3));
            nominal_jinv(st, s, g, l);
        }
    }
    free(adv);
    /* nominal results: the evaluation with every draw zero */
    somac__tol_ws w;
    w.fallbacks = 0;
    double *x = calloc((size_t)st->D, sizeof *x);
    long solves = 0;
    if (!x) {
        somac_tol_free(st);
        return NULL;
    }
    rc = somac__tol_eval(st, x, &w, st->nomr, &solves);
    free(x);
    if (rc != SOMAC_OK)
        return fail(st, rc, "%s", "the nominal prototype does not solve open loop");
    for (int g = 0; g <= G; g++)
        for (int k = 0; k < 4 + 2 * L; k++) {
            int i = somac__tol_idx(st, g, k);
            st->shift[i] = g < G && k < 2 ? st->nomr[i] : 0.0;
        }
    st->status = SOMAC_OK;
    return st;
}

void somac_tol_free(somac_tol_study *st)
{
    if (!st)
        return;
    free(st->theta);
    free(st->alpha);
    free(st->pos);
    free(st->nomr);
    free(st->jinv);
    free(st->shift);
    free(st->raw);
    free(st);
}

int somac_tol_status(const somac_tol_study *st)
{
    return st->status;
}

const char *somac_tol_errmsg(const somac_tol_study *st)
{
    return st->err[0] ? st->err : somac_strerror(st->status);
}

long somac_tol_items(const somac_tol_study *st)
{
    return (st->o.samples + SOMAC__TOL_BLOCK - 1) / SOMAC__TOL_BLOCK;
}

size_t somac_tol_raw_size(const somac_tol_study *st)
{
    return st->rawsize;
}

void *somac_tol_raw(somac_tol_study *st)
{
    return st->raw;
}

static void draw_all(const somac_tol_study *st, long j, int stream, double *x)
{
    for (int f = 0; f < st->nf; f++)
        somac__tol_draw(st, j, stream, f, x + st->foff[f]);
}

/* One work item into raw. */
static void run_item(const somac_tol_study *st, long item, somac__tol_ws *w, void *raw)
{
    somac__tol_head *h = raw;
    long j0 = item * SOMAC__TOL_BLOCK, j1 = j0 + SOMAC__TOL_BLOCK;
    if (j1 > st->o.samples)
        j1 = st->o.samples;
    long solves = 0;
    for (long j = j0; j < j1; j++) {
        draw_all(st, j, 0, w->xa);
        int ok = somac__tol_eval(st, w->xa, w, w->ra, &solves) == SOMAC_OK;
        h->done++;
        if (ok)
            somac__tol_add(st, raw, w->ra);
        else
            h->failed++;
        if (j >= st->o.sobol)
            continue;
        draw_all(st, j, 1, w->xb);
        int okb = ok && somac__tol_eval(st, w->xb, w, w->rb, &solves) == SOMAC_OK;
        for (int f = 0; f < st->nf && okb; f++) {
            if (!somac__tol_active(st, f))
                continue;
            memcpy(w->xab, w->xa, sizeof(double) * (size_t)st->D);
            memcpy(w->xab + st->foff[f], w->xb + st->foff[f],
                   sizeof(double) * (size_t)st->fdim[f]);
            okb = somac__tol_eval(st, w->xab, w, w->rab, &solves) == SOMAC_OK;
            for (int q = 0; q < 4; q++)
                w->yab[f][q] = w->rab[somac__tol_idx(st, st->G, q)];
        }
        if (okb)
            somac__tol_add_sobol(st, raw, w->ra + somac__tol_idx(st, st->G, 0),
                                 w->rb + somac__tol_idx(st, st->G, 0),
                                 (const double (*)[4])w->yab);
        else
            h->sobol_failed++;
    }
    h->solves += solves;
}

static int run_items(somac_tol_study *st, long from, long to, long stride)
{
    if (st->status != SOMAC_OK)
        return st->status;
    long n = somac_tol_items(st);
    if (from < 0)
        from = 0;
    if (to > n)
        to = n;
    int err = 0;
    int threads = st->o.threads > 0 ? st->o.threads : omp_get_max_threads();
#pragma omp parallel num_threads(threads) reduction(| : err)
    {
        somac__tol_ws w;
        w.fallbacks = 0;
        size_t D = (size_t)st->D, R = (size_t)st->nr;
        double *buf = malloc(sizeof(double) * (3 * D + 3 * R + 4 * (size_t)st->nf));
        void *raw = aligned_alloc(16, st->rawsize);
        if (!buf || !raw) {
            err = 1;
        } else {
            somac__tol_raw_init(raw, st->nq, st->nf);
            w.xa = buf;
            w.xb = buf + D;
            w.xab = buf + 2 * D;
            w.ra = buf + 3 * D;
            w.rb = w.ra + R;
            w.rab = w.rb + R;
            w.yab = (double (*)[4])(w.rab + R);
#pragma omp for schedule(dynamic, 1)
            for (long i = from; i < to; i += stride)
                run_item(st, i, &w, raw);
            ((somac__tol_head *)raw)->fallbacks += w.fallbacks;
#pragma omp critical(somac_tol_merge)
            somac_tol_merge_raw(st->raw, raw); /* exact: any order */
        }
        free(buf);
        free(raw);
    }
    return err ? SOMAC_ENOMEM : SOMAC_OK;
}

int somac_tol_run(somac_tol_study *st, long from, long to)
{
    return run_items(st, from, to, 1);
}

int somac_tol_run_strided(somac_tol_study *st, long offset, long stride)
{
    if (stride < 1 || offset < 0)
        return SOMAC_EINVAL;
    return run_items(st, offset, somac_tol_items(st), stride);
}

long somac_tol_done(const somac_tol_study *st)
{
    return (long)((const somac__tol_head *)st->raw)->done;
}

long somac_tol_failed(const somac_tol_study *st)
{
    return (long)((const somac__tol_head *)st->raw)->failed;
}

long somac_tol_fallbacks(const somac_tol_study *st)
{
    return (long)((const somac__tol_head *)st->raw)->fallbacks;
}

long long somac_tol_solves(const somac_tol_study *st)
{
    return (long long)((const somac__tol_head *)st->raw)->solves;
}

int somac_tol_factors(const somac_tol_study *st)
{
    return st->nf;
}

const char *somac_tol_factor_name(const somac_tol_study *st, int f, char *buf, size_t n)
{
    if (f < st->N)
        snprintf(buf, n, "stiffness.%d", f + 1);
    else
        snprintf(buf, n, "%s", somac_tol_param_name(f - st->N));
    return buf;
}
