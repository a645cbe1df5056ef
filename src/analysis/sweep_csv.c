/* sweep_csv.c -- a sweep as CSV: one row per case, display units in the
 * header ("field.strength [mT]"), empty numbers and the status for a case
 * without a result.
 *
 * Numbers are the shortest decimal that reads back bit for bit
 * (util/numfmt.c), so the file holds exactly the doubles computed (in
 * display units; the sweep stores solver noise as 0, see sw->zero_length).
 * The rows are formatted in blocks, each by whichever thread is free into
 * its own buffer; a thread that finishes a block writes the finished blocks
 * that are next in order, unless another thread is writing (no thread waits
 * for another: an ordered loop spins, which on a loaded 2-core machine made
 * the 2-thread writer 3x slower than one thread), and what is left is
 * written at the end (the sink, sweep_impl.h).  somac_sweep_write_csv()
 * formats blocks of CSV_BLOCK rows after the run; somac_sweep_run_csv()
 * (sweep.c) formats each block of cases right after solving it, so the
 * formatting and most of the writing overlap the solving and a 2-thread
 * sweep does not wait for one thread to print 10^5 rows.
 */
#include <math.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <pthread.h>
#endif

#include "io/io_impl.h"
#include "util/team.h"
#include "util/util_impl.h"
#include "analysis_impl.h"
#include "sweep_impl.h"

#define CSV_BLOCK 2048 /* rows per buffer */

/* A growing text buffer, one per thread. */
typedef struct {
    char *p;
    size_t len, cap;
} tbuf;

static int tb_reserve(tbuf *b, size_t more)
{
    if (b->len + more <= b->cap)
        return 0;
    size_t cap = b->cap ? b->cap : 4096;
    while (cap < b->len + more)
        cap *= 2;
    char *p = realloc(b->p, cap);
    if (!p)
        return -1;
    b->p = p;
    b->cap = cap;
    return 0;
}

static void tb_put(tbuf *b, const char *s, size_t n)
{
    memcpy(b->p + b->len, s, n);
    b->len += n;
}

/* v and the separator after it (room reserved by the caller) */
static void tb_num(tbuf *b, double v, char sep)
{
    b->len += (size_t)somac__fmt_double(b->p + b->len, SOMAC__FMT_DOUBLE_MAX, v);
    b->p[b->len++] = sep;
}

/* The blocks of rows and their writing in order. */
struct somac__csv_sink {
    FILE *f;
    tbuf *b;           /* [nblocks] the rows of each block */
    atomic_int *ready; /* [nblocks] 0 formatting, 1 formatted, 2 out of memory */
    int nblocks;
    int next;          /* the first block not yet written */
    int failed;        /* 1 out of memory, 2 a write failed: nothing after it is written */
    double sc[2];      /* display scale of each swept axis */
#ifdef _OPENMP
    pthread_mutex_t lk; /* held by the thread writing */
#endif
};

/* Write the formatted blocks from o->next on, in order, and free them (by
 * one thread at a time). */
static void drain(somac__csv_sink *o)
{
    while (o->next < o->nblocks) {
        int st = atomic_load_explicit(&o->ready[o->next], memory_order_acquire);
        if (!st)
            return;
        tbuf *b = &o->b[o->next++];
        if (!o->failed && st == 2)
            o->failed = 1;
        else if (!o->failed && b->len && fwrite(b->p, 1, b->len, o->f) != b->len)
            o->failed = 2;
        free(b->p);
        b->p = NULL;
    }
}

/* display unit and scale of a swept key */
static void axis_unit(const somac_axis *ax, const char **unit, double *scale)
{
    if (ax->key < 0) {
        *unit = "deg";
        *scale = 180.0 / M_PI;
    } else {
        *unit = somac__keys[ax->key].unit;
        *scale = somac__keys[ax->key].scale;
    }
}

/* case c as a row into b (reason: the text of a failed case, or NULL);
 * -1 when out of memory */
static int format_row(const somac_sweep_case *c, int naxes, const double *sc,
                      const char *reason, tbuf *b)
{
    if (c->status == SOMAC_OK)
        reason = NULL;
    const char *st = somac_strerror(c->status);
    size_t need = 6 * (SOMAC__FMT_DOUBLE_MAX + 1) + 2 * strlen(st) + 16
                  + (reason ? 2 * strlen(reason) : 0);
    if (tb_reserve(b, need))
        return -1;
    for (int a = 0; a < naxes; a++)
        tb_num(b, c->value[a] * sc[a], ',');
    tb_num(b, c->gamma * (180.0 / M_PI), ',');
    if (c->status == SOMAC_OK) {
        tb_num(b, c->sigma * 1e3, ',');
        tb_num(b, c->dmax * 1e3, ',');
        if (isfinite(c->shape_error))
            tb_num(b, c->shape_error * 1e3, ',');
        else /* no standard shape at this gamma (or another N) */
            tb_put(b, "-,", 2);
        tb_put(b, "ok\n", 3);
    } else if (reason) {
        /* the reason, quoted as CSV (RFC 4180) */
        tb_put(b, ",,,\"", 4);
        tb_put(b, st, strlen(st));
        tb_put(b, ": ", 2);
        for (const char *p = reason; *p; p++) {
            if (*p == '"')
                b->p[b->len++] = '"';
            b->p[b->len++] = *p;
        }
        tb_put(b, "\"\n", 2);
    } else {
        tb_put(b, ",,,", 3);
        tb_put(b, st, strlen(st));
        b->p[b->len++] = '\n';
    }
    return 0;
}

