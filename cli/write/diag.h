/* diag.h -- the bottom of the somac command: its exit codes, its one-line
 * diagnostics on stderr and the check of stdout at exit, shared by the
 * writers (cli/write/), the common options (cli/common.c) and the commands
 * (cli/cmd/). */
#ifndef SOMAC_CLI_DIAG_H
#define SOMAC_CLI_DIAG_H

#include <math.h>

/* Exit codes (documented in README.md and somac.1). */
enum {
    EXIT_OK = 0,
    EXIT_IO = 1,      /* output could not be written; out of memory */
    EXIT_USAGE = 2,   /* bad command line */
    EXIT_INPUT = 3,   /* bad design file or value */
    EXIT_NOCONV = 4,  /* the solver did not converge */
    EXIT_DESIGN = 5   /* physically impossible design */
};

/* "somac: message" on stderr. */
void cli_error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/* With on = 1 (--json), the first cli_error() also prints
 * {"status": "error", "error": "message"} on stdout. */
void cli_json_errors(int on);

/* "somac: warning: message" on stderr (the run goes on). */
void cli_warn(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/* Angles are shown in degrees. */
#define RAD2DEG (180.0 / M_PI)

#endif
