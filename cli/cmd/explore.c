/* explore.c -- somac explore: write the browser explorer (libsomac in
 * WebAssembly, web/) into a directory with the design loaded. */
#include <arpa/inet.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <netinet/in.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/time.h>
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
    "                     [--serve [--port N]]\n"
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
    "  --serve              then serve DIR on http://127.0.0.1 (only there) until\n"
    "                       interrupted, for browsers that refuse file://\n"
    "  --port N             the port for --serve (default: any free one)\n"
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

/* ---- --serve: the written files over HTTP on the loopback interface ---- */

static const char *content_type(const char *name)
{
    const char *dot = strrchr(name, '.');
    if (dot && !strcmp(dot, ".html"))
        return "text/html; charset=utf-8";
    if (dot && !strcmp(dot, ".js"))
        return "text/javascript; charset=utf-8";
    if (dot && !strcmp(dot, ".css"))
        return "text/css; charset=utf-8";
    return "application/octet-stream";
}

static void send_all(int c, const char *buf, size_t n)
{
    while (n) {
        ssize_t k = send(c, buf, n, MSG_NOSIGNAL);
        if (k <= 0)
            return;
        buf += k;
        n -= (size_t)k;
    }
}

static void reply(int c, const char *status, const char *type, const char *body, size_t n)
{
    char head[256];
    int k = snprintf(head, sizeof head,
                     "HTTP/1.0 %s\r\nContent-Type: %s\r\nContent-Length: %zu\r\n"
                     "Cache-Control: no-store\r\nConnection: close\r\n\r\n",
                     status, type, n);
    send_all(c, head, (size_t)k);
    send_all(c, body, n);
}

/* One request: "GET /NAME" for a file NAME of the written directory (a
 * plain name: letters, digits, '.', '_', '-', not starting with '.'). */
static void handle(int c, int dfd)
{
    char req[2048];
    size_t n = 0;
    while (n < sizeof req - 1) {
        ssize_t k = recv(c, req + n, sizeof req - 1 - n, 0);
        if (k <= 0)
            break;
        n += (size_t)k;
        req[n] = '\0';
        if (strstr(req, "\r\n\r\n") || strstr(req, "\n\n"))
            break;
    }
    req[n] = '\0';
    const char *e404 = "not found\n";
    if (strncmp(req, "GET /", 5)) {
        reply(c, "405 Method Not Allowed", "text/plain", "GET only\n", 9);
        return;
    }
    char name[NAME_MAX + 1];
    size_t len = strcspn(req + 5, " ?#\r\n");
    if (len == 0) {
        strcpy(name, "index.html");
    } else if (len > NAME_MAX) {
        reply(c, "404 Not Found", "text/plain", e404, strlen(e404));
        return;
    } else {
        memcpy(name, req + 5, len);
        name[len] = '\0';
    }
    int ok = name[0] != '.';
    for (const char *p = name; *p && ok; p++)
        ok = (*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') || (*p >= '0' && *p <= '9')
             || *p == '.' || *p == '_' || *p == '-';
    int fd = ok ? openat(dfd, name, O_RDONLY | O_NOFOLLOW | O_CLOEXEC) : -1;
    struct stat st;
    if (fd < 0 || fstat(fd, &st) || !S_ISREG(st.st_mode) || (size_t)st.st_size > MAX_WEB_FILE) {
        if (fd >= 0)
            close(fd);
        reply(c, "404 Not Found", "text/plain", e404, strlen(e404));
        return;
    }
    char *buf = malloc((size_t)st.st_size + 1);
    ssize_t got = buf ? read(fd, buf, (size_t)st.st_size) : -1;
    close(fd);
    if (got == (ssize_t)st.st_size)
        reply(c, "200 OK", content_type(name), buf, (size_t)got);
    else
        reply(c, "500 Internal Server Error", "text/plain", "read error\n", 11);
    free(buf);
}

static int serve(const char *dir, int port)
{
    int dfd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    struct sockaddr_in a = {.sin_family = AF_INET, .sin_port = htons((unsigned short)port)};
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    int one = 1;
    socklen_t al = sizeof a;
    if (dfd < 0 || fd < 0 || setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one)
        || bind(fd, (struct sockaddr *)&a, sizeof a) || listen(fd, 16)
        || getsockname(fd, (struct sockaddr *)&a, &al)) {
        cli_error("explore: cannot serve on 127.0.0.1:%d: %s", port, strerror(errno));
        if (fd >= 0)
            close(fd);
        if (dfd >= 0)
            close(dfd);
        return EXIT_IO;
    }
    printf("http://127.0.0.1:%d/index.html\n", ntohs(a.sin_port));
    if (fflush(stdout)) {
        close(fd);
        close(dfd);
        return EXIT_IO;
    }
    fprintf(stderr, "somac: explore: serving %s on 127.0.0.1 only; interrupt (Ctrl-C) to stop\n",
            cli_q(dir));
    signal(SIGPIPE, SIG_IGN);
    for (;;) {
        int c = accept(fd, NULL, NULL);
        if (c < 0) {
            if (errno == EINTR || errno == ECONNABORTED)
                continue;
            cli_error("explore: accept: %s", strerror(errno));
            break;
        }
        struct timeval tv = {5, 0};
        setsockopt(c, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
        setsockopt(c, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
        handle(c, dfd);
        close(c);
    }
    close(fd);
    close(dfd);
    return EXIT_IO;
}

#define MAX_EXPLORE_SETS 64

/* declared here and in somac.c until cli.h (shared) lists it */
int cmd_explore(int argc, char **argv);

int cmd_explore(int argc, char **argv)
{
    cli_common c;
    const char *out_s = "somac-explore", *port_s = NULL;
    int serve_f = 0;
    cli_opt ex[] = {{.name = "out", .dest = &out_s}, {.name = "serve", .flag = &serve_f},
                    {.name = "port", .dest = &port_s}};
    int rc = cli_parse(argc, argv, "explore", help, ex, 3, &c);
    if (rc != CLI_CONTINUE)
        return rc;
    long port = 0;
    if (port_s) {
        char *end;
        errno = 0;
        port = strtol(port_s, &end, 10);
        if (!serve_f || errno || end == port_s || *end || port < 1 || port > 65535) {
            cli_error(serve_f ? "explore: --port takes a port number 1..65535, not '%s'"
                              : "explore: --port '%s' needs --serve",
                      cli_q(port_s));
            return EXIT_USAGE;
        }
    }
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
        else if (!strcmp(argv[i], "--out") || !strcmp(argv[i], "--port"))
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
    if (serve_f)
        return serve(out_s, (int)port);
    cli_out co;
    if ((rc = cli_out_open(&co)))
        return rc;
    print_url(co.f, out_s);
    return cli_out_emit(&co);
}
