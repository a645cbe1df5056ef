/* solve.c -- the equilibrium solver: damped Newton with the analytic Jacobian,
 * kept inside the bounds by projection, with GSL's hybridsj as fallback
 * (hybrid.c) and the final check of check.c; relax.c holds the
 * pseudo-transient continuation used where a forward branch ends.
 *
 * Newton allocates nothing: the residual and Jacobian live in stack arrays and
 * each step is solved in place by somac__dense_solve() (Gaussian elimination
 * with partial pivoting); GSL is used only by the hybridsj fallback, which
 * allocates its workspace per call.  Success is declared only after the
 * residual is re-evaluated at the returned point and found below ftol with
 * every unknown inside its bounds.
 */
#include <string.h>

#include "solve_impl.h"

static void clamp(int n, double *x, const double *lo, const double *hi)
{
    for (int i = 0; i < n; i++)
        x[i] = fmin(fmax(x[i], lo[i]), hi[i]);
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
        st->residual = somac__maxabs(n, F); /* F is evaluated at the current x */
        if (st->residual <= o->ftol)
            return SOMAC_OK;
        double f2 = somac__sumsq(n, F);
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
                && somac__sumsq(n, Ft) <= (1.0 - 1e-4 * lambda) * f2)
                break;
            lambda *= 0.5;
            if (lambda < 1e-10)
                return SOMAC_ENOCONV;
        }
        memcpy(x, xt, sizeof(double) * (size_t)n);
        memcpy(F, Ft, sizeof(double) * (size_t)n);
        memcpy(J, Jt, sizeof(double) * (size_t)n * (size_t)n);
    }
    st->residual = somac__maxabs(n, F);
    return st->residual <= o->ftol ? SOMAC_OK : SOMAC_ENOCONV;
}

int somac__solve_local(const somac__problem *p, double *x, somac_stats *st)
{
    *st = (somac_stats){SOMAC_ENOCONV, SOMAC_METHOD_NEWTON, 0, 0, HUGE_VAL, 0, 0.0};
    if (newton(p, x, st) == SOMAC_OK && somac__check(p, x, st, 0) == SOMAC_OK)
        return st->status = SOMAC_OK;
    return st->status = SOMAC_ENOCONV;
}

int somac__solve(const somac__problem *p, double *x, somac_stats *st)
{
    int n = somac__problem_size(p);
    double x0[SOMAC__NMAX];
    memcpy(x0, x, sizeof(double) * (size_t)n);
    *st = (somac_stats){SOMAC_ENOCONV, SOMAC_METHOD_NEWTON, 0, 0, HUGE_VAL, 0, 0.0};

    if (newton(p, x, st) == SOMAC_OK && somac__check(p, x, st, 0) == SOMAC_OK)
        return st->status = SOMAC_OK;
    if (p->s->opts.fallback) {
        memcpy(x, x0, sizeof(double) * (size_t)n);
        st->method = SOMAC_METHOD_HYBRID;
        int rc = somac__hybrid(p, x, st);
        if (rc == SOMAC_ENOMEM)
            return st->status = rc;
        if (rc == SOMAC_OK && somac__check(p, x, st, 1) == SOMAC_OK)
            return st->status = SOMAC_OK;
    }
    somac__check(p, x, st, 1);
    return st->status = SOMAC_ENOCONV;
}
