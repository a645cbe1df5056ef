/* msg.c -- the one formatter of the library's one-line messages. */
#include <stdarg.h>
#include <stdio.h>

#include "util_impl.h"

int somac__msg(char *buf, size_t len, const char *fmt, ...)
{
    if (buf && len) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(buf, len, fmt, ap);
        va_end(ap);
    }
    return SOMAC_EINVAL;
}
