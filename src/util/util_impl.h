/* util_impl.h -- private to libsomac: small numerical helpers with no
 * knowledge of the model (the bottom layer; see tests/test_layers.sh).
 * Any folder of src/ may include it, as may tests/ and bench/. */
#ifndef SOMAC_UTIL_IMPL_H
#define SOMAC_UTIL_IMPL_H

#include <math.h>
#include <stddef.h>

#include "somac/core.h"

#define SOMAC__NMAX (SOMAC_MAX_SEGMENTS + 1) /* largest unknown count */

/* dense.c: A dx = -F by partial pivoting (A n x n row-major, n <= SOMAC__NMAX,
 * overwritten); -1 if singular. */
int somac__dense_solve(int n, double *A, const double *F, double *dx);

/* numfmt.c: v as the shortest of %.15g, %.16g, %.17g that strtod() reads
 * back bit for bit (a 15-digit decimal stays as written, every double round
 * trips).  Writes at most size bytes with the NUL ("" if it does not fit) and
 * returns the length, as snprintf().  SOMAC__FMT_DOUBLE_MAX always fits. */
#include <stddef.h>
#define SOMAC__FMT_DOUBLE_MAX 32
int somac__fmt_double(char *buf, size_t size, double v);
/* The same by the plain search (snprintf() and strtod() per precision): the
 * reference for the tests of the fast path. */
int somac__fmt_double_reference(char *buf, size_t size, double v);
/* msg.c: format a one-line message into buf (nothing when buf is NULL or len
 * is 0, truncated to len); returns SOMAC_EINVAL, the usual status, so that
 * `return somac__msg(msg, n, ...)` reports bad input in one line. */
int somac__msg(char *buf, size_t len, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

/* stats.c: mean and sample standard deviation (1/(n-1); 0 for n < 2; mean
 * 0 for n = 0) of v[0..n-1]. */
void somac__mean_sd(const double *v, int n, double *mean, double *sd);

/* vec3.c: c = a x b (c may alias a or b). */
void somac__cross(const double a[3], const double b[3], double c[3]);
/* c = a - b */
void somac__sub3(const double a[3], const double b[3], double c[3]);
double somac__dot3(const double a[3], const double b[3]);
/* a /= |a|; -1 (a unchanged) if |a| <= 1e-12 */
int somac__unit3(double a[3]);
/* C = A B, 3x3 row-major (C may alias A or B) */
void somac__mul33(const double A[9], const double B[9], double C[9]);

#endif
