/* explore.c -- somac explore: write the browser explorer (libsomac in
 * WebAssembly, web/) into a directory with the design loaded. */
#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli.h"

#ifndef SOMAC_WEB_BUILD_DIR
#define SOMAC_WEB_BUILD_DIR ""
#endif
#ifndef SOMAC_WEB_INSTALL_DIR
#define SOMAC_WEB_INSTALL_DIR ""
#endif

static const char help[] =
    "Usage: somac explore [FILE] [--set SECTION.KEY=VALUE]... [--out DIR]\n"
    "\n"
    "Write the interactive explorer -- libsomac compiled to WebAssembly, one\n"
    "static page -- into DIR with the design loaded, and print its file:// URL.\n"
    "Open it in a browser: edit the design, see Table I, drag theta and t for\n"
    "the forward shape, pick gamma for the advancement, see Fig. 5.\n"
    "\n"
    "  FILE                 INI design file (default: the paper's SO-MAC)\n"
    "  --set S.K=VALUE      override one design key (applied after FILE)\n"
    "  --out DIR            output directory (default: somac-explore), replaced\n"
    "                       all at once\n"
    "  --help               show this help\n"
    "\n"
    "The page comes from the built web files: $SOMAC_WEB_DIR if set, else\n"
    "share/somac/web beside the installed somac, else the build tree's\n"
    "web/dist (sh scripts/build_web.sh).\n";

#define MAX_WEB_FILE (16u << 20)

static int is_web_dir(const char *dir)
{
    char p[PATH_MAX];
    struct stat st;
    const char *need[] = {"index.html", "somac_wasm.js", "somac.js", "app.js"};
    for (size_t i = 0; i < sizeof need / sizeof need[0]; i++) {
        if (snprintf(p, sizeof p, "%s/%s", dir, need[i]) >= (int)sizeof p
            || stat(p, &st) || !S_ISREG(st.st_mode))
            return 0;
    }
    return 1;
}

/* The directory of the built page, or NULL with a message. */
static const char *find_web_dir(char *buf, size_t n)
{
    const char *env = getenv("SOMAC_WEB_DIR");
    if (env && *env) {
        if (is_web_dir(env))
            return env;
        cli_error("explore: SOMAC_WEB_DIR=%s holds no built page (index.html, somac_wasm.js)",
                  cli_q(env));
        return NULL;
    }
    char exe[PATH_MAX];
    ssize_t k = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (k > 0) {
        exe[k] = '\0';
        char *slash = strrchr(exe, '/');
        if (slash) {
            *slash = '\0';
            if (snprintf(buf, n, "%s/../share/somac/web", exe) < (int)n && is_web_dir(buf))
                return buf;
        }
    }
    if (*SOMAC_WEB_INSTALL_DIR && is_web_dir(SOMAC_WEB_INSTALL_DIR))
        return SOMAC_WEB_INSTALL_DIR;
    if (*SOMAC_WEB_BUILD_DIR && is_web_dir(SOMAC_WEB_BUILD_DIR))
        return SOMAC_WEB_BUILD_DIR;
    cli_error("explore: the web page is not built (run 'sh scripts/build_web.sh', which needs "
              "emscripten; looked in share/somac/web and %s)",
              *SOMAC_WEB_BUILD_DIR ? SOMAC_WEB_BUILD_DIR : "web/dist");
    return NULL;
}

/* Whole file into a new buffer (regular files up to max bytes). */
static char *slurp(const char *path, size_t max, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    struct stat st;
    char *buf = NULL;
    if (!fstat(fileno(f), &st) && S_ISREG(st.st_mode) && (size_t)st.st_size <= max
        && (buf = malloc((size_t)st.st_size + 1))) {
        *len = fread(buf, 1, (size_t)st.st_size, f);
        if (*len != (size_t)st.st_size || ferror(f)) {
            free(buf);
            buf = NULL;
        } else {
            buf[*len] = '\0';
        }
    }
    fclose(f);
    return buf;
}

/* text as a JavaScript string literal (JSON escaping). */
static void js_string(FILE *f, const char *s, size_t n)
{
    fputc('"', f);
    for (size_t i = 0; i < n; i++) {
        unsigned char c = (unsigned char)s[i];
        if (c == '"' || c == '\\')
            fprintf(f, "\\%c", c);
        else if (c == '\n')
            fputs("\\n", f);
        else if (c < 0x20 || c == 0x7f || c == '<')
            fprintf(f, "\\u%04x", c);
        else
            fputc(c, f);
    }
    fputc('"', f);
}

