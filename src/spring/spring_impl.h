/* spring_impl.h -- private to libsomac: what the files of src/spring/ build
 * on: the public API (design, CSV reader, advancement, efficiency), the
 * message formatter and the comparison contexts of analysis/.  No private
 * declarations of its own are shared yet. */
#ifndef SOMAC_SPRING_IMPL_H
#define SOMAC_SPRING_IMPL_H

#include <math.h>

#include "somac/io.h"
#include "somac/spring.h"
#include "util/util_impl.h"
#include "analysis/analysis_impl.h"

#endif
