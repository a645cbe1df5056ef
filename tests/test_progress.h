/* test_progress.h -- a progress callback that checks its calls: one thread
 * at a time, done counting 1, 2, ... by one, total the same in every call.
 * Shared by the tests of the threaded runs (reproduce, sweeps). */
#ifndef SOMAC_TEST_PROGRESS_H
#define SOMAC_TEST_PROGRESS_H

#include <stdatomic.h>

typedef struct prog {
    atomic_int inside, bad; /* a call under way; a broken rule seen */
    int calls, last, total;
} prog;

static inline void on_progress(int done, int total, void *user)
{
    prog *p = user;
    if (atomic_fetch_add(&p->inside, 1) != 0)
        atomic_store(&p->bad, 1); /* two threads at once */
    if (done != p->last + 1 || (p->total && total != p->total))
        atomic_store(&p->bad, 1);
    p->last = done;
    p->total = total;
    p->calls++;
    atomic_fetch_sub(&p->inside, 1);
}

#endif
