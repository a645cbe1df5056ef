/* figure.c -- see figure.h.  gnuplot is found on PATH and started with
 * posix_spawn in the staging directory; its commands come on a pipe and name
 * only somac's own file names, so no path is ever part of a command. */
#define _GNU_SOURCE
#include <errno.h>
#include <pthread.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <libdeflate.h>

#include "canvas.h"
#include "diag.h"
#include "figure.h"

extern char **environ;

/* The first executable regular file "gnuplot" on PATH (as execvp searches). */
static int find_gnuplot(char *buf, size_t n)
{
    const char *path = getenv("PATH");
    if (!path)
        path = "/bin:/usr/bin";
    for (const char *p = path;; p++) {
        const char *end = strchr(p, ':');
        size_t len = end ? (size_t)(end - p) : strlen(p);
        struct stat st;
        if (snprintf(buf, n, "%.*s/gnuplot", len ? (int)len : 1, len ? p : ".") < (int)n
            && stat(buf, &st) == 0 && S_ISREG(st.st_mode) && access(buf, X_OK) == 0)
            return 0;
        if (!end)
            return -1;
        p = end;
    }
}

int fig_available(void)
{
    char buf[PATH_MAX];
    return find_gnuplot(buf, sizeof buf) == 0;
}

/* The last non-empty line of gnuplot's output (its error), printable. */
static void last_line(int fd, char *msg, size_t n)
{
    char buf[4096];
    off_t size = lseek(fd, 0, SEEK_END);
    off_t from = size > (off_t)sizeof buf - 1 ? size - (off_t)sizeof buf + 1 : 0;
    ssize_t k = size > 0 ? pread(fd, buf, (size_t)(size - from), from) : 0;
    msg[0] = '\0';
    if (k <= 0)
        return;
    buf[k] = '\0';
    while (k > 0 && (buf[k - 1] == '\n' || buf[k - 1] == '\r' || buf[k - 1] == ' '))
        buf[--k] = '\0';
    char *s = strrchr(buf, '\n');
    s = s ? s + 1 : buf;
    size_t j = 0;
    for (; *s && j + 1 < n && j < 160; s++)
        msg[j++] = (unsigned char)*s < 0x20 || *s == 0x7f ? '?' : *s;
    msg[j] = '\0';
}

/* What the script check prints when gnuplot ran every script of the canvas
 * figures to the end. */
#define CHECK_MARK "somac: every figure script ran"

/* Copy gnuplot's output (warnings of a good run) to stderr, without the gif
 * terminal's "N frames in animation sequence" note or the check's mark. */
static void pass_on(int fd)
{
    char buf[4096];
    ssize_t k;
    off_t at = 0;
    while ((k = pread(fd, buf, sizeof buf - 1, at)) > 0) {
        buf[k] = '\0';
        char *nl = strchr(buf, '\n');
        size_t len = nl ? (size_t)(nl - buf) + 1 : (size_t)k;
        const char *skip[2] = {" frames in animation sequence", CHECK_MARK};
        int keep = 1;
        for (int j = 0; j < 2; j++) {
            const char *m = strstr(buf, skip[j]);
            keep &= !m || (nl && m > nl);
        }
        if (keep)
            fwrite(buf, 1, len, stderr);
        at += (off_t)len;
    }
}

/* A gnuplot being fed: its pid, its output, the write end of its stdin. */
typedef struct gp {
    pid_t pid;
    int log, in;
} gp;

/* Start gnuplot in the staging directory, its stdin a pipe; slot 0 or 1 for
 * the signal handler.  Returns 0, or -1 after a message. */
