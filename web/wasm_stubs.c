/* wasm_stubs.c -- what the WebAssembly build (SOMAC_WASM) puts in place of
 * GSL.  The browser build leaves out src/solve/hybrid.c (GSL's hybridsj, the
 * fallback after a failed Newton solve) and src/measure/ (SVD, multifit):
 * here a failed Newton solve stays a failure (SOMAC_ENOCONV, with the
 * library's own message from the caller), it is never replaced by a shape.
 * The physics -- residuals, Jacobians, Newton, continuation, relaxation --
 * is the library's, compiled from the same sources. */
#include <gsl/gsl_errno.h>

#include "solve/solve_impl.h"

int somac__hybrid(const somac__problem *p, double *x, somac_stats *st)
{
    (void)p;
    (void)x;
    (void)st;
    return SOMAC_ENOCONV;
}

gsl_error_handler_t *gsl_set_error_handler_off(void)
{
    return 0;
}
