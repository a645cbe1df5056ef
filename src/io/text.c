/* text.c -- whole text files for every reader (CSV, design files, cameras):
 * size limit, directories and NUL bytes refused, a UTF-8 byte-order mark
 * skipped; then one line at a time. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "io_impl.h"

int somac__text_read(const char *path, const char *what, size_t max, char **buf,
                     size_t *len, char *msg, size_t n)
{
    *buf = NULL;
    *len = 0;
    FILE *f = fopen(path, "r");
    if (!f) {
        return somac__msg(msg, n, "%s: cannot open%s%s: %s", path, what ? " " : "", what ? what : "",
                          strerror(errno));
    }
    struct stat sb;
    if (fstat(fileno(f), &sb) == 0 && S_ISDIR(sb.st_mode)) {
        fclose(f);
        return somac__msg(msg, n, "%s: is a directory", path);
    }
    size_t cap = 0, k = 0;
    char *b = NULL;
    int line = 1, rc = SOMAC_OK;
    for (;;) {
        if (k + 65536 + 1 > cap) {
            size_t nc = cap ? 2 * cap : 65536 + 1;
            if (nc > max + 65536 + 1)
                nc = max + 65536 + 1;
            char *nb = realloc(b, nc);
            if (!nb) {
                rc = SOMAC_ENOMEM;
                somac__msg(msg, n, "%s: out of memory", path);
                break;
            }
            b = nb;
            cap = nc;
        }
        size_t got = fread(b + k, 1, cap - 1 - k, f);
        /* a NUL byte is no text: refuse it at once (reading /dev/zero stops here) */
        const char *z = memchr(b + k, '\0', got);
        if (z) {
            for (const char *c = b; c < z; c++)
                line += *c == '\n';
            rc = SOMAC_EINVAL;
            somac__msg(msg, n, "%s:%d: NUL byte at offset %zu: not a text file", path, line,
                       (size_t)(z - b));
            break;
        }
        k += got;
        if (k > max) {
            rc = SOMAC_EINVAL;
            somac__msg(msg, n, "%s: larger than %zu bytes, the limit for %s", path, max,
                       what ? what : "this file");
            break;
        }
        if (got == 0) {
            if (ferror(f)) {
                rc = SOMAC_EINVAL;
                somac__msg(msg, n, "%s: read error: %s", path, strerror(errno));
            }
            break;
        }
    }
    fclose(f);
    if (rc) {
        free(b);
        return rc;
    }
    b[k] = '\0';
    if (k >= 3 && !memcmp(b, "\xef\xbb\xbf", 3)) { /* a UTF-8 byte-order mark */
        memmove(b, b + 3, k - 2);
        k -= 3;
    }
    *buf = b;
    *len = k;
    return SOMAC_OK;
}

char *somac__text_line(char **cursor)
{
    char *p = *cursor;
    if (!p || !*p)
        return NULL;
    char *e = strchr(p, '\n');
    if (e) {
        *e = '\0';
        *cursor = e + 1;
    } else {
        *cursor = p + strlen(p);
    }
    return p;
}

char *somac__ini_line(char **cursor, int *line, char *str, int num, int *too_long)
{
    char *p = somac__text_line(cursor);
    *too_long = 0;
    if (!p)
        return NULL;
    ++*line;
    while (*p == ' ' || *p == '\t')
        p++;
    size_t len = strlen(p);
    if (len + 2 > (size_t)num) {
        *too_long = 1;
        return NULL;
    }
    memcpy(str, p, len);
    str[len] = '\n';
    str[len + 1] = '\0';
    return str;
}
