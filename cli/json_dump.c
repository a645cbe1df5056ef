/* json_dump.c -- a jansson tree as text, in json_dumps()'s layout with
 * JSON_INDENT(n), but every real as the shortest decimal that reads back bit
 * for bit (util/numfmt.c: 0.04, not jansson's %.17g 0.040000000000000001)
 * and formatted without stdio (a results.json holds tens of thousands of
 * numbers).  A real that prints like an integer gets ".0", as in jansson, so
 * it reads back as a real.  Strings are escaped as JSON requires (", \,
 * control characters); UTF-8 passes through. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <jansson.h>

#include "cli.h"

typedef cli_jbuf jbuf;

static int jb_reserve(jbuf *b, size_t more)
{
    if (b->bad)
        return -1;
    if (b->len + more < b->cap)
        return 0;
    size_t cap = b->cap ? b->cap : 4096;
    while (cap <= b->len + more)
        cap *= 2;
    char *p = realloc(b->p, cap);
    if (!p) {
        b->bad = 1;
        return -1;
    }
    b->p = p;
    b->cap = cap;
    return 0;
}

static void jb_put(jbuf *b, const char *s, size_t n)
{
    if (jb_reserve(b, n) == 0) {
        memcpy(b->p + b->len, s, n);
        b->len += n;
    }
}

static void jb_indent(jbuf *b, int indent, int depth)
{
    size_t n = (size_t)indent * (size_t)depth;
    if (jb_reserve(b, n + 1) == 0) {
        b->p[b->len++] = '\n';
        memset(b->p + b->len, ' ', n);
        b->len += n;
    }
}

static void jb_string(jbuf *b, const char *s, size_t n)
{
    static const char hex[] = "0123456789ABCDEF"; /* as jansson */
    if (jb_reserve(b, 6 * n + 2))
        return;
    char *o = b->p + b->len;
    *o++ = '"';
    for (size_t i = 0; i < n; i++) {
        unsigned char c = (unsigned char)s[i];
        if (c == '"' || c == '\\') {
            *o++ = '\\';
            *o++ = (char)c;
        } else if (c >= 0x20) {
            *o++ = (char)c;
        } else {
            *o++ = '\\';
            switch (c) {
            case '\b': *o++ = 'b'; break;
            case '\f': *o++ = 'f'; break;
            case '\n': *o++ = 'n'; break;
            case '\r': *o++ = 'r'; break;
            case '\t': *o++ = 't'; break;
            default:
                memcpy(o, "u00", 3);
                o += 3;
                *o++ = hex[c >> 4];
                *o++ = hex[c & 15];
            }
        }
    }
    *o++ = '"';
    b->len = (size_t)(o - b->p);
}

static void jb_real(jbuf *b, double v)
{
    if (jb_reserve(b, SOMAC_FORMAT_DOUBLE_MAX + 2))
        return;
    char *o = b->p + b->len;
    int n = somac_format_double(o, SOMAC_FORMAT_DOUBLE_MAX, v);
    if (!memchr(o, '.', (size_t)n) && !memchr(o, 'e', (size_t)n)) {
        memcpy(o + n, ".0", 2);
        n += 2;
    }
    b->len += (size_t)n;
}

static void jb_value(jbuf *b, const json_t *j, int indent, int depth)
{
    char tmp[32];
    switch (json_typeof(j)) {
    case JSON_OBJECT: {
        if (json_object_size(j) == 0) {
            jb_put(b, "{}", 2);
            break;
        }
        jb_put(b, "{", 1);
        const char *key;
        json_t *v;
        size_t i = 0;
        json_object_foreach((json_t *)j, key, v) {
            if (i++)
                jb_put(b, ",", 1);
            jb_indent(b, indent, depth + 1);
            jb_string(b, key, strlen(key));
            jb_put(b, ": ", 2);
            jb_value(b, v, indent, depth + 1);
        }
        jb_indent(b, indent, depth);
        jb_put(b, "}", 1);
        break;
    }
    case JSON_ARRAY: {
        size_t n = json_array_size(j);
        if (n == 0) {
            jb_put(b, "[]", 2);
            break;
        }
        jb_put(b, "[", 1);
        for (size_t i = 0; i < n; i++) {
            if (i)
                jb_put(b, ",", 1);
            jb_indent(b, indent, depth + 1);
            jb_value(b, json_array_get(j, i), indent, depth + 1);
        }
        jb_indent(b, indent, depth);
        jb_put(b, "]", 1);
        break;
    }
    case JSON_STRING:
        jb_string(b, json_string_value(j), json_string_length(j));
        break;
    case JSON_INTEGER: {
        int n = snprintf(tmp, sizeof tmp, "%" JSON_INTEGER_FORMAT, json_integer_value(j));
        jb_put(b, tmp, (size_t)n);
        break;
    }
    case JSON_REAL:
        jb_real(b, json_real_value(j));
        break;
    case JSON_TRUE:
        jb_put(b, "true", 4);
        break;
    case JSON_FALSE:
        jb_put(b, "false", 5);
        break;
    case JSON_NULL:
        jb_put(b, "null", 4);
        break;
    }
}

