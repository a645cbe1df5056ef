/* outdir.c -- see outdir.h. */
#define _GNU_SOURCE
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/statfs.h>
#include <linux/magic.h>
#include <sys/uio.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "diag.h"
#include "outdir.h"

#define STAGING ".somac-staging."
#define ASIDE ".somac-old."
#define JOURNAL ".somac-journal."
#define NAME_SHOWN 200 /* bytes of NAME in a staging name (NAME_MAX is 255) */

/* Durability: every file of the new tree is on disk before the rename that
 * publishes it, and the parent directory is synced after the rename.  On
 * Linux the staged files are not synced one by one as they are closed:
 * the commit makes one syncfs(2) on the staging directory (sync_staged),
 * which writes back every dirty file and directory of that file system and
 * commits its journal once.  On this machine's ext4 (2026-12, 20 kB files)
 * that is 0.55 ms for 1 file (fsync 0.63 ms), 1.2 ms for 13 (fsync one
 * after another 5.1 ms) and 3.5 ms for 45 (17 ms), so it is used for any
 * number of files.  Its cost: it also flushes other processes' dirty data
 * on that file system; with 64 MB of someone else's dirty data the
 * per-file fsyncs wait as long (23 ms against 27 ms: ext4's ordered mode
 * writes that data with the journal commit anyway).  Write errors still
 * show: fflush/ferror/fclose at each close, and syncfs returns the
 * writeback errors of the file system since the staging directory was
 * opened (errseq, Linux >= 5.8; older kernels report only some).
 * Elsewhere sync_staged fsyncs each recorded file at the commit (and the
 * entries carried over from the old DIR are synced as they are copied). */
#if defined(__linux__)
#define SYNC_AT_COMMIT 1 /* one syncfs covers the files, so no fsync per file */
#else
#define SYNC_AT_COMMIT 0
#endif

static outdir *volatile active;       /* what a signal must clean up */
static volatile pid_t child[2];       /* running gnuplots */
/* The commit blocks the signals in its own thread only; one delivered to
 * another thread (OpenMP workers) during the commit is kept for its end. */
static volatile sig_atomic_t committing, pending;
/* The thread that stages the files: a signal that another thread takes
 * (reproduce's JSON thread, the figure threads, OpenMP workers) is sent on
 * to it, so the handler never removes the staging directory while this
 * thread is adding a file to it. */
static pthread_t owner;
static const int sigs[] = {SIGINT, SIGTERM, SIGHUP};
static struct sigaction saved[3];

/* ---- test hooks (see outdir.h) ---- */

static int fault(const char *var, int *count)
{
    const char *v = getenv(var);
    ++*count;
    return v && atoi(v) == *count;
}

void outdir_test_stop(const char *point)
{
    const char *v = getenv("SOMAC_TEST_STOP");
    if (v && !strcmp(v, point))
        raise(SIGSTOP);
}

static int nrename;

static int do_rename(int fd, const char *from, int tofd, const char *to, unsigned flags)
{
    if (fault("SOMAC_TEST_FAIL_RENAME", &nrename)) {
        errno = EIO;
        return -1;
    }
    const char *noex = getenv("SOMAC_TEST_NO_EXCHANGE");
    if ((flags & RENAME_EXCHANGE) && noex && !strcmp(noex, "1")) {
        errno = EINVAL;
        return -1;
    }
    return renameat2(fd, from, tofd, to, flags);
}

/* ---- messages ---- */

/* s for a one-line message: at most 120 bytes, control bytes escaped */
static const char *shown(const char *s, char *buf, size_t n)
{
    size_t k = 0;
    for (; *s && k + 5 < n && k < 120; s++) {
        unsigned char c = (unsigned char)*s;
        if (c < 0x20 || c == 0x7f)
            k += (size_t)snprintf(buf + k, n - k, "\\x%02x", c);
        else
            buf[k++] = (char)c;
    }
    if (*s && k + 4 < n)
        buf[k++] = '.', buf[k++] = '.', buf[k++] = '.';
    buf[k] = '\0';
    return buf;
}

void outdir_error(outdir *o, const char *fmt, ...)
{
    o->failed = 1;
    if (o->reported)
        return;
    o->reported = 1;
    va_list ap;
    va_start(ap, fmt);
    fputs("somac: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
}

#define DIRNAME(o) shown((o)->dir, show_, sizeof show_)

/* ---- signals ---- */

void outdir_set_child(pid_t pid)
{
    child[0] = pid;
}

void outdir_set_child2(pid_t pid)
{
    child[1] = pid;
}

static void on_signal(int sig)
{
    if (committing) {
        pending = sig;
        return;
    }
    if (!pthread_equal(pthread_self(), owner)) {
        pthread_kill(owner, sig); /* both async-signal-safe */
        return;
    }
    outdir *o = active;
    for (int k = 0; k < 2; k++) {
        pid_t c = child[k];
        if (c > 0) {
            kill(c, SIGKILL);
            waitpid(c, NULL, 0);
        }
    }
    if (o) { /* before the commit the staging directory holds recorded names only */
        for (int i = 0; i < o->nfiles; i++)
            unlinkat(o->sfd, o->files[i], 0);
        unlinkat(o->pfd, o->sname, AT_REMOVEDIR);
    }
    struct sigaction dfl;
    memset(&dfl, 0, sizeof dfl);
    dfl.sa_handler = SIG_DFL;
    sigemptyset(&dfl.sa_mask);
    sigaction(sig, &dfl, NULL);
    raise(sig); /* delivered with the default action when the handler returns */
}

static void catch_signals(outdir *o)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    for (int i = 0; i < 3; i++)
        sigaddset(&sa.sa_mask, sigs[i]);
    active = o;
    owner = pthread_self();
    for (int i = 0; i < 3; i++) /* a signal ignored on entry (nohup, sh's &) stays so */
        if (sigaction(sigs[i], NULL, &saved[i]) == 0 && saved[i].sa_handler != SIG_IGN)
            sigaction(sigs[i], &sa, NULL);
}

