/* team.c -- the caller's thread and nt - 1 POSIX threads for one parallel
 * region (team.h).
 *
 * Each new thread starts on a CPU other than the caller's (one each, in
 * turn, among the CPUs the caller may use) and, as its first act, widens
 * its mask back to the caller's: it may then move anywhere the caller may,
 * nothing stays pinned.  Left to the scheduler, a new thread is queued on
 * its creator's CPU (a bare pthread_create() in 20 fresh processes on the
 * 2-vCPU machine, 2026-12: 19 started there), so the two share one core
 * until the balancer moves one, milliseconds later; an OpenMP team's first
 * region in a fresh process started 2-6 ms late for the same reason
 * (OMP_PROC_BIND places its threads at creation, but pins them for good and
 * is read from the environment at start).  Used by somac_reproduce()'s
 * work items and by the sweeps and their CSV writer. */
#define _GNU_SOURCE /* sched_getcpu(), CPU_SET(), pthread_attr_setaffinity_np() */
#include <stdlib.h>
#ifdef _OPENMP
#include <pthread.h>
#include <sched.h>
#endif

#include "team.h"

#define TEAM_STACK 64 /* threads whose bookkeeping fits on the stack */

#ifdef _OPENMP
typedef struct member {
    void (*fn)(void *, int);
    void *arg;
    int thread;
    const cpu_set_t *widen; /* the caller's CPUs (this thread's: one), or NULL */
    pthread_t tid;
    int started;
} member;

static void *member_main(void *p)
{
    const member *m = p;
    if (m->widen)
        sched_setaffinity(0, sizeof *m->widen, m->widen);
    m->fn(m->arg, m->thread);
    return NULL;
}
#endif

int somac__team_run(int nt, void (*fn)(void *arg, int thread), void *arg)
{
#ifdef _OPENMP
    if (nt > 1) {
        member stack[TEAM_STACK], *m = stack;
        if (nt > TEAM_STACK && !(m = malloc(sizeof *m * (size_t)nt))) {
            m = stack; /* the ones that fit; the others' share goes to them */
            nt = TEAM_STACK;
        }
        int here = sched_getcpu(), ncpu = 0, cpu[TEAM_STACK]; /* the places to start on */
        cpu_set_t all;
        if (here >= 0 && sched_getaffinity(0, sizeof all, &all) == 0)
            for (int c = 0; c < CPU_SETSIZE && ncpu < TEAM_STACK; c++)
                if (c != here && CPU_ISSET(c, &all))
                    cpu[ncpu++] = c;
        for (int t = 1; t < nt; t++) {
            pthread_attr_t at;
            int attr = ncpu > 0 && pthread_attr_init(&at) == 0;
            if (attr) {
                cpu_set_t one;
                CPU_ZERO(&one);
                CPU_SET(cpu[(t - 1) % ncpu], &one);
                if (pthread_attr_setaffinity_np(&at, sizeof one, &one) != 0) {
                    pthread_attr_destroy(&at);
                    attr = 0;
                }
            }
            m[t] = (member){.fn = fn, .arg = arg, .thread = t, .widen = attr ? &all : NULL};
            m[t].started = pthread_create(&m[t].tid, attr ? &at : NULL, member_main, &m[t]) == 0;
            if (attr) {
                pthread_attr_destroy(&at);
                if (!m[t].started) { /* placed or not */
                    m[t].widen = NULL;
                    m[t].started = pthread_create(&m[t].tid, NULL, member_main, &m[t]) == 0;
                }
            }
        }
        fn(arg, 0);
        int ran = 1;
        for (int t = 1; t < nt; t++)
            if (m[t].started) {
                pthread_join(m[t].tid, NULL);
                ran++;
            }
        if (m != stack)
            free(m);
        return ran;
    }
#else
    (void)nt; /* no threads in this build (WebAssembly) */
#endif
    fn(arg, 0);
    return 1;
}
