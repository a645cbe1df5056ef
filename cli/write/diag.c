/* diag.c -- the command's diagnostics: one line on stderr per error, and
 * stdout checked at exit. */
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "diag.h"

static int reported; /* an error is on stderr: the exit code already says so */
static int json_errors; /* --json: the first error also as a JSON object on stdout */

void cli_json_errors(int on)
{
    json_errors = on;
}

/* {"status": "error", "error": "..."} on stdout (the error text escaped). */
static void json_error(const char *buf)
{
    fputs("{\"status\": \"error\", \"error\": \"", stdout);
    for (const unsigned char *c = (const unsigned char *)buf; *c; c++)
        if (*c == '"' || *c == '\\')
            fprintf(stdout, "\\%c", *c);
        else if (*c < 0x20 || *c == 0x7f)
            fprintf(stdout, "\\u%04x", *c);
        else
            fputc(*c, stdout);
    fputs("\"}\n", stdout);
    fflush(stdout);
}

/* Every command's stdout is checked at exit (help and version texts too):
 * a failed write, flush or close -- a full disk, /dev/full -- must not end
 * with exit 0.  Registered before main() runs, so cli/somac.c needs no call. */
static void close_stdout(void)
{
    int bad = ferror(stdout);
    if ((fclose(stdout) != 0 || bad) && !reported) {
        fprintf(stderr, "somac: cannot write output: %s\n",
                errno ? strerror(errno) : "write error");
        _exit(EXIT_IO);
    }
}

__attribute__((constructor)) static void check_stdout_at_exit(void)
{
    atexit(close_stdout);
}

static void put_line(const char *prefix, const char *buf);

void cli_warn(const char *fmt, ...)
{
    char buf[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    put_line("somac: warning: ", buf);
}

void cli_error(const char *fmt, ...)
{
    char buf[2048];
    reported = 1;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    put_line("somac: ", buf);
    if (json_errors == 1) {
        json_errors = 2; /* one object: the first error */
        json_error(buf);
    }
}

static void put_line(const char *prefix, const char *buf)
{
    /* one line, whatever a path or a library message holds: control bytes
     * escaped (echoed input is already cut by somac_sanitize()) */
    fputs(prefix, stderr);
    for (const unsigned char *c = (const unsigned char *)buf; *c; c++)
        if (*c < 0x20 || *c == 0x7f)
            fprintf(stderr, "\\x%02x", *c);
        else
            fputc(*c, stderr);
    fputc('\n', stderr);
}
