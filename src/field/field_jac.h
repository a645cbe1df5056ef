/* field_jac.h -- for the equilibrium's Jacobian (src/model/field_eq.c): a
 * source's field with the derivatives of its in-plane gradient block, the
 * third derivatives of the potential that the gradient-force moments need. */
#ifndef SOMAC_FIELD_JAC_H
#define SOMAC_FIELD_JAC_H

#include "somac/field.h"

/* As somac_source_eval_full() at the n points p[0..n-1] (one theta, one
 * tip: what depends on them only is formed once), and dG[i][k][a][b] =
 * dG_ab/d(k) at p[i] for a, b in {1, 2} (y, z; the x row and column are 0,
 * not computed) along k = 0: p_y, 1: p_z, 2: theta, 3: tip y, 4: tip z
 * [T/m^2, T/(m rad)].  have[i] = 1 if dG[i] is filled, 0 if the source has
 * no analytic dG there (v[i] is still filled).  dG and have NULL: the field
 * alone (as somac_source_eval_full() at each point, the per-call work done
 * once).  Returns SOMAC_FIELD_OK or the first point's error as
 * somac_source_eval_full(). */
int somac__source_eval_dG(const somac_source *s, double theta, const double tip[3], int n,
                          const double (*p)[3], somac_field_value *v, double (*dG)[5][3][3],
                          int *have, char *msg, size_t msglen);

/* somac__source_eval_dG() with a memo of the calling thread's recent
 * successful evaluations without dG (of up to SOMAC__MEMO_N points): a call
 * without dG at the points of one of them (the same source, theta, tip where
 * the source follows it, and points, bit for bit) copies its v instead of
 * evaluating again; v is bit for bit what the evaluation gives (it does not
 * depend on whether dG is asked for).  The equilibrium evaluates the same
 * points again after a solve (the state's torques, its loads): those come
 * from the memo.  The memo is per thread and keyed by the source's serial
 * number, so the source stays const and shareable, and a freed source is
 * never matched. */
#define SOMAC__MEMO_N 8
/* The source's serial number: unique over the process's sources (a source
 * made after s was freed has another), 0 for NULL. */
unsigned long long somac__source_serial(const somac_source *s);
int somac__source_eval_memo(const somac_source *s, double theta, const double tip[3], int n,
                            const double (*p)[3], somac_field_value *v, double (*dG)[5][3][3],
                            int *have, char *msg, size_t msglen);
/* What somac__source_eval_memo() without dG does to the memo at these points
 * (an entry asked for again is kept), without the values: 1 if it holds
 * them, else 0 (nothing is evaluated). */
int somac__source_memo_keep(const somac_source *s, double theta, const double tip[3], int n,
                            const double (*p)[3]);

/* Whether a magnet of bounding radius r [m] centred at p [m] meets the
 * source's conductors or magnet (a coil's wire or winding, the EPM's or a
 * fixed magnet's volume) for theta and the tip: 1 with what it meets in what
 * ("inside coil 2's winding", "against coil 1's wire", "against the EPM"),
 * else 0 (also for a uniform field). */
int somac__source_contact(const somac_source *s, double theta, const double tip[3],
                          const double p[3], double r, char *what, size_t len);
/* The same for n points at once: the first in contact, 1-based, or 0. */
int somac__source_contact_n(const somac_source *s, double theta, const double tip[3], int n,
                            const double (*p)[3], double r, char *what, size_t len);
/* somac__source_contact_n() where theta, the tip (if s follows it) and the
 * points are known to be finite (an evaluation there succeeded): without
 * the tests. */
int somac__source_contact_finite(const somac_source *s, double theta, const double tip[3], int n,
                                 const double (*p)[3], double r, char *what, size_t len);

#endif
