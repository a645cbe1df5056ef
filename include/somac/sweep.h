/* somac/sweep.h -- sensitivity sweeps of design keys over gamma (Section IV-B)
 * and their CSV writer.
 *
 * Ownership: somac_sweep_run() allocates *out; free it with
 * somac_sweep_free().  Threads: the sweep runs its cases on the caller's
 * thread and nthreads - 1 POSIX threads of its own (joined before it
 * returns; none in builds without OpenMP), each with its own stack context,
 * and calls the progress callback from one thread at a time; the base context is written only before and after the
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
 * not exceed TO, STEP must be positive, both ends valid for the key.  Real
 * keys only, unless integer keys are allowed (somac_axis_parse_any). */
int somac_axis_parse(const char *text, somac_axis *ax, char *msg, size_t msglen);
/* As somac_axis_parse(), also for integer keys (spring.segments), for a
 * redesign sweep. */
int somac_axis_parse_any(const char *text, somac_axis *ax, char *msg, size_t msglen);
/* Parse a gamma range "FROM:TO:STEP" within 0..180 deg. */
int somac_gamma_axis_parse(const char *text, somac_axis *ax, char *msg, size_t msglen);
double somac_axis_value(const somac_axis *ax, int i);

typedef struct somac_sweep_case {
    double value[2];     /* swept values [SI] */
    double gamma;        /* [rad] */
    double sigma, dmax;  /* pivot errors [m] */
    double shape_error;  /* against the standard shape at the same gamma [m] */
    int status;          /* SOMAC_OK, or why this case has no numbers */
    int reason;          /* index into somac_sweep.reasons of the one-line
                            reason of a failed case, or -1 */
    int segments;        /* the case's N (differs from the base's only in a
                            redesign sweep of spring.segments) */
} somac_sweep_case;

typedef struct somac_sweep {
    int naxes;
    somac_axis axis[2];
    somac_axis gamma;
    int segments;
    double kb[SOMAC_MAX_SEGMENTS]; /* held fixed: the base design's */
    int ncases;          /* axis[0].n * axis[1].n * gamma.n, gamma fastest */
    somac_sweep_case *cases;
    int redesign;        /* 1: the stiffness design re-run per case */
    int *ref_status;     /* [gamma.n] status of the standard shape per gamma;
                            a case whose standard shape failed has
                            shape_error NaN but keeps its own numbers */
    double *case_kb;     /* redesign only: [ncases * SOMAC_MAX_SEGMENTS] the
                            case's own k_b [N m/rad] (its first segments
                            values; NULL otherwise) */
    char **reasons;      /* distinct failure reasons (nreasons) */
    int nreasons;
    int nthreads;        /* threads the run used (the CSV writer formats with
                            as many) */
    double zero_length;  /* [m] the resolution of a length: ftol (the Newton
                            residual bound, rad) times the base design's
                            total length; sigma, dmax and shape_error below
                            it are solver noise and are stored (and so
                            written in CSV and JSON) as 0 */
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

/* Flags of somac_sweep_run_flags(). */
enum { SOMAC_SWEEP_REDESIGN = 1 };
/* As somac_sweep_run(); with SOMAC_SWEEP_REDESIGN the recursive stiffness
 * design (Section III-C) is re-run for every case, so any design key may be
 * swept, integer keys (spring.segments) included; a case whose design is
 * infeasible keeps its status and reason (somac_sweep.reasons).  The shape
 * error compares with the base design's advancement and is NaN where the
 * case's N differs from the base's. */
int somac_sweep_run_flags(somac *base, const somac_axis *axes, int naxes,
                          const somac_axis *gamma, int flags, int nthreads,
                          somac_progress_fn progress, void *user, somac_sweep **out);
/* As somac_sweep_run_flags(), and the sweep's CSV written to csv while the
 * cases are solved: each thread formats the rows of the block it has just
 * solved, and the blocks are written in order, so the text is byte for byte
 * what somac_sweep_write_csv() writes, on any thread count.  A CSV error
 * (SOMAC_ENOMEM, or SOMAC_EINVAL when a write failed) fails the call; *out
 * is then NULL and csv holds an incomplete text. */
int somac_sweep_run_csv(somac *base, const somac_axis *axes, int naxes,
                        const somac_axis *gamma, int flags, int nthreads,
                        somac_progress_fn progress, void *user, FILE *csv, somac_sweep **out);
/* The default gamma axis of a design: 0..somac_design_gamma_max(d) in steps of
 * at most 10 deg that divide it. */
void somac_gamma_axis_default(const somac_design *d, somac_axis *ax);

/* Write the sweep as CSV (one row per case, display units in the header;
 * numbers as the shortest decimal that reads back bit for bit).  The rows are formatted in parallel, in
 * blocks, on sw->nthreads threads and written in order; SOMAC_ENOMEM or
 * SOMAC_EINVAL (a write error) on failure. */
int somac_sweep_write_csv(const somac_sweep *sw, FILE *f);
/* The same on nthreads threads (<= 0: sw->nthreads). */
int somac_sweep_write_csv_threads(const somac_sweep *sw, FILE *f, int nthreads);

#ifdef __cplusplus
}
#endif
#endif /* SOMAC_SWEEP_H */
