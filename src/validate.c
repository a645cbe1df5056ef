/* validate.c -- the model against registered measurements (Section VI-B, C):
 * shape errors per (theta, t, trial), steering-pivot errors and tip errors
 * per gamma over trials; and calibration of the model (beyond the paper):
 * scales on the remanence and the spring stiffnesses, optionally a field-angle
 * offset, fitted to the shapes by nonlinear least squares. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_blas.h>
#include <gsl/gsl_multifit_nlinear.h>

#include "somac_internal.h"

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
        int ok = somac_shape(s, v->groups[g].theta, v->groups[g].t, &st) == SOMAC_OK;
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

/* ---- calibration ---------------------------------------------------------- */

typedef struct {
    const somac *s;
    const somac_measurements *m;
    const double *kb;
    int fit_offset;
    int fix_m;          /* remanence scale held at 1 */
    int nshape;
    int nkeys;          /* distinct (theta, t) of the shape captures */
    int *key;           /* per capture: its (theta, t), -1 for pivot trials */
    int *key_capture;   /* per key: the first capture with it */
    somac_state *state; /* per key: the model shape of this evaluation */
} cal_ctx;

#define BOUND 3.0 /* |log scale| < 3: scales between 0.05 and 20 */

/* A trial point outside the domain (or without a model shape) gets large
 * residuals: GSL's driver does not retry a step whose function evaluation
 * fails, it overwrites the error, so the trust region must see a worse cost
 * and shrink instead. */
static int penalty(gsl_vector *f)
{
    gsl_vector_set_all(f, 1.0); /* 1 m per coordinate: far worse than any shape */
    return GSL_SUCCESS;
}

/* residuals: measured - model (y, z) for every magnet of every shape capture */
static int cal_f(const gsl_vector *x, void *data, gsl_vector *f)
{
    const cal_ctx *c = data;
    const somac_design *d0 = &c->s->d;
    somac_design d = *d0;
    /* x = (log ratio, log remanence scale[, offset]): the ratio remanence /
     * stiffness is what the field torque sees, so it is one coordinate and the
     * weakly determined remanence scale the other */
    double lr = gsl_vector_get(x, 0), lm = c->fix_m ? 0.0 : gsl_vector_get(x, 1);
    double dth = c->fit_offset ? gsl_vector_get(x, c->fix_m ? 1 : 2) : 0.0;
    if (!(fabs(lr) < BOUND) || !(fabs(lm) < BOUND) || !(fabs(dth) < 0.5))
        return penalty(f);
    double sm = exp(lm), sk = exp(lm - lr);
    d.remanence *= sm;
    if (!(d.remanence <= 2.5))
        return penalty(f);
    d.n_stiffness = d.segments;
    for (int i = 0; i < d.segments; i++)
        d.stiffness[i] = c->kb[i] * sk;
    somac ctx;
    somac__init(&ctx, &d);
    if (!ctx.valid)
        return penalty(f);
    ctx.opts = c->s->opts;
    for (int k = 0; k < c->nkeys; k++) { /* each (theta, t) once */
        const somac_capture *ck = &c->m->cap[c->key_capture[k]];
        if (somac_shape(&ctx, ck->angle + dth, ck->t, &c->state[k]) != SOMAC_OK)
            return penalty(f);
    }
    size_t r = 0;
    for (int j = 0; j < c->m->n; j++) {
        const somac_capture *cj = &c->m->cap[j];
        if (c->key[j] < 0)
            continue;
        const somac_state *st = &c->state[c->key[j]];
        for (int i = 0; i <= cj->t; i++) {
            gsl_vector_set(f, r++, cj->yz[i][0] - st->pos[i][0]);
            gsl_vector_set(f, r++, cj->yz[i][1] - st->pos[i][1]);
        }
    }
    return GSL_SUCCESS;
}

