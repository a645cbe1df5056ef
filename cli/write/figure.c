/* figure.c -- see figure.h.  gnuplot is found on PATH and started with
 * posix_spawn in the staging directory; its commands come on a pipe and name
 * only somac's own file names, so no path is ever part of a command. */
#define _GNU_SOURCE
#include <errno.h>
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

/* Copy gnuplot's output (warnings of a good run) to stderr, without the gif
 * terminal's "N frames in animation sequence" note. */
static void pass_on(int fd)
{
    char buf[4096];
    ssize_t k;
    off_t at = 0;
    while ((k = pread(fd, buf, sizeof buf - 1, at)) > 0) {
        buf[k] = '\0';
        char *nl = strchr(buf, '\n');
        size_t len = nl ? (size_t)(nl - buf) + 1 : (size_t)k;
        if (!strstr(buf, " frames in animation sequence") || (nl && strstr(buf, " frames in animation sequence") > nl))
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

/* Wait for g; 0 when it exited 0 after reading every command (werr 0), else
 * -1 after a message naming the scripts name. */
static int finish_gnuplot(outdir *o, int slot, gp *g, int werr, const char *name)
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
    return finish_gnuplot(o, 0, &g, werr, name);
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

/* file, written by gnuplot, is complete (png: 1 PNG, 0 SVG, 2 GIF); fsync it. */
static int check_file(outdir *o, const char *file, int png)
{
    int fd = openat(o->sfd, file, O_RDONLY | O_CLOEXEC);
    struct stat st;
    int ok = fd >= 0 && fstat(fd, &st) == 0 && st.st_size > 0
             && (png == 2   ? gif_complete(fd, st.st_size)
                 : png == 1 ? png_complete(fd, st.st_size)
                            : svg_complete(fd, st.st_size));
    if (!ok) {
        outdir_error(o, "gnuplot wrote %s incomplete or not at all (disk full?)", file);
    } else if (fsync(fd) != 0) {
        outdir_error(o, "%s: cannot sync: %s", file, strerror(errno));
        ok = 0;
    }
    if (fd >= 0)
        close(fd);
    return ok ? 0 : -1;
}

/* NAME.gp with the header and body; 0 or -1 after a message. */
static int write_script(outdir *o, const char *name, const char *body, int w, int h,
                        const char *term, const char *ext, char *file, size_t n)
{
    if (strlen(name) > 200 || strspn(name, "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                           "0123456789_") != strlen(name)) {
        outdir_error(o, "figure name '%s' is not a plain name", name);
        return -1;
    }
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
    return run_gnuplot(o, file, cmds) || check_file(o, gif, 2) ? -1 : 0;
}

/* The figures fig_render() queued for o, in two groups of about equal
 * pixel area, rendered by two gnuplots side by side (two cores) at
 * outdir_commit() (fig_flush), and the files to check then. */
typedef struct figgroup {
    char *cmds;
    size_t len, cap;
    double area;       /* w h of its figures [px^2] */
    char names[1024];  /* "a.gp, b.gp" for messages */
} figgroup;

static struct {
    outdir *o;
    figgroup g[2];
    int n;
    char png[OUTDIR_MAX_FILES][256], svg[OUTDIR_MAX_FILES][256];
} queue;

static void queue_drop(void)
{
    free(queue.g[0].cmds);
    free(queue.g[1].cmds);
    memset(&queue, 0, sizeof queue);
}

static int fig_flush(void *vo)
{
    outdir *o = vo;
    o->flush = NULL;
    if (queue.o != o || queue.n == 0) {
        queue_drop();
        return 0;
    }
    gp g[2];
    int ng = queue.g[1].len ? 2 : 1, rc = 0, started = 0;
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
    outdir_test_stop("gnuplot");
    int werr[2] = {0, 0};
    for (int k = 0; k < ng; k++)
        werr[k] = feed_gnuplot(&g[k], queue.g[k].cmds);
    for (int k = 0; k < ng; k++)
        if (finish_gnuplot(o, k, &g[k], werr[k], queue.g[k].names) && rc == 0)
            rc = -1;
    for (int i = 0; i < queue.n && rc == 0; i++)
        if (check_file(o, queue.png[i], 1) || check_file(o, queue.svg[i], 0))
            rc = -1;
    queue_drop();
    return rc;
}

int fig_render(outdir *o, const char *name, const char *body, int w, int h)
{
    char file[256], png[256], svg[256];
    /* names are somac's own; they are quoted in gnuplot commands below */
    if (strlen(name) > 200 || strspn(name, "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                           "0123456789_") != strlen(name)) {
        outdir_error(o, "figure name '%s' is not a plain name", name);
        return -1;
    }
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
    if (outdir_add(o, png) || outdir_add(o, svg)) /* before gnuplot creates them */
        return -1;
    char cmds[2048];
    /* each figure from gnuplot's initial state: one process renders all */
    int k = snprintf(cmds, sizeof cmds,
                     "reset session\n"
                     "set terminal pngcairo size %d,%d font 'Sans,11'\nset output '%s'\n"
                     "load '%s'\nunset output\n"
                     "set terminal svg size %d,%d font 'Sans,11' dynamic\nset output '%s'\n"
                     "load '%s'\nunset output\n",
                     w, h, png, file, w, h, svg, file);
    if (queue.o != o)
        queue_drop();
    if (queue.n >= OUTDIR_MAX_FILES) {
        outdir_error(o, "%s: too many figures in one directory", name);
        return -1;
    }
    figgroup *q = &queue.g[queue.g[1].area < queue.g[0].area];
    if (q->len + (size_t)k + 1 > q->cap) {
        size_t cap = q->cap ? 2 * q->cap : 8192;
        char *c = realloc(q->cmds, cap);
        if (!c) {
            outdir_error(o, "%s: out of memory for the figure queue", name);
            return -1;
        }
        q->cmds = c;
        q->cap = cap;
    }
    memcpy(q->cmds + q->len, cmds, (size_t)k + 1);
    q->len += (size_t)k;
    q->area += (double)w * h;
    size_t nl = strlen(q->names);
    snprintf(q->names + nl, sizeof q->names - nl, "%s%s", nl ? ", " : "", file);
    snprintf(queue.png[queue.n], sizeof queue.png[0], "%s", png);
    snprintf(queue.svg[queue.n], sizeof queue.svg[0], "%s", svg);
    queue.n++;
    queue.o = o;
    o->flush = fig_flush;
    return 0;
}