static void release_signals(void)
{
    if (!active)
        return;
    active = NULL;
    for (int i = 0; i < 3; i++)
        sigaction(sigs[i], &saved[i], NULL);
}

static void block_signals(sigset_t *old)
{
    sigset_t set;
    sigemptyset(&set);
    for (int i = 0; i < 3; i++)
        sigaddset(&set, sigs[i]);
    sigprocmask(SIG_BLOCK, &set, old);
    committing = 1;
}

/* After finish() restored the dispositions: a signal kept during the commit
 * is raised when the mask is restored. */
static void rm_wait(void);

static void unblock_signals(const sigset_t *old)
{
    committing = 0;
    sigset_t held;
    int die = pending;
    if (!die && sigpending(&held) == 0)
        for (int i = 0; i < 3; i++)
            die |= sigismember(&held, sigs[i]) == 1;
    if (die)
        rm_wait(); /* the commit's removal of the old tree, done before dying */
    if (pending)
        raise(pending);
    sigprocmask(SIG_SETMASK, old, NULL);
}

/* ---- trees ---- */

static int rmtree(int dfd, const char *name, int depth)
{
    struct stat st;
    if (fstatat(dfd, name, &st, AT_SYMLINK_NOFOLLOW) != 0)
        return errno == ENOENT ? 0 : -1;
    if (!S_ISDIR(st.st_mode))
        return unlinkat(dfd, name, 0);
    int fd = depth < 64 ? openat(dfd, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC) : -1;
    DIR *d = fd >= 0 ? fdopendir(fd) : NULL;
    if (!d) {
        if (fd >= 0)
            close(fd);
        return -1;
    }
    struct dirent *e;
    while ((e = readdir(d)))
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, ".."))
            rmtree(fd, e->d_name, depth + 1);
    closedir(d);
    return unlinkat(dfd, name, AT_REMOVEDIR);
}

/* The old tree after the swap, removed while the command finishes (its
 * output on stdout, freeing); the process waits for it at exit (atexit),
 * so it never ends with the tree half there.  This thread removes the
 * entries itself while no unlink sleeps (tmpfs: a few us each; up to
 * RM_INLINE_NS of CPU in all): threads there cost more than the work,
 * 0.1-0.4 ms to create, and on a loaded machine a thread that got no core
 * kept the exit waiting for it 1.5-4 ms (2026-12).  Once an unlink sleeps
 * (waits for the device), the rest is shared by up to RM_THREADS threads:
 * on a file system
 * that discards freed blocks as it frees them (ext4 without a journal,
 * mounted with discard, as on this machine, 2026-12) each unlink of a file
 * waits 80-150 us, and reproduce --no-figures's 12 such waits one after
 * another were 1.1-1.4 ms; side by side 0.7-0.9 ms, and that beside the
 * rest of the command.  At exit this thread takes what the threads have
 * not and waits only for the unlinks under way, not for threads still to
 * start (they find nothing left; they are joined before the job is reused).
 * A subdirectory is removed by one thread (rmtree()).  The threads keep the
 * commit's signal mask (all blocked); a run killed meanwhile leaves the old
 * tree at the staging name, which the next run removes (its PID is gone). */
/* 6 threads (with this one 7 unlinks at once) against 16 measured (2026-12,
 * reproduce --no-figures, 11 entries, 3 x 41 runs under load 4): 16 took
 * 0.4-0.8 ms more CPU and no less time, 4 and 6 the same time; under heavy
 * I/O from elsewhere (each unlink 1-3 ms) more threads were faster. */
#define RM_THREADS 6
#define RM_INLINE_NS 1000000 /* of this thread's CPU time, removing inline at most */

static struct rm_job {
    int dfd, fd, n, nt; /* the tree's parent and the tree; entries; threads */
    char name[NAME_MAX + 1];
    char **names;
    unsigned char *type; /* d_type */
    atomic_int next, bad;
    int done;            /* entries removed or failed (under lock) */
    int go, quit;        /* under lock: the entries are listed; no removal */
    int want;            /* threads rm_prepare() starts, in all */
    pthread_mutex_t lock;
    pthread_cond_t cond;
    pthread_t tid[RM_THREADS];
    int running;         /* a removal under way */
    int prepared;        /* rm_prepare()'s threads wait for go */
} rmj = {.lock = PTHREAD_MUTEX_INITIALIZER, .cond = PTHREAD_COND_INITIALIZER};

/* This thread's voluntary context switches (it slept: an unlink waited for
 * the device; being preempted on a loaded machine is not counted) and CPU
 * time [ns]. */
static void thread_usage(long *nvcsw, long long *cpu)
{
    struct rusage ru;
    struct timespec ts;
    *nvcsw = getrusage(RUSAGE_THREAD, &ru) == 0 ? ru.ru_nvcsw : 0;
    *cpu = clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) == 0
               ? ts.tv_sec * 1000000000LL + ts.tv_nsec : 0;
}

/* Remove entries until none is left, or (inline) until one waited for the
 * device or this thread spent RM_INLINE_NS on them; 1 when stopped so. */
