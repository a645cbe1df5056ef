/* batch_impl.h -- private to libsomac: the batch kernel's helpers for the
 * layers above (src/analysis/batch_advance.c). */
#ifndef SOMAC_BATCH_IMPL_H
#define SOMAC_BATCH_IMPL_H

#include "solve/solve_impl.h"
#include "somac/batch.h"

/* The states of L solved lanes of t free segments (kind ADVANCE: x[0] =
 * theta, x[1..t] = alpha), as somac__fill_state() with the context's field
 * (uniform, no gravity: the lanes somac_batch_stage() solved side by side)
 * to rounding, computed for W lanes at once: t, theta, alpha, phi, pos,
 * torque and contact of *out[k]; a lane with out[k] == NULL is skipped. */
void somac__batch_states(int t, int L, const somac_batch_lane *lanes, somac_state *const *out);

/* s[k] = sin a[k], c[k] = cos a[k] (k < n) as the batch kernel computes
 * them (its reduction and polynomials, within about an ulp; libmvec's where
 * an |a| in a row of 8 exceeds 1e5): for tests/test_batch.c. */
void somac__batch_sincos(int n, const double *a, double *s, double *c);

#endif
