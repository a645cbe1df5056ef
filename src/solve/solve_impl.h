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

/* v into [lo, hi], as Newton bounds its trial points: comparisons rather
 * than fmin/fmax (no calls; a NaN goes to lo exactly as with fmax).  Also
 * the contact walk's test of whether a recorded point is its own
 * (advance_source.c). */
static inline double somac__clamp(double v, double lo, double hi)
{
    v = v > lo ? v : lo;
    return v < hi ? v : hi;
}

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

/* solve.c: what a solve of problem p from x0 computes depends on: p's
 * fields, the context's design, options and source (its serial number:
 * a context freed and another made in its place never matches) and x0.
 * somac__solve_key_of() fills k (zeroed first: compare with memcmp()). */
typedef struct somac__solve_key {
    const somac *s;         /* the problem's context */
    unsigned long long src; /* somac__source_serial() of its source */
    somac_design d;
    somac_solver_opts o;
    int exact_jac;
    somac__kind kind;
    int t, dense, n;
    double theta, alpha_fix, gamma, target[2], kb[SOMAC__NMAX], x0[SOMAC__NMAX];
} somac__solve_key;
void somac__solve_key_of(const somac__problem *p, const double *x0, int n,
                         somac__solve_key *k);

/* solve.c: the path of this thread's last damped Newton in a general source
 * that failed (newton_general()), for the contact walk of
 * analysis/advance_source.c, which follows the same damped Newton from the
 * same start and may read what Newton saw instead of evaluating it again.
 * Iterate k = 0..iters-1 (x_0 = key.x0; x_k+1 the trial Newton accepted) had
 * its residual and Jacobian evaluated together; there:
 *   lu_ok[k]  0: the LU of its Jacobian failed (Newton stopped there);
 *   dx + k n  its step (lu_solve of solve.c: the arithmetic of
 *             somac__dense_solve());
 *   trials[k] the trials lambda = 1, 1/2, ... Newton evaluated;
 *   finite[k] bit j: trial j's residual F was finite (its Jacobian aside);
 *   walk[k]   the first of them with a finite residual and
 *             sum F^2 <= (1 - 1e-4 lambda) sum F(x_k)^2, F without the
 *             Jacobian asked for (-1: none): Newton accepted it too (its
 *             Jacobian finite), except at the last iterate recorded.
 * A path that continues past iters (an iterate without its Jacobian, a
 * chord step, the end of the buffer) is simply not recorded further. */
#define SOMAC__PATH_ITER 32
#define SOMAC__PATH_DX 256 /* doubles of steps */
typedef struct somac__newton_path {
    int valid;
    somac__solve_key key;
    int iters;
    signed char lu_ok[SOMAC__PATH_ITER];
    signed char trials[SOMAC__PATH_ITER], walk[SOMAC__PATH_ITER];
    unsigned long long finite[SOMAC__PATH_ITER];
    double dx[SOMAC__PATH_DX];
} somac__newton_path;
/* The path recorded for the failed solve whose key (somac__solve_key_of():
 * the problem and its start) is k, or NULL. */
const somac__newton_path *somac__newton_path_of(const somac__solve_key *k);

#endif
