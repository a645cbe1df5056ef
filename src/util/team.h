/* team.h -- private to libsomac: a team of threads for one parallel region,
 * the caller's thread and nt - 1 POSIX threads (util/team.c). */
#ifndef SOMAC_UTIL_TEAM_H
#define SOMAC_UTIL_TEAM_H

/* Run fn(arg, 0) on the caller's thread and fn(arg, t), t = 1..nt-1, each
 * on a new thread, and return when all have returned (the joins sleep: an
 * OpenMP team's threads spin for milliseconds after a region, and on a
 * shared 2-core machine they took that time from the other processes).
 * Everything the caller wrote before the call is visible to every fn, and
 * everything every fn wrote is visible to the caller after it (thread
 * creation and join synchronise memory).  A thread that cannot be created
 * runs nothing: fn must share out the work dynamically (e.g. items taken
 * from an atomic counter), so that the others do its share.  nt <= 1, and
 * builds without threads (no _OPENMP: WebAssembly), run fn(arg, 0) alone
 * on the caller's thread and create nothing.  Returns the number of
 * threads that ran fn (1..nt). */
int somac__team_run(int nt, void (*fn)(void *arg, int thread), void *arg);

#endif