char *cli_json_dumps(const json_t *root, int indent)
{
    jbuf b = {NULL, 0, 0, 0};
    if (!root)
        return NULL;
    jb_value(&b, root, indent, 0);
    if (jb_reserve(&b, 1)) {
        free(b.p);
        return NULL;
    }
    b.p[b.len] = '\0';
    return b.p;
}

/* ---- the same text written as it goes (cli_jw) ---- */

void cli_jw_init(cli_jw *w, int indent)
{
    memset(w, 0, sizeof *w);
    w->indent = indent;
}

/* before a value: in an array the separator and the line break (in an
 * object cli_jw_key() wrote them) */
static void jw_pre(cli_jw *w)
{
    int d = w->depth;
    if (d > 0 && w->arr[d - 1]) {
        if (!w->first[d - 1])
            jb_put(&w->b, ",", 1);
        w->first[d - 1] = 0;
        jb_indent(&w->b, w->indent, d);
    }
}

void cli_jw_key(cli_jw *w, const char *key)
{
    int d = w->depth;
    if (!w->first[d - 1])
        jb_put(&w->b, ",", 1);
    w->first[d - 1] = 0;
    jb_indent(&w->b, w->indent, d);
    jb_string(&w->b, key, strlen(key));
    jb_put(&w->b, ": ", 2);
    w->key = key;
}

void cli_jw_open(cli_jw *w, int brace)
{
    jw_pre(w);
    if (w->depth == CLI_JW_DEPTH) {
        w->b.bad = 1;
        return;
    }
    char c = brace == '[' ? '[' : '{';
    jb_put(&w->b, &c, 1);
    w->arr[w->depth] = c == '[';
    w->first[w->depth] = 1;
    w->depth++;
}

void cli_jw_close(cli_jw *w)
{
    if (w->depth == 0) {
        w->b.bad = 1;
        return;
    }
    int d = --w->depth;
    char c = w->arr[d] ? ']' : '}';
    if (!w->first[d])
        jb_indent(&w->b, w->indent, d);
    jb_put(&w->b, &c, 1);
}

void cli_jw_resume(cli_jw *w, int brace)
{
    if (w->depth == CLI_JW_DEPTH) {
        w->b.bad = 1;
        return;
    }
    w->arr[w->depth] = brace == '[';
    w->first[w->depth] = 0;
    w->depth++;
}

void cli_jw_suspend(cli_jw *w)
{
    if (w->depth == 0)
        w->b.bad = 1;
    else
        w->depth--;
}

void cli_jw_real(cli_jw *w, double v)
{
    if (!isfinite(v)) { /* the message cli_jpack() and cli_jreal() give */
        int member = w->depth > 0 && !w->arr[w->depth - 1];
        if (!w->err[0])
            snprintf(w->err, sizeof w->err, "%s%s%g is not a finite number",
                     member ? w->key : "", member ? " = " : "a value ", v);
        jw_pre(w);
        jb_put(&w->b, "null", 4);
        return;
    }
    jw_pre(w);
    jb_real(&w->b, v);
}

void cli_jw_reals(cli_jw *w, const double *v, int n)
{
    cli_jw_open(w, '[');
    for (int i = 0; i < n; i++)
        cli_jw_real(w, v[i]);
    cli_jw_close(w);
}

void cli_jw_int(cli_jw *w, long long v)
{
    char tmp[32];
    jw_pre(w);
    int n = snprintf(tmp, sizeof tmp, "%lld", v);
    jb_put(&w->b, tmp, (size_t)n);
}

void cli_jw_str(cli_jw *w, const char *s)
{
    jw_pre(w);
    jb_string(&w->b, s, strlen(s));
}

void cli_jw_bool(cli_jw *w, int v)
{
    jw_pre(w);
    jb_put(&w->b, v ? "true" : "false", v ? 4 : 5);
}

void cli_jw_null(cli_jw *w)
{
    jw_pre(w);
    jb_put(&w->b, "null", 4);
}

char *cli_jw_finish(cli_jw *w, size_t *len)
{
    if (w->depth || w->err[0] || jb_reserve(&w->b, 1)) {
        free(w->b.p);
        w->b.p = NULL;
        return NULL;
    }
    w->b.p[w->b.len] = '\0';
    if (len)
        *len = w->b.len;
    char *p = w->b.p;
    w->b.p = NULL;
    return p;
}
