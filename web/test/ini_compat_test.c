/* ini_compat_test.c -- web/ini_compat.c (the inih parser of the WebAssembly
 * build) against Debian's libinih, the parser of the native build: for
 * hand-written design-file texts and 20000 random ones, both must make the
 * same handler calls (section, name, value, in order) and return the same
 * line.  ctest web_ini_compat. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ini.h>

int web_ini_parse_stream(ini_reader reader, void *stream, ini_handler handler, void *user);

typedef struct {
    const char *cur;
    char log[8192];
    size_t len;
} run;

/* fgets on a string (the library's reader gives whole lines, each < 200) */
static char *reader(char *str, int num, void *stream)
{
    run *r = stream;
    if (!*r->cur)
        return NULL;
    const char *nl = strchr(r->cur, '\n');
    size_t n = nl ? (size_t)(nl - r->cur + 1) : strlen(r->cur);
    if (n > (size_t)num - 1)
        n = (size_t)num - 1;
    memcpy(str, r->cur, n);
    str[n] = '\0';
    r->cur += n;
    return str;
}

static int handler(void *user, const char *section, const char *name, const char *value)
{
    run *r = user;
    int n = snprintf(r->log + r->len, sizeof r->log - r->len, "[%s] <%s> = <%s>\n", section,
                     name, value);
    if (n > 0 && (size_t)n < sizeof r->log - r->len)
        r->len += (size_t)n;
    return strcmp(name, "bad") != 0; /* a handler failure on key 'bad' */
}

static int same(const char *text)
{
    run a = {.cur = text}, b = {.cur = text};
    int ra = ini_parse_stream(reader, &a, handler, &a);
    int rb = web_ini_parse_stream(reader, &b, handler, &b);
    if (ra != rb || strcmp(a.log, b.log)) {
        printf("MISMATCH for:\n%s\n-- libinih (%d):\n%s-- ini_compat (%d):\n%s", text, ra, a.log,
               rb, b.log);
        return 0;
    }
    return 1;
}

int main(void)
{
    static const char *cases[] = {
        "[magnet]\nremanence = 1.42 T\ndiameter=1.5mm\n",
        "; comment\n# comment\n\n[field]\nstrength = 40 mT ; inline\nbeta = 20deg;not a comment\n",
        "[spring]\nstiffness = 1e-5, 2e-5,\n  3e-5\n\tcontinued\n",
        "\xef\xbb\xbf[lumen]\ndistance = 80 mm\n",
        "[magnet\nremanence = 1\n",
        "[magnet]\njust words\nkey : value with colon\n",
        "key = outside a section\n[a]\nbad = 1\nbad = 2\nok = 3\n",
        "[a]\n = empty name\nname =\nname=   \n[]\nx=y\n",
        "[a very long section name that is longer than fifty characters in total]\n"
        "a key name that is longer than fifty characters, too, surely = v\n",
        "[a] ; comment after a section\n[b]junk\nk=v ;c ; d\n",
        "[a]\nk = v\n   [indented] section\n  ; indented comment\n",
    };
    int fails = 0;
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
        fails += !same(cases[i]);
    /* random texts over the characters the parser cares about */
    static const char alphabet[] = "[]=:;# \t\nabk\xef\xbb\xbf" "bad";
    srand(17);
    for (int i = 0; i < 20000 && fails < 5; i++) {
        char text[400];
        int n = rand() % 300;
        int col = 0;
        for (int k = 0; k < n; k++) {
            char c = alphabet[rand() % (int)(sizeof alphabet - 1)];
            col = c == '\n' ? 0 : col + 1;
            if (col > 150)
                c = '\n', col = 0;
            text[k] = c;
        }
        text[n] = '\0';
        fails += !same(text);
    }
    printf("%s\n", fails ? "ini_compat differs from libinih" : "ini_compat agrees with libinih");
    return fails != 0;
}
