/* field_jac.h -- for the equilibrium's Jacobian (src/model/field_eq.c): a
 * source's field with the derivatives of its in-plane gradient block, the
 * third derivatives of the potential that the gradient-force moments need. */
#ifndef SOMAC_FIELD_JAC_H
#define SOMAC_FIELD_JAC_H

#include "somac/field.h"

/* eval_dG's return for "v is filled, but no analytic dG at this point". */
#define SOMAC__NO_DG 1

/* As somac_source_eval_full(), and dG[k][i][j] = dG_ij/d(k) for i, j in
 * {1, 2} (y, z; the x row and column are 0, not computed) along k = 0: p_y,
 * 1: p_z, 2: theta, 3: tip y, 4: tip z [T/m^2, T/(m rad)].  *have = 1 if dG
 * is filled, 0 if the source has no analytic dG there (v is still filled).
 * Returns SOMAC_FIELD_OK or an error as somac_source_eval_full(). */
int somac__source_eval_dG(const somac_source *s, double theta, const double tip[3],
                          const double p[3], somac_field_value *v, double dG[5][3][3],
                          int *have, char *msg, size_t msglen);

#endif
