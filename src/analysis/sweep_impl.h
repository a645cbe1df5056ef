/* sweep_impl.h -- private to libsomac: the sweep CSV's rows written in
 * order from blocks formatted on any thread (sweep_csv.c), shared by
 * somac_sweep_write_csv_threads() and the sweep run that formats each block
 * of rows right after solving it (somac_sweep_run_csv(), sweep.c). */
#ifndef SOMAC_SWEEP_IMPL_H
#define SOMAC_SWEEP_IMPL_H

#include <stdio.h>

#include "somac/sweep.h"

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

#endif