static int rm_entries(struct rm_job *j, int inline_)
{
    long sw0 = 0, sw;
    long long cpu0 = 0, cpu;
    if (inline_)
        thread_usage(&sw0, &cpu0);
    for (int i; (i = atomic_fetch_add(&j->next, 1)) < j->n;) {
        int ty = j->type[i];
        int rc = ty != DT_DIR && ty != DT_UNKNOWN ? unlinkat(j->fd, j->names[i], 0)
                                                  : rmtree(j->fd, j->names[i], 1);
        if (rc != 0)
            atomic_store(&j->bad, 1);
        pthread_mutex_lock(&j->lock);
        if (++j->done == j->n)
            pthread_cond_broadcast(&j->cond);
        pthread_mutex_unlock(&j->lock);
        if (inline_) {
            thread_usage(&sw, &cpu);
            if (sw != sw0 || cpu - cpu0 > RM_INLINE_NS)
                return 1;
        }
    }
    return 0;
}

/* A thread: once the entries are listed (go), its share of them. */
static void *rm_worker(void *arg)
{
    struct rm_job *j = arg;
    pthread_mutex_lock(&j->lock);
    while (!j->go && !j->quit)
        pthread_cond_wait(&j->cond, &j->lock);
    int quit = j->quit;
    pthread_mutex_unlock(&j->lock);
    if (!quit)
        rm_entries(j, 0);
    return NULL;
}

static void rm_threads(struct rm_job *j, int upto)
{
    pthread_attr_t at;
    int attr = pthread_attr_init(&at) == 0;
    if (attr)
        pthread_attr_setstacksize(&at, 64 * 1024);
    for (;;) {
        pthread_mutex_lock(&j->lock);
        int t = j->nt, stop = t >= upto || j->quit;
        if (!stop && pthread_create(&j->tid[t], attr ? &at : NULL, rm_worker, j) == 0)
            j->nt++;
        else
            stop = 1;
        pthread_mutex_unlock(&j->lock);
        if (stop)
            break;
    }
    if (attr)
        pthread_attr_destroy(&at);
}

/* rm_prepare()'s first thread: it starts the others, then works as one. */
static void *rm_spawner(void *arg)
{
    struct rm_job *j = arg;
    rm_threads(j, j->want);
    return rm_worker(j);
}

/* Wait for the removal (if any) and remove the directory itself. */
static void rm_wait(void)
{
    struct rm_job *j = &rmj;
    if (!j->running)
        return;
    rm_entries(j, 0); /* what the threads have not taken yet */
    pthread_mutex_lock(&j->lock);
    while (j->done < j->n)
        pthread_cond_wait(&j->cond, &j->lock);
    pthread_mutex_unlock(&j->lock);
    for (int i = 0; i < j->n; i++)
        free(j->names[i]);
    free(j->names);
    free(j->type);
    j->names = NULL;
    j->type = NULL;
    close(j->fd);
    if (!atomic_load(&j->bad))
        unlinkat(j->dfd, j->name, AT_REMOVEDIR); /* if this fails, the next run removes it */
    close(j->dfd);
    j->running = 0;
}

/* The last job done and its threads joined (the first one, which may start
 * the others, first); a new one, nothing listed. */
static void rm_reset(void)
{
    struct rm_job *j = &rmj;
    rm_wait();
    pthread_mutex_lock(&j->lock);
    if (j->prepared) { /* prepared, never started (the swap failed) */
        j->quit = 1;
        pthread_cond_broadcast(&j->cond);
    }
    int nt = j->nt;
    pthread_mutex_unlock(&j->lock);
    for (int t = 0; t < nt; t++) {
        pthread_join(j->tid[t], NULL);
        if (t == 0) {
            pthread_mutex_lock(&j->lock);
            nt = j->nt; /* final once the first has returned */
            pthread_mutex_unlock(&j->lock);
        }
    }
    j->nt = j->n = j->done = j->go = j->quit = j->prepared = 0;
    j->names = NULL;
    j->type = NULL;
    atomic_store(&j->next, 0);
    atomic_store(&j->bad, 0);
}

/* Before the commit's sync, when the swap will leave an old tree of n
 * entries on a file system whose unlinks wait for the device: threads
 * started now, while the sync waits, so that they are there to remove the
 * old tree right after the swap (0.1-0.3 ms of creating them on the
 * removal's path otherwise; they wait for rm_start(), or leave at
 * rm_reset()).  One thread is made here; it makes the others (up to
 * RM_THREADS, one per entry). */
static void rm_prepare(int fd, int n)
{
    struct rm_job *j = &rmj;
    struct statfs sf;
    rm_reset();
    if (n < 2 || (fstatfs(fd, &sf) == 0 && (sf.f_type == TMPFS_MAGIC || sf.f_type == RAMFS_MAGIC)))
        return; /* removed inline (rm_start()) */
    j->want = n < RM_THREADS ? n : RM_THREADS;
    pthread_attr_t at;
    int attr = pthread_attr_init(&at) == 0;
    if (attr)
        pthread_attr_setstacksize(&at, 64 * 1024);
    if (pthread_create(&j->tid[0], attr ? &at : NULL, rm_spawner, j) == 0) {
        j->nt = 1;
        j->prepared = 1;
    }
    if (attr)
        pthread_attr_destroy(&at);
}

/* The swap failed: the prepared threads leave. */
static void rm_cancel(void)
{
    if (rmj.prepared && !rmj.running)
        rm_reset();
}

/* Start removing dfd/name (rm_wait() completes it); without memory it is
 * removed here. */