/* Copy every regular file of the page except the default design.js. */
static void copy_page(outdir *o, const char *web)
{
    DIR *d = opendir(web);
    if (!d) {
        outdir_error(o, "explore: cannot read %s: %s", cli_q(web), strerror(errno));
        return;
    }
    struct dirent *e;
    while (!o->failed && (e = readdir(d))) {
        if (e->d_name[0] == '.' || !strcmp(e->d_name, "design.js"))
            continue;
        char p[PATH_MAX];
        struct stat st;
        if (snprintf(p, sizeof p, "%s/%s", web, e->d_name) >= (int)sizeof p || stat(p, &st)
            || !S_ISREG(st.st_mode))
            continue;
        size_t len = 0;
        char *buf = slurp(p, MAX_WEB_FILE, &len);
        if (!buf) {
            outdir_error(o, "explore: cannot read %s", cli_q(p));
            break;
        }
        FILE *f = outdir_open(o, e->d_name);
        if (f) {
            fwrite(buf, 1, len, f);
            outdir_close(o, f, e->d_name);
        }
        free(buf);
    }
    closedir(d);
}

/* design.js: the design file's text (checked by the CLI already) and the
 * --set overrides, applied by the page through the same library calls. */
static void write_design(outdir *o, const char *file, const char *text, size_t len,
                         int nsets, const char **sets)
{
    FILE *f = outdir_open(o, "design.js");
    if (!f)
        return;
    fputs("/* design.js -- written by somac explore: the design the page opens with */\n"
          "window.SOMAC_PRELOAD = {",
          f);
    if (file) {
        const char *base = strrchr(file, '/');
        base = base ? base + 1 : file;
        fputs("name: ", f);
        js_string(f, base, strlen(base));
        fputs(", ini: ", f);
        js_string(f, text, len);
        fputs(", ", f);
    }
    fputs("sets: [", f);
    for (int i = 0; i < nsets; i++) {
        if (i)
            fputs(", ", f);
        js_string(f, sets[i], strlen(sets[i]));
    }
    fputs("]};\n", f);
    outdir_close(o, f, "design.js");
}

/* "file://" and the absolute path of DIR/index.html, percent-encoded. */
static void print_url(FILE *f, const char *dir)
{
    char abs[PATH_MAX];
    if (!realpath(dir, abs))
        snprintf(abs, sizeof abs, "%s", dir);
    fputs("file://", f);
    for (const unsigned char *p = (const unsigned char *)abs; *p; p++) {
        if ((*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') || (*p >= '0' && *p <= '9')
            || strchr("/._~-", *p))
            fputc(*p, f);
        else
            fprintf(f, "%%%02X", *p);
    }
    fputs("/index.html\n", f);
}

#define MAX_EXPLORE_SETS 64

/* declared here and in somac.c until cli.h (shared) lists it */
int cmd_explore(int argc, char **argv);

int cmd_explore(int argc, char **argv)
{
    cli_common c;
    const char *out_s = "somac-explore";
    cli_opt ex[] = {{.name = "out", .dest = &out_s}};
    int rc = cli_parse(argc, argv, "explore", help, ex, 1, &c);
    if (rc != CLI_CONTINUE)
        return rc;
    if (c.json) {
        cli_error("explore: --json does not apply (the page exports JSON itself)");
        return EXIT_USAGE;
    }
    /* cli_parse() checked and loaded the design; the page gets the same
     * file and --set list (getopt left the file last) */
    const char *file = optind < argc ? argv[optind] : NULL;
    const char *sets[MAX_EXPLORE_SETS];
    int nsets = 0;
    for (int i = 1; i < argc && nsets < MAX_EXPLORE_SETS; i++) {
        if (!strcmp(argv[i], "--set") && i + 1 < argc)
            sets[nsets++] = argv[++i];
        else if (!strncmp(argv[i], "--set=", 6))
            sets[nsets++] = argv[i] + 6;
        else if (!strcmp(argv[i], "--out"))
            i++;
    }
    char wbuf[PATH_MAX];
    const char *web = find_web_dir(wbuf, sizeof wbuf);
    if (!web)
        return EXIT_IO;
    size_t len = 0;
    char *text = NULL;
    if (file && !(text = slurp(file, SOMAC_INI_MAX_BYTES, &len))) {
        cli_error("explore: cannot read %s", cli_q(file));
        return EXIT_INPUT;
    }
    outdir o;
    if ((rc = outdir_begin(&o, out_s))) {
        free(text);
        return rc;
    }
    copy_page(&o, web);
    if (!o.failed)
        write_design(&o, file, text, len, nsets, (const char **)sets);
    free(text);
    if ((rc = outdir_commit(&o)))
        return rc;
    cli_out co;
    if ((rc = cli_out_open(&co)))
        return rc;
    print_url(co.f, out_s);
    return cli_out_emit(&co);
}
