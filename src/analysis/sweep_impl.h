/* sweep_impl.h -- private to libsomac: the sweep CSV's rows written in
 * order from blocks formatted on any thread (sweep_csv.c), shared by
 * somac_sweep_write_csv_threads() and the sweep run that formats each block
 * of rows right after solving it (somac_sweep_run_csv(), sweep.c). */
#ifndef SOMAC_SWEEP_IMPL_H
#define SOMAC_SWEEP_IMPL_H

#include <stdio.h>

#include "somac/sweep.h"
#include "analysis_impl.h"

typedef struct somac__csv_sink somac__csv_sink;

/* Write the header of sw's CSV to f and return a sink for nblocks blocks of
 * rows; NULL when out of memory.  sw->naxes and sw->axis must be set. */
somac__csv_sink *somac__csv_open(const somac_sweep *sw, FILE *f, int nblocks);
/* Format rows i0..i1-1 of sw as block k (each block once, from any thread),
 * then write the finished blocks that are next in order unless another
 * thread is writing (no thread waits).  reasons[i - i0] is the reason text
 * of a failed row (NULL: none); reasons NULL takes them from sw->reasons
 * (only when no thread adds reasons).  ok 0: the rows are missing (out of
 * memory), the CSV fails. */
void somac__csv_block(somac__csv_sink *o, const somac_sweep *sw, int k, int i0, int i1,
                      const char *const *reasons, int ok);
/* Write what is left and free the sink: SOMAC_OK, SOMAC_ENOMEM, or
 * SOMAC_EINVAL when a write failed (nothing after it is written). */
int somac__csv_close(somac__csv_sink *o);

/* One thread's block buffers, kept from one sweep to the next that the
 * same thread runs (reproduce runs its two sweeps in a row): the second
 * sweep writes into pages the first faulted in, and the standard shapes the
 * caller has solved are not solved again.  Zero-initialise; free with
 * somac__sweep_ws_free().  The results are those of somac_sweep_run(). */
typedef struct somac__sweep_lane somac__sweep_lane;
typedef struct somac__sweep_ws {
    somac *ctx;          /* [SWEEP_BLOCK] the cases' contexts */
    somac **cp;
    /* [SWEEP_BLOCK] their advancements, compact (somac__batch_advance()):
     * the headers, the last state solved, the shape error's sums */
    somac__adv_head *head;
    double (*pivot)[2];  /* [SWEEP_BLOCK * SOMAC_MAX_SEGMENTS] their pivots, packed */
    somac__adv_work work; /* the batch's scratch */
    somac_state *last;
    somac_state **lastp;
    somac__sweep_lane *lane;
    somac_advance *gen;  /* one, for a case in a general source (on first use) */
    double *gam;
    int *cs;
    const char **rs;
    somac_advance *ref;  /* [nref] the standard shapes */
    int nref;
    /* the standard shapes the caller has: given[g] is somac_advance_gamma()
     * of the sweep's base toward gamma value g, done (status SOMAC_OK)
     * where given_ok[g]; the others are solved (NULL given: all) */
    const somac_advance *given;
    const int *given_ok;
} somac__sweep_ws;
/* somac_sweep_run() with ws's buffers on the caller's thread */
int somac__sweep_run_ws(somac *base, const somac_axis *axes, int naxes,
                        const somac_axis *gamma, int nthreads, somac_progress_fn progress,
                        void *user, somac__sweep_ws *ws, somac_sweep **out);
void somac__sweep_ws_free(somac__sweep_ws *ws);

#endif
