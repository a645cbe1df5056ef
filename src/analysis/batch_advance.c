/* batch_advance.c -- somac_batch_advance(): advancement (Section IV-A) toward
 * many directions (and designs) at once, each stage t solved for all
 * directions side by side by somac_batch_stage().  The steps per direction are advance.c's:
 * the start value of eq. (13), the lumen centre from state 2 (eq. 12), the
 * wrapped theta, the state and the pivot errors of eqs. (14)-(15).
 * somac__batch_advance() does the work with the results compact (headers,
 * states where the caller says); somac_batch_advance_designs() gives it
 * the states of its advancements and copies the headers in. */
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis_impl.h"
#include "solve/batch_impl.h"

int somac_batch_advance(somac *s, int K, const double *gamma, somac_advance *out)
{
    if (K < 0 || (K > 0 && (!gamma || !out)))
        return SOMAC_EINVAL;
    somac **ctx = malloc(sizeof *ctx * (size_t)(K > 0 ? K : 1));
    if (!ctx)
        return somac__fail(s, SOMAC_ENOMEM, "out of memory for %d directions", K);
    for (int k = 0; k < K; k++)
        ctx[k] = s;
    int rc = somac_batch_advance_designs(K, ctx, gamma, out);
    free(ctx);
    return rc == SOMAC_OK ? somac__ok(s) : rc;
}

int somac_batch_advance_designs(int K, somac *const *ctx, const double *gamma,
                                somac_advance *out)
{
    if (K < 0 || (K > 0 && (!ctx || !gamma || !out)))
        return SOMAC_EINVAL;
    for (int k = 0; k < K; k++) {
        somac *s = ctx[k];
        memset(&out[k], 0, offsetof(somac_advance, state));
        out[k].status = SOMAC_EINVAL;
        if (!s || !s->valid)
            return SOMAC_EINVAL;
        if (!isfinite(gamma[k]) || gamma[k] < 0.0 || gamma[k] > M_PI)
            return somac__fail(s, SOMAC_EINVAL, "gamma = %g rad is outside 0..pi (0..180 deg)",
                               gamma[k]);
    }
    somac__adv_head *head = malloc(sizeof *head * (size_t)(K > 0 ? K : 1));
    somac_state **st = calloc((size_t)(K > 0 ? K : 1), sizeof *st);
    if (!head || !st) {
        free(head);
        free(st);
        return K > 0 ? somac__fail(ctx[0], SOMAC_ENOMEM, "out of memory for %d directions", K)
                     : SOMAC_ENOMEM;
    }
    for (int k = 0; k < K; k++) {
        st[k] = out[k].state;
        head[k].pivot = out[k].pivot;
    }
    int rc = somac__batch_advance(K, ctx, gamma, head, st, 1, out, 1, NULL, NULL, NULL);
    for (int k = 0; k < K; k++) { /* the header; states and pivots are in place */
        somac_advance *a = &out[k];
        const somac__adv_head *h = &head[k];
        a->gamma = h->gamma;
        a->segments = h->segments;
        a->target[0] = h->target[0];
        a->target[1] = h->target[1];
        a->status = h->status;
        if (h->status == SOMAC_OK) {
            a->sigma = h->sigma;
            a->dmax = h->dmax;
        }
    }
    free(head);
    free(st);
    return rc;
}

/* h as before the solve (the pivots' place kept) */
static void head_reset(somac__adv_head *h)
{
    h->gamma = 0.0;
    h->segments = 0;
    h->target[0] = h->target[1] = 0.0;
    h->status = SOMAC_EINVAL;
}

/* h from a, the scalar advancement, and its states to fn */
static void head_of(const somac_advance *a, int k, somac__adv_head *h, somac__state_fn fn,
                    void *user)
{
    h->gamma = a->gamma;
    h->segments = a->segments;
    h->target[0] = a->target[0];
    h->target[1] = a->target[1];
    h->status = a->status;
    if (a->status != SOMAC_OK)
        return;
    h->sigma = a->sigma;
    h->dmax = a->dmax;
    if (h->pivot != a->pivot)
        memcpy(h->pivot, a->pivot, sizeof a->pivot[0] * (size_t)(a->segments - 1));
    for (int i = 0; fn && i < a->segments - 1; i++)
        fn(user, k, i + 2, &a->state[i]);
}

