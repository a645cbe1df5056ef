/* calibrate.c -- calibration of the model (beyond the paper): scales on the
 * remanence and the spring stiffnesses, optionally a field-angle offset,
 * fitted to the registered shapes by nonlinear least squares. */
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_blas.h>
#include <gsl/gsl_multifit_nlinear.h>

#include "measure_impl.h"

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
        if (somac_shape_state(&ctx, ck->angle + dth, ck->t, &c->state[k]) != SOMAC_OK)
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
    int rc = somac_kb(s, kb);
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
