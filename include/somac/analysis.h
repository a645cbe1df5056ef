/* somac/analysis.h -- the paper's analyses for one context: forward shapes, the
 * recursive stiffness design (Section III-C), steering-pivot advancement
 * (Section IV-A), pivot and shape errors, bending and propulsion efficiency
 * and its comparison against another stiffness (Section IV-C, Fig. 6 g-i).
 *
 * Ownership: every result is a fixed-size struct owned by the caller.  The
 * solves allocate nothing, except that a stage whose Newton fails falls back
 * to GSL's hybridsj, which allocates its workspace and frees it before
 * returning; somac_efficiency_compare() also allocates (and frees) a
 * comparison context and one advancement.  Threads: the `somac *` calls write the context's status, error
 * text and cached k_b (see core.h).
 */
#ifndef SOMAC_ANALYSIS_H
#define SOMAC_ANALYSIS_H

#include "core.h"
#include "model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Recursive stiffness design (Section III-C). */
typedef struct somac_stiffness_design {
    int segments;                          /* N */
    double kb[SOMAC_MAX_SEGMENTS];         /* k_b,1..k_b,N [N m/rad] */
    double target[2];                      /* lumen centre p_t (y, z) [m] */
    somac_state step[SOMAC_MAX_SEGMENTS];  /* step n = 2..N at index n-2 */
    int status;
} somac_stiffness_design;

/* Steering-pivot advancement toward gamma (Section IV-A). */
typedef struct somac_advance {
    double gamma;                          /* target direction [rad] */
    int segments;                          /* N; states t = 2..N */
    double target[2];                      /* lumen centre p_t (y, z) [m] */
    somac_state state[SOMAC_MAX_SEGMENTS]; /* t = 2..N at index t-2 */
    double pivot[SOMAC_MAX_SEGMENTS][2];   /* magnet t in state t [m] */
    double sigma;                          /* RMS pivot deviation, eq. (14) [m] */
    double dmax;                           /* max pivot distance, eq. (15) [m] */
    int status;
} somac_advance;

/* ------------------------------------------------------------------------ */
/* Analyses                                                                 */

/* Forward solve into a state: the spring angles for field direction theta with t free
 * segments (1..N), reached by rotating the field from 0 to theta
 * (continuation).  A negative theta bends the other way. */
int somac_shape_state(somac *s, double theta, int t, somac_state *out);
/* Warm-started forward solve (control loops): the spring angles for field
 * direction theta with from->t free segments, continued in theta from the
 * equilibrium *from (e.g. the last control step's state) instead of from the
 * straight chain at theta = 0.  From a state reached from 0, it gives the
 * state somac_shape_state() reaches on the same branch, in a few iterations
 * for a small change of theta. */
int somac_shape_from(somac *s, const somac_state *from, double theta, somac_state *out);

/* The recursive stiffness design (Section III-C) of the context's design,
 * computed afresh into *out (k_b, theta*_n, alpha*, solver statistics); the
 * cached k_b alone is somac_kb(). */
int somac_stiffness_design_of(somac *s, somac_stiffness_design *out);

/* Steering-pivot advancement toward gamma in [0, pi] with the context's
 * stiffnesses (somac_kb()). */
int somac_advance_gamma(somac *s, double gamma, somac_advance *out);

/* Pivot statistics of eqs. (14)-(15) over n positions (n >= 2). */
void somac_pivot_errors(int n, const double (*p)[2], double *sigma, double *dmax);

/* Shape error of advancement a against the standard shape ref (same N):
 * per length t = 2..N the RMSE over the t+1 magnet positions, then the mean
 * over the lengths [m]. */
double somac_shape_error(const somac_advance *a, const somac_advance *ref);

/* Solver noise set to 0 in place: angles below the default Newton tolerance
 * ftol (1e-12 rad) and lengths below ftol times d's chain length [m].  For
 * output; somac_reproduce() and sweeps apply it, the solvers do not. */
void somac_state_denoise(const somac_design *d, somac_state *st);
void somac_advance_denoise(const somac_design *d, somac_advance *a);

/* Advancement in the context's field source against the uniform model
 * (MODEL.md, "Non-uniform fields").  open_loop = 0: compensated (the
 * advancement solved in the source, p_t from its own t = 2 state, as
 * somac_advance_gamma()); 1: the uniform model's theta schedule applied in
 * the source (each state a forward solve warm-started from the uniform
 * state).  k_b stay the uniform design's. */
typedef struct somac_source_advance {
    int open_loop;
    somac_advance adv;       /* the states in the source; sigma, dmax theirs */
    somac_advance uniform;   /* the uniform model's advancement */
    somac_loads loads[SOMAC_MAX_SEGMENTS]; /* per state t = 2..N at t-2 */
    double tip_shift;        /* largest tip (magnet 1) displacement from the
                                uniform model's state, over t [m] */
    double shape_shift;      /* the same over every magnet [m] */
    double shape_error;      /* somac_shape_error() against the uniform [m] */
    double gradient_ratio;   /* largest |gradient-force torque| / |field
                                torque| on the pivot spring (spring t) [-] */
    double out_of_plane;     /* largest |F_x| on a magnet [N] */
} somac_source_advance;

