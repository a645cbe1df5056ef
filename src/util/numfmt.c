/* numfmt.c -- the shortest decimal that reads back as the same double. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "util_impl.h"

/* %.15g is exact for every decimal of 15 digits, %.17g for every double; the
 * first of %.15g, %.16g, %.17g that strtod() turns back into v bit for bit
 * is the output (%g drops trailing zeros, so 0.1 prints as "0.1").  Infinities
 * and NaN print as %g does ("inf", "-inf", "nan"). */
int somac__fmt_double(char *buf, size_t size, double v)
{
    int len = 0;
    if (!isfinite(v))
        return snprintf(buf, size, "%g", v);
    for (int prec = 15; prec <= 17; prec++) {
        char tmp[SOMAC__FMT_DOUBLE_MAX];
        len = snprintf(tmp, sizeof tmp, "%.*g", prec, v);
        double back = strtod(tmp, NULL);
        if (prec == 17 || memcmp(&back, &v, sizeof v) == 0) {
            if ((size_t)len < size)
                memcpy(buf, tmp, (size_t)len + 1);
            else if (size > 0)
                buf[0] = '\0';
            break;
        }
    }
    return len;
}
