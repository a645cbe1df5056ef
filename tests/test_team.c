/* test_team.c -- the thread team (util/team.c, issue 15) and the sweep run
 * on it (analysis/sweep.c): every thread index runs once, 0 on the caller's
 * thread; the threads' plain writes are visible after the call; each new
 * thread runs fn with the caller's CPUs (started elsewhere, then widened:
 * nothing stays pinned) and the caller's own CPUs are untouched, also with
 * the caller held to one CPU; items taken from a counter are each done once
 * whatever the team's size; a sweep's progress calls are done = 1..total,
 * one at a time, on any thread count, and its cases the same bits. */
#define _GNU_SOURCE /* sched_getaffinity(), CPU_SET() */
#include <check.h>
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <string.h>

#include "somac.h"
#include "util/team.h"
#include "testutil.h"
#include "test_progress.h"

#define MAXT 80
#define NITEMS 5000

typedef struct team_probe {
    pthread_t caller;
    cpu_set_t want;              /* the caller's CPUs */
    atomic_int runs[MAXT];       /* fn calls per thread index */
    atomic_int bad_mask, on_caller, off_caller;
    pthread_t tid[MAXT];
    atomic_int next;             /* the next item */
    int done_by[NITEMS];         /* plain writes: 1 + the index that did item i */
    int count[NITEMS];
} team_probe;

static void probe_fn(void *arg, int t)
{
    team_probe *p = arg;
    if (t < 0 || t >= MAXT)
        return;
    atomic_fetch_add(&p->runs[t], 1);
    p->tid[t] = pthread_self();
    if (pthread_equal(pthread_self(), p->caller))
        atomic_fetch_add(&p->on_caller, t == 0 ? 1 : 100);
    else
        atomic_fetch_add(&p->off_caller, t != 0 ? 1 : 100);
    cpu_set_t now;
    if (sched_getaffinity(0, sizeof now, &now) != 0 || !CPU_EQUAL(&now, &p->want))
        atomic_store(&p->bad_mask, 1);
    for (int i; (i = atomic_fetch_add_explicit(&p->next, 1, memory_order_relaxed)) < NITEMS;) {
        p->done_by[i] = 1 + t;
        p->count[i]++;
    }
}

/* one call of nt threads, checked */
static void check_team(int nt)
{
    static team_probe p; /* large; one call at a time */
    memset(&p, 0, sizeof p);
    p.caller = pthread_self();
    ck_assert_int_eq(sched_getaffinity(0, sizeof p.want, &p.want), 0);
    int ran = somac__team_run(nt, probe_fn, &p);
    int want = nt < 1 ? 1 : nt;
    ck_assert_int_eq(ran, want);
    for (int t = 0; t < MAXT; t++)
        ck_assert_int_eq(atomic_load(&p.runs[t]), t < want ? 1 : 0);
    ck_assert_int_eq(atomic_load(&p.on_caller), 1);        /* index 0, and only it */
    ck_assert_int_eq(atomic_load(&p.off_caller), want - 1);
    for (int a = 1; a < want; a++) /* each index on a thread of its own */
        for (int b = 0; b < a; b++)
            ck_assert(!pthread_equal(p.tid[a], p.tid[b]));
    ck_assert_int_eq(atomic_load(&p.bad_mask), 0);
    for (int i = 0; i < NITEMS; i++) {
        ck_assert_int_eq(p.count[i], 1);
        ck_assert(p.done_by[i] >= 1 && p.done_by[i] <= want);
    }
    cpu_set_t after;
    ck_assert_int_eq(sched_getaffinity(0, sizeof after, &after), 0);
    ck_assert(CPU_EQUAL(&after, &p.want)); /* the caller's CPUs untouched */
}

START_TEST(test_team_counts)
{
    for (int nt = 0; nt <= 5; nt++)
        check_team(nt);
    check_team(MAXT); /* more than team.c keeps on its stack */
}
END_TEST

/* the caller held to one CPU (no other to start on), then to each CPU it
 * may use: the threads run with the caller's mask, which stays as it was */
START_TEST(test_team_held)
{
    cpu_set_t all;
    ck_assert_int_eq(sched_getaffinity(0, sizeof all, &all), 0);
    for (int c = 0; c < CPU_SETSIZE; c++) {
        if (!CPU_ISSET(c, &all))
            continue;
        cpu_set_t one;
        CPU_ZERO(&one);
        CPU_SET(c, &one);
        ck_assert_int_eq(sched_setaffinity(0, sizeof one, &one), 0);
        check_team(3);
    }
    ck_assert_int_eq(sched_setaffinity(0, sizeof all, &all), 0);
    check_team(3);
}
END_TEST

/* the same bits (NaN too) */
static int same_case(const somac_sweep_case *a, const somac_sweep_case *b)
{
    return a->status == b->status && a->reason == b->reason && a->segments == b->segments
           && !memcmp(a->value, b->value, sizeof a->value) && !memcmp(&a->gamma, &b->gamma, 8)
           && !memcmp(&a->sigma, &b->sigma, 8) && !memcmp(&a->dmax, &b->dmax, 8)
           && !memcmp(&a->shape_error, &b->shape_error, 8);
}

/* 1000 cases (16 blocks of 64, the last short) on 1, 2, 3 threads and
 * auto: progress done = 1..1000 one call at a time, the same bits */
START_TEST(test_sweep_progress)
{
    somac_design d;
    somac_design_default(&d);
    somac *s = somac_create(&d);
    ck_assert_ptr_nonnull(s);
    somac_axis ax, g;
    char msg[200];
    ck_assert_int_eq(somac_axis_parse_any("field.strength=30mT:49.8mT:0.2mT", &ax, msg, sizeof msg), 0);
    ck_assert_int_eq(somac_gamma_axis_parse("0:90deg:10deg", &g, msg, sizeof msg), 0);
    somac_sweep *ref = NULL;
    int threads[] = {1, 2, 3, 0};
    for (int k = 0; k < 4; k++) {
        prog p;
        memset(&p, 0, sizeof p);
        atomic_init(&p.inside, 0);
        atomic_init(&p.bad, 0);
        somac_sweep *sw;
        ck_assert_int_eq(somac_sweep_run(s, &ax, 1, &g, threads[k], on_progress, &p, &sw),
                         SOMAC_OK);
        ck_assert_int_eq(sw->ncases, 1000);
        ck_assert_int_eq(atomic_load(&p.bad), 0);
        ck_assert_int_eq(p.total, sw->ncases);
        ck_assert_int_eq(p.calls, sw->ncases);
        ck_assert_int_eq(p.last, sw->ncases);
        if (!ref) {
            ref = sw;
            continue;
        }
        for (int c = 0; c < sw->ncases; c++)
            ck_assert_msg(same_case(&sw->cases[c], &ref->cases[c]), "threads %d case %d",
                          threads[k], c);
        somac_sweep_free(sw);
    }
    somac_sweep_free(ref);
    somac_free(s);
}
END_TEST

int main(void)
{
    Suite *s = suite_create("team");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, test_team_counts);
    tcase_add_test(tc, test_team_held);
    tcase_add_test(tc, test_sweep_progress);
    suite_add_tcase(s, tc);
    return test_run(s);
}
