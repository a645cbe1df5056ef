/* somac/model.h -- the planar model (eqs. 1-8): segment poses, the neighbour
 * interaction, states from given angles, the equilibrium residuals and the
 * centreline.
 *
 * No allocation.  The `const somac *` calls only read the context (see
 * core.h for sharing a context between threads).
 */
#ifndef SOMAC_MODEL_H
#define SOMAC_MODEL_H

#include "core.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Pose of magnet n in the frame of magnet n+1 for bending angle a (eq. 1):
 * writes (y, z) [m].  Straight limit (0, l_m + l_s) at a = 0. */
void somac_segment_offset(const somac *s, double a, double yz[2]);

/* Neighbour interaction on magnet n at bending angle a: x-components of the
 * dipole torque t_in,n and the equivalent torque t_eq,n of the dipole force
 * (eq. 7) [N m]. */
void somac_interaction(const somac *s, double a, double *t_in, double *t_eq);

/* Fill st->phi, st->pos and st->torque for t free segments, field direction
 * theta and angles alpha[0..t-1] (magnet t+1 clamped at the origin). */
int somac_state_eval(somac *s, int t, double theta, const double *alpha,
                     somac_state *st);

/* Equilibrium residuals F_n = T_n / k_b,n - alpha_n (eq. 8 with the sign of
 * Hooke's law, scaled by 1/k_b,n so that F is in rad) and the analytic Jacobian dF_n/d(theta,
 * alpha_1..alpha_t), row-major t x (t+1).  kb has t entries.  J may be NULL. */
int somac_equilibrium(const somac *s, int t, double theta, const double *alpha,
                      const double *kb, double *F, double *J);

/* The loads of a state in the context's field source (MODEL.md, "Non-uniform
 * fields"), per magnet i = 1..t (index i-1): the field B(p_i) [T], its
 * gradient G(p_i) [T/m], the force F_i = G^T m_i (+ gravity) [N] -- its x
 * component is the out-of-plane load that presses the catheter onto a wall
 * -- and the field torque m_i x B [N m] (its y, z components are
 * out-of-plane); per spring n = 1..t: the field-torque part sum_{i<=n}
 * (m_i x B_i)_x and the gradient-force part sum_{i<=n} ((p_i - s_n) x F_i)_x
 * of T_n [N m].  With the uniform default every force is zero. */
typedef struct somac_loads {
    int t;
    double B[SOMAC_MAX_SEGMENTS][3];
    double G[SOMAC_MAX_SEGMENTS][3][3];
    double force[SOMAC_MAX_SEGMENTS][3];
    double torque[SOMAC_MAX_SEGMENTS][3];
    double field_torque[SOMAC_MAX_SEGMENTS];
    double force_torque[SOMAC_MAX_SEGMENTS];
} somac_loads;

/* Fill *out for state st (its t, theta, alpha) in the context's source.
 * SOMAC_EINVAL for a bad state or a magnet where the source is undefined
 * (message on s). */
int somac_state_loads(somac *s, const somac_state *st, somac_loads *out);

/* Points (y, z) [m] along the catheter's centreline, tip to base: each
 * magnet a straight piece, each spring an arc of per_spring (>= 1) pieces.
 * Returns the number of points (2 (t+1) + t (per_spring - 1)), or -1 if it
 * exceeds max. */
int somac_centreline(const somac *s, const somac_state *st, int per_spring,
                     double (*pts)[2], int max);

#ifdef __cplusplus
}
#endif
#endif /* SOMAC_MODEL_H */
