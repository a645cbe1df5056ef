/* csv.c -- small CSV tables with units in the header ("x [mm]"): the
 * generic reader.  No quoting: cells are plain numbers and words.  The file
 * is read by text.c; the sweep writer is analysis/sweep_csv.c. */
#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io_impl.h"

struct somac_csv {
    char *path;
    int ncols, nrows, cap;
    char **head, **unit;  /* ncols */
    char **cells;         /* nrows * ncols */
    int *lines;           /* nrows */
};

static char *dup(const char *s, size_t n)
{
    char *p = malloc(n + 1);
    if (p) {
        memcpy(p, s, n);
        p[n] = '\0';
    }
    return p;
}

static char *trim(char *s)
{
    while (isspace((unsigned char)*s))
        s++;
    size_t n = strlen(s);
    while (n && isspace((unsigned char)s[n - 1]))
        s[--n] = '\0';
    return s;
}

/* Split line in place at commas. */
static int split(char *line, char **cell, int max)
{
    int n = 0;
    for (char *p = line;; n++) {
        char *c = strchr(p, ',');
        if (n == max)
            return -1;
        if (c)
            *c = '\0';
        cell[n] = trim(p);
        if (!c)
            return n + 1;
        p = c + 1;
    }
}

void somac_csv_free(somac_csv *c)
{
    if (!c)
        return;
    for (int j = 0; j < c->ncols; j++) {
        free(c->head ? c->head[j] : NULL);
        free(c->unit ? c->unit[j] : NULL);
    }
    for (long i = 0; i < (long)c->nrows * c->ncols; i++)
        free(c->cells[i]);
    free(c->head);
    free(c->unit);
    free(c->cells);
    free(c->lines);
    free(c->path);
    free(c);
}

#define MAXCOLS 64
#define MAXLINE 4096

