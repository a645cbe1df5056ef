/* solve.c -- the equilibrium solver: damped Newton with the analytic Jacobian,
 * kept inside the bounds by projection, with GSL's hybridsj as fallback.
 *
 * Newton allocates nothing: the residual and Jacobian live in stack arrays and
 * each step is solved in place by somac__dense_solve() (Gaussian elimination
 * with partial pivoting); GSL is used only by the hybridsj fallback, which
 * allocates its workspace per call.  Success is declared only after the
 * residual is re-evaluated at the returned point and found below ftol with
 * every unknown inside its bounds.
 */
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_multiroots.h>

#include "somac_internal.h"

static void clamp(int n, double *x, const double *lo, const double *hi)
{
    for (int i = 0; i < n; i++)
        x[i] = fmin(fmax(x[i], lo[i]), hi[i]);
}

static double sumsq(int n, const double *F)
{
    double s = 0.0;
    for (int i = 0; i < n; i++)
        s += F[i] * F[i];
    return s;
}

static double maxabs(int n, const double *F)
{
    double m = 0.0;
    for (int i = 0; i < n; i++)
        m = fmax(m, fabs(F[i]));
    return m;
}

/* Solve A dx = -F by Gaussian elimination with partial pivoting, A (n x n,
 * row-major) overwritten.  For the 3..33 unknowns here this is several times
 * faster than gsl_linalg_LU_decomp/solve on views, whose per-column BLAS calls
 * dominate at this size (tests/test_model.c checks it against GSL's LU). */
int somac__dense_solve(int n, double *A, const double *F, double *dx)
{
    double b[SOMAC__NMAX];
    for (int i = 0; i < n; i++)
        b[i] = -F[i];
    for (int k = 0; k < n; k++) {
        int p = k;
        double big = fabs(A[(size_t)k * n + k]);
        for (int i = k + 1; i < n; i++) {
            double v = fabs(A[(size_t)i * n + k]);
            if (v > big) {
                big = v;
                p = i;
            }
        }
        if (!(big > 0.0))
            return -1; /* singular (or NaN) */
        if (p != k) {
            for (int j = k; j < n; j++) {
                double tmp = A[(size_t)k * n + j];
                A[(size_t)k * n + j] = A[(size_t)p * n + j];
                A[(size_t)p * n + j] = tmp;
            }
            double tmp = b[k];
            b[k] = b[p];
            b[p] = tmp;
        }
        const double *rk = A + (size_t)k * n;
        double inv = 1.0 / rk[k];
        for (int i = k + 1; i < n; i++) {
            double *ri = A + (size_t)i * n;
            double m = ri[k] * inv;
            if (m == 0.0)
                continue;
            for (int j = k + 1; j < n; j++)
                ri[j] -= m * rk[j];
            b[i] -= m * b[k];
        }
    }
    for (int i = n - 1; i >= 0; i--) {
        const double *ri = A + (size_t)i * n;
        double v = b[i];
        for (int j = i + 1; j < n; j++)
            v -= ri[j] * dx[j];
        dx[i] = v / ri[i];
        if (!isfinite(dx[i]))
            return -1;
    }
    return 0;
}

static int newton(const somac__problem *p, double *x, somac_stats *st)
{
    const somac_solver_opts *o = &p->s->opts;
    int n = somac__problem_size(p);
    double lo[SOMAC__NMAX], hi[SOMAC__NMAX];
    double F[SOMAC__NMAX], J[SOMAC__NMAX * SOMAC__NMAX];
    double Ft[SOMAC__NMAX], Jt[SOMAC__NMAX * SOMAC__NMAX];
    double dx[SOMAC__NMAX], xt[SOMAC__NMAX];

    somac__bounds(p, lo, hi);
    clamp(n, x, lo, hi);
    st->evaluations++;
    if (somac__residual(p, x, F, J) != 0)
        return SOMAC_ENOCONV;
    for (int it = 0; it < o->max_iter; it++) {
        st->residual = maxabs(n, F); /* F is evaluated at the current x */
        if (st->residual <= o->ftol)
            return SOMAC_OK;
        double f2 = sumsq(n, F);
        if (somac__dense_solve(n, J, F, dx) != 0)
            return SOMAC_ENOCONV;
        st->iterations++;
        double lambda = 1.0;
        for (;;) {
            for (int i = 0; i < n; i++)
                xt[i] = x[i] + lambda * dx[i];
            clamp(n, xt, lo, hi);
            st->evaluations++;
            if (somac__residual(p, xt, Ft, Jt) == 0
                && sumsq(n, Ft) <= (1.0 - 1e-4 * lambda) * f2)
                break;
            lambda *= 0.5;
            if (lambda < 1e-10)
                return SOMAC_ENOCONV;
        }
        memcpy(x, xt, sizeof(double) * (size_t)n);
        memcpy(F, Ft, sizeof(double) * (size_t)n);
        memcpy(J, Jt, sizeof(double) * (size_t)n * (size_t)n);
    }
    st->residual = maxabs(n, F);
    return st->residual <= o->ftol ? SOMAC_OK : SOMAC_ENOCONV;
}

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

