/* spring_impl.h -- private to libsomac: what the files of src/spring/ build
 * on.  The spring module uses only the public API (design, CSV reader); no
 * private declarations are shared yet. */
#ifndef SOMAC_SPRING_IMPL_H
#define SOMAC_SPRING_IMPL_H

#include <math.h>

#include "somac/io.h"
#include "somac/spring.h"

#endif
