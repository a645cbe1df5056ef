/* util_impl.h -- private to libsomac: small numerical helpers with no
 * knowledge of the model (the bottom layer; see tests/test_layers.sh).
 * Any folder of src/ may include it, as may tests/ and bench/. */
#ifndef SOMAC_UTIL_IMPL_H
#define SOMAC_UTIL_IMPL_H

#include <math.h>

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

/* vec3.c: c = a x b (c may alias a or b). */
void somac__cross(const double a[3], const double b[3], double c[3]);

#endif
