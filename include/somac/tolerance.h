/* somac/tolerance.h -- manufacturing tolerance study (issue 14): Monte Carlo
 * over perturbed prototypes driven open loop by the nominal advancement
 * schedule, distributions of the pivot errors (eqs. 14-15), tip and shape
 * error against the nominal model, and Sobol sensitivity indices.
 *
 * Random numbers: Philox4x64-10 (Random123), keyed by the seed and counted by
 * (sample, factor, stream, block), so every sample's draws are the same
 * whatever thread or process evaluates it.  Statistics are accumulated
 * exactly (fixed-point integer sums, integer histogram counts, min/max), so
 * merging partial results in any order gives bit-identical output: threads
 * and MPI ranks change only the speed.
 *
 * Ownership: somac_tol_create() allocates a study; free it with
 * somac_tol_free().  Threads: somac_tol_run() uses OpenMP itself; calls on one
 * study must not overlap.  The library never links MPI: a caller reduces
 * somac_tol_raw() buffers with somac_tol_merge_raw().
 */
#ifndef SOMAC_TOLERANCE_H
#define SOMAC_TOLERANCE_H

#include <stddef.h>
#include <stdint.h>

#include "core.h"

#ifdef __cplusplus
extern "C" {
#endif

/* One tolerance: a distribution of the error about the nominal value. */
typedef enum { SOMAC_TOL_NONE = 0, SOMAC_TOL_NORMAL, SOMAC_TOL_UNIFORM } somac_tol_dist;

typedef struct somac_tol {
    int dist;      /* somac_tol_dist */
    int relative;  /* 1: value is a fraction of the nominal value */
    double value;  /* normal: standard deviation; uniform: half-width
                      [SI, or a fraction when relative] */
} somac_tol;

/* The tolerances other than the per-spring stiffness. */
typedef enum {
    SOMAC_TOL_REMANENCE = 0, /* B_r of every magnet (one batch) */
    SOMAC_TOL_MAGNET_LENGTH, /* l_m [m] */
    SOMAC_TOL_MAGNET_DIAMETER, /* d_m [m] */
    SOMAC_TOL_SPRING_LENGTH, /* l_s [m] (r_d scaled, alpha_d kept) */
    SOMAC_TOL_FIELD,         /* |B| [T], one value per prototype run */
    SOMAC_TOL_PROTRACTOR,    /* field direction error, independent per state
                                (gamma, t): a hand-set protractor [rad] */
    SOMAC_TOL_BASE_POSITION, /* clamp position (y and z independently) [m] */
    SOMAC_TOL_BASE_ANGLE,    /* clamp angle against the field frame [rad] */
    SOMAC_TOL_MEASUREMENT,   /* measured magnet centre, each coordinate [m] */
    SOMAC_TOL_NPARAMS
} somac_tol_param;

typedef struct somac_tol_spec {
    int segments;                      /* N: kb[] has N entries */
    somac_tol kb[SOMAC_MAX_SEGMENTS];  /* k_b,n, independent per spring */
    somac_tol param[SOMAC_TOL_NPARAMS];
} somac_tol_spec;

/* INI key of a parameter in [tolerance] ("remanence", ...). */
const char *somac_tol_param_name(int p);

/* All tolerances zero (the nominal prototype). */
void somac_tol_zero(somac_tol_spec *sp, int segments);
/* The paper's prototype (Sections V-VI), each value justified in
 * tolerance.c: k_b normal 3.11 % (RMS of Table II's e_kb), field uniform
 * +-2 mT (38-42 mT), protractor normal 1 deg, measurement normal 0.05 mm,
 * base position normal 0.05 mm, base angle normal 0.5 deg, remanence
 * normal 1 %, magnet length and diameter uniform +-0.05 mm, spring length
 * normal 0.05 mm. */
void somac_tol_default(somac_tol_spec *sp, int segments);

/* Read the [tolerance] section of the design file at path (other sections
 * are skipped; the design reader checks them).  Without the section *found
 * is 0 and sp is unchanged; with it sp holds exactly the keys given (others
 * zero).  Values read "normal 3 %", "uniform 2 mT", "normal 1 deg", and
 * stiffness takes one value or N comma-separated ones.  On failure returns
 * SOMAC_EINVAL with "path:line: tolerance.key: problem" and sp unchanged. */
int somac_tol_load(somac_tol_spec *sp, int segments, const char *path, int *found,
                   char *msg, size_t msglen);

/* ------------------------------------------------------------------------ */
/* The study                                                                 */

#define SOMAC_TOL_MAX_GAMMA 64

typedef struct somac_tol_opts {
    long samples;      /* Monte Carlo samples (>= 1) */
    long sobol;        /* base samples of the Sobol estimators (0: none;
                          <= samples, <= 2^20); costs sobol * (factors + 1)
                          extra evaluations */
    uint64_t seed;
    int threads;       /* 0: OpenMP default */
    int ngamma;        /* directions, 1..SOMAC_TOL_MAX_GAMMA */
    double gamma[SOMAC_TOL_MAX_GAMMA]; /* [rad] */
} somac_tol_opts;

typedef struct somac_tol_study somac_tol_study; /* opaque */

/* Solve the nominal advancements (s's design and stiffnesses) and allocate
 * the accumulators.  Returns NULL when out of memory; otherwise check
 * somac_tol_status() (a nominal failure leaves the reason in
 * somac_tol_errmsg()). */
somac_tol_study *somac_tol_create(somac *s, const somac_tol_spec *sp,
                                  const somac_tol_opts *o);
void somac_tol_free(somac_tol_study *st);
int somac_tol_status(const somac_tol_study *st);
const char *somac_tol_errmsg(const somac_tol_study *st);

/* Evaluate the work items [from, to) of 0..somac_tol_items()-1 (blocks of
 * samples) and add them to the study's accumulators.  Items may be run in
 * any split and order (threads, ranks): the result is the same. */
long somac_tol_items(const somac_tol_study *st);
int somac_tol_run(somac_tol_study *st, long from, long to);
/* Run the items i with i % stride == offset (a rank's share). */
int somac_tol_run_strided(somac_tol_study *st, long offset, long stride);

/* The accumulators as one contiguous buffer of somac_tol_raw_size() bytes
 * (owned by the study), and the exact merge of such buffers: dst += src. */
size_t somac_tol_raw_size(const somac_tol_study *st);
void *somac_tol_raw(somac_tol_study *st);
void somac_tol_merge_raw(void *dst, const void *src);

/* ---- results ---- */

/* Quantities per sample and gamma.  Tip and shape error are against the
 * nominal model's state; per gamma they are the mean over the lengths. */
typedef enum {
    SOMAC_TOLQ_SIGMA = 0, /* sigma_gamma, eq. (14) [m] */
    SOMAC_TOLQ_DMAX,      /* d_gamma,max, eq. (15) [m] */
    SOMAC_TOLQ_TIP,       /* |p_1 - p_1,nominal| [m] */
    SOMAC_TOLQ_SHAPE,     /* RMSE over the t+1 magnets [m] */
    SOMAC_TOLQ_N
} somac_tol_quantity;

#define SOMAC_TOL_NPCT 5
extern const double somac_tol_percentiles[SOMAC_TOL_NPCT]; /* 5 25 50 75 95 */

typedef struct somac_tol_stat {
    long n;            /* samples counted */
    double mean, sd;   /* sd with 1/(n-1) [m] */
    double min, max;   /* [m] */
    double pct[SOMAC_TOL_NPCT]; /* from the histogram (bin width below) [m] */
    double nominal;    /* the nominal model's value [m] */
} somac_tol_stat;

/* Statistics of quantity q for direction index g (0..ngamma-1, or -1 pooled
 * over all directions) and length t (0: per gamma; 2..N: that length, for TIP
 * and SHAPE only).  SOMAC_EINVAL for an index out of range. */
int somac_tol_stat_of(const somac_tol_study *st, int q, int g, int t, somac_tol_stat *out);
/* The histogram behind it: *nbins counts over [0, nbins * width) plus the
 * overflow in counts[nbins]. */
int somac_tol_hist(const somac_tol_study *st, int q, int g, int t,
                   const int64_t **counts, int *nbins, double *width);
/* Samples evaluated, and those left out of every statistic: a state with no
 * equilibrium near the nominal one (Newton from it fails) nor on the way from
 * theta = 0 (somac_shape_state(): e.g. gamma = 180 deg, t = 2 with soft tip springs,
 * where the tip folds onto the chain and the model has no contact). */
long somac_tol_done(const somac_tol_study *st);
long somac_tol_failed(const somac_tol_study *st);
/* States whose Newton solve from the nominal state failed and that were
 * solved by continuation from theta = 0 instead (somac_shape_state()). */
long somac_tol_fallbacks(const somac_tol_study *st);
/* Stage solves made (for throughput). */
long long somac_tol_solves(const somac_tol_study *st);

/* Sobol indices of factor f (0..somac_tol_factors()-1: springs 1..N, then
 * the somac_tol_param in order) for the per-sample mean over gamma of
 * quantity q: Saltelli's (2010) first-order estimator with f(B) centred on
 * the sample mean, Jansen's total, 95 % intervals from the central limit
 * theorem by the delta method (the variance's own error included).
 * active = 0 for a zero tolerance; NaN indices when the output does not vary. */
typedef struct somac_tol_sobol {
    int active;
    long n;                 /* base samples used */
    double first, first_ci; /* S_i +- half-width */
    double total, total_ci; /* S_T,i +- half-width */
} somac_tol_sobol;

int somac_tol_factors(const somac_tol_study *st);
/* Name of factor f ("stiffness.3", "field", ...) into buf. */
const char *somac_tol_factor_name(const somac_tol_study *st, int f, char *buf, size_t n);
int somac_tol_sobol_of(const somac_tol_study *st, int q, int f, somac_tol_sobol *out);

#ifdef __cplusplus
}
#endif
#endif /* SOMAC_TOLERANCE_H */
