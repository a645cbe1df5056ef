/* lu.h -- LU with partial pivoting for the small dense Newton systems, inline
 * so that a caller with n a constant gets the loops unrolled (solve.c);
 * util/dense.c's somac__dense_solve() is factor + solve. */
#ifndef SOMAC_UTIL_LU_H
#define SOMAC_UTIL_LU_H

#include <math.h>
#include <stddef.h>

#include "util_impl.h"

/* LU with partial pivoting of A (n x n, row-major, overwritten: U and the
 * multipliers), the rows' order in piv, kept for more right-hand sides
 * (the chord steps of solve.c); somac__dense_solve() is the two in one
 * call.  -1 if singular (or NaN). */
static inline __attribute__((always_inline)) int somac__lu_factor_n(int n, double *A, int *piv)
{
#pragma GCC unroll 9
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
            return -1;
        piv[k] = p;
        if (p != k)
            for (int j = 0; j < n; j++) {
                double tmp = A[(size_t)k * n + j];
                A[(size_t)k * n + j] = A[(size_t)p * n + j];
                A[(size_t)p * n + j] = tmp;
            }
        const double *rk = A + (size_t)k * n;
        double inv = 1.0 / rk[k];
        for (int i = k + 1; i < n; i++) {
            double *ri = A + (size_t)i * n;
            double m = ri[k] * inv;
            ri[k] = m;
            if (m == 0.0)
                continue;
#pragma GCC unroll 9
            for (int j = k + 1; j < n; j++)
                ri[j] -= m * rk[j];
        }
    }
    return 0;
}

/* dx = -A^-1 F from somac__lu_factor_n()'s A and piv; -1 if dx is not finite. */
static inline __attribute__((always_inline)) int somac__lu_solve_n(int n, const double *A,
                                                                   const int *piv,
                                                                   const double *F, double *dx)
{
    double b[SOMAC__NMAX];
    for (int i = 0; i < n; i++)
        b[i] = -F[i];
    for (int k = 0; k < n; k++) {
        int p = piv[k];
        if (p != k) {
            double tmp = b[k];
            b[k] = b[p];
            b[p] = tmp;
        }
    }
#pragma GCC unroll 9
    for (int k = 0; k < n; k++)
#pragma GCC unroll 9
        for (int i = k + 1; i < n; i++) {
            double m = A[(size_t)i * n + k];
            if (m != 0.0)
                b[i] -= m * b[k];
        }
    for (int i = n - 1; i >= 0; i--) {
        const double *ri = A + (size_t)i * n;
        double v = b[i];
#pragma GCC unroll 9
        for (int j = i + 1; j < n; j++)
            v -= ri[j] * dx[j];
        dx[i] = v / ri[i];
        if (!isfinite(dx[i]))
            return -1;
    }
    return 0;
}

#endif /* SOMAC_UTIL_LU_H */