int somac_advance_source(somac *s, double gamma, int open_loop, somac_source_advance *out);

/* The commands that make state st in the context's source: for an EPM its
 * centre [m] and axis (north, unit), and the same as a unit quaternion
 * (w, x, y, z) rotating +z onto the axis (for a robot's tool frame); for a
 * coil pair its axis u(theta), centre and the current per one-turn loop
 * [A]; for the uniform field its direction.  loads: B and G at every
 * magnet (somac_state_loads()); for a coil system the currents. */
typedef struct somac_actuation {
    int kind;          /* somac_source_kind */
    double theta;      /* commanded direction [rad] */
    double centre[3];  /* EPM centre / coil pair centre [m] */
    double axis[3];    /* EPM north axis / coil pair axis [-] */
    double quat[4];    /* EPM orientation (w, x, y, z) */
    double current;    /* coil pair [A] */
    int n_coils;       /* coil system: the currents [A] (least squares within
                          the bounds, somac_coil_system_currents()), the
                          weighted residual [T] and how many sit at a bound */
    double currents[SOMAC_SPEC_MAX_COILS];
    double residual;
    int n_bound;
    somac_loads loads;
} somac_actuation;

int somac_actuation_of(somac *s, const somac_state *st, somac_actuation *out);

/* The sources of the paper's two setups: a coil pair fitted to its measured
 * 42/38/42 mT profile (data/coils_paper.ini) and an N52-like 50 mm EPM 40 mT
 * above the tip (data/epm_ur5e.ini). */
void somac_setup_coils_paper(somac_source_spec *sp);
void somac_setup_epm_ur5e(somac_source_spec *sp);

/* The paper's "gradient effects are negligible", tested for design d in its
 * source (d->source), per gamma: the largest ratio of gradient-force torque
 * to field torque on the pivot spring (compensated schedule), the pivot
 * errors compensated, open loop and in the uniform model, the shape change
 * against the uniform model (shape error and tip shift, both schedules),
 * the largest out-of-plane force, and for an exact cylinder magnet the
 * largest magnet displacement between its dipole model and it (compensated).
 * A gamma that fails has status != SOMAC_OK and zeros.  Allocates only
 * temporary contexts. */
typedef struct somac_gradient_row {
    double gamma;                 /* [rad] */
    int status;
    double ratio;                 /* [-] */
    double sigma, dmax;           /* compensated, eq. (14), (15) [m] */
    double sigma_open, dmax_open; /* open loop [m] */
    double sigma_uniform;         /* the uniform model's [m] */
    double shape_comp, shape_open;/* somac_shape_error() vs uniform [m] */
    double tip_comp, tip_open;    /* tip shift vs uniform [m] */
    double out_of_plane;          /* largest |F_x| on a magnet [N] */
    double dipole_diff;           /* [m]; 0 unless an exact magnet */
    char reason[200];             /* why, when status != SOMAC_OK (the solve's message,
                                     e.g. a named contact with a coil's wire); else "" */
} somac_gradient_row;

int somac_gradient_study(const somac_design *d, int n, const double *gamma,
                         somac_gradient_row *rows, char *msg, size_t msglen);

/* Bending and propulsion efficiency of one advancement (Section IV-C). */
typedef struct somac_efficiency {
    double gamma;                          /* [rad] */
    int lengths;                           /* N - 1 (t = 2..N) */
    double bending[SOMAC_MAX_SEGMENTS];    /* (alpha_t + alpha_t-1) / sum alpha, per t */
    double propulsion[SOMAC_MAX_SEGMENTS]; /* per push t -> t+1 (N - 2 values) */
    double bending_mean, bending_sd;       /* sd with 1/(n-1) */
    double propulsion_mean, propulsion_sd;
    int bending_defined;                   /* 0 when the chain is straight (0/0) */
} somac_efficiency;

int somac_efficiency_of(const somac *s, const somac_advance *a, somac_efficiency *out);

/* Efficiency of the context's design (ea, oka) beside the same design with
 * bending stiffnesses kb_cmp[0..N-1] and the same solver options (eb, okb),
 * for each of the n directions gamma[i] [rad] (Fig. 6 g-i).  The four arrays
 * have n entries and belong to the caller; ok[i] is 0 where that advancement
 * did not converge (its entry then holds only gamma).  Returns SOMAC_EDESIGN
 * when the design itself cannot advance, SOMAC_EINVAL when kb_cmp is
 * rejected ("comparison stiffness: ..."), SOMAC_ENOMEM; the reason is on s.
 * Allocates (and frees) a comparison context. */
int somac_efficiency_compare(somac *s, const double *kb_cmp, int n, const double *gamma,
                             somac_efficiency *ea, int *oka, somac_efficiency *eb, int *okb);

/* The paper's non-optimised comparison [k1, k2, 2 kN, 2 kN, 4 kN, 4 kN]; for
 * other N, springs 3..N take 2 kN for the first half (rounded up), 4 kN after. */
void somac_nonoptimised_stiffness(int N, const double *kb, double *out);

#ifdef __cplusplus
}
#endif
#endif /* SOMAC_ANALYSIS_H */
