/* somac/reproduce.h -- the paper's whole simulation section for one design: Table I,
 * Fig. 5, 6 (a)-(i), 7 and 9 as numbers.
 *
 * Ownership: somac_reproduce() allocates *out (and, while it runs, a
 * comparison context); free the result with somac_reproduction_free().
 * Threads: somac_reproduce() runs its parts (the advancements per gamma, the
 * two sweeps, the non-optimised comparison, the gradient rows, the shapes)
 * on nthreads threads (the caller's and nthreads - 1 POSIX threads, joined
 * before it returns; one thread in builds without OpenMP).  The result is the
 * same bits on any thread count.  progress, if given, is called from one
 * thread at a time with done = 1, 2, ... of total = the cases of both sweeps.
 * A context s is not for two threads at once (as everywhere in somac).
 */
#ifndef SOMAC_REPRODUCE_H
#define SOMAC_REPRODUCE_H

#include "analysis.h"
#include "sweep.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct somac_reproduction {
    somac_stiffness_design design;          /* Table I */
    double kb_nonopt[SOMAC_MAX_SEGMENTS];   /* the non-optimised comparison */
    int ngamma;                             /* gamma = 0, 10, .. deg up to 2 alpha_d */
    somac_advance *advance;                 /* design, per gamma (Fig. 5, 9) */
    somac_advance *advance_nonopt;          /* comparison, per gamma (Fig. 6 g) */
    int *nonopt_status;                     /* per gamma */
    somac_efficiency *eff, *eff_nonopt;     /* per gamma (Fig. 6 h, i) */
    somac_sweep *field_sweep;               /* |B| from 0.875 to 1.125 x design, 11 */
    somac_sweep *distance_sweep;            /* d_p from 0.5 to 1.75 x design, 11 */
    int nshape_t, nshape_theta;             /* Fig. 7: t = 2..N x theta = 30..180 deg */
    double shape_theta[6];
    somac_state *shapes;                    /* [t - 2][theta] */
    int *shape_status;
    double sigma_max, dmax_max;             /* over gamma (Fig. 5) [m] */
    double gamma_sigma_max, gamma_dmax_max; /* where [rad] */
    /* beyond the paper's model: the gradient study (somac_gradient_study())
     * of the design in the paper's two setups, [0] the coil pair of
     * data/coils_paper.ini, [1] the EPM of data/epm_ur5e.ini, over gamma =
     * 10, 20, .. deg up to 2 alpha_d */
    int ngrad;
    somac_gradient_row *grad[2];
} somac_reproduction;

/* Compute everything (nthreads <= 0: all cores); *out allocated on success,
 * free with somac_reproduction_free(). */
int somac_reproduce(somac *s, int nthreads, somac_progress_fn progress, void *user,
                    somac_reproduction **out);
void somac_reproduction_free(somac_reproduction *r);

#ifdef __cplusplus
}
#endif
#endif /* SOMAC_REPRODUCE_H */