/* the scratch arrays of somac__batch_advance() for K directions, in one block */
typedef struct adv_scratch {
    somac_batch_lane *lane;
    int *idx;         /* lane -> direction */
    double *kb;       /* k_b of direction k at [k * nkb] */
    int *live;        /* still advancing */
    somac_state **sto; /* lane -> state */
    const double **kbp; /* k_b of k */
    double *a0;       /* alpha_1 of the state before the last */
} adv_scratch;

#define ALIGN_UP(n) (((n) + 63) & ~(size_t)63)

/* the block's size (carve NULL) or the arrays carved from it */
static size_t scratch_layout(size_t K, int nkb, char *carve, adv_scratch *sc)
{
    size_t off = 0, sz[7] = {sizeof *sc->lane * K, sizeof *sc->idx * K,
                             sizeof *sc->kb * K * (size_t)nkb, sizeof *sc->live * K,
                             sizeof *sc->sto * K, sizeof *sc->kbp * K, sizeof *sc->a0 * K};
    void *at[7];
    for (int i = 0; i < 7; i++) {
        at[i] = carve ? carve + off : NULL;
        off += ALIGN_UP(sz[i]);
    }
    if (carve) {
        sc->lane = at[0];
        sc->idx = at[1];
        sc->kb = at[2];
        sc->live = at[3];
        sc->sto = at[4];
        sc->kbp = at[5];
        sc->a0 = at[6];
    }
    return off;
}

