/* gsl/gsl_errno.h for the WebAssembly build only (SOMAC_WASM): the browser
 * build links no GSL, and src/model/context.c needs only this declaration
 * (wasm_stubs.c defines it as a no-op). */
#ifndef SOMAC_WEB_GSL_ERRNO_H
#define SOMAC_WEB_GSL_ERRNO_H
typedef void gsl_error_handler_t(const char *reason, const char *file, int line,
                                 int gsl_errno);
gsl_error_handler_t *gsl_set_error_handler_off(void);
#endif
