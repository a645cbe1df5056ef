/* somac/optimize.h -- buildable-design optimisation (issue 12): choose free
 * design parameters (beta, |B|, r_d, and N by an outer loop) to minimise the
 * worst steering-pivot error sigma_gamma (eq. 14) -- or maximise the worst
 * bending efficiency -- over the design's range gamma = 0..2 alpha_d, subject
 * to every designed k_b being buildable: within e_kb of a spring from a
 * wire/coil grid (somac_spring_grid_for()) or of a catalogue unit.
 *
 * The continuous part is NLopt's COBYLA on the unit cube of the free
 * parameters (e_kb as its inequality constraint); N is an outer loop.
 * Ownership: somac_optimize() fills *out and allocates out->trace; free it
 * with somac_optimize_free().  Threads: no shared state.
 */
#ifndef SOMAC_OPTIMIZE_H
#define SOMAC_OPTIMIZE_H

#include <stddef.h>
#include "core.h"
#include "spring.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { /* free parameters (somac_optimize_opts.free) */
    SOMAC_OPT_BETA = 1,        /* field.beta */
    SOMAC_OPT_FIELD = 2,       /* field.strength */
    SOMAC_OPT_BEND_RADIUS = 4  /* spring.bend_radius */
};
enum { SOMAC_OPT_PIVOT = 0, SOMAC_OPT_EFFICIENCY = 1 }; /* objectives */

typedef struct somac_optimize_opts {
    int free;             /* SOMAC_OPT_* mask (0: beta and |B|) */
    int seg_min, seg_max; /* N loop (0: the design's N only) */
    double lo[3], hi[3];  /* bounds of beta [rad], |B| [T], r_d [m] (0: default:
                             beta 5..45 deg, |B| 0.5..1.5 x, r_d 0.55 d_m .. 2 x) */
    int objective;        /* SOMAC_OPT_PIVOT or SOMAC_OPT_EFFICIENCY */
    double ekb_max;       /* largest e_kb of a buildable spring (0: 0.05) */
    const somac_catalogue_item *catalogue; /* NULL: the design's spring grid */
    int ncatalogue;
    int maxeval;          /* evaluations per N (0: 80) */
} somac_optimize_opts;

typedef struct somac_optimize_point {
    int segments;
    double beta, field, bend_radius; /* [rad], [T], [m] */
    int status;           /* SOMAC_OK, or why the design failed */
    double sigma_worst;   /* max sigma_gamma over the range [m] */
    double bending_worst; /* min mean bending efficiency, gamma >= 30 deg */
    double ekb_worst;     /* largest e_kb to the nearest buildable spring */
    int buildable;        /* ekb_worst <= ekb_max */
} somac_optimize_point;

typedef struct somac_optimize_result {
    somac_design best;    /* the best buildable design (k_b from its recursion) */
    somac_optimize_point best_point;
    int found;            /* 0: no buildable design was met (best = the start) */
    somac_optimize_point *trace; /* every evaluation, in order */
    int ntrace;
} somac_optimize_result;

/* SOMAC_OK (found may still be 0), SOMAC_EINVAL (bad options, msg),
 * SOMAC_ENOMEM. */
int somac_optimize(const somac_design *d, const somac_optimize_opts *o,
                   somac_optimize_result *out, char *msg, size_t msglen);
void somac_optimize_free(somac_optimize_result *r);

#ifdef __cplusplus
}
#endif
#endif /* SOMAC_OPTIMIZE_H */
