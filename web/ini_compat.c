/* ini_compat.c -- ini_parse_stream() with the behaviour of inih r55 as
 * Debian builds it (libinih 55: handler without line numbers, multi-line
 * values, ';' and '#' start comments, ';' inline comments after whitespace
 * (not on continuation lines),
 * 200-byte lines, 50-byte section and key names, every line parsed, the
 * first failing line returned).  Only for the WebAssembly build, where
 * Debian's libinih is not available as wasm: src/io/design_file.c is the
 * same file as in the native library and does every check of its own
 * (line length, section names, keys, values) before or after this parser;
 * tests/test_ini_compat.c runs this file against the real libinih. */
#include <ctype.h>
#include <string.h>

#include <ini.h>

#define INI_MAX_LINE 200
#define MAX_SECTION 50
#define MAX_NAME 50

static char *rstrip(char *s)
{
    char *p = s + strlen(s);
    while (p > s && isspace((unsigned char)*--p))
        *p = '\0';
    return s;
}

static char *lskip(const char *s)
{
    while (*s && isspace((unsigned char)*s))
        s++;
    return (char *)s;
}

/* First char of chars (or NUL), or the start of an inline ';' comment that
 * follows whitespace. */
static char *find_chars_or_comment(const char *s, const char *chars)
{
    int was_space = 0;
    while (*s && (!chars || !strchr(chars, *s)) && !(was_space && *s == ';')) {
        was_space = isspace((unsigned char)*s);
        s++;
    }
    return (char *)s;
}

static void strncpy0(char *dest, const char *src, size_t size)
{
    size_t i;
    for (i = 0; i < size - 1 && src[i]; i++)
        dest[i] = src[i];
    dest[i] = '\0';
}

int ini_parse_stream(ini_reader reader, void *stream, ini_handler handler, void *user)
{
    char line[INI_MAX_LINE];
    char section[MAX_SECTION] = "";
    char prev_name[MAX_NAME] = "";
    int lineno = 0, error = 0;

    while (reader(line, INI_MAX_LINE, stream) != NULL) {
        lineno++;
        char *start = line;
        if (lineno == 1 && (unsigned char)start[0] == 0xEF
            && (unsigned char)start[1] == 0xBB && (unsigned char)start[2] == 0xBF)
            start += 3;
        start = lskip(rstrip(start));

        if (strchr(";#", *start) && *start) {
            /* a comment line */
        } else if (*prev_name && *start && start > line) {
            /* a continuation line: another value for the previous name,
             * taken whole (inih r55 strips no inline comment here) */
            if (!handler(user, section, prev_name, start) && !error)
                error = lineno;
        } else if (*start == '[') {
            char *end = find_chars_or_comment(start + 1, "]");
            if (*end == ']') {
                *end = '\0';
                strncpy0(section, start + 1, sizeof section);
                *prev_name = '\0';
            } else if (!error) {
                error = lineno;
            }
        } else if (*start) {
            char *end = find_chars_or_comment(start, "=:");
            if (*end == '=' || *end == ':') {
                *end = '\0';
                char *name = rstrip(start);
                char *value = end + 1;
                end = find_chars_or_comment(value, NULL);
                if (*end)
                    *end = '\0';
                value = lskip(value);
                rstrip(value);
                strncpy0(prev_name, name, sizeof prev_name);
                if (!handler(user, section, name, value) && !error)
                    error = lineno;
            } else if (!error) {
                error = lineno;
            }
        }
    }
    return error;
}