static double mean_error(const cal_ctx *c, const gsl_vector *x, gsl_vector *f)
{
    cal_f(x, (void *)c, f); /* a penalty reads as a 1 m error */
    size_t r = 0;
    double sum = 0;
    for (int j = 0; j < c->m->n; j++) {
        const somac_capture *cj = &c->m->cap[j];
        if (cj->experiment != SOMAC_EXP_SHAPE)
            continue;
        double ss = 0;
        for (int i = 0; i <= cj->t; i++, r += 2)
            ss += gsl_vector_get(f, r) * gsl_vector_get(f, r)
                  + gsl_vector_get(f, r + 1) * gsl_vector_get(f, r + 1);
        sum += sqrt(ss / (cj->t + 1));
    }
    return sum / c->nshape;
}

/* One least-squares fit; writes the scales and errors into out. */
static int fit(somac *s, cal_ctx *c, size_t n, somac_calibration *out)
{
    size_t p = 1 + !c->fix_m + (size_t)c->fit_offset;
    gsl_multifit_nlinear_fdf fdf = {cal_f, NULL, NULL, n, p, c, 0, 0, 0};
    gsl_multifit_nlinear_parameters prm = gsl_multifit_nlinear_default_parameters();
    prm.solver = gsl_multifit_nlinear_solver_svd; /* the scales are nearly collinear */
    gsl_multifit_nlinear_workspace *w =
        gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &prm, n, p);
    gsl_vector *x0 = gsl_vector_alloc(p), *f = gsl_vector_alloc(n);
    gsl_matrix *cov = gsl_matrix_alloc(p, p);
    int rc = SOMAC_ENOMEM, info;
    if (!w || !x0 || !f || !cov)
        goto done;
    gsl_vector_set_all(x0, 0.0); /* the nominal design: scales 1, no offset */
    rc = SOMAC_ENOCONV;
    if (gsl_multifit_nlinear_init(x0, &fdf, w) != GSL_SUCCESS) {
        somac__fail(s, rc, "calibration: cannot start");
        goto done;
    }
    int st = gsl_multifit_nlinear_driver(500, 1e-9, 1e-10, 1e-12, NULL, NULL, &info, w);
    out->iterations += (int)gsl_multifit_nlinear_niter(w);
    if (st != GSL_SUCCESS) {
        somac__fail(s, rc, "calibration did not converge after %d iterations (%s)",
                    out->iterations, gsl_strerror(st));
        goto done;
    }
    const gsl_vector *x = gsl_multifit_nlinear_position(w);
    gsl_matrix *J = gsl_multifit_nlinear_jac(w);
    gsl_multifit_nlinear_covar(J, 0.0, cov);
    double chisq;
    gsl_blas_ddot(gsl_multifit_nlinear_residual(w), gsl_multifit_nlinear_residual(w), &chisq);
    double s2 = chisq / (double)(n - p);
    /* back from (log r, log m) by the delta method: m = e^lm, k = e^(lm - lr) */
    double lr = gsl_vector_get(x, 0), lm = c->fix_m ? 0.0 : gsl_vector_get(x, 1);
    double vrr = s2 * gsl_matrix_get(cov, 0, 0);
    double vmm = c->fix_m ? 0.0 : s2 * gsl_matrix_get(cov, 1, 1);
    double vrm = c->fix_m ? 0.0 : s2 * gsl_matrix_get(cov, 0, 1);
    out->ratio = exp(lr);
    out->remanence_scale = exp(lm);
    out->stiffness_scale = exp(lm - lr);
    out->ratio_se = out->ratio * sqrt(vrr);
    out->remanence_se = out->remanence_scale * sqrt(vmm);
    double vk = vmm + vrr - 2 * vrm; /* var(lm - lr) */
    out->stiffness_se = out->stiffness_scale * sqrt(fmax(vk, 0.0));
    out->correlation = c->fix_m ? 0.0 : (vmm - vrm) / sqrt(vmm * fmax(vk, 1e-300));
    if (c->fit_offset) {
        size_t io = c->fix_m ? 1 : 2;
        out->theta_offset = gsl_vector_get(x, io);
        out->theta_offset_se = sqrt(s2 * gsl_matrix_get(cov, io, io));
    }
    out->remanence_fixed = c->fix_m;
    out->error_after = mean_error(c, x, f);
    /* a scale on the edge of its range is no minimum: the caller refits */
    rc = fabs(lr) > 0.999 * BOUND || fabs(lm) > 0.999 * BOUND ? SOMAC_EDESIGN : SOMAC_OK;
    if (rc == SOMAC_OK && !(isfinite(out->error_after) && isfinite(out->ratio_se)
                            && isfinite(out->remanence_se) && isfinite(out->stiffness_se))) {
        rc = SOMAC_ENOCONV;
        somac__fail(s, rc, "calibration: the fit is degenerate");
    }
