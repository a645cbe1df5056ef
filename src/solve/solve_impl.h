/* solve_impl.h -- private to libsomac: the equilibrium solver.  The first
 * block is what the layers above use; the rest is shared only by the files of
 * src/solve/.  Folders above solve/ may include it, as may tests/ and bench/. */
#ifndef SOMAC_SOLVE_IMPL_H
#define SOMAC_SOLVE_IMPL_H

#include "model/model_impl.h"

/* solve.c: damped, bounded Newton with fallback; x in/out. */
int somac__solve(const somac__problem *p, double *x, somac_stats *st);
/* somac__solve() that, when ch != NULL, leaves in ch the evaluation at the
 * returned x (for somac__fill_state_chain()) if Newton converged on the
 * structured path; ch->t = 0 otherwise.  seed (may be NULL, or ch itself):
 * the stage before's evaluation for the first one (somac__residual_chain());
 * the result is the same with or without it. */
int somac__solve_chain(const somac__problem *p, double *x, somac_stats *st,
                       somac__chainout *ch, const somac__chainout *seed);
/* Newton only (no fallback), verified. */
int somac__solve_local(const somac__problem *p, double *x, somac_stats *st);
/* relax.c: pseudo-transient continuation to a stable equilibrium (FORWARD),
 * verified. */
int somac__relax(const somac__problem *p, double *x, somac_stats *st);

/* bench/ and tests only: non-zero forces the dense reference path in every
 * Newton solve (as problem.dense = 1), for before/after timings in one run.
 * Set it only while no solve runs. */
extern int somac__newton_dense;

/* ---- inside src/solve/ only ---- */

/* Sum of squares and largest magnitude of F[0..n-1]. */
static inline double somac__sumsq(int n, const double *F)
{
    double s = 0.0;
    for (int i = 0; i < n; i++)
        s += F[i] * F[i];
    return s;
}

/* (a comparison, not fmax(): the same result, NaN ignored, without a call) */
static inline double somac__maxabs(int n, const double *F)
{
    double m = 0.0;
    for (int i = 0; i < n; i++) {
        double a = fabs(F[i]);
        m = a > m ? a : m;
    }
    return m;
}

/* check.c: the final test of a solve: finite, inside the bounds, residual
 * below tolerance (fresh != 0: the residual is evaluated again at x). */
int somac__check(const somac__problem *p, const double *x, somac_stats *st, int fresh);
/* somac__check() with the bounds of p given (somac__bounds()). */
int somac__check_in(const somac__problem *p, const double *x, somac_stats *st, int fresh,
                    const double *lo, const double *hi);

/* structured.c (and its lane-parallel copy in batch.c): the dense LU takes
 * over below these */
#define SOMAC__PIVOT_TOL 1e-12 /* pivot / largest row sum of T */
#define SOMAC__BORDER_TOL 1e-2 /* |b.v| / sum |b_i v_i| (cancellation) */

/* structured.c: the Newton step J dx = -F from the parts of J in O(t); -1 on
 * a small pivot (then solve densely). */
int somac__structured_step(const somac__jparts *jp, const double *F, double *dx);

/* hybrid.c: GSL's hybridsj from x (unbounded; allocates its workspace). */
int somac__hybrid(const somac__problem *p, double *x, somac_stats *st);

#endif