int somac__batch_advance(int K, somac *const *ctx, const double *gamma, somac__adv_head *head,
                         somac_state *const *st, int stride, somac_advance *gen, int gen_each,
                         somac__state_fn fn, void *user, somac__adv_work *work)
{
    int first_fail = SOMAC_OK, Nmax = 0, nkb = 1;
    size_t n = (size_t)(K > 0 ? K : 1);
    for (int k = 0; k < K; k++) /* k_b packed by the largest N */
        nkb = ctx[k]->d.segments > nkb ? ctx[k]->d.segments : nkb;
    size_t need = scratch_layout(n, nkb, NULL, NULL);
    somac__adv_work own = {0}, *wk = work ? work : &own;
    if (wk->size < need) {
        free(wk->p);
        wk->size = (wk->p = malloc(need)) ? need : 0;
    }
    if (!wk->p) {
        for (int k = 0; k < K; k++) /* as left by the checks */
            head_reset(&head[k]);
        return K > 0 ? somac__fail(ctx[0], SOMAC_ENOMEM, "out of memory for %d directions", K)
                     : SOMAC_ENOMEM;
    }
    adv_scratch sc;
    scratch_layout(n, nkb, wk->p, &sc);
    somac_batch_lane *lane = sc.lane;
    int *idx = sc.idx, *live = sc.live;
    somac_state **sto = sc.sto;
    const double **kbp = sc.kbp;
    double *a0 = sc.a0;
    for (int k = 0; k < K; k++) {
        somac *s = ctx[k];
        somac__adv_head *h = &head[k];
        head_reset(h);
        live[k] = 0;
        a0[k] = 0.0;
        if (somac__field_ctx(s).general) {
            /* a general source (or gravity): no structure to share; the
             * scalar advancement, its source checks included */
            somac_advance *g = &gen[gen_each ? k : 0];
            int rc = somac_advance_gamma(s, gamma[k], g);
            head_of(g, k, h, fn, user);
            if (rc != SOMAC_OK && first_fail == SOMAC_OK)
                first_fail = rc;
            continue;
        }
        double *kbk = &sc.kb[(size_t)k * (size_t)nkb];
        int rc = somac__check_reach(s);
        if (rc == SOMAC_OK)
            rc = somac_kb(s, kbk);
        kbp[k] = kbk;
        if (k > 0 && ctx[k - 1] == s && live[k - 1])
            kbp[k] = kbp[k - 1]; /* the same stiffnesses: one array (the kernel
                                    takes its reciprocals once) */
        live[k] = rc == SOMAC_OK;
        if (rc != SOMAC_OK) {
            h->status = rc;
            if (first_fail == SOMAC_OK)
                first_fail = rc;
            continue;
        }
        h->gamma = gamma[k];
        h->segments = s->d.segments;
        Nmax = s->d.segments > Nmax ? s->d.segments : Nmax;
    }
    for (int t = 2; t <= Nmax; t++) {
        int L = 0;
        for (int k = 0; k < K; k++) {
            if (!live[k] || t > ctx[k]->d.segments)
                continue;
            const somac_design *d = &ctx[k]->d;
            somac_batch_lane *l = &lane[L];
            *l = (somac_batch_lane){.s = ctx[k], .kb = kbp[k], .gamma = gamma[k],
                                    .target = {head[k].target[0], head[k].target[1]}};
            if (t == 2) { /* eq. (13) */
                l->x[0] = gamma[k] + d->beta * gamma[k] / (2.0 * d->design_angle);
                l->x[1] = l->x[2] = 0.5 * gamma[k];
            } else { /* from state t-1 (and t-2's alpha_1, kept: stride 0
                      * writes state t over t-1) */
                const somac_state *prev = &st[k][(size_t)(t - 3) * (size_t)stride];
                somac__advance_start_from(t, prev, a0[k], l->x);
                a0[k] = prev->alpha[0];
            }
            idx[L++] = k;
        }
        if (L == 0)
            break;
        somac_batch_stage(SOMAC_BATCH_ADVANCE, t, L, lane);
        /* the states of the solved lanes side by side (x = theta, alpha) */
        for (int j = 0; j < L; j++) {
            somac_state *o = &st[idx[j]][(size_t)(t - 2) * (size_t)stride];
            memset(o, 0, sizeof *o);
            sto[j] = lane[j].stats.status == SOMAC_OK ? o : NULL;
            if (sto[j])
                lane[j].x[0] = somac_wrap_theta(lane[j].x[0]);
        }
        somac__batch_states(t, L, lane, sto);
        for (int j = 0; j < L; j++) {
            int k = idx[j];
            somac__adv_head *a = &head[k];
            somac_batch_lane *l = &lane[j];
            somac *s = ctx[k];
            somac_state *sp = &st[k][(size_t)(t - 2) * (size_t)stride];
            somac__problem p = {.s = s, .kind = SOMAC__ADVANCE, .t = t, .kb = kbp[k],
                                .gamma = l->gamma, .target = {l->target[0], l->target[1]}};
            sp->stats = l->stats;
            if (l->stats.status != SOMAC_OK) {
                char what[80];
                snprintf(what, sizeof what, "advance toward gamma = %.4g deg: state t = %d",
                         l->gamma * 180.0 / M_PI, t);
                a->status = somac__stage_fail(s, &p, &sp->stats, what);
                live[k] = 0;
                if (first_fail == SOMAC_OK)
                    first_fail = a->status;
                continue;
            }
            if (t == 2)
                somac__lumen_target(s, sp, a->target);
            a->pivot[t - 2][0] = sp->pos[t - 1][0];
            a->pivot[t - 2][1] = sp->pos[t - 1][1];
            if (fn)
                fn(user, k, t, sp);
        }
    }
    for (int k = 0; k < K; k++) {
        somac__adv_head *a = &head[k];
        if (!live[k])
            continue;
        somac_pivot_errors(a->segments - 1, (const double (*)[2])a->pivot, &a->sigma, &a->dmax);
        a->status = SOMAC_OK;
        somac__ok(ctx[k]);
    }
    free(own.p);
    return first_fail;
}