done:
    if (rc == SOMAC_ENOMEM)
        somac__fail(s, rc, "out of memory");
    gsl_multifit_nlinear_free(w);
    gsl_vector_free(x0);
    gsl_vector_free(f);
    gsl_matrix_free(cov);
    return rc;
}

int somac_calibrate(somac *s, const somac_measurements *m, int fit_offset,
                    somac_calibration *out)
{
    memset(out, 0, sizeof *out);
    out->status = SOMAC_EINVAL;
    out->fit_offset = fit_offset;
    if (!s->valid)
        return SOMAC_EINVAL;
    double kb[SOMAC_MAX_SEGMENTS];
    int rc = somac_stiffness(s, kb);
    if (rc)
        return out->status = rc;
    size_t n = 0;
    int nshape = 0;
    for (int j = 0; j < m->n; j++)
        if (m->cap[j].experiment == SOMAC_EXP_SHAPE) {
            if (m->cap[j].t > s->d.segments)
                return out->status = somac__fail(s, SOMAC_EINVAL, "line %d: t = %d exceeds N = %d",
                                                 m->cap[j].line, m->cap[j].t, s->d.segments);
            n += 2 * (size_t)(m->cap[j].t + 1);
            nshape++;
        }
    if (n <= 3)
        return out->status = somac__fail(s, SOMAC_EINVAL,
                                         "calibration needs shape trials (experiment theta)");
    cal_ctx c = {s, m, kb, fit_offset, 0, nshape, 0, NULL, NULL, NULL};
    c.key = malloc(sizeof(int) * (size_t)m->n);
    c.key_capture = malloc(sizeof(int) * (size_t)m->n);
    c.state = malloc(sizeof(somac_state) * (size_t)m->n);
    gsl_vector *x0 = gsl_vector_calloc(3), *f = gsl_vector_alloc(n);
    rc = SOMAC_ENOMEM;
    if (!c.key || !c.key_capture || !c.state || !x0 || !f) {
        somac__fail(s, rc, "out of memory");
        goto done;
    }
    somac__index ix = {0};
    if (somac__index_init(&ix, m->n)) {
        somac__fail(s, rc, "out of memory");
        goto done;
    }
    for (int j = 0; j < m->n; j++) { /* each (theta, t) once, by an index */
        const somac_capture *cj = &m->cap[j];
        c.key[j] = -1;
        if (cj->experiment != SOMAC_EXP_SHAPE)
            continue;
        somac__ckey key = {SOMAC_EXP_SHAPE, cj->angle, cj->t, 0};
        int k = somac__index_get(&ix, &key, c.nkeys);
        if (k == c.nkeys)
            c.key_capture[c.nkeys++] = j;
        c.key[j] = k;
    }
    somac__index_free(&ix);
    out->error_before = mean_error(&c, x0, f);
    rc = SOMAC_ENOCONV;
    if (!isfinite(out->error_before) || out->error_before >= 0.5) {
        somac__fail(s, rc, "calibration: the nominal model has no shape for some trial");
        goto done;
    }
    rc = fit(s, &c, n, out);
    if (rc == SOMAC_EDESIGN) { /* the scales ran apart to a bound: fit the ratio only */
        c.fix_m = 1;
        rc = fit(s, &c, n, out);
        if (rc == SOMAC_EDESIGN) {
            rc = SOMAC_ENOCONV;
            somac__fail(s, rc, "calibration: the remanence/stiffness ratio runs to the edge "
                               "of its range (0.05..20); the model does not fit these shapes");
        }
    }
    if (rc == SOMAC_OK)
        somac__ok(s);
done:
    out->status = rc;
    free(c.key);
    free(c.key_capture);
    free(c.state);
    gsl_vector_free(x0);
    gsl_vector_free(f);
    return rc;
}
