/* dense.c -- a small dense linear solve for the Newton steps. */
#include "lu.h"

/* Solve A dx = -F by Gaussian elimination with partial pivoting, A (n x n,
 * row-major) overwritten.  For the 3..33 unknowns here this is several times
 * faster than gsl_linalg_LU_decomp/solve on views, whose per-column BLAS calls
 * dominate at this size (tests/test_model.c checks it against GSL's LU). */
int somac__dense_solve(int n, double *A, const double *F, double *dx)
{
    int piv[SOMAC__NMAX];
    if (somac__lu_factor_n(n, A, piv))
        return -1; /* singular (or NaN) */
    return somac__lu_solve_n(n, A, piv, F, dx);
}
