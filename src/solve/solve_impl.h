/* solve_impl.h -- private to src/solve/: the pieces of the equilibrium
 * solver shared by its files.  The solver's entry points used by the layers
 * above (somac__solve, somac__solve_local, somac__relax) are declared in
 * somac_internal.h. */
#ifndef SOMAC_SOLVE_IMPL_H
#define SOMAC_SOLVE_IMPL_H

#include "somac_internal.h"

/* Sum of squares and largest magnitude of F[0..n-1]. */
static inline double somac__sumsq(int n, const double *F)
{
    double s = 0.0;
    for (int i = 0; i < n; i++)
        s += F[i] * F[i];
    return s;
}

static inline double somac__maxabs(int n, const double *F)
{
    double m = 0.0;
    for (int i = 0; i < n; i++)
        m = fmax(m, fabs(F[i]));
    return m;
}

/* check.c: the final test of a solve: finite, inside the bounds, residual
 * below tolerance (fresh != 0: the residual is evaluated again at x). */
int somac__check(const somac__problem *p, const double *x, somac_stats *st, int fresh);

/* hybrid.c: GSL's hybridsj from x (unbounded; allocates its workspace). */
int somac__hybrid(const somac__problem *p, double *x, somac_stats *st);

#endif