static void rm_start(int dfd, const char *name)
{
    static int registered;
    struct rm_job *j = &rmj;
    if (!j->prepared)
        rm_reset();
    j->fd = openat(dfd, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    j->dfd = j->fd >= 0 ? fcntl(dfd, F_DUPFD_CLOEXEC, 0) : -1;
    int fd2 = j->dfd >= 0 ? dup(j->fd) : -1;
    DIR *d = fd2 >= 0 ? fdopendir(fd2) : NULL;
    if (!d && fd2 >= 0)
        close(fd2);
    int cap = 0, nomem = !d || (!registered && atexit(rm_wait) != 0);
    registered |= !nomem;
    struct dirent *e;
    while (!nomem && (e = readdir(d))) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
            continue;
        if (j->n == cap) {
            cap = cap ? 2 * cap : 32;
            char **nn = realloc(j->names, sizeof *nn * (size_t)cap);
            unsigned char *tt = nn ? realloc(j->type, (size_t)cap) : NULL;
            j->names = nn ? nn : j->names;
            j->type = tt ? tt : j->type;
            if (!nn || !tt) {
                nomem = 1;
                break;
            }
        }
        if (!(j->names[j->n] = strdup(e->d_name))) {
            nomem = 1;
            break;
        }
        j->type[j->n++] = e->d_type;
    }
    if (d)
        closedir(d);
    snprintf(j->name, sizeof j->name, "%s", name);
    j->running = 1;
    pthread_mutex_lock(&j->lock);
    j->go = 1; /* the prepared threads start */
    j->prepared = 0;
    pthread_cond_broadcast(&j->cond);
    pthread_mutex_unlock(&j->lock);
    if (nomem) { /* here: the entries listed, then the rest one by one */
        rm_wait();
        rmtree(dfd, name, 0);
        return;
    }
    if (j->nt > 0)
        return;
    if (!rm_entries(j, 1)) { /* all quick: the directory too */
        rm_wait();
        return;
    }
    int left = j->n - atomic_load(&j->next);
    rm_threads(j, left < 4 ? left : 4); /* made now, on the removal's path: fewer */
}

static int copy_file(int from, int to, const char *name, mode_t mode)
{
    int in = openat(from, name, O_RDONLY | O_NOFOLLOW | O_CLOEXEC), out = -1, rc = -1;
    if (in < 0 || (out = openat(to, name, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode)) < 0)
        goto done;
    char buf[65536];
    ssize_t k;
    while ((k = read(in, buf, sizeof buf)) > 0)
        for (char *p = buf; k > 0;) {
            ssize_t w = write(out, p, (size_t)k);
            if (w < 0 && errno == EINTR)
                continue;
            if (w < 0)
                goto done;
            p += w;
            k -= w;
        }
    if (k == 0 && (SYNC_AT_COMMIT || fsync(out) == 0)) /* else sync_staged */
        rc = 0;
done:
    if (in >= 0)
        close(in);
    if (out >= 0 && close(out) != 0)
        rc = -1;
    return rc;
}

/* Entry NAME of directory from, recreated in to: hard links (a copy where a
 * link is refused), directories recreated. */
static int carry_entry(int from, int to, const char *name, int depth)
{
    struct stat st;
    if (fstatat(from, name, &st, AT_SYMLINK_NOFOLLOW) != 0)
        return -1;
    if (!S_ISDIR(st.st_mode)) {
        if (linkat(from, name, to, name, 0) == 0)
            return 0;
        return S_ISREG(st.st_mode) ? copy_file(from, to, name, st.st_mode & 07777) : -1;
    }
    if (depth >= 64 || mkdirat(to, name, 0700) != 0)
        return -1;
    int fi = openat(from, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    int fo = openat(to, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    DIR *d = fi >= 0 && fo >= 0 ? fdopendir(fi) : NULL;
    int rc = d ? 0 : -1;
    struct dirent *e;
    while (d && rc == 0 && (e = readdir(d)))
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, ".."))
            rc = carry_entry(fi, fo, e->d_name, depth + 1);
    if (d)
        closedir(d);
    else if (fi >= 0)
        close(fi);
    if (rc == 0 && (fchmod(fo, st.st_mode & 07777) != 0 || (!SYNC_AT_COMMIT && fsync(fo) != 0)))
        rc = -1;
    if (fo >= 0)
        close(fo);
    return rc;
}

static int is_output(const outdir *o, const char *name)
{
    for (int i = 0; i < o->nfiles; i++)
        if (!strcmp(o->files[i], name))
            return 1;
    return 0;
}

/* Every entry of the old DIR that is not an output, into the staging
 * directory; an output name taken by a directory there is an error. */
static int carry_over(outdir *o, int *nentries)
{
    char show_[512];
    int fd = openat(o->pfd, o->name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    DIR *d = fd >= 0 ? fdopendir(fd) : NULL;
    if (!d) {
        outdir_error(o, "%s: cannot read: %s", DIRNAME(o), strerror(errno));
        if (fd >= 0)
            close(fd);
        return -1;
    }
    int rc = 0;
    struct dirent *e;
    struct stat st;
    while (rc == 0 && (errno = 0, e = readdir(d))) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, ".."))
            continue;
        ++*nentries;
        if (is_output(o, e->d_name)) { /* a directory there? (d_type: no stat for a file) */
            if ((e->d_type == DT_DIR || e->d_type == DT_UNKNOWN)
                && fstatat(fd, e->d_name, &st, AT_SYMLINK_NOFOLLOW) == 0 && S_ISDIR(st.st_mode)) {
                char sn[512];
                outdir_error(o, "%s/%s: is a directory where somac writes a file; nothing "
                             "written", DIRNAME(o), shown(e->d_name, sn, sizeof sn));
                rc = -1;
            }
        } else if (carry_entry(fd, o->sfd, e->d_name, 0) != 0) {
            char sn[512];
            outdir_error(o, "%s/%s: cannot keep it in the new directory: %s", DIRNAME(o),
                         shown(e->d_name, sn, sizeof sn), strerror(errno));
            rc = -1;
        }
    }
    if (rc == 0 && errno) {
        outdir_error(o, "%s: cannot read: %s", DIRNAME(o), strerror(errno));
        rc = -1;
    }
    closedir(d);
    return rc;
}

