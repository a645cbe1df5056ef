/* json_dump.c -- a jansson tree as text, in json_dumps()'s layout with
 * JSON_INDENT(n), but every real as the shortest decimal that reads back bit
 * for bit (util/numfmt.c: 0.04, not jansson's %.17g 0.040000000000000001)
 * and formatted without stdio (a results.json holds tens of thousands of
 * numbers).  A real that prints like an integer gets ".0", as in jansson, so
 * it reads back as a real.  Strings are escaped as JSON requires (", \,
 * control characters); UTF-8 passes through. */
#include <stdlib.h>
#include <string.h>

#include <jansson.h>

#include "cli.h"

typedef struct {
    char *p;
    size_t len, cap;
    int bad;
} jbuf;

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