static int hybrid(const somac__problem *p, double *x, somac_stats *st)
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

/* Final check: finite, inside the bounds, residual below tolerance.  With
 * fresh != 0 the residual is evaluated again at x; otherwise st->residual must
 * already be that of x (Newton's last evaluation is at its returned point). */
static int check(const somac__problem *p, const double *x, somac_stats *st, int fresh)
{
    int n = somac__problem_size(p);
    double lo[SOMAC__NMAX], hi[SOMAC__NMAX];
    somac__bounds(p, lo, hi);
    if (fresh) {
        st->evaluations++;
        st->residual = somac__residual_norm(p, x);
    }
    st->bound = 0;
    for (int i = 0; i < n; i++)
        if (!isfinite(x[i]) || x[i] < lo[i] || x[i] > hi[i]) {
            if (isfinite(x[i]) && st->residual <= p->s->opts.ftol) {
                st->bound = i + 1; /* a root, but outside the bounds */
                st->bound_value = x[i];
            }
            return SOMAC_ENOCONV;
        }
    return st->residual <= p->s->opts.ftol ? SOMAC_OK : SOMAC_ENOCONV;
}

/* Pseudo-transient continuation (Kelley & Keyes): linearly implicit Euler on
 * dx/dtau = F(x), (I/h - J) dx = F, with the pseudo time step h grown as the
 * residual falls (SER rule).  It follows the overdamped motion of the chain
 * and so settles only on stable equilibria -- the state a catheter snaps to
 * when a branch ends.  Only for FORWARD problems, where F is a restoring
 * torque balance in every unknown. */
int somac__relax(const somac__problem *p, double *x, somac_stats *st)
{
    int n = somac__problem_size(p);
    double lo[SOMAC__NMAX], hi[SOMAC__NMAX];
    double F[SOMAC__NMAX], J[SOMAC__NMAX * SOMAC__NMAX], dx[SOMAC__NMAX], mF[SOMAC__NMAX];
    double h = 0.05, f0 = -1.0;
    *st = (somac_stats){SOMAC_ENOCONV, SOMAC_METHOD_CONTINUATION, 0, 0, HUGE_VAL, 0, 0.0};
    somac__bounds(p, lo, hi);
    for (int it = 0; it < 20 * p->s->opts.max_iter; it++) {
        st->evaluations++;
        if (somac__residual(p, x, F, J) != 0)
            return SOMAC_ENOCONV;
        double f = sqrt(sumsq(n, F));
        if (maxabs(n, F) <= p->s->opts.ftol)
            return check(p, x, st, 1) == SOMAC_OK ? (st->status = SOMAC_OK) : SOMAC_ENOCONV;
        if (f0 < 0.0)
            f0 = f;
        h = fmin(0.05 * f0 / f, 1e12);
        for (int i = 0; i < n; i++) {
            for (int j = 0; j < n; j++)
                J[(size_t)i * n + j] = -J[(size_t)i * n + j];
            J[(size_t)i * n + i] += 1.0 / h;
            mF[i] = -F[i];
        }
        if (somac__dense_solve(n, J, mF, dx) != 0)
            return SOMAC_ENOCONV;
        st->iterations++;
        double moved = 0.0;
        for (int i = 0; i < n; i++) {
            double xi = fmin(fmax(x[i] + dx[i], lo[i]), hi[i]);
            moved = fmax(moved, fabs(xi - x[i]));
            x[i] = xi;
        }
        if (moved < 1e-15) /* pinned on a bound: no equilibrium inside */
            return SOMAC_ENOCONV;
    }
    return SOMAC_ENOCONV;
}

int somac__solve_local(const somac__problem *p, double *x, somac_stats *st)
{
    *st = (somac_stats){SOMAC_ENOCONV, SOMAC_METHOD_NEWTON, 0, 0, HUGE_VAL, 0, 0.0};
    if (newton(p, x, st) == SOMAC_OK && check(p, x, st, 0) == SOMAC_OK)
        return st->status = SOMAC_OK;
    return st->status = SOMAC_ENOCONV;
}

int somac__solve(const somac__problem *p, double *x, somac_stats *st)
{
    int n = somac__problem_size(p);
    double x0[SOMAC__NMAX];
    memcpy(x0, x, sizeof(double) * (size_t)n);
    *st = (somac_stats){SOMAC_ENOCONV, SOMAC_METHOD_NEWTON, 0, 0, HUGE_VAL, 0, 0.0};

    if (newton(p, x, st) == SOMAC_OK && check(p, x, st, 0) == SOMAC_OK)
        return st->status = SOMAC_OK;
    if (p->s->opts.fallback) {
        memcpy(x, x0, sizeof(double) * (size_t)n);
        st->method = SOMAC_METHOD_HYBRID;
        int rc = hybrid(p, x, st);
        if (rc == SOMAC_ENOMEM)
            return st->status = rc;
        if (rc == SOMAC_OK && check(p, x, st, 1) == SOMAC_OK)
            return st->status = SOMAC_OK;
    }
    check(p, x, st, 1);
    return st->status = SOMAC_ENOCONV;
}
