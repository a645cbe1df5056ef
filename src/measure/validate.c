/* validate.c -- the model against registered measurements (Section VI-B, C):
 * shape errors per (theta, t, trial), steering-pivot errors and tip errors
 * per gamma over trials.  Calibration is calibrate.c. */
#include <stdlib.h>

#include "measure_impl.h"

static void stat_of(const double *v, int n, somac_stat *s)
{
    double m = 0, ss = 0;
    for (int i = 0; i < n; i++)
        m += v[i] / n;
    for (int i = 0; i < n; i++)
        ss += (v[i] - m) * (v[i] - m);
    s->mean = n ? m : 0;
    s->sd = n > 1 ? sqrt(ss / (n - 1)) : 0;
    s->n = n;
}

void somac_validation_free(somac_validation *v)
{
    if (v) {
        free(v->sample_error);
        free(v->groups);
        free(v->pivot);
        free(v);
    }
}

static double shape_rmse(const somac_capture *c, const somac_state *st)
{
    double ss = 0;
    for (int i = 0; i <= c->t; i++) {
        double dy = c->yz[i][0] - st->pos[i][0], dz = c->yz[i][1] - st->pos[i][1];
        ss += dy * dy + dz * dz;
    }
    return sqrt(ss / (c->t + 1));
}

