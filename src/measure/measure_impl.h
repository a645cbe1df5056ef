/* measure_impl.h -- private to libsomac: pieces shared by the files of
 * src/measure/.  It sits on top of the library: synthesis and calibration
 * build stack contexts and solve stages (analysis/, model/).  tests/ and
 * bench/ may include it. */
#ifndef SOMAC_MEASURE_IMPL_H
#define SOMAC_MEASURE_IMPL_H

#include "somac/io.h"
#include "somac/measure.h"
#include "analysis/analysis_impl.h"

/* "theta" for SOMAC_EXP_SHAPE, "gamma" for SOMAC_EXP_PIVOT: the experiment
 * column of the measurement CSV (measurements.c). */
const char *somac__exp_name(int e);

#endif
