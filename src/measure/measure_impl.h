/* measure_impl.h -- private to libsomac: pieces shared by the files of
 * src/measure/.  It sits on top of the library: synthesis and calibration
 * build stack contexts and solve stages (analysis/, model/).  tests/ and
 * bench/ may include it. */
#ifndef SOMAC_MEASURE_IMPL_H
#define SOMAC_MEASURE_IMPL_H

#include "somac/io.h"
#include "somac/measure.h"
#include "io/io_impl.h"
#include "analysis/analysis_impl.h"

/* "theta" for SOMAC_EXP_SHAPE, "gamma" for SOMAC_EXP_PIVOT: the experiment
 * column of the measurement CSV (measurements.c). */
const char *somac__exp_name(int e);

/* index.c: captures (or groups of them) by key, in O(1): open addressing.
 * Fields a use does not key on are set to 0. */
typedef struct somac__ckey {
    int experiment;
    double angle; /* [rad] */
    int t, trial;
} somac__ckey;
typedef struct somac__index {
    size_t mask;
    somac__ckey *key;
    int *val; /* -1: empty slot */
} somac__index;
/* Room for n keys; SOMAC_ENOMEM (and *ix freed) on failure. */
int somac__index_init(somac__index *ix, int n);
void somac__index_free(somac__index *ix);
/* The value stored for k, or: if absent, -1 when insert < 0, else insert
 * (stored for k).  At most n distinct keys. */
int somac__index_get(somac__index *ix, const somac__ckey *k, int insert);

#endif
