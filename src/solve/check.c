/* check.c -- the convergence test every solve ends with. */
#include "solve_impl.h"

/* Final check: finite, inside the bounds, residual below tolerance.  With
 * fresh != 0 the residual is evaluated again at x; otherwise st->residual must
 * already be that of x (Newton's last evaluation is at its returned point). */
int somac__check(const somac__problem *p, const double *x, somac_stats *st, int fresh)
{
    double lo[SOMAC__NMAX], hi[SOMAC__NMAX];
    somac__bounds(p, lo, hi);
    return somac__check_in(p, x, st, fresh, lo, hi);
}

int somac__check_in(const somac__problem *p, const double *x, somac_stats *st, int fresh,
                    const double *lo, const double *hi)
{
    int n = somac__problem_size(p);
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