int somac_validate(somac *s, const somac_measurements *m, somac_validation **out)
{
    *out = NULL;
    if (!s->valid)
        return SOMAC_EINVAL;
    int N = s->d.segments, rc = SOMAC_ENOMEM;
    for (int j = 0; j < m->n; j++)
        if (m->cap[j].t > N || (m->cap[j].experiment == SOMAC_EXP_PIVOT && m->cap[j].t < 2))
            return somac__fail(s, SOMAC_EINVAL,
                               "line %d: t = %d does not fit the design's %d segments%s",
                               m->cap[j].line, m->cap[j].t, N,
                               m->cap[j].experiment == SOMAC_EXP_PIVOT ? " (pivot trials: 2..N)" : "");
    somac_validation *v = calloc(1, sizeof *v);
    double *tmp = malloc(sizeof(double) * (size_t)(3 * m->n + 1));
    somac_advance *adv = malloc(sizeof *adv);
    if (!v || !tmp || !adv)
        goto fail;
    v->sample_error = malloc(sizeof(double) * (size_t)m->n);
    v->groups = calloc((size_t)m->n, sizeof *v->groups);
    v->pivot = calloc((size_t)m->n, sizeof *v->pivot);
    if (!v->sample_error || !v->groups || !v->pivot)
        goto fail;
    double rs = 0;
    int rn = 0;
    for (int j = 0; j < m->n; j++)
        if (!m->cap[j].reference) {
            rs += m->cap[j].reg_rmse;
            rn++;
        }
    v->registration_rmse = rn ? rs / rn : 0;

    /* shape trials: one forward solve per (theta, t) */
    int ns = 0;
    for (int j = 0; j < m->n; j++) {
        const somac_capture *c = &m->cap[j];
        v->sample_error[j] = -1;
        if (c->experiment != SOMAC_EXP_SHAPE)
            continue;
        int g;
        for (g = 0; g < v->ngroups; g++)
            if (v->groups[g].theta == c->angle && v->groups[g].t == c->t)
                break;
        if (g == v->ngroups) {
            v->groups[g].theta = c->angle;
            v->groups[g].t = c->t;
            v->ngroups++;
        }
    }
    for (int g = 0; g < v->ngroups; g++) {
        somac_state st;
        int ok = somac_shape(s, v->groups[g].theta, v->groups[g].t, &st) == SOMAC_OK;
        int k = 0;
        for (int j = 0; j < m->n; j++) {
            const somac_capture *c = &m->cap[j];
            if (c->experiment != SOMAC_EXP_SHAPE || c->angle != v->groups[g].theta
                || c->t != v->groups[g].t)
                continue;
            if (!ok) {
                v->failed++;
                continue;
            }
            v->sample_error[j] = shape_rmse(c, &st);
            tmp[k++] = v->sample_error[j];
            ns++;
        }
        stat_of(tmp, k, &v->groups[g].error);
    }
    v->nsamples = ns;
    int k = 0;
    for (int j = 0; j < m->n; j++)
        if (v->sample_error[j] >= 0)
            tmp[k++] = v->sample_error[j];
    stat_of(tmp, k, &v->shape);

    /* pivot trials: per gamma, per trial the pivots over t, the tip vs the model */
    double *sg = tmp + m->n, *dm = tmp + 2 * m->n;
    int nall = 0;
    double *tips = malloc(sizeof(double) * (size_t)(m->n + 1));
    if (!tips)
        goto fail;
    for (int j = 0; j < m->n; j++) {
        const somac_capture *c = &m->cap[j];
        if (c->experiment != SOMAC_EXP_PIVOT)
            continue;
        int g;
        for (g = 0; g < v->npivot; g++)
            if (v->pivot[g].gamma == c->angle)
                break;
        if (g < v->npivot)
            continue;
        v->pivot[v->npivot++].gamma = c->angle;
    }
    somac_stat *acc[3] = {&v->sigma, &v->dmax, &v->tip};
    double *pooled[3];
    pooled[0] = malloc(sizeof(double) * (size_t)(m->n + 1));
    pooled[1] = malloc(sizeof(double) * (size_t)(m->n + 1));
    pooled[2] = malloc(sizeof(double) * (size_t)(m->n + 1));
    if (!pooled[0] || !pooled[1] || !pooled[2]) {
        free(tips);
        for (int q = 0; q < 3; q++)
            free(pooled[q]);
        goto fail;
    }
    for (int g = 0; g < v->npivot; g++) {
        double gamma = v->pivot[g].gamma;
        int model_ok = somac_advance_gamma(s, gamma, adv) == SOMAC_OK;
        int ntr = 0;
        /* each trial of this gamma */
        for (int j = 0; j < m->n; j++) {
            const somac_capture *c = &m->cap[j];
            if (c->experiment != SOMAC_EXP_PIVOT || c->angle != gamma)
                continue;
            int first = 1;
            for (int q = 0; q < j; q++)
                if (m->cap[q].experiment == SOMAC_EXP_PIVOT && m->cap[q].angle == gamma
                    && m->cap[q].trial == c->trial)
                    first = 0;
            if (!first)
                continue;
            double piv[SOMAC_MAX_SEGMENTS][2], tip = 0;
            int np = 0;
            for (int q = 0; q < m->n; q++) {
                const somac_capture *d = &m->cap[q];
                if (d->experiment != SOMAC_EXP_PIVOT || d->angle != gamma || d->trial != c->trial)
                    continue;
                piv[np][0] = d->yz[d->t - 1][0];
                piv[np][1] = d->yz[d->t - 1][1];
                if (model_ok) {
                    const double *p1 = adv->state[d->t - 2].pos[0];
                    tip += hypot(d->yz[0][0] - p1[0], d->yz[0][1] - p1[1]);
                }
                np++;
            }
            if (np < 2)
                continue; /* one length: no pivot motion to measure */
            double sgm, dmx;
            somac_pivot_errors(np, (const double (*)[2])piv, &sgm, &dmx);
            sg[ntr] = sgm;
            dm[ntr] = dmx;
            tips[ntr] = tip / np;
            pooled[0][nall] = sgm;
            pooled[1][nall] = dmx;
            pooled[2][nall] = tip / np;
            nall++;
            ntr++;
        }
        stat_of(sg, ntr, &v->pivot[g].sigma);
        stat_of(dm, ntr, &v->pivot[g].dmax);
        if (model_ok)
            stat_of(tips, ntr, &v->pivot[g].tip);
        else
            v->failed++;
    }
    for (int q = 0; q < 3; q++) {
        stat_of(pooled[q], nall, acc[q]);
        free(pooled[q]);
    }
    free(tips);
    free(tmp);
    free(adv);
    *out = v;
    return somac__ok(s);
fail:
    free(tmp);
    free(adv);
    somac_validation_free(v);
    return somac__fail(s, rc, "out of memory");
}