int somac_csv_read(const char *path, somac_csv **out, char *msg, size_t n)
{
    *out = NULL;
    char *text, *cur, *line, *cell[MAXCOLS];
    size_t size;
    int rc = somac__text_read(path, NULL, SOMAC_CSV_MAX_BYTES, &text, &size, msg, n);
    if (rc)
        return rc;
    somac_csv *c = calloc(1, sizeof *c);
    int lineno = 0;
    rc = SOMAC_ENOMEM;
    if (!c || !(c->path = dup(path, strlen(path))))
        goto fail;
    cur = text;
    while ((line = somac__text_line(&cur))) {
        lineno++;
        if (strlen(line) > MAXLINE) {
            rc = SOMAC_EINVAL;
            somac__msg(msg, n, "%s:%d: line is longer than %d characters", path, lineno,
                       MAXLINE);
            goto fail;
        }
        char *t = trim(line);
        if (!*t || *t == '#')
            continue;
        int k = split(t, cell, MAXCOLS);
        if (k < 0) {
            rc = SOMAC_EINVAL;
            somac__msg(msg, n, "%s:%d: more than %d columns", path, lineno, MAXCOLS);
            goto fail;
        }
        if (!c->head) { /* header: "name [unit]" */
            c->ncols = k;
            c->head = calloc((size_t)k, sizeof *c->head);
            c->unit = calloc((size_t)k, sizeof *c->unit);
            if (!c->head || !c->unit)
                goto fail;
            for (int j = 0; j < k; j++) {
                char *br = strchr(cell[j], '['), *name = cell[j], *u = "";
                if (br) {
                    char *e = strchr(br, ']');
                    if (!e || e[1]) {
                        rc = SOMAC_EINVAL;
                        char q[SOMAC_SANITIZE_MAX];
                        somac__msg(msg, n, "%s:%d: header '%s': expected 'name [unit]'",
                                   path, lineno, somac_sanitize(cell[j], q, sizeof q));
                        goto fail;
                    }
                    *br = *e = '\0';
                    u = trim(br + 1);
                    name = trim(name);
                }
                if (!*name) {
                    rc = SOMAC_EINVAL;
                    somac__msg(msg, n, "%s:%d: header column %d has no name", path,
                               lineno, j + 1);
                    goto fail;
                }
                for (int i = 0; i < j; i++)
                    if (!strcmp(c->head[i], name)) {
                        rc = SOMAC_EINVAL;
                        char q[SOMAC_SANITIZE_MAX];
                        somac__msg(msg, n, "%s:%d: column '%s' appears twice", path,
                                   lineno, somac_sanitize(name, q, sizeof q));
                        goto fail;
                    }
                if (!(c->head[j] = dup(name, strlen(name))) || !(c->unit[j] = dup(u, strlen(u))))
                    goto fail;
            }
            continue;
        }
        if (k != c->ncols) {
            rc = SOMAC_EINVAL;
            somac__msg(msg, n, "%s:%d: %d cells, the header has %d", path, lineno, k,
                       c->ncols);
            goto fail;
        }
        if (c->nrows == c->cap) {
            int cap = c->cap ? 2 * c->cap : 64;
            char **cells = realloc(c->cells, sizeof(char *) * (size_t)cap * (size_t)c->ncols);
            if (!cells)
                goto fail;
            c->cells = cells;
            int *lines = realloc(c->lines, sizeof(int) * (size_t)cap);
            if (!lines)
                goto fail;
            c->lines = lines;
            c->cap = cap;
        }
        for (int j = 0; j < k; j++) {
            char **dst = &c->cells[(size_t)c->nrows * c->ncols + j];
            if (!(*dst = dup(cell[j], strlen(cell[j])))) {
                for (int i = 0; i < j; i++)
                    free(c->cells[(size_t)c->nrows * c->ncols + i]);
                goto fail;
            }
        }
        c->lines[c->nrows++] = lineno;
    }
    if (!c->head) {
        rc = SOMAC_EINVAL;
        somac__msg(msg, n, "%s: no header row", path);
        goto fail;
    }
    free(text);
    *out = c;
    return SOMAC_OK;
fail:
    if (rc == SOMAC_ENOMEM)
        somac__msg(msg, n, "%s: out of memory", path);
    free(text);
    somac_csv_free(c);
    return rc;
}

int somac_csv_rows(const somac_csv *c) { return c->nrows; }
int somac_csv_cols(const somac_csv *c) { return c->ncols; }
const char *somac_csv_header(const somac_csv *c, int j) { return c->head[j]; }
const char *somac_csv_unit(const somac_csv *c, int j) { return c->unit[j]; }
int somac_csv_line(const somac_csv *c, int i) { return c->lines[i]; }

const char *somac_csv_cell(const somac_csv *c, int i, int j)
{
    return c->cells[(size_t)i * c->ncols + j];
}

int somac_csv_find(const somac_csv *c, const char *name)
{
    for (int j = 0; j < c->ncols; j++)
        if (!strcmp(c->head[j], name))
            return j;
    return -1;
}

int somac_csv_number(const somac_csv *c, int i, int j, somac_quantity q, double *v,
                     char *msg, size_t n)
{
    char text[160], sub[400], h[SOMAC_SANITIZE_MAX];
    const char *cell = somac_csv_cell(c, i, j);
    somac_sanitize(c->head[j], h, sizeof h);
    if (!*cell) {
        return somac__msg(msg, n, "%s:%d: column '%s': empty cell", c->path, c->lines[i], h);
    }
    /* the header's unit applies unless the cell carries its own */
    char *end;
    strtod(cell, &end);
    while (isspace((unsigned char)*end))
        end++;
    if (*end || end == cell)
        snprintf(text, sizeof text, "%s", cell);
    else
        snprintf(text, sizeof text, "%s %s", cell, c->unit[j]);
    int rc = somac_parse_quantity(text, q, v, sub, sizeof sub);
    if (rc)
        somac__msg(msg, n, "%s:%d: column '%s': %s", c->path, c->lines[i], h, sub);
    return rc;
}
