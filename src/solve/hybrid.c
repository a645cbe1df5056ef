/* hybrid.c -- the fallback after a failed Newton: GSL's hybridsj (Powell's
 * hybrid method with the analytic Jacobian).  Unlike Newton it is unbounded
 * and allocates its workspace per call. */
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_multiroots.h>

#include "solve_impl.h"

/* GSL adaptors for the fallback. */
struct gsl_ctx {
    const somac__problem *p;
    int evals;
};

static int g_f(const gsl_vector *x, void *v, gsl_vector *f)
{
    struct gsl_ctx *c = v;
    c->evals++;
    return somac__residual(c->p, x->data, f->data, NULL) ? GSL_EBADFUNC : GSL_SUCCESS;
}

static int g_fdf(const gsl_vector *x, void *v, gsl_vector *f, gsl_matrix *J)
{
    struct gsl_ctx *c = v;
    int n = somac__problem_size(c->p);
    double Jb[SOMAC__NMAX * SOMAC__NMAX];
    c->evals++;
    if (somac__residual(c->p, x->data, f->data, Jb))
        return GSL_EBADFUNC;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            gsl_matrix_set(J, (size_t)i, (size_t)j, Jb[(size_t)i * n + j]);
    return GSL_SUCCESS;
}

static int g_df(const gsl_vector *x, void *v, gsl_matrix *J)
{
    double f[SOMAC__NMAX];
    gsl_vector_view fv = gsl_vector_view_array(f, J->size1);
    return g_fdf(x, v, &fv.vector, J);
}

int somac__hybrid(const somac__problem *p, double *x, somac_stats *st)
{
    int n = somac__problem_size(p);
    struct gsl_ctx c = {p, 0};
    gsl_multiroot_function_fdf fn = {g_f, g_df, g_fdf, (size_t)n, &c};
    gsl_multiroot_fdfsolver *sv =
        gsl_multiroot_fdfsolver_alloc(gsl_multiroot_fdfsolver_hybridsj, (size_t)n);
    if (!sv)
        return SOMAC_ENOMEM;
    gsl_vector_view xv = gsl_vector_view_array(x, (size_t)n);
    int rc = SOMAC_ENOCONV;
    if (gsl_multiroot_fdfsolver_set(sv, &fn, &xv.vector) == GSL_SUCCESS) {
        for (int it = 0; it < 4 * p->s->opts.max_iter; it++) {
            st->iterations++;
            if (gsl_multiroot_fdfsolver_iterate(sv) != GSL_SUCCESS)
                break;
            if (gsl_multiroot_test_residual(sv->f, p->s->opts.ftol) == GSL_SUCCESS) {
                rc = SOMAC_OK;
                break;
            }
        }
        memcpy(x, sv->x->data, sizeof(double) * (size_t)n);
        /* hybridsj is unbounded: accept a root that sits on a bound up to
         * rounding, reject one that is really outside (the final check()). */
        double lo[SOMAC__NMAX], hi[SOMAC__NMAX];
        somac__bounds(p, lo, hi);
        for (int i = 0; i < n; i++)
            if (x[i] > lo[i] - 1e-12 && x[i] < hi[i] + 1e-12)
                x[i] = fmin(fmax(x[i], lo[i]), hi[i]);
    }
    st->evaluations += c.evals;
    gsl_multiroot_fdfsolver_free(sv);
    return rc;
}
