/* measure_impl.h -- private to src/measure/: pieces shared by its files. */
#ifndef SOMAC_MEASURE_IMPL_H
#define SOMAC_MEASURE_IMPL_H

#include "somac_internal.h"

/* "theta" for SOMAC_EXP_SHAPE, "gamma" for SOMAC_EXP_PIVOT: the experiment
 * column of the measurement CSV (measurements.c). */
const char *somac__exp_name(int e);

#endif