/* ---- begin: stale runs, staging ---- */

static int alive(long pid)
{
    return pid > 0 && (kill((pid_t)pid, 0) == 0 || errno == EPERM);
}

/* A journal of a dead in-place commit (mount point): move the rest of the
 * files it names from staging into DIR, then remove both. */
static void roll_forward(outdir *o, const char *suffix)
{
    char jn[2 * NAME_MAX], sn[2 * NAME_MAX];
    snprintf(jn, sizeof jn, "%s" JOURNAL "%s", o->prefix, suffix);
    snprintf(sn, sizeof sn, "%s" STAGING "%s", o->prefix, suffix);
    int jfd = openat(o->pfd, jn, O_RDONLY | O_CLOEXEC);
    int sfd = openat(o->pfd, sn, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    FILE *j = jfd >= 0 ? fdopen(jfd, "r") : NULL;
    char *line = NULL;
    size_t cap = 0;
    ssize_t k;
    while (j && sfd >= 0 && (k = getline(&line, &cap, j)) > 0) {
        line[k - 1] = line[k - 1] == '\n' ? '\0' : line[k - 1];
        renameat(sfd, line, o->pfd, line); /* ENOENT: moved before the run died */
    }
    free(line);
    if (j)
        fclose(j);
    else if (jfd >= 0)
        close(jfd);
    if (sfd >= 0)
        close(sfd);
    fsync(o->pfd);
    unlinkat(o->pfd, jn, 0);
    rmtree(o->pfd, sn, 0);
}

/* Leftovers of dead runs on the same target.  Staging is removed; an aside
 * directory is renamed back when the target is missing (the run died between
 * its two renames), else removed; a journal (in-place commit) is completed. */
static void recover(outdir *o)
{
    int fd = dup(o->pfd);
    DIR *d = fd >= 0 ? fdopendir(fd) : NULL;
    if (!d) {
        if (fd >= 0)
            close(fd);
        return;
    }
    char pre[3][NAME_MAX + 32];
    snprintf(pre[0], sizeof pre[0], "%s" STAGING, o->prefix);
    snprintf(pre[1], sizeof pre[1], "%s" ASIDE, o->prefix);
    snprintf(pre[2], sizeof pre[2], "%s" JOURNAL, o->prefix);
    struct dirent *e;
    struct stat st;
    while ((e = readdir(d)))
        for (int k = 0; k < 3; k++) {
            size_t n = strlen(pre[k]);
            if (strncmp(e->d_name, pre[k], n))
                continue;
            char *end, jn[3 * NAME_MAX];
            long pid = strtol(e->d_name + n, &end, 10);
            if (*end != '.' || pid == (long)getpid() || alive(pid))
                continue;
            snprintf(jn, sizeof jn, "%s%s", pre[2], e->d_name + n);
            size_t len = strlen(e->d_name);
            if (k == 0 && fstatat(o->pfd, jn, &st, AT_SYMLINK_NOFOLLOW) == 0)
                continue; /* its journal completes it */
            if (k == 1 && fstatat(o->pfd, o->name, &st, AT_SYMLINK_NOFOLLOW) != 0
                && errno == ENOENT)
                renameat(o->pfd, e->d_name, o->pfd, o->name); /* roll back */
            else if (k == 2 && !(len > 4 && !strcmp(e->d_name + len - 4, ".tmp")))
                roll_forward(o, e->d_name + n);
            else
                rmtree(o->pfd, e->d_name, 0);
        }
    closedir(d);
}

static int split(outdir *o, const char *path, char *parent, size_t np)
{
    const char *slash = strrchr(path, '/');
    const char *base = slash ? slash + 1 : path;
    if (strlen(base) > NAME_MAX || !*base)
        return -1;
    strcpy(o->name, base);
    if (!slash)
        snprintf(parent, np, ".");
    else if (slash == path)
        snprintf(parent, np, "/");
    else
        snprintf(parent, np, "%.*s", (int)(slash - path), path);
    return 0;
}

/* The current directory or one of its ancestors is st (swapping it would
 * leave the user's shell in the removed old tree). */
static int holds_cwd(const struct stat *st)
{
    int fd = open(".", O_RDONLY | O_DIRECTORY | O_CLOEXEC), found = 0;
    for (int up = 0; fd >= 0 && up < 256 && !found; up++) {
        struct stat c;
        if (fstat(fd, &c) != 0)
            break;
        found = c.st_dev == st->st_dev && c.st_ino == st->st_ino;
        int p = openat(fd, "..", O_RDONLY | O_DIRECTORY | O_CLOEXEC);
        struct stat pc;
        if (p >= 0 && fstat(p, &pc) == 0 && pc.st_dev == c.st_dev && pc.st_ino == c.st_ino) {
            close(p); /* the root */
            p = -1;
        }
        close(fd);
        fd = p;
    }
    if (fd >= 0)
        close(fd);
    return found;
}

/* Commit in place: the staging directory and somac's names go inside DIR
 * (see outdir.h); leftovers of dead runs there are handled first. */
static int in_place(outdir *o)
{
    char show_[512];
    int dfd = openat(o->pfd, o->name, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd < 0) {
        cli_error("%s: %s", DIRNAME(o), strerror(errno));
        return -1;
    }
    close(o->pfd);
    o->pfd = dfd;
    o->inplace = 1;
    o->prefix[0] = '\0';
    recover(o);
    return 0;
}

/* Create and open the staging directory in the directory at path (o->pfd);
 * 0 or an errno. */
static int stage(outdir *o, const char *path)
{
    char tmp[PATH_MAX];
    if (snprintf(tmp, sizeof tmp, "%s/%s" STAGING "%ld.XXXXXX", path, o->prefix,
                 (long)getpid()) >= (int)sizeof tmp)
        return ENAMETOOLONG;
    if (!mkdtemp(tmp))
        return errno;
    strcpy(o->sname, strrchr(tmp, '/') + 1);
    if ((o->sfd = openat(o->pfd, o->sname, O_RDONLY | O_DIRECTORY | O_CLOEXEC)) < 0) {
        int e = errno;
        unlinkat(o->pfd, o->sname, AT_REMOVEDIR);
        o->sname[0] = '\0';
        return e;
    }
    return 0;
}

int outdir_begin(outdir *o, const char *dir)
{
    char show_[512];
    memset(o, 0, sizeof *o);
    o->pfd = o->sfd = -1;
    if (!*dir || strlen(dir) >= sizeof o->dir) {
        cli_error("--out: directory name is empty or too long");
        return EXIT_USAGE;
    }
    strcpy(o->dir, dir);
    size_t n = strlen(o->dir);
    while (n > 1 && o->dir[n - 1] == '/')
        o->dir[--n] = '\0';
    /* a symlink, ".", "..": the directory they name */
    char path[PATH_MAX], parent[PATH_MAX];
    const char *base = strrchr(o->dir, '/') ? strrchr(o->dir, '/') + 1 : o->dir;
    struct stat st, pst;
    strcpy(path, o->dir);
    if (!strcmp(base, ".") || !strcmp(base, "..")
        || (lstat(o->dir, &st) == 0 && S_ISLNK(st.st_mode))) {
        if (!realpath(o->dir, path)) {
            cli_error("%s: %s", DIRNAME(o), strerror(errno));
            return EXIT_IO;
        }
    }
    if (split(o, path, parent, sizeof parent)) {
        cli_error("%s: not a directory somac can replace (the root, or a name too long)",
                  DIRNAME(o));
        return EXIT_USAGE;
    }
    if ((o->pfd = open(parent, O_RDONLY | O_DIRECTORY | O_CLOEXEC)) < 0) {
        cli_error("%s: cannot open its parent directory: %s", DIRNAME(o), strerror(errno));
        return EXIT_IO;
    }
    snprintf(o->prefix, sizeof o->prefix, ".%.*s", NAME_SHOWN, o->name);
    recover(o);
    int exists = fstatat(o->pfd, o->name, &st, AT_SYMLINK_NOFOLLOW) == 0;
    if (exists && !S_ISDIR(st.st_mode)) {
        cli_error("%s: exists and is not a directory", DIRNAME(o));
        goto fail_input;
    }
    if (!exists && errno != ENOENT) {
        cli_error("%s: %s", DIRNAME(o), strerror(errno));
        goto fail_io;
    }
    struct statx sx;
    if (exists
        && ((fstat(o->pfd, &pst) == 0 && (st.st_dev != pst.st_dev || st.st_ino == pst.st_ino))
            || (statx(o->pfd, o->name, AT_SYMLINK_NOFOLLOW, STATX_INO, &sx) == 0
                && (sx.stx_attributes_mask & sx.stx_attributes & STATX_ATTR_MOUNT_ROOT))
            || holds_cwd(&st))
        && in_place(o))
        goto fail_io;
    int e = stage(o, o->inplace ? path : parent);
    if (e && exists && !o->inplace && (e == EACCES || e == EPERM)) {
        /* DIR is writable but its parent is not: commit in place */
        if (in_place(o))
            goto fail_io;
        e = stage(o, path);
    }
    if (e) {
        cli_error("%s: cannot create a staging directory %s it: %s", DIRNAME(o),
                  o->inplace ? "in" : "beside", strerror(e));
        goto fail_io;
    }
    catch_signals(o);
    return EXIT_OK;
fail_input:
    close(o->pfd);
    o->pfd = -1;
    return EXIT_INPUT;
fail_io:
    close(o->pfd);
    o->pfd = -1;
    return EXIT_IO;
}

/* ---- files ---- */

int outdir_add(outdir *o, const char *name)
{
    char show_[512];
    if (is_output(o, name))
        return 0;
    if (o->nfiles == OUTDIR_MAX_FILES || !(o->files[o->nfiles] = strdup(name))) {
        outdir_error(o, "%s: too many output files or out of memory", DIRNAME(o));
        return -1;
    }
    o->nfiles++; /* after the name is in place: the signal handler reads it */
    return 0;
}

FILE *outdir_open(outdir *o, const char *name)
{
    char show_[512];
    if (outdir_add(o, name))
        return NULL;
    int fd = openat(o->sfd, name, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    FILE *f = fd >= 0 ? fdopen(fd, "w") : NULL;
    if (!f) {
        outdir_error(o, "%s/%s: cannot write: %s", DIRNAME(o), name, strerror(errno));
        if (fd >= 0)
            close(fd);
    }
    return f;
}

static int nwrite, nclosed;

/* No sync_file_range(SYNC_FILE_RANGE_WRITE) here either (it was, as a
 * hint): each call submitted its file's writeback alone, 11 small
 * submissions for reproduce --no-figures, where the commit's one syncfs
 * submits them together; measured here (2026-12, ext4, 25 runs each
 * interleaved) the creates, hints and syncfs took 4.1 ms with the hints
 * against 3.8 ms without (medians, the disk shared and busy), and less CPU. */
/* A file written and closed: err (0 or an errno) reported; the test stop
 * after the N-th file. */
static int closed(outdir *o, const char *name, int err)
{
    char show_[512];
    if (err) {
        outdir_error(o, "%s/%s: write error: %s", DIRNAME(o), name, strerror(err));
        return -1;
    }
    char num[16];
    snprintf(num, sizeof num, "%d", ++nclosed);
    outdir_test_stop(num);
    return 0;
}

/* No fsync here: the commit syncs every staged file at once (sync_staged). */
int outdir_close(outdir *o, FILE *f, const char *name)
{
    int err = 0;
    errno = 0;
    if (fflush(f) != 0 || ferror(f))
        err = errno ? errno : EIO;
    else if (fault("SOMAC_TEST_FAIL_WRITE", &nwrite))
        err = ENOSPC;
    if (fclose(f) != 0 && !err)
        err = errno;
    return closed(o, name, err);
}

int outdir_writev(outdir *o, const char *name, const struct iovec *iov, int n)
{
    char show_[512];
    if (outdir_add(o, name))
        return -1;
    int fd = openat(o->sfd, name, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd < 0) {
        outdir_error(o, "%s/%s: cannot write: %s", DIRNAME(o), name, strerror(errno));
        return -1;
    }
    struct iovec v[OUTDIR_MAX_IOV];
    int err = n < 0 || n > OUTDIR_MAX_IOV ? EINVAL : 0, k = 0;
    if (!err)
        memcpy(v, iov, sizeof *v * (size_t)n);
    while (!err && k < n) {
        if (v[k].iov_len == 0) {
            k++;
            continue;
        }
        ssize_t w = writev(fd, v + k, n - k);
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0) {
            err = w < 0 ? errno : EIO;
            break;
        }
        for (size_t left = (size_t)w; left > 0 && k < n;) { /* past what was written */
            size_t m = left < v[k].iov_len ? left : v[k].iov_len;
            v[k].iov_base = (char *)v[k].iov_base + m;
            v[k].iov_len -= m;
            left -= m;
            if (v[k].iov_len == 0)
                k++;
        }
    }
    if (!err && fault("SOMAC_TEST_FAIL_WRITE", &nwrite))
        err = ENOSPC;
    if (close(fd) != 0 && !err)
        err = errno;
    return closed(o, name, err);
}

int outdir_write(outdir *o, const char *name, const void *data, size_t n)
{
    struct iovec v = {(void *)data, n};
    return outdir_writev(o, name, &v, 1);
}

/* ---- end ---- */

static void free_names(outdir *o)
{
    int n = o->nfiles;
    o->nfiles = 0;
    for (int i = 0; i < n; i++)
        free(o->files[i]);
}

static void finish(outdir *o)
{
    release_signals();
    free_names(o);
    if (o->sfd >= 0)
        close(o->sfd);
    if (o->pfd >= 0)
        close(o->pfd);
    o->sfd = o->pfd = -1;
}

void outdir_abort(outdir *o)
{
    sigset_t old;
    block_signals(&old);
    if (o->pfd >= 0 && o->sname[0])
        rmtree(o->pfd, o->sname, 0);
    finish(o);
    unblock_signals(&old);
}

/* Every file and the entries of the staging directory on disk (see the
 * comment at the top); 0, or -1 with errno set. */
static int sync_staged(outdir *o)
{
#if SYNC_AT_COMMIT
    return syncfs(o->sfd);
#else
    for (int i = 0; i < o->nfiles; i++) {
        int fd = openat(o->sfd, o->files[i], O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
        if (fd < 0 && errno == ENOENT)
            continue; /* recorded, not written (a tool's output that did not come) */
        int bad = fd < 0 || fsync(fd) != 0, e = errno;
        if (fd >= 0)
            close(fd);
        if (bad) {
            errno = e;
            return -1;
        }
    }
    return fsync(o->sfd);
#endif
}

/* The swap; signals are blocked.  Returns 0 when DIR is the new tree. */
static int swap(outdir *o)
{
    char show_[512];
    struct stat st;
    int exists = fstatat(o->pfd, o->name, &st, AT_SYMLINK_NOFOLLOW) == 0;
    if (!exists && errno != ENOENT) {
        outdir_error(o, "%s: %s", DIRNAME(o), strerror(errno));
        return -1;
    }
    if (exists && !S_ISDIR(st.st_mode)) {
        outdir_error(o, "%s: exists and is not a directory", DIRNAME(o));
        return -1;
    }
    mode_t mask = umask(0);
    umask(mask);
    int nold = 0; /* entries of the old tree */
    if (exists && carry_over(o, &nold))
        return -1;
    if (exists && geteuid() == 0 && fchown(o->sfd, st.st_uid, st.st_gid) != 0) {
        /* keep going: the new DIR is root's */
    }
    if (exists)
        rm_prepare(o->pfd, nold); /* its threads start while the sync waits */
    if (fchmod(o->sfd, exists ? st.st_mode & 07777 : 0777 & ~mask) != 0 || sync_staged(o) != 0) {
        outdir_error(o, "%s: cannot sync the staging directory: %s", DIRNAME(o),
                     strerror(errno));
        return -1;
    }
    outdir_test_stop("swap");
    char old[NAME_MAX + 1];
    strcpy(old, o->sname); /* where the old tree ends up */
    int rc;
    if (!exists)
        rc = do_rename(o->pfd, o->sname, o->pfd, o->name, RENAME_NOREPLACE);
    else if ((rc = do_rename(o->pfd, o->sname, o->pfd, o->name, RENAME_EXCHANGE)) != 0
             && (errno == EINVAL || errno == ENOSYS || errno == ENOTSUP)) {
        /* no exchange here: DIR aside, staging in, and back on failure */
        size_t nn = strlen(o->name) < NAME_SHOWN ? strlen(o->name) : NAME_SHOWN;
        snprintf(old, sizeof old, ".%.*s" ASIDE "%s", NAME_SHOWN, o->name,
                 o->sname + 1 + nn + strlen(STAGING)); /* the same PID.XXXXXX */
        if ((rc = do_rename(o->pfd, o->name, o->pfd, old, RENAME_NOREPLACE)) == 0) {
            outdir_test_stop("aside");
            if ((rc = do_rename(o->pfd, o->sname, o->pfd, o->name, RENAME_NOREPLACE)) != 0) {
                int e = errno;
                if (renameat(o->pfd, old, o->pfd, o->name) != 0) {
                    char sn[512];
                    outdir_error(o, "%s: not replaced (%s), and the old directory is still at "
                                 "%s; the next run restores it", DIRNAME(o), strerror(e),
                                 shown(old, sn, sizeof sn));
                    return -1;
                }
                errno = e;
            }
        }
    }
    if (rc != 0) {
        if (errno == EXDEV || errno == EBUSY)
            outdir_error(o, "%s: is a mount point or in use (%s), which cannot be replaced "
                         "as a whole; use a directory inside it", DIRNAME(o), strerror(errno));
        else
            outdir_error(o, "%s: cannot move into place: %s", DIRNAME(o), strerror(errno));
        return -1;
    }
    o->sname[0] = '\0'; /* nothing of ours to clean any more */
    fsync(o->pfd);
    if (exists)
        rm_start(o->pfd, old); /* if this fails, the next run removes it */
    return 0;
}

/* The commit of a mount point DIR, in place; signals are blocked.  The
 * journal (the output names) is the commit point: once it is in place the
 * files are renamed into DIR one by one, and a run that dies on the way
 * leaves the journal for the next run to complete. */
static int commit_in_place(outdir *o)
{
    char show_[512], jn[NAME_MAX + 1], jt[NAME_MAX + 8];
    struct stat st;
    for (int i = 0; i < o->nfiles; i++)
        if (fstatat(o->pfd, o->files[i], &st, AT_SYMLINK_NOFOLLOW) == 0 && S_ISDIR(st.st_mode)) {
            outdir_error(o, "%s/%s: is a directory where somac writes a file; nothing written",
                         DIRNAME(o), o->files[i]);
            return -1;
        }
    const char *suffix = o->sname + strlen(STAGING);
    snprintf(jn, sizeof jn, JOURNAL "%s", suffix);
    snprintf(jt, sizeof jt, "%s.tmp", jn);
    int fd = openat(o->pfd, jt, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
    FILE *j = fd >= 0 ? fdopen(fd, "w") : NULL;
    int bad = !j || sync_staged(o) != 0;
    for (int i = 0; j && i < o->nfiles; i++)
        fprintf(j, "%s\n", o->files[i]);
    bad |= j && (fflush(j) != 0 || ferror(j) || fsync(fd) != 0);
    if (j ? fclose(j) != 0 : fd >= 0 && close(fd) != 0)
        bad = 1;
    outdir_test_stop("swap");
    if (bad || do_rename(o->pfd, jt, o->pfd, jn, RENAME_NOREPLACE) != 0 || fsync(o->pfd) != 0) {
        outdir_error(o, "%s: cannot write the commit journal: %s", DIRNAME(o), strerror(errno));
        unlinkat(o->pfd, jt, 0);
        unlinkat(o->pfd, jn, 0);
        return -1;
    }
    for (int i = 0; i < o->nfiles; i++) {
        if (do_rename(o->sfd, o->files[i], o->pfd, o->files[i], 0) != 0 && errno != ENOENT) {
            outdir_error(o, "%s/%s: cannot move into place (%s); the next somac run on %s "
                         "completes the replacement", DIRNAME(o), o->files[i], strerror(errno),
                         DIRNAME(o));
            o->sname[0] = '\0'; /* staging and journal stay for the next run */
            return -1;
        }
        if (i == 0)
            outdir_test_stop("journal");
    }
    fsync(o->pfd);
    unlinkat(o->pfd, jn, 0);
    rmtree(o->pfd, o->sname, 0);
    o->sname[0] = '\0';
    return 0;
}

static int (*commit_hook)(outdir *o);

void outdir_set_commit_hook(int (*hook)(outdir *o))
{
    commit_hook = hook;
}

int outdir_commit(outdir *o)
{
    char show_[512];
    if (o->flush && !o->failed && o->flush(o) != 0)
        o->failed = 1;
    if (commit_hook && !o->failed && commit_hook(o) != 0)
        o->failed = 1;
    if (o->failed) {
        outdir_error(o, "%s: not written (an output step failed)", DIRNAME(o));
        outdir_abort(o);
        return EXIT_IO;
    }
    sigset_t old;
    block_signals(&old);
    int rc = o->inplace ? commit_in_place(o) : swap(o);
    if (rc != 0)
        rm_cancel();
    if (rc != 0 && o->sname[0])
        rmtree(o->pfd, o->sname, 0);
    finish(o);
    unblock_signals(&old);
    return rc ? EXIT_IO : EXIT_OK;
}
