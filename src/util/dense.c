/* dense.c -- a small dense linear solve for the Newton steps. */
#include "util_impl.h"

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
