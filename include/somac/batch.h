/* somac/batch.h -- many independent solves at once (issue 15): the stage
 * solves of advancement for many (design, gamma) and forward solves for many
 * field directions, vectorised across the batch (structure of arrays, the
 * residuals and Jacobian terms of all lanes side by side with vector sin and
 * cos), each lane converging on its own with its own status.  A lane's result
 * is the scalar solve's to rounding (1e-13): same Newton iteration, same
 * checks, and a lane that Newton does not bring home is solved again by the
 * scalar path with its fallback. */
#ifndef SOMAC_BATCH_H
#define SOMAC_BATCH_H

#include "somac/core.h"
#include "somac/analysis.h"

typedef enum somac_batch_kind {
    SOMAC_BATCH_ADVANCE, /* x = theta, alpha_1..t: eq. (8) rows and, for t = 2,
                            alpha_1 + alpha_2 = gamma, for t >= 3 the alignment
                            with the lumen centre (eqs. 11-12) */
    SOMAC_BATCH_FORWARD  /* x = alpha_1..t at a given theta: eq. (8) rows */
} somac_batch_kind;

/* One lane: its problem in, its solution out. */
typedef struct somac_batch_lane {
    const somac *s;                   /* design and solver options (read only) */
    const double *kb;                 /* k_b,1..t [N m/rad] */
    double gamma;                     /* ADVANCE t = 2: target direction [rad] */
    double target[2];                 /* ADVANCE t >= 3: lumen centre p_t (y, z) [m] */
    double theta;                     /* FORWARD: field direction [rad] */
    double x[SOMAC_MAX_SEGMENTS + 1]; /* in: start, out: solution [rad] */
    somac_stats stats;                /* out: status, method, iterations, ... */
} somac_batch_lane;

/* Solve K lanes of one kind and t (1..SOMAC_MAX_SEGMENTS; ADVANCE t >= 2).
 * Returns SOMAC_OK if every lane converged, SOMAC_EINVAL on bad arguments
 * (nothing solved), else the status of the first lane that failed (each
 * lane's stats.status says which). */
int somac_batch_stage(somac_batch_kind kind, int t, int K, somac_batch_lane *lanes);

/* Advancement toward K directions gamma[k] with the context's stiffnesses:
 * out[k] exactly as somac_advance_gamma(s, gamma[k], &out[k]) up to rounding
 * (1e-13), the stages of all directions solved side by side.  Returns
 * SOMAC_OK, or the status of the first direction that failed (its out[k]
 * and the context's error say why). */
int somac_batch_advance(somac *s, int K, const double *gamma, somac_advance *out);

/* As somac_batch_advance(), direction k with its own context ctx[k]
 * (designs may differ, N too: a lane leaves after its last state; contexts
 * may repeat): the (design, gamma) pairs of a sweep or a tolerance study in
 * one call.  A context that cannot advance (reach, stiffness) fails only its
 * own directions.  Returns SOMAC_OK or the first failing direction's status;
 * each out[k].status and each context's error say which and why. */
int somac_batch_advance_designs(int K, somac *const *ctx, const double *gamma,
                                somac_advance *out);

#endif
