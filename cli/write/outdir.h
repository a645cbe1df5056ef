/* outdir.h -- an output directory replaced all at once.
 *
 * Files are written into a hidden staging directory beside DIR,
 * .NAME.somac-staging.PID.XXXXXX.  The commit hard-links (or copies) every
 * entry of the old DIR that this run does not write into the staging
 * directory, syncs the staged tree (one syncfs(2) on Linux, see outdir.c),
 * then swaps the two directories with renameat2(RENAME_EXCHANGE) (rename()
 * when DIR does not exist yet), syncs the parent and removes the old tree
 * (in this thread while its unlinks do not wait for the device, else by
 * threads started while the sync waits, as the command finishes; the
 * process waits for the removal at exit, and before dying of a signal held
 * during the commit),
 * so DIR is at every moment either all old or all new.  Where the
 * filesystem refuses the exchange, DIR is renamed aside to
 * .NAME.somac-old.PID.XXXXXX and the staging directory renamed in; a run
 * killed between the two renames leaves the aside name, and the next run on
 * the same DIR renames it back.  Every run first removes the staging
 * directories of runs whose PID is gone.
 * SIGINT, SIGTERM and SIGHUP remove the staging directory (and kill a running
 * gnuplot) before the process dies of the signal.
 *
 * A DIR that is a mount point (a container volume) cannot be swapped: it is
 * staged inside itself (DIR/.somac-staging.PID.XXXXXX) and committed in
 * place.  The commit writes a journal DIR/.somac-journal.PID.XXXXXX (the
 * output names), then renames the files into DIR one by one; a run that
 * dies during that loop leaves the journal, and the next run on DIR rolls it
 * forward.  Old files there are replaced, others kept.
 *
 * Test hooks (test-only; read from the environment, default off):
 *   SOMAC_TEST_FAIL_RENAME=N  the N-th rename of the commit fails with EIO
 *   SOMAC_TEST_FAIL_WRITE=N   the N-th file written fails with ENOSPC
 *   SOMAC_TEST_NO_EXCHANGE=1  RENAME_EXCHANGE is refused (EINVAL): fallback
 *   SOMAC_TEST_STOP=POINT     raise(SIGSTOP) at POINT: N (after the N-th file
 *                             is written), "gnuplot" (gnuplot just started),
 *                             "swap" (before the swap), "aside" (fallback:
 *                             DIR renamed aside, staging not yet in place),
 *                             "journal" (mount point: journal written, one
 *                             file moved in) */
#ifndef SOMAC_OUTDIR_H
#define SOMAC_OUTDIR_H

#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <sys/types.h>

#define OUTDIR_MAX_FILES 256

typedef struct {
    char dir[PATH_MAX];      /* target as given (for messages) */
    char name[NAME_MAX + 1]; /* last component of the target */
    char sname[NAME_MAX + 1]; /* staging directory, in pfd */
    char prefix[NAME_MAX + 1]; /* of somac's names in pfd: ".NAME", or "" in place */
    int pfd, sfd;            /* the target's parent (the target itself when
                                inplace) and the staging directory */
    int inplace;             /* the target is a mount point: commit in place */
    volatile sig_atomic_t nfiles; /* names recorded (read by the signal handler) */
    char *files[OUTDIR_MAX_FILES];
    int failed;
    int reported;     /* a message about the failure was printed */
    /* work queued for the commit (figure.c: the figures, one gnuplot run);
     * 0, or -1 after a message; NULL when nothing is queued */
    int (*flush)(void *o);
} outdir;

int outdir_begin(outdir *o, const char *dir);
/* Open NAME for writing in the staging directory (NULL and a message on error). */
FILE *outdir_open(outdir *o, const char *name);
/* Flush and close f; records a write error (the data reach the disk at
 * outdir_commit(), before the swap). */
int outdir_close(outdir *o, FILE *f, const char *name);
/* NAME with the n bytes of data, written at once (one write(2)); 0, or -1
 * after a message (as outdir_open() and outdir_close()). */
int outdir_write(outdir *o, const char *name, const void *data, size_t n);
/* The same from n <= OUTDIR_MAX_IOV pieces, one after the other (writev(2)). */
#define OUTDIR_MAX_IOV 16
struct iovec;
int outdir_writev(outdir *o, const char *name, const struct iovec *iov, int n);
/* Record NAME as an output before a tool writes it into the staging directory
 * (o->sfd), so that it is removed on failure or a signal. */
int outdir_add(outdir *o, const char *name);
/* Mark the output as failed; print the one-line reason (if none was yet). */
void outdir_error(outdir *o, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
int outdir_commit(outdir *o);  /* exit code; on failure DIR is as it was */
/* A last step of every commit, after the queued work and before the swap,
 * that may write more files (cli/results.c: provenance.json beside CSV
 * files); nonzero fails the output. */
void outdir_set_commit_hook(int (*hook)(outdir *o));
void outdir_abort(outdir *o);

/* A child process (gnuplot) writing into the staging directory, killed by
 * the signal handler; 0 when none. */
void outdir_set_child(pid_t pid);
/* A second one (figure.c renders on two cores). */
void outdir_set_child2(pid_t pid);
/* Test hook: stop here if SOMAC_TEST_STOP names this point. */
void outdir_test_stop(const char *point);

#endif
