/* batch_advance.c -- somac_batch_advance(): advancement (Section IV-A) toward
 * many directions (and designs) at once, each stage t solved for all
 * directions side by side by somac_batch_stage().  The steps per direction are advance.c's:
 * the start value of eq. (13), the lumen centre from state 2 (eq. 12), the
 * wrapped theta, the state and the pivot errors of eqs. (14)-(15). */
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
    int first_fail = SOMAC_OK, Nmax = 0;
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
    somac_batch_lane *lane = malloc(sizeof *lane * (size_t)(K > 0 ? K : 1));
    int *idx = malloc(sizeof *idx * (size_t)(K > 0 ? K : 1)); /* lane -> direction */
    double (*kb)[SOMAC_MAX_SEGMENTS] = malloc(sizeof *kb * (size_t)(K > 0 ? K : 1));
    int *live = malloc(sizeof *live * (size_t)(K > 0 ? K : 1)); /* still advancing */
    somac_state **sto = malloc(sizeof *sto * (size_t)(K > 0 ? K : 1)); /* lane -> state */
    const double **kbp = malloc(sizeof *kbp * (size_t)(K > 0 ? K : 1)); /* k_b of k */
    if (!lane || !idx || !kb || !live || !sto || !kbp) {
        free(kbp);
        free(lane);
        free(idx);
        free(kb);
        free(live);
        free(sto);
        return K > 0 ? somac__fail(ctx[0], SOMAC_ENOMEM, "out of memory for %d directions", K)
                     : SOMAC_ENOMEM;
    }
    for (int k = 0; k < K; k++) {
        somac *s = ctx[k];
        live[k] = 0;
        if (somac__field_ctx(s).general) {
            /* a general source (or gravity): no structure to share; the
             * scalar advancement, its source checks included */
            int rc = somac_advance_gamma(s, gamma[k], &out[k]);
            if (rc != SOMAC_OK && first_fail == SOMAC_OK)
                first_fail = rc;
            continue;
        }
        int rc = somac__check_reach(s);
        if (rc == SOMAC_OK)
            rc = somac_kb(s, kb[k]);
        kbp[k] = kb[k];
        if (k > 0 && ctx[k - 1] == s && live[k - 1])
            kbp[k] = kbp[k - 1]; /* the same stiffnesses: one array (the kernel
                                    takes its reciprocals once) */
        live[k] = rc == SOMAC_OK;
        if (rc != SOMAC_OK) {
            out[k].status = rc;
            if (first_fail == SOMAC_OK)
                first_fail = rc;
            continue;
        }
        out[k].gamma = gamma[k];
        out[k].segments = s->d.segments;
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
                                    .target = {out[k].target[0], out[k].target[1]}};
            if (t == 2) { /* eq. (13) */
                l->x[0] = gamma[k] + d->beta * gamma[k] / (2.0 * d->design_angle);
                l->x[1] = l->x[2] = 0.5 * gamma[k];
            } else {
                somac__advance_start(t, out[k].state, l->x);
            }
            idx[L++] = k;
        }
        if (L == 0)
            break;
        somac_batch_stage(SOMAC_BATCH_ADVANCE, t, L, lane);
        /* the states of the solved lanes side by side (x = theta, alpha) */
        for (int j = 0; j < L; j++) {
            somac_state *st = &out[idx[j]].state[t - 2];
            memset(st, 0, sizeof *st);
            sto[j] = lane[j].stats.status == SOMAC_OK ? st : NULL;
            if (sto[j])
                lane[j].x[0] = somac_wrap_theta(lane[j].x[0]);
        }
        somac__batch_states(t, L, lane, sto);
        for (int j = 0; j < L; j++) {
            int k = idx[j];
            somac_advance *a = &out[k];
            somac_batch_lane *l = &lane[j];
            somac *s = ctx[k];
            somac_state *st = &a->state[t - 2];
            somac__problem p = {.s = s, .kind = SOMAC__ADVANCE, .t = t, .kb = kbp[k],
                                .gamma = l->gamma, .target = {l->target[0], l->target[1]}};
            st->stats = l->stats;
            if (l->stats.status != SOMAC_OK) {
                char what[80];
                snprintf(what, sizeof what, "advance toward gamma = %.4g deg: state t = %d",
                         l->gamma * 180.0 / M_PI, t);
                a->status = somac__stage_fail(s, &p, &st->stats, what);
                live[k] = 0;
                if (first_fail == SOMAC_OK)
                    first_fail = a->status;
                continue;
            }
            if (t == 2)
                somac__lumen_target(s, st, a->target);
            a->pivot[t - 2][0] = st->pos[t - 1][0];
            a->pivot[t - 2][1] = st->pos[t - 1][1];
        }
    }
    for (int k = 0; k < K; k++) {
        somac_advance *a = &out[k];
        if (!live[k])
            continue;
        somac_pivot_errors(a->segments - 1, (const double (*)[2])a->pivot, &a->sigma, &a->dmax);
        a->status = SOMAC_OK;
        somac__ok(ctx[k]);
    }
    free(lane);
    free(idx);
    free(kb);
    free(live);
    free(sto);
    free(kbp);
    return first_fail;
}