static int start_gnuplot(outdir *o, int slot, gp *g)
{
    char exe[PATH_MAX];
    g->pid = 0;
    g->log = g->in = -1;
    if (find_gnuplot(exe, sizeof exe)) {
        outdir_error(o, "gnuplot not found on PATH (install gnuplot-nox)");
        return -1;
    }
    int p[2] = {-1, -1}, log = memfd_create("somac-gnuplot", MFD_CLOEXEC);
    if (log < 0 || pipe2(p, O_CLOEXEC) != 0) {
        outdir_error(o, "cannot start gnuplot: %s", strerror(errno));
        if (log >= 0)
            close(log);
        return -1;
    }
    posix_spawn_file_actions_t fa;
    posix_spawnattr_t at;
    sigset_t def, none;
    sigemptyset(&none);
    sigemptyset(&def);
    sigaddset(&def, SIGPIPE);
    sigaddset(&def, SIGINT);
    sigaddset(&def, SIGTERM);
    sigaddset(&def, SIGHUP);
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, p[0], 0);
    posix_spawn_file_actions_adddup2(&fa, log, 1);
    posix_spawn_file_actions_adddup2(&fa, log, 2);
    posix_spawn_file_actions_addfchdir_np(&fa, o->sfd);
    posix_spawnattr_init(&at);
    posix_spawnattr_setsigdefault(&at, &def);
    posix_spawnattr_setsigmask(&at, &none);
    posix_spawnattr_setflags(&at, POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
    char *argv[] = {(char *)"gnuplot", NULL};
    pid_t pid;
    int e = posix_spawn(&pid, exe, &fa, &at, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    posix_spawnattr_destroy(&at);
    close(p[0]);
    if (e) {
        close(p[1]);
        close(log);
        outdir_error(o, "cannot run gnuplot: %s", strerror(e));
        return -1;
    }
    (slot ? outdir_set_child2 : outdir_set_child)(pid);
    g->pid = pid;
    g->log = log;
    g->in = p[1];
    return 0;
}

/* Write cmds to g's stdin and close it; 0 or the errno. */
static int feed_gnuplot(gp *g, const char *cmds)
{
    /* a gnuplot that stops reading gives EPIPE here, not SIGPIPE */
    struct sigaction ign, old;
    memset(&ign, 0, sizeof ign);
    ign.sa_handler = SIG_IGN;
    sigemptyset(&ign.sa_mask);
    sigaction(SIGPIPE, &ign, &old);
    size_t left = strlen(cmds);
    int werr = 0;
    for (const char *q = cmds; left;) {
        ssize_t k = write(g->in, q, left);
        if (k < 0 && errno == EINTR)
            continue;
        if (k < 0) {
            werr = errno;
            break;
        }
        q += k;
        left -= (size_t)k;
    }
    close(g->in);
    g->in = -1;
    sigaction(SIGPIPE, &old, NULL);
    return werr;
}

/* 1 if gnuplot's output (the memfd fd) holds mark. */
static int log_has(int fd, const char *mark)
{
    off_t size = lseek(fd, 0, SEEK_END);
    if (size <= 0 || size > (1 << 24))
        return 0;
    char *b = malloc((size_t)size);
    int found = b && pread(fd, b, (size_t)size, 0) == size
                && memmem(b, (size_t)size, mark, strlen(mark)) != NULL;
    free(b);
    return found;
}

/* Wait for g; 0 when it exited 0 after reading every command (werr 0), else
 * -1 after a message naming the scripts name. */
static int finish_gnuplot(outdir *o, int slot, gp *g, int werr, const char *name,
                          int want_mark)
{
    char why[200];
    int st = 0;
    pid_t w;
    while ((w = waitpid(g->pid, &st, 0)) < 0 && errno == EINTR)
        ;
    (slot ? outdir_set_child2 : outdir_set_child)(0);
    int rc = 0;
    if (w < 0 || !WIFEXITED(st) || WEXITSTATUS(st) != 0 || werr) {
        char tail[200];
        last_line(g->log, tail, sizeof tail);
        if (w < 0)
            snprintf(why, sizeof why, "%s", strerror(errno));
        else if (WIFSIGNALED(st))
            snprintf(why, sizeof why, "killed by signal %d", WTERMSIG(st));
        else if (WEXITSTATUS(st))
            snprintf(why, sizeof why, "exit status %d", WEXITSTATUS(st));
        else
            snprintf(why, sizeof why, "it stopped reading commands: %s", strerror(werr));
        outdir_error(o, "gnuplot failed on %s (%s)%s%s", name, why, *tail ? ": " : "", tail);
        rc = -1;
    } else if (want_mark && !log_has(g->log, CHECK_MARK)) {
        outdir_error(o, "gnuplot exited before it ran %s to the end", name);
        rc = -1;
    } else {
        pass_on(g->log);
    }
    close(g->log);
    g->log = -1;
    return rc;
}

/* Run gnuplot with cmds on its stdin, in the staging directory.  Returns 0
 * when it exited 0 after reading every command; else -1 after a message. */
static int run_gnuplot(outdir *o, const char *name, const char *cmds)
{
    gp g;
    if (start_gnuplot(o, 0, &g))
        return -1;
    outdir_test_stop("gnuplot");
    int werr = feed_gnuplot(&g, cmds);
    return finish_gnuplot(o, 0, &g, werr, name, 0);
}

static uint32_t be32(const unsigned char *b)
{
    return (uint32_t)b[0] << 24 | (uint32_t)b[1] << 16 | (uint32_t)b[2] << 8 | b[3];
}

/* A PNG whose chunks run from the signature to an IEND that ends the file. */
static int png_complete(int fd, off_t size)
{
    unsigned char b[8];
    if (pread(fd, b, 8, 0) != 8 || memcmp(b, "\x89PNG\r\n\x1a\n", 8))
        return 0;
    for (off_t at = 8; at + 12 <= size;) {
        if (pread(fd, b, 8, at) != 8)
            return 0;
        at += 12 + (off_t)be32(b);
        if (!memcmp(b + 4, "IEND", 4))
            return be32(b) == 0 && at == size;
    }
    return 0;
}

/* An SVG that ends with its closing tag. */
static int svg_complete(int fd, off_t size)
{
    char b[64];
    off_t from = size > 64 ? size - 64 : 0;
    ssize_t k = pread(fd, b, (size_t)(size - from), from);
    while (k > 0 && (b[k - 1] == '\n' || b[k - 1] == '\r' || b[k - 1] == ' '))
        k--;
    return k >= 6 && !memcmp(b + k - 6, "</svg>", 6);
}

/* A GIF: its signature, and the trailer byte 0x3B at the end. */
static int gif_complete(int fd, off_t size)
{
    unsigned char b[6];
    return size > 14 && pread(fd, b, 6, 0) == 6 && !memcmp(b, "GIF89a", 6)
           && pread(fd, b, 1, size - 1) == 1 && b[0] == 0x3B;
}

/* A PDF: its header, and %%EOF at the end (a newline after it allowed). */
static int pdf_complete(int fd, off_t size)
{
    char b[16];
    off_t from = size > 16 ? size - 16 : 0;
    ssize_t k = pread(fd, b, (size_t)(size - from), from);
    while (k > 0 && (b[k - 1] == '\n' || b[k - 1] == '\r'))
        k--;
    char h[5];
    return k >= 5 && !memcmp(b + k - 5, "%%EOF", 5) && pread(fd, h, 5, 0) == 5
           && !memcmp(h, "%PDF-", 5);
}

/* file, written by gnuplot (or by somac: canvas figures), is complete (png:
 * 1 PNG, 0 SVG, 2 GIF, 3 PDF); the commit syncs it (outdir.c). */
static int check_file(outdir *o, const char *file, int png, int by_somac)
{
    int fd = openat(o->sfd, file, O_RDONLY | O_CLOEXEC);
    struct stat st;
    int ok = fd >= 0 && fstat(fd, &st) == 0 && st.st_size > 0
             && (png == 3   ? pdf_complete(fd, st.st_size)
                 : png == 2 ? gif_complete(fd, st.st_size)
                 : png == 1 ? png_complete(fd, st.st_size)
                            : svg_complete(fd, st.st_size));
    if (!ok)
        outdir_error(o, "%s wrote %s incomplete or not at all (disk full?)",
                     by_somac ? "somac" : "gnuplot", file);
    if (fd >= 0)
        close(fd);
    return ok ? 0 : -1;
}

static int plain_name(outdir *o, const char *name)
{
    if (strlen(name) > 200 || strspn(name, "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                           "0123456789_") != strlen(name)) {
        outdir_error(o, "figure name '%s' is not a plain name", name);
        return -1;
    }
    return 0;
}

/* NAME.gp with the header and body; 0 or -1 after a message. */
static int write_script(outdir *o, const char *name, const char *body, int w, int h,
                        const char *term, const char *ext, char *file, size_t n)
{
    if (plain_name(o, name))
        return -1;
    snprintf(file, n, "%s.gp", name);
    FILE *f = outdir_open(o, file);
    if (!f)
        return -1;
    fprintf(f, "# %s.gp -- made by somac; render with e.g.\n"
               "#   gnuplot -e \"set term %s size %d,%d; set output '%s.%s'\" %s.gp\n"
               "# (run in this directory: the data files are named relative to it)\n\n"
               "set encoding utf8\n%s",
            name, term, w, h, name, ext, name, body);
    return outdir_close(o, f, file);
}

int fig_render_gif(outdir *o, const char *name, const char *body, int w, int h, int delay)
{
    char file[256], gif[256], cmds[1024];
    if (write_script(o, name, body, w, h, "gif animate", "gif", file, sizeof file))
        return -1;
    snprintf(gif, sizeof gif, "%s.gif", name);
    if (outdir_add(o, gif))
        return -1;
    snprintf(cmds, sizeof cmds,
             "set terminal gif animate delay %d size %d,%d font 'Sans,10'\nset output '%s'\n"
             "load '%s'\nunset output\n",
             delay, w, h, gif, file);
    return run_gnuplot(o, file, cmds) || check_file(o, gif, 2, 0) ? -1 : 0;
}

/* The figures queued for o: fig_render()'s in two groups of about equal
 * pixel area, rendered by two gnuplots side by side (two cores) at
 * outdir_commit() (fig_flush), and the files to check then; fig_canvas()'s
 * drawn by somac on two threads, their scripts run by gnuplot to the dumb
 * terminal (into /dev/null) as a check, in the lighter group. */
typedef struct figgroup {
    char *cmds;
    size_t len, cap;
    double area;       /* w h of its figures [px^2] */
    char names[1024];  /* "a.gp, b.gp" for messages */
    int check;         /* it runs canvas figures' scripts: expect CHECK_MARK */
} figgroup;

typedef struct buf {
    unsigned char *p;
    size_t n, cap;
    int err; /* out of memory */
} buf;

/* A figure drawn by somac: the recording, its three files in memory. */
typedef struct canvasfig {
    char name[208];
    cv_fig *fig;
    buf out[3];  /* PNG, SVG, PDF */
    int err;     /* rendering failed (out of memory, cairo) */
} canvasfig;

static const char *const canvas_ext[3] = {"png", "svg", "pdf"};

static struct {
    outdir *o;
    figgroup g[2];
    int n;
    char png[OUTDIR_MAX_FILES][256], svg[OUTDIR_MAX_FILES][256];
    canvasfig cf[OUTDIR_MAX_FILES / 4];
    int ncf;     /* queued (under qlock) */
    int next;    /* next to render: the worker and, at the commit, this thread */
    int closed;  /* no more figures: the worker renders what is left and ends */
    int worker;  /* the worker thread runs */
    pthread_t th;
} queue;

/* The worker starts with the first canvas figure and renders each as soon
 * as it is queued, while this thread draws the next; qlock guards ncf,
 * next and closed. */
static pthread_mutex_t qlock = PTHREAD_MUTEX_INITIALIZER;
static pthread_cond_t qwake = PTHREAD_COND_INITIALIZER;

static double area(const canvasfig *c)
{
    return (double)cv_width(c->fig) * cv_height(c->fig);
}

/* No more figures: those not yet taken largest first, so that the two
 * threads end together. */
static void close_queue(void)
{
    pthread_mutex_lock(&qlock);
    for (int i = queue.next + 1; i < queue.ncf; i++)
        for (int j = i; j > queue.next && area(&queue.cf[j]) > area(&queue.cf[j - 1]); j--) {
            canvasfig t = queue.cf[j];
            queue.cf[j] = queue.cf[j - 1];
            queue.cf[j - 1] = t;
        }
    queue.closed = 1;
    pthread_cond_broadcast(&qwake);
    pthread_mutex_unlock(&qlock);
}

static void queue_drop(void)
{
    if (queue.worker) {
        close_queue();
        pthread_join(queue.th, NULL);
    }
    free(queue.g[0].cmds);
    free(queue.g[1].cmds);
    for (int i = 0; i < queue.ncf; i++) {
        cv_free(queue.cf[i].fig);
        for (int k = 0; k < 3; k++)
            free(queue.cf[i].out[k].p);
    }
    memset(&queue, 0, sizeof queue);
}

/* Append cmds (k bytes) to group q; 0 or -1 after a message. */
static int group_add(outdir *o, figgroup *q, const char *cmds, size_t k, const char *file,
                     double area)
{
    if (q->len + k + 1 > q->cap) {
        size_t cap = q->cap ? 2 * q->cap : 8192;
        while (cap < q->len + k + 1)
            cap *= 2;
        char *c = realloc(q->cmds, cap);
        if (!c) {
            outdir_error(o, "%s: out of memory for the figure queue", file);
            return -1;
        }
        q->cmds = c;
        q->cap = cap;
    }
    memcpy(q->cmds + q->len, cmds, k + 1);
    q->len += k;
    q->area += area;
    size_t nl = strlen(q->names);
    if (*file)
        snprintf(q->names + nl, sizeof q->names - nl, "%s%s", nl ? ", " : "", file);
    return 0;
}

/* ---- canvas figures: PNG (written here), SVG and PDF (cairo) into memory ---- */

static void buf_put(buf *b, const void *d, size_t n)
{
    if (b->err || n == 0)
        return;
    if (b->n + n > b->cap) {
        size_t cap = b->cap ? 2 * b->cap : 65536;
        while (cap < b->n + n)
            cap *= 2;
        unsigned char *p = realloc(b->p, cap);
        if (!p) {
            b->err = 1;
            return;
        }
        b->p = p;
        b->cap = cap;
    }
    memcpy(b->p + b->n, d, n);
    b->n += n;
}

static cairo_status_t cairo_to_buf(void *c, const unsigned char *d, unsigned int n)
{
    buf *b = c;
    buf_put(b, d, n);
    return b->err ? CAIRO_STATUS_NO_MEMORY : CAIRO_STATUS_SUCCESS;
}

static void put32(buf *b, uint32_t v)
{
    unsigned char x[4] = {v >> 24, v >> 16 & 0xff, v >> 8 & 0xff, v & 0xff};
    buf_put(b, x, 4);
}

/* One PNG chunk: length, type, data, CRC-32 of type and data. */
static void png_chunk(buf *b, const char *type, const unsigned char *d, size_t n)
{
    put32(b, (uint32_t)n);
    buf_put(b, type, 4);
    buf_put(b, d, n);
    uint32_t crc = libdeflate_crc32(0, type, 4);
    if (n) /* libdeflate_crc32(crc, NULL, 0) is 0, not crc */
        crc = libdeflate_crc32(crc, d, n);
    put32(b, crc);
}

/* ---- a run-length deflate for PNG rows ----
 * One fixed-Huffman block (RFC 1951, 3.2.6) whose only matches are runs: a
 * byte equal to the one before (distance 1) or bytes equal to those a row
 * above (distance = the row's length), 3..258 bytes, the longer taken;
 * anything else a literal.  After the Sub filter a plot's rows are mostly
 * zeros and mostly repeat the row above, so no hashing is needed: on
 * fig7_shapes about 6.5 times as fast as libdeflate's level 1 for a file
 * about 1.3 times as large (bench/bench_figures.sh measures the whole). */
typedef struct bits {
    unsigned char *p;
    size_t n;
    uint64_t acc; /* pending bits, LSB first */
    int nacc;
} bits;

static void put_bits(bits *b, uint32_t v, int n) /* v's n low bits (n <= 24) */
{
    b->acc |= (uint64_t)v << b->nacc;
    b->nacc += n;
    if (b->nacc >= 32) {
        for (int k = 0; k < 4; k++)
            b->p[b->n++] = (unsigned char)(b->acc >> 8 * k);
        b->acc >>= 32;
        b->nacc -= 32;
    }
}

static uint32_t reverse_bits(uint32_t v, int n)
{
    uint32_t r = 0;
    for (int i = 0; i < n; i++)
        r |= (v >> i & 1) << (n - 1 - i);
    return r;
}

/* The fixed literal/length code of symbol s (0..287), bit-reversed for the
 * LSB-first stream, and its length. */
static void fixed_code(int s, uint32_t *code, int *len)
{
    if (s < 144)
        *code = 0x30 + (uint32_t)s, *len = 8;
    else if (s < 256)
        *code = 0x190 + (uint32_t)(s - 144), *len = 9;
    else if (s < 280)
        *code = (uint32_t)(s - 256), *len = 7;
    else
        *code = 0xC0 + (uint32_t)(s - 280), *len = 8;
    *code = reverse_bits(*code, *len);
}

/* Room rle_deflate() needs for n bytes: a literal costs at most 9 bits. */
static size_t rle_bound(size_t n)
{
    return n + n / 8 + 64;
}

/* How many bytes (at most max) at p equal those at q, 8 at a time. */
static size_t same_run(const unsigned char *p, const unsigned char *q, size_t max)
{
    size_t L = 0;
    for (; L + 8 <= max; L += 8) {
        uint64_t a, b;
        memcpy(&a, p + L, 8);
        memcpy(&b, q + L, 8);
        if (a != b)
            break;
    }
    while (L < max && p[L] == q[L])
        L++;
    return L;
}

/* How many bytes (at most max) at p equal v, 8 at a time. */
static size_t byte_run(const unsigned char *p, unsigned char v, size_t max)
{
    uint64_t vv = 0x0101010101010101u * v;
    size_t L = 0;
    for (; L + 8 <= max; L += 8) {
        uint64_t a;
        memcpy(&a, p + L, 8);
        if (a != vv)
            break;
    }
    while (L < max && p[L] == v)
        L++;
    return L;
}

/* Deflate raw[0..n) (rows of row bytes) into out, zlib-wrapped; returns the
 * length. */
static size_t rle_deflate(const unsigned char *raw, size_t n, size_t row, unsigned char *out)
{
    static const int lbase[29] = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,  15,  17,  19,  23, 27,
                                  31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
    static const int lextra[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                   2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
    static const int dbase[30] = {1,    2,    3,    4,    5,    7,    9,    13,   17,    25,
                                  33,   49,   65,   97,   129,  193,  257,  385,  513,   769,
                                  1025, 1537, 2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577};
    uint32_t lit[256], lcode[259];
    int litn[256], lcoden[259];
    for (int v = 0; v < 256; v++)
        fixed_code(v, &lit[v], &litn[v]);
    for (int L = 3, k = 0; L <= 258; L++) {
        while (k < 28 && L >= lbase[k + 1])
            k++;
        fixed_code(257 + k, &lcode[L], &lcoden[L]);
        lcode[L] |= (uint32_t)(L - lbase[k]) << lcoden[L]; /* its extra bits */
        lcoden[L] += lextra[k];
    }
    /* the row's distance code (5 bits, fixed) and extra bits; rows longer
     * than the 32 KiB window get no row matches */
    int up = row <= 32768, dc = 29;
    while (dc > 0 && (size_t)dbase[dc] > row)
        dc--;
    uint32_t dup = reverse_bits((uint32_t)dc, 5) | (uint32_t)(row - (size_t)dbase[dc]) << 5;
    int dupn = 5 + (dc < 4 ? 0 : dc / 2 - 1);
    bits b = {out, 0, 0, 0};
    b.p[b.n++] = 0x78; /* deflate, 32 KiB window */
    b.p[b.n++] = 0x01; /* fastest; 0x7801 is a multiple of 31 */
    put_bits(&b, 1 | 1 << 1, 3); /* BFINAL, BTYPE 01: fixed codes */
    for (size_t i = 0; i < n;) {
        size_t max = n - i < 258 ? n - i : 258, L1 = 0, L2 = 0;
        if (i > 0)
            L1 = byte_run(raw + i, raw[i - 1], max);
        if (up && L1 < max && i >= row)
            L2 = same_run(raw + i, raw + i - row, max);
        if (L1 >= 3 && L1 >= L2) {
            put_bits(&b, lcode[L1], lcoden[L1]);
            put_bits(&b, 0, 5); /* distance 1: code 0 */
            i += L1;
        } else if (L2 >= 3) {
            put_bits(&b, lcode[L2], lcoden[L2]);
            put_bits(&b, dup, dupn);
            i += L2;
        } else {
            put_bits(&b, lit[raw[i]], litn[raw[i]]);
            i++;
        }
    }
    uint32_t eob;
    int eobn;
    fixed_code(256, &eob, &eobn);
    put_bits(&b, eob, eobn);
    for (; b.nacc > 0; b.nacc -= 8, b.acc >>= 8)
        b.p[b.n++] = (unsigned char)b.acc;
    uint32_t ad = libdeflate_adler32(1, raw, n);
    for (int k = 3; k >= 0; k--)
        b.p[b.n++] = (unsigned char)(ad >> 8 * k);
    return b.n;
}

/* The recording rasterised on white and written as an 8-bit RGB PNG: each
 * row with the Sub filter (plots are flat colour, so mostly zeros), the
 * image deflated by rle_deflate(). */
/* Per-thread scratch, grown as needed and kept for the next figure: fresh
 * large blocks would each be mapped and zero-filled by the kernel. */
typedef struct scratch {
    unsigned char *p[4]; /* pixels, filtered rows, deflated, one row's differences */
    size_t n[4];
} scratch;

static unsigned char *grow_scratch(scratch *s, int k, size_t n)
{
    if (s->n[k] < n) {
        free(s->p[k]);
        s->p[k] = malloc(n);
        s->n[k] = s->p[k] ? n : 0;
    }
    return s->p[k];
}

/* One row of cairo's RGB24 (a native-endian 0x00RRGGBB word per pixel) as
 * PNG RGB bytes with the Sub filter: each byte minus the same byte of the
 * pixel before, mod 256.  The differences are taken on whole words, byte
 * by byte (h sets each byte's top bit so that no borrow crosses into the
 * next; the compiler vectorises it), into d, then written out. */
static void sub_filter(const unsigned char *row, int w, unsigned char *r, uint32_t *d)
{
    const uint32_t *px = (const uint32_t *)(const void *)row, h = 0x80808080u;
    r[0] = 1; /* Sub */
    if (w > 0)
        d[0] = px[0];
    for (int x = 1; x < w; x++)
        d[x] = ((px[x] | h) - (px[x - 1] & ~h)) ^ ((px[x] ^ ~px[x - 1]) & h);
    for (int x = 0; x < w; x++) {
        r[1 + 3 * x] = (unsigned char)(d[x] >> 16);
        r[2 + 3 * x] = (unsigned char)(d[x] >> 8);
        r[3 + 3 * x] = (unsigned char)d[x];
    }
}

static int render_png(cv_fig *fig, buf *out, scratch *sc)
{
    int w = cv_width(fig), h = cv_height(fig);
    int stride = cairo_format_stride_for_width(CAIRO_FORMAT_RGB24, w);
    unsigned char *data = grow_scratch(sc, 0, (size_t)stride * h);
    size_t row = 1 + 3 * (size_t)w, raw_n = row * (size_t)h;
    unsigned char *raw = grow_scratch(sc, 1, raw_n);
    if (!data || !raw)
        return -1;
    cairo_surface_t *img = cairo_image_surface_create_for_data(data, CAIRO_FORMAT_RGB24, w, h, stride);
    cairo_t *cr = cairo_create(img);
    /* the recording is opaque (cv_new paints it white), so SOURCE gives the
     * pixels OVER would (the same bytes); cairo then replays it onto img
     * directly, where for OVER it replays it into a cleared image of the
     * same size first and composites that (a quarter more time here) */
    cairo_set_operator(cr, CAIRO_OPERATOR_SOURCE);
    cairo_set_source_surface(cr, cv_surface(fig), 0, 0);
    cairo_paint(cr);
    int bad = cairo_status(cr) != CAIRO_STATUS_SUCCESS;
    cairo_destroy(cr);
    cairo_surface_flush(img);
    cairo_surface_destroy(img);
    size_t zn = 0;
    if (!bad) {
        uint32_t *d = (uint32_t *)(void *)grow_scratch(sc, 3, sizeof *d * (size_t)w);
        if (!d)
            return -1;
        for (int y = 0; y < h; y++)
            sub_filter(data + (size_t)y * stride, w, raw + (size_t)y * row, d);
        unsigned char *z = grow_scratch(sc, 2, rle_bound(raw_n));
        zn = z ? rle_deflate(raw, raw_n, row, z) : 0;
    }
    if (zn > 0) {
        unsigned char ihdr[13] = {w >> 24, w >> 16 & 0xff, w >> 8 & 0xff, w & 0xff,
                                  h >> 24, h >> 16 & 0xff, h >> 8 & 0xff, h & 0xff,
                                  8, 2, 0, 0, 0}; /* 8 bit, RGB, deflate, adaptive, no interlace */
        buf_put(out, "\x89PNG\r\n\x1a\n", 8);
        png_chunk(out, "IHDR", ihdr, sizeof ihdr);
        png_chunk(out, "IDAT", sc->p[2], zn);
        png_chunk(out, "IEND", NULL, 0);
    }
    return zn > 0 && !out->err ? 0 : -1;
}

/* cairo names an SVG's embedded surfaces "surface<unique id>" (id="..." and
 * xlink:href="#..."), the id from a counter of the whole process, so the
 * same figure got other names from run to run (the figures are recorded on
 * one thread while another renders).  Renumbered here 1, 2, ... in the order
 * of first appearance: the same figure, the same bytes.  Returns 0, or -1
 * when out of memory (*b unchanged). */
static int svg_canonical_ids(buf *b)
{
    static const char key[] = "surface";
    const size_t kl = sizeof key - 1;
    unsigned long ids[64];
    int nid = 0;
    buf o = {NULL, 0, 0, 0};
    size_t i = 0, from = 0;
    while (i + kl < b->n) {
        const unsigned char *q = memmem(b->p + i, b->n - i, key, kl);
        if (!q)
            break;
        i = (size_t)(q - b->p);
        int named = i >= 4 && (!memcmp(b->p + i - 4, "id=\"", 4) || b->p[i - 1] == '#');
        size_t d = i + kl, e = d;
        while (e < b->n && e - d < 12 && b->p[e] >= '0' && b->p[e] <= '9')
            e++;
        if (!named || e == d || e >= b->n
            || (b->p[e] != '"' && b->p[e] != ')')) {
            i++;
            continue;
        }
        unsigned long v = 0;
        for (size_t k = d; k < e; k++)
            v = 10 * v + (unsigned long)(b->p[k] - '0');
        int k = 0;
        while (k < nid && ids[k] != v)
            k++;
        if (k == nid) {
            if (nid == (int)(sizeof ids / sizeof ids[0])) { /* more than cairo writes */
                free(o.p);
                return 0;
            }
            ids[nid++] = v;
        }
        char num[24];
        int nn = snprintf(num, sizeof num, "%d", k + 1);
        buf_put(&o, b->p + from, d - from);
        buf_put(&o, num, (size_t)nn);
        from = i = e;
    }
    if (nid == 0)
        return 0;
    buf_put(&o, b->p + from, b->n - from);
    if (o.err) {
        free(o.p);
        return -1;
    }
    free(b->p);
    *b = o;
    return 0;
}

/* The recording replayed into an SVG (pdf 0) or PDF (1 pt = 1/72 in, the
 * pixel taken as 1/96 in) surface: vector paths and glyphs. */
static int render_vector(cv_fig *fig, buf *out, int pdf)
{
    double w = cv_width(fig), h = cv_height(fig), k = pdf ? 0.75 : 1;
    cairo_surface_t *sf = pdf ? cairo_pdf_surface_create_for_stream(cairo_to_buf, out, w * k, h * k)
                              : cairo_svg_surface_create_for_stream(cairo_to_buf, out, w, h);
    cairo_t *cr = cairo_create(sf);
    cairo_scale(cr, k, k);
    cairo_set_source_surface(cr, cv_surface(fig), 0, 0);
    cairo_paint(cr);
    int bad = cairo_status(cr) != CAIRO_STATUS_SUCCESS;
    cairo_destroy(cr);
    cairo_surface_finish(sf);
    bad |= cairo_surface_status(sf) != CAIRO_STATUS_SUCCESS;
    cairo_surface_destroy(sf);
    if (!bad && !out->err && !pdf && svg_canonical_ids(out) != 0)
        out->err = 1;
    return bad || out->err ? -1 : 0;
}

static void *render_canvas(void *unused)
{
    (void)unused;
    scratch sc = {{NULL, NULL, NULL, NULL}, {0, 0, 0, 0}};
    for (;;) {
        pthread_mutex_lock(&qlock);
        while (queue.next >= queue.ncf && !queue.closed)
            pthread_cond_wait(&qwake, &qlock);
        int i = queue.next < queue.ncf ? queue.next++ : -1;
        pthread_mutex_unlock(&qlock);
        if (i < 0)
            break;
        canvasfig *c = &queue.cf[i];
        c->err = render_png(c->fig, &c->out[0], &sc) || render_vector(c->fig, &c->out[1], 0)
                 || render_vector(c->fig, &c->out[2], 1);
    }
    for (int k = 0; k < 4; k++)
        free(sc.p[k]);
    return NULL;
}

/* Start the worker (once; if it cannot start, this thread renders
 * everything at the commit). */
static void start_worker(void)
{
    if (queue.worker)
        return;
    /* the signals stay with this thread (outdir's handler) */
    sigset_t all, old;
    sigfillset(&all);
    pthread_sigmask(SIG_BLOCK, &all, &old);
    queue.worker = pthread_create(&queue.th, NULL, render_canvas, NULL) == 0;
    pthread_sigmask(SIG_SETMASK, &old, NULL);
}

/* The files of the canvas figures, written into the staging directory
 * (each name recorded with outdir_add first, as for gnuplot's files); the
 * commit syncs them with the rest (outdir.c, sync_staged). */
static int write_canvas(outdir *o)
{
    char file[256];
    for (int i = 0; i < queue.ncf; i++)
        for (int k = 0; k < 3; k++) {
            canvasfig *c = &queue.cf[i];
            snprintf(file, sizeof file, "%s.%s", c->name, canvas_ext[k]);
            if (outdir_add(o, file))
                return -1;
            int fd = openat(o->sfd, file, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666), err = 0;
            if (fd < 0) {
                outdir_error(o, "%s: cannot write: %s", file, strerror(errno));
                return -1;
            }
            for (size_t at = 0; at < c->out[k].n;) {
                ssize_t w = write(fd, c->out[k].p + at, c->out[k].n - at);
                if (w < 0 && errno == EINTR)
                    continue;
                if (w <= 0) {
                    err = w < 0 ? errno : EIO;
                    break;
                }
                at += (size_t)w;
            }
            if (close(fd) != 0 && !err)
                err = errno;
            free(c->out[k].p);
            c->out[k].p = NULL;
            if (err) {
                outdir_error(o, "%s: write error: %s", file, strerror(err));
                return -1;
            }
        }
    return 0;
}

/* Render what the worker has not yet (on this thread too), then write the
 * figures (this thread: outdir is not thread-safe).  0 or -1 after a
 * message. */
static int flush_canvas(outdir *o)
{
    if (!queue.ncf)
        return 0;
    close_queue();
    render_canvas(NULL);
    if (queue.worker) {
        pthread_join(queue.th, NULL);
        queue.worker = 0;
    }
    for (int i = 0; i < queue.ncf; i++)
        if (queue.cf[i].err) {
            outdir_error(o, "%s: the figure could not be drawn (out of memory?)", queue.cf[i].name);
            return -1;
        }
    return write_canvas(o);
}

static int fig_flush(void *vo)
{
    outdir *o = vo;
    o->flush = NULL;
    if (queue.o != o || (queue.n == 0 && queue.ncf == 0)) {
        queue_drop();
        return 0;
    }
    gp g[2];
    int ng = queue.g[1].len ? 2 : queue.g[0].len ? 1 : 0, rc = 0, started = 0;
    for (int k = 0; k < ng; k++)
        if (queue.g[k].check) {
            static const char mark[] = "print \"" CHECK_MARK "\"\n";
            if (group_add(o, &queue.g[k], mark, sizeof mark - 1, "", 0)) {
                queue_drop();
                return -1;
            }
        }
    for (; started < ng; started++)
        if (start_gnuplot(o, started, &g[started])) {
            rc = -1;
            break;
        }
    if (rc) { /* the second could not start (a message said why): stop the first */
        for (int k = 0; k < started; k++) {
            kill(g[k].pid, SIGKILL);
            close(g[k].in);
            while (waitpid(g[k].pid, NULL, 0) < 0 && errno == EINTR)
                ;
            (k ? outdir_set_child2 : outdir_set_child)(0);
            close(g[k].log);
        }
        queue_drop();
        return -1;
    }
    if (ng)
        outdir_test_stop("gnuplot");
    int werr[2] = {0, 0};
    for (int k = 0; k < ng; k++)
        werr[k] = feed_gnuplot(&g[k], queue.g[k].cmds);
    /* gnuplot works on its own core meanwhile */
    rc = flush_canvas(o);
    for (int k = 0; k < ng; k++)
        if (finish_gnuplot(o, k, &g[k], werr[k], queue.g[k].names, queue.g[k].check)
            && rc == 0)
            rc = -1;
    for (int i = 0; i < queue.n && rc == 0; i++) {
        char pdf[256];
        size_t n = strlen(queue.png[i]);
        snprintf(pdf, sizeof pdf, "%.*s.pdf", (int)(n > 4 ? n - 4 : n), queue.png[i]);
        if (check_file(o, queue.png[i], 1, 0) || check_file(o, queue.svg[i], 0, 0)
            || check_file(o, pdf, 3, 0))
            rc = -1;
    }
    for (int i = 0; i < queue.ncf && rc == 0; i++)
        for (int k = 0; k < 3 && rc == 0; k++) {
            char file[256];
            snprintf(file, sizeof file, "%s.%s", queue.cf[i].name, canvas_ext[k]);
            if (check_file(o, file, k == 0 ? 1 : k == 1 ? 0 : 3, 1))
                rc = -1;
        }
    queue_drop();
    return rc;
}

int fig_render(outdir *o, const char *name, const char *body, int w, int h)
{
    char file[256], png[256], svg[256];
    /* names are somac's own; they are quoted in gnuplot commands below */
    if (plain_name(o, name))
        return -1;
    snprintf(file, sizeof file, "%s.gp", name);
    FILE *f = outdir_open(o, file);
    if (!f)
        return -1;
    fprintf(f, "# %s.gp -- made by somac; render with e.g.\n"
               "#   gnuplot -e \"set term pngcairo size %d,%d; set output '%s.png'\" %s.gp\n"
               "# (run in this directory: the data files are named relative to it)\n\n"
               "set encoding utf8\n%s",
            name, w, h, name, name, body);
    if (outdir_close(o, f, file))
        return -1;
    snprintf(png, sizeof png, "%s.png", name);
    snprintf(svg, sizeof svg, "%s.svg", name);
    char pdf[256];
    snprintf(pdf, sizeof pdf, "%s.pdf", name);
    if (outdir_add(o, png) || outdir_add(o, svg) || outdir_add(o, pdf)) /* before gnuplot */
        return -1;
    char cmds[2048];
    /* each figure from gnuplot's initial state: one process renders all; the
     * PDF at 72 px per inch, so that its text has the PNG's proportions */
    int k = snprintf(cmds, sizeof cmds,
                     "reset session\n"
                     "set terminal pngcairo size %d,%d font 'Sans,11'\nset output '%s'\n"
                     "load '%s'\nunset output\n"
                     "set terminal svg size %d,%d font 'Sans,11' dynamic\nset output '%s'\n"
                     "load '%s'\nunset output\n"
                     "set terminal pdfcairo size %.4fin,%.4fin font 'Sans,11'\nset output '%s'\n"
                     "load '%s'\nunset output\n",
                     w, h, png, file, w, h, svg, file, w / 72.0, h / 72.0, pdf, file);
    if (queue.o != o)
        queue_drop();
    if (queue.n >= OUTDIR_MAX_FILES) {
        outdir_error(o, "%s: too many figures in one directory", name);
        return -1;
    }
    if (group_add(o, &queue.g[queue.g[1].area < queue.g[0].area], cmds, (size_t)k, file,
                  (double)w * h))
        return -1;
    snprintf(queue.png[queue.n], sizeof queue.png[0], "%s", png);
    snprintf(queue.svg[queue.n], sizeof queue.svg[0], "%s", svg);
    queue.n++;
    queue.o = o;
    o->flush = fig_flush;
    return 0;
}

/* Take over the queue for o (a new output drops what another left). */
static void queue_for(outdir *o)
{
    if (queue.o != o)
        queue_drop();
    queue.o = o;
    o->flush = fig_flush;
}

FILE *fig_open(outdir *o, const char *name)
{
    queue_for(o);
    return outdir_open(o, name);
}

int fig_close(outdir *o, FILE *f, const char *name)
{
    return outdir_close(o, f, name);
}

static pthread_t prefetch_th;

static void *prefetch(void *unused)
{
    (void)unused;
    cv_load();
    cv_warm_fonts();
    return NULL;
}

/* At exit, before the libraries' destructors run: a command that fails
 * early waits for the thread (at most its few ms) rather than tearing
 * cairo and fontconfig down under it. */
static void join_prefetch(void)
{
    pthread_join(prefetch_th, NULL);
}

void fig_prefetch(void)
{
    static int started;
    if (started)
        return;
    /* the signals stay with the main thread (outdir's handler) */
    sigset_t all, old;
    sigfillset(&all);
    pthread_sigmask(SIG_BLOCK, &all, &old);
    if (pthread_create(&prefetch_th, NULL, prefetch, NULL) == 0) {
        started = 1;
        if (atexit(join_prefetch) != 0) { /* cannot wait at exit: wait now */
            pthread_join(prefetch_th, NULL);
        }
    } /* else cairo is loaded by the first figure */
    pthread_sigmask(SIG_SETMASK, &old, NULL);
}

int fig_canvas(outdir *o, const char *name, const char *body, cv_fig *fig)
{
    char file[256];
    if (!fig) {
        const char *why = cv_load_error();
        outdir_error(o, "%s: %s", name, why ? why : "out of memory for the figure");
        return -1;
    }
    int w = cv_width(fig), h = cv_height(fig);
    if (plain_name(o, name)) {
        cv_free(fig);
        return -1;
    }
    snprintf(file, sizeof file, "%s.gp", name);
    FILE *f = fig_open(o, file);
    if (!f) {
        cv_free(fig);
        return -1;
    }
    fprintf(f, "# %s.gp -- made by somac.  %s.png, %s.svg and %s.pdf were drawn by somac\n"
               "# itself (cairo); this script draws the same data (%s.dat) with gnuplot\n"
               "# for editing, e.g.\n"
               "#   gnuplot -e \"set term pngcairo size %d,%d; set output '%s.png'\" %s.gp\n"
               "# (run in this directory: the data files are named relative to it)\n\n"
               "set encoding utf8\n%s",
            name, name, name, name, name, w, h, name, name, body);
    if (fig_close(o, f, file)) {
        cv_free(fig);
        return -1;
    }
    if (queue.ncf >= (int)(sizeof queue.cf / sizeof queue.cf[0])) {
        outdir_error(o, "%s: too many figures in one directory", name);
        cv_free(fig);
        return -1;
    }
    /* the script check: about 60 x 35 px per character cell */
    char cmds[1024];
    int k = snprintf(cmds, sizeof cmds,
                     "reset session\nset terminal dumb size %d,%d\nset output '/dev/null'\n"
                     "load '%s'\nunset output\n",
                     w / 8 > 40 ? w / 8 : 40, h / 14 > 20 ? h / 14 : 20, file);
    /* all checks in one gnuplot: the group that already has them, else the
     * lighter one (they add no area) */
    figgroup *q = &queue.g[queue.g[1].check || (!queue.g[0].check && queue.g[1].area < queue.g[0].area)];
    if (group_add(o, q, cmds, (size_t)k, file, 0)) {
        cv_free(fig);
        return -1;
    }
    q->check = 1;
    canvasfig *c = &queue.cf[queue.ncf];
    memset(c, 0, sizeof *c);
    snprintf(c->name, sizeof c->name, "%s", name);
    c->fig = fig;
    pthread_mutex_lock(&qlock);
    queue.ncf++;
    pthread_cond_signal(&qwake);
    pthread_mutex_unlock(&qlock);
    start_worker();
    queue.o = o;
    o->flush = fig_flush;
    return 0;
}
