/* design_file.c -- INI design files (inih) and "section.key=value" overrides.
 *
 * inih is built without line numbers in its handler, so the file is fed
 * through ini_parse_stream() with a reader that counts lines; the reader also
 * checks section headers, which inih reports only when a key follows them.
 * Every message reads "file:line: section.key: problem".  The file is applied
 * to a copy; the caller's design changes only if the whole file is good.
 */
#include <ctype.h>
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ini.h>

#include "io_impl.h"

typedef struct {
    char *cur;                   /* the rest of the file (somac__text_read) */
    const char *path;
    int line;                    /* lines read so far */
    somac_design d;              /* working copy */
    int seen[128];                /* line where each key was set, 0 = unset */
    int failed;                  /* first error recorded */
    char *msg;
    size_t n;
} loader;

static void record(loader *L, int line, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void record(loader *L, int line, const char *fmt, ...)
{
    if (L->failed)
        return;
    L->failed = 1;
    char sub[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(sub, sizeof sub, fmt, ap);
    va_end(ap);
    somac__msg(L->msg, L->n, "%s:%d: %s", L->path, line, sub);
}

/* Sections whose keys another reader owns (they are skipped here). */
static const char *const other_sections[] = {"tolerance"};

static int other_section(const char *name)
{
    for (size_t k = 0; k < sizeof other_sections / sizeof other_sections[0]; k++)
        if (!strcmp(other_sections[k], name))
            return 1;
    return 0;
}

static int known_section(const char *name)
{
    if (other_section(name))
        return 1;
    for (int k = 0; k < somac__nkeys; k++)
        if (!strcmp(somac__keys[k].section, name))
            return 1;
    return 0;
}

/* fgets on the buffer: counts lines, rejects over-long ones, passes an
 * indented line as if it were not indented (inih would take it for a
 * continuation of the key before), and checks "[section]". */
static char *reader(char *str, int num, void *stream)
{
    loader *L = stream;
    int too_long;
    if (L->failed || !somac__ini_line(&L->cur, &L->line, str, num, &too_long)) {
        if (!L->failed && too_long)
            record(L, L->line, "line is longer than %d characters", num - 2);
        return NULL;
    }
    const char *p = str;
    if (*p == '[') {
        const char *e = strchr(p, ']');
        char name[64], t[SOMAC_SANITIZE_MAX];
        size_t k = e ? (size_t)(e - p - 1) : 0;
        if (!e || k >= sizeof name) {
            record(L, L->line, "malformed section header");
            return NULL;
        }
        memcpy(name, p + 1, k);
        name[k] = '\0';
        if (!known_section(name)) {
            record(L, L->line,
                   "unknown section [%s] (sections: magnet, spring, field, lumen, source, gravity, coil1..coil8, tolerance)",
                   somac_sanitize(name, t, sizeof t));
            return NULL;
        }
    }
    return str;
}

static int handler(void *user, const char *section, const char *name, const char *value)
{
    loader *L = user;
    char sub[200], full[2 * SOMAC_SANITIZE_MAX + 2], t1[SOMAC_SANITIZE_MAX],
        t2[SOMAC_SANITIZE_MAX];
    if (L->failed)
        return 0;
    if (!*section) {
        record(L, L->line, "key '%s' is outside a section", somac_sanitize(name, t1, sizeof t1));
        return 0;
    }
    if (other_section(section))
        return 1; /* e.g. [tolerance]: read by somac_tol_load() */
    snprintf(full, sizeof full, "%s.%s", somac_sanitize(section, t1, sizeof t1),
             somac_sanitize(name, t2, sizeof t2));
    int k = somac__key_find(section, name);
    if (k < 0) {
        snprintf(full, sizeof full, "%s.%s", section, name);
        somac__key_unknown(full, sub, sizeof sub);
        record(L, L->line, "%s", sub);
        return 0;
    }
    if (L->seen[k]) {
        snprintf(sub, sizeof sub, "duplicate key (first set on line %d)", L->seen[k]);
        record(L, L->line, "%s: %s", full, sub);
        return 0;
    }
    L->seen[k] = L->line;
    if (somac__key_set(&L->d, k, value, sub, sizeof sub)) {
        record(L, L->line, "%s: %s", full, sub);
        return 0;
    }
    return 1;
}

int somac_design_load(somac_design *d, const char *path, char *msg, size_t n)
{
    loader L = {.path = path, .d = *d, .msg = msg, .n = n};
    char *text;
    size_t size;
    int rc = somac__text_read(path, "design file", SOMAC_INI_MAX_BYTES, &text, &size, msg, n);
    if (rc)
        return rc;
    L.cur = text;
    rc = ini_parse_stream(reader, &L, handler, &L);
    free(text);
    if (rc > 0 && !L.failed) /* a line inih could not parse */
        record(&L, rc, "syntax error (expected 'key = value' or '[section]')");
    if (rc < 0 && !L.failed)
        record(&L, 0, "out of memory while reading");
    if (L.failed)
        return SOMAC_EINVAL;
    /* values that must agree with each other */
    int key;
    char sub[200];
    if (somac__design_check(&L.d, &key, sub, sizeof sub)) {
        int line = key >= 0 ? L.seen[key] : 0;
        if (line)
            return somac__msg(msg, n, "%s:%d: %s", path, line, sub);
        return somac__msg(msg, n, "%s: %s", path, sub);
    }
    *d = L.d;
    return SOMAC_OK;
}

int somac_design_set(somac_design *d, const char *assign, char *msg, size_t n)
{
    const char *eq = strchr(assign, '=');
    const char *dot = strchr(assign, '.');
    char sub[200], t[SOMAC_SANITIZE_MAX];
    if (!eq || !dot || dot > eq || (size_t)(dot - assign) >= 32 || (size_t)(eq - dot - 1) >= 32)
        return somac__msg(msg, n, "'%s': expected SECTION.KEY=VALUE",
                          somac_sanitize(assign, t, sizeof t));
    char full[72]; /* "section.key" */
    memcpy(full, assign, (size_t)(eq - assign));
    full[eq - assign] = '\0';
    int k = somac__key_lookup(assign, (size_t)(eq - assign));
    if (k < 0)
        return somac__key_unknown(full, msg, n);
    somac_design tmp = *d;
    if (somac__key_set(&tmp, k, eq + 1, sub, sizeof sub))
        return somac__msg(msg, n, "%s: %s", full, sub);
    *d = tmp;
    return SOMAC_OK;
}