somac__csv_sink *somac__csv_open(const somac_sweep *sw, FILE *f, int nblocks)
{
    somac__csv_sink *o = calloc(1, sizeof *o);
    if (!o)
        return NULL;
    o->f = f;
    o->nblocks = nblocks;
    o->b = calloc((size_t)nblocks + 1, sizeof *o->b);
    o->ready = calloc((size_t)nblocks + 1, sizeof *o->ready);
    if (!o->b || !o->ready) {
        free(o->b);
        free(o->ready);
        free(o);
        return NULL;
    }
    for (int a = 0; a < sw->naxes; a++) {
        const char *u;
        axis_unit(&sw->axis[a], &u, &o->sc[a]);
        fprintf(f, "%s [%s],", sw->axis[a].name, u);
    }
    fprintf(f, "gamma [deg],sigma [mm],dmax [mm],shape_error [mm],status\n");
#ifdef _OPENMP
    static const pthread_mutex_t unlocked = PTHREAD_MUTEX_INITIALIZER;
    o->lk = unlocked;
#endif
    return o;
}

void somac__csv_block(somac__csv_sink *o, const somac_sweep *sw, int k, int i0, int i1,
                      const char *const *reasons, int ok)
{
    /* formatted in a buffer of this thread's own, not in o->b[k]: the
     * neighbouring block's buffer, written by another thread, shares its
     * cache line */
    tbuf b = {NULL, 0, 0};
    if (ok && i1 > i0) /* room for rows of about 80 bytes at once */
        ok = tb_reserve(&b, (size_t)(i1 - i0) * 96) == 0;
    for (int i = i0; i < i1 && ok; i++) {
        const somac_sweep_case *c = &sw->cases[i];
        const char *r = reasons ? reasons[i - i0]
                        : c->reason >= 0 && c->reason < sw->nreasons ? sw->reasons[c->reason]
                                                                     : NULL;
        ok = format_row(c, sw->naxes, o->sc, r, &b) == 0;
    }
    o->b[k] = b;
    atomic_store_explicit(&o->ready[k], ok ? 1 : 2, memory_order_release);
#ifdef _OPENMP
    /* write what is ready, unless another thread is writing (then it or
     * somac__csv_close() writes this block): nobody waits */
    if (pthread_mutex_trylock(&o->lk) == 0) {
        drain(o);
        pthread_mutex_unlock(&o->lk);
    }
#else
    drain(o);
#endif
}

int somac__csv_close(somac__csv_sink *o)
{
#ifdef _OPENMP
    pthread_mutex_destroy(&o->lk);
#endif
    drain(o);
    for (int k = o->next; k < o->nblocks; k++) /* not formatted: a failed run */
        free(o->b[k].p);
    int rc = o->failed == 1 || o->next < o->nblocks ? SOMAC_ENOMEM
             : o->failed || ferror(o->f)            ? SOMAC_EINVAL
                                                    : SOMAC_OK;
    free(o->b);
    free(o->ready);
    free(o);
    return rc;
}

int somac_sweep_write_csv(const somac_sweep *sw, FILE *f)
{
    return somac_sweep_write_csv_threads(sw, f, 0);
}

/* The blocks of a CSV written after the run, for its threads. */
typedef struct {
    somac__csv_sink *o;
    const somac_sweep *sw;
    int nblocks;
    atomic_int next; /* the next block to format */
} csv_job;

static void csv_thread(void *arg, int thread)
{
    csv_job *j = arg;
    (void)thread;
    for (int k; (k = atomic_fetch_add_explicit(&j->next, 1, memory_order_relaxed)) < j->nblocks;) {
        int i1 = (k + 1) * CSV_BLOCK < j->sw->ncases ? (k + 1) * CSV_BLOCK : j->sw->ncases;
        somac__csv_block(j->o, j->sw, k, k * CSV_BLOCK, i1, NULL, 1);
    }
}

int somac_sweep_write_csv_threads(const somac_sweep *sw, FILE *f, int nthreads)
{
    int nblocks = (sw->ncases + CSV_BLOCK - 1) / CSV_BLOCK;
    somac__csv_sink *o = somac__csv_open(sw, f, nblocks);
    if (!o)
        return SOMAC_ENOMEM;
    if (nthreads <= 0)
        nthreads = sw->nthreads > 0 ? sw->nthreads : 1;
    if (nthreads > nblocks)
        nthreads = nblocks > 0 ? nblocks : 1;
    csv_job j = {.o = o, .sw = sw, .nblocks = nblocks};
    atomic_init(&j.next, 0);
    somac__team_run(nthreads, csv_thread, &j); /* the blocks are read after the joins */
    return somac__csv_close(o);
}
