/* relax.c -- pseudo-transient continuation to a stable equilibrium. */
#include "solve_impl.h"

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
        double f = sqrt(somac__sumsq(n, F));
        if (somac__maxabs(n, F) <= p->s->opts.ftol)
            return somac__check(p, x, st, 1) == SOMAC_OK ? (st->status = SOMAC_OK) : SOMAC_ENOCONV;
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
