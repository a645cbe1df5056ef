/* batch_advance.c -- somac_batch_advance(): advancement (Section IV-A) toward
 * many directions at once, each stage t solved for all directions side by
 * side by somac_batch_stage().  The steps per direction are advance.c's:
 * the start value of eq. (13), the lumen centre from state 2 (eq. 12), the
 * wrapped theta, the state and the pivot errors of eqs. (14)-(15). */
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis_impl.h"
#include "somac/batch.h"

int somac_batch_advance(somac *s, int K, const double *gamma, somac_advance *out)
{
    if (!s->valid || K < 0 || (K > 0 && (!gamma || !out)))
        return SOMAC_EINVAL;
    for (int k = 0; k < K; k++) {
        memset(&out[k], 0, offsetof(somac_advance, state));
        out[k].status = SOMAC_EINVAL;
        if (!isfinite(gamma[k]) || gamma[k] < 0.0 || gamma[k] > M_PI)
            return somac__fail(s, SOMAC_EINVAL, "gamma = %g rad is outside 0..pi (0..180 deg)",
                               gamma[k]);
    }
    double kb[SOMAC_MAX_SEGMENTS];
    int rc = somac__check_reach(s);
    if (rc == SOMAC_OK)
        rc = somac_stiffness(s, kb);
    if (rc != SOMAC_OK) {
        for (int k = 0; k < K; k++)
            out[k].status = rc;
        return rc;
    }
    if (K == 0)
        return somac__ok(s);
    somac_batch_lane *lane = malloc(sizeof *lane * (size_t)K);
    int *idx = malloc(sizeof *idx * (size_t)K); /* lane -> direction */
    if (!lane || !idx) {
        free(lane);
        free(idx);
        return somac__fail(s, SOMAC_ENOMEM, "out of memory for %d directions", K);
    }
    const somac_design *d = &s->d;
    int N = d->segments, first_fail = SOMAC_OK;
    double gmax = 2.0 * d->design_angle;
    for (int k = 0; k < K; k++) {
        out[k].gamma = gamma[k];
        out[k].segments = N;
    }
    for (int t = 2; t <= N; t++) {
        int L = 0;
        for (int k = 0; k < K; k++) {
            if (t > 2 && out[k].status != SOMAC_EINVAL)
                continue; /* failed at an earlier stage */
            somac_batch_lane *l = &lane[L];
            *l = (somac_batch_lane){.s = s, .kb = kb, .gamma = gamma[k],
                                    .target = {out[k].target[0], out[k].target[1]}};
            if (t == 2) {
                l->x[0] = gamma[k] + d->beta * gamma[k] / gmax;
                l->x[1] = l->x[2] = 0.5 * gamma[k];
            } else {
                const somac_state *prev = &out[k].state[t - 3];
                l->x[0] = prev->theta;
                l->x[1] = SOMAC__DELTA;
                for (int i = 0; i < t - 1; i++)
                    l->x[2 + i] = prev->alpha[i];
            }
            idx[L++] = k;
        }
        if (L == 0)
            break;
        somac_batch_stage(SOMAC_BATCH_ADVANCE, t, L, lane);
        for (int j = 0; j < L; j++) {
            somac_advance *a = &out[idx[j]];
            somac_batch_lane *l = &lane[j];
            somac_state *st = &a->state[t - 2];
            memset(st, 0, sizeof *st);
            somac__problem p = {.s = s, .kind = SOMAC__ADVANCE, .t = t, .kb = kb,
                                .gamma = l->gamma, .target = {l->target[0], l->target[1]}};
            if (l->stats.status == SOMAC_OK) {
                double theta, alpha[SOMAC__NMAX];
                l->x[0] = somac_wrap_theta(l->x[0]);
                somac__unpack(&p, l->x, &theta, alpha);
                somac__fill_state(s, t, theta, alpha, st);
            }
            st->stats = l->stats;
            if (l->stats.status != SOMAC_OK) {
                char what[80];
                snprintf(what, sizeof what, "advance toward gamma = %.4g deg: state t = %d",
                         l->gamma * 180.0 / M_PI, t);
                a->status = somac__stage_fail(s, &p, &st->stats, what);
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
        if (a->status != SOMAC_EINVAL)
            continue;
        somac_pivot_errors(N - 1, (const double (*)[2])a->pivot, &a->sigma, &a->dmax);
        a->status = SOMAC_OK;
    }
    free(lane);
    free(idx);
    return first_fail == SOMAC_OK ? somac__ok(s) : first_fail;
}
