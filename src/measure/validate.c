/* validate.c -- the model against registered measurements (Section VI-B, C):
 * shape errors per (theta, t, trial), steering-pivot errors and tip errors
 * per gamma over trials.  Calibration is calibrate.c. */
#include <stdlib.h>
#include <string.h>

#include "measure_impl.h"

static void stat_of(const double *v, int n, somac_stat *s)
{
    somac__mean_sd(v, n, &s->mean, &s->sd);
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

/* Items 0..n-1 grouped by key: group[j], and per group a list in item
 * order (head, next; -1 ends).  One pass over an index: linear in n. */
typedef struct {
    int ngroups;
    int *group, *head, *tail, *next;
    somac__index ix;
} grouping;

static void grouping_free(grouping *g)
{
    free(g->group);
    free(g->head);
    free(g->tail);
    free(g->next);
    somac__index_free(&g->ix);
}

static int grouping_init(grouping *g, int n)
{
    memset(g, 0, sizeof *g);
    size_t k = (size_t)(n > 0 ? n : 1);
    g->group = malloc(k * sizeof(int));
    g->head = malloc(k * sizeof(int));
    g->tail = malloc(k * sizeof(int));
    g->next = malloc(k * sizeof(int));
    if (!g->group || !g->head || !g->tail || !g->next || somac__index_init(&g->ix, n)) {
        grouping_free(g);
        return SOMAC_ENOMEM;
    }
    return SOMAC_OK;
}

/* Put item j (items added in increasing order) into the group of key. */
static int grouping_add(grouping *g, int j, const somac__ckey *key)
{
    int k = somac__index_get(&g->ix, key, g->ngroups);
    if (k == g->ngroups) {
        g->ngroups++;
        g->head[k] = j;
    } else {
        g->next[g->tail[k]] = j;
    }
    g->tail[k] = j;
    g->next[j] = -1;
    return g->group[j] = k;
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
    grouping gs, gp, gt;
    if (grouping_init(&gs, m->n))
        goto fail;
    if (grouping_init(&gp, m->n)) {
        grouping_free(&gs);
        goto fail;
    }
    if (grouping_init(&gt, m->n)) {
        grouping_free(&gs);
        grouping_free(&gp);
        goto fail;
    }
    for (int j = 0; j < m->n; j++) {
        const somac_capture *c = &m->cap[j];
        v->sample_error[j] = -1;
        if (c->experiment != SOMAC_EXP_SHAPE)
            continue;
        somac__ckey key = {SOMAC_EXP_SHAPE, c->angle, c->t, 0};
        int g = grouping_add(&gs, j, &key);
        v->groups[g].theta = c->angle;
        v->groups[g].t = c->t;
    }
    v->ngroups = gs.ngroups;
    for (int g = 0; g < v->ngroups; g++) {
        somac_state st;
        int ok = somac_shape_state(s, v->groups[g].theta, v->groups[g].t, &st) == SOMAC_OK;
        int k = 0;
        for (int j = gs.head[g]; j >= 0; j = gs.next[j]) {
            const somac_capture *c = &m->cap[j];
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

    /* pivot trials: per gamma, per trial the pivots over t, the tip vs the
     * model; trials (gamma, trial) grouped into their gamma (gp, of trial
     * groups) and captures into their trial (gt) */
    double *sg = tmp + m->n, *dm = tmp + 2 * m->n;
    int nall = 0;
    double *tips = malloc(sizeof(double) * (size_t)(m->n + 1));
    somac_stat *acc[3] = {&v->sigma, &v->dmax, &v->tip};
    double *pooled[3];
    pooled[0] = malloc(sizeof(double) * (size_t)(m->n + 1));
    pooled[1] = malloc(sizeof(double) * (size_t)(m->n + 1));
    pooled[2] = malloc(sizeof(double) * (size_t)(m->n + 1));
    if (!tips || !pooled[0] || !pooled[1] || !pooled[2]) {
        free(tips);
        for (int q = 0; q < 3; q++)
            free(pooled[q]);
        grouping_free(&gs);
        grouping_free(&gp);
        grouping_free(&gt);
        goto fail;
    }
    for (int j = 0; j < m->n; j++) {
        const somac_capture *c = &m->cap[j];
        if (c->experiment != SOMAC_EXP_PIVOT)
            continue;
        somac__ckey tkey = {SOMAC_EXP_PIVOT, c->angle, 0, c->trial};
        int ntr0 = gt.ngroups, tr = grouping_add(&gt, j, &tkey);
        if (tr == ntr0) { /* a new trial: into its gamma */
            somac__ckey gkey = {SOMAC_EXP_PIVOT, c->angle, 0, 0};
            int g = grouping_add(&gp, tr, &gkey);
            v->pivot[g].gamma = c->angle;
        }
    }
    v->npivot = gp.ngroups;
    for (int g = 0; g < v->npivot; g++) {
        double gamma = v->pivot[g].gamma;
        int model_ok = somac_advance_gamma(s, gamma, adv) == SOMAC_OK;
        int ntr = 0;
        /* each trial of this gamma */
        for (int tr = gp.head[g]; tr >= 0; tr = gp.next[tr]) {
            double piv[SOMAC_MAX_SEGMENTS][2], tip = 0;
            int np = 0;
            for (int q = gt.head[tr]; q >= 0; q = gt.next[q]) {
                const somac_capture *d = &m->cap[q];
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
    grouping_free(&gs);
    grouping_free(&gp);
    grouping_free(&gt);
    for (int q = 0; q < 3; q++) {
        stat_of(pooled[q], nall, acc[q]);
        free(pooled[q]);
    }
    free(tips);
    free(tmp);
    free(adv);
    /* the statistics reach the report: finite, or no result */
    double check[] = {v->registration_rmse, v->shape.mean, v->shape.sd, v->sigma.mean,
                      v->sigma.sd, v->dmax.mean, v->dmax.sd, v->tip.mean, v->tip.sd};
    for (size_t i = 0; i < sizeof check / sizeof check[0]; i++)
        if (!isfinite(check[i])) {
            somac_validation_free(v);
            return somac__fail(s, SOMAC_EINVAL, "the errors are not finite (coordinates too "
                                                "large for the model's units)");
        }
    *out = v;
    return somac__ok(s);
fail:
    free(tmp);
    free(adv);
    somac_validation_free(v);
    return somac__fail(s, rc, "out of memory");
}
