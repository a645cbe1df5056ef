/* somac/sweep.h -- sensitivity sweeps of design keys over gamma (Section IV-B)
 * and their CSV writer.
 *
 * Ownership: somac_sweep_run() allocates *out; free it with
 * somac_sweep_free().  Threads: the sweep runs its cases on OpenMP threads,
 * each with its own stack context, and calls the progress callback from one
 * thread at a time; the base context is written only before and after the
 * cases (status, error text, cached k_b), so it must not be used by another
 * thread during the call.
 */
#ifndef SOMAC_SWEEP_H
#define SOMAC_SWEEP_H

#include <stdio.h>
#include "core.h"

#ifdef __cplusplus
extern "C" {
#endif

/* One swept quantity: a real-valued design key (or gamma when key < 0). */
typedef struct somac_axis {
    int key;            /* design key index; -1 for gamma */
    char name[40];      /* "field.strength" or "gamma" */
    double from, to, step; /* [SI] */
    int n;              /* number of values */
} somac_axis;

/* Parse "section.key=FROM:TO:STEP" (units allowed on each number).  FROM must
 * not exceed TO, STEP must be positive, both ends valid for the key. */
int somac_axis_parse(const char *text, somac_axis *ax, char *msg, size_t msglen);
/* Parse a gamma range "FROM:TO:STEP" within 0..180 deg. */
int somac_gamma_axis_parse(const char *text, somac_axis *ax, char *msg, size_t msglen);
double somac_axis_value(const somac_axis *ax, int i);

typedef struct somac_sweep_case {
    double value[2];     /* swept values [SI] */
    double gamma;        /* [rad] */
    double sigma, dmax;  /* pivot errors [m] */
    double shape_error;  /* against the standard shape at the same gamma [m] */
    int status;          /* SOMAC_OK, or why this case has no numbers */
} somac_sweep_case;

typedef struct somac_sweep {
    int naxes;
    somac_axis axis[2];
    somac_axis gamma;
    int segments;
    double kb[SOMAC_MAX_SEGMENTS]; /* held fixed: the base design's */
    int ncases;          /* axis[0].n * axis[1].n * gamma.n, gamma fastest */
    somac_sweep_case *cases;
} somac_sweep;

/* Progress callback: done of total cases (called from one thread at a time). */
typedef void (*somac_progress_fn)(int done, int total, void *user);

/* Sweep naxes (1 or 2) design keys over gamma with the base design's
 * stiffnesses held fixed.  nthreads <= 0: all cores for 1000 cases or more,
 * one thread below (where threads cost more than they save).  The results do
 * not depend on the thread count.  On success *out is allocated; free it with
 * somac_sweep_free().  Cases that fail keep their status; the call fails only
 * when the base design or the standard shapes cannot be computed. */
int somac_sweep_run(somac *base, const somac_axis *axes, int naxes,
                    const somac_axis *gamma, int nthreads, somac_progress_fn progress,
                    void *user, somac_sweep **out);
void somac_sweep_free(somac_sweep *sw);

/* Write the sweep as CSV (one row per case, display units in the header). */
int somac_sweep_write_csv(const somac_sweep *sw, FILE *f);

#ifdef __cplusplus
}
#endif
#endif /* SOMAC_SWEEP_H */
