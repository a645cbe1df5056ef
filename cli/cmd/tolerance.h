/* tolerance.h -- somac tolerance, shared by the somac command and the MPI
 * program (mpi/somac_mpi.c), which runs the same command on every rank. */
#ifndef SOMAC_CLI_TOLERANCE_H
#define SOMAC_CLI_TOLERANCE_H

#include <stddef.h>

/* How the work is split: rank r of size evaluates the items i with
 * i % size == r; reduce() merges every rank's accumulator buffer (n bytes)
 * exactly into rank 0's (somac_tol_merge_raw) and returns 0 on success.  Only
 * rank 0 writes output. */
typedef struct tolerance_par {
    int rank, size;
    int (*reduce)(void *raw, size_t n, void *ctx);
    void *ctx;
} tolerance_par;

/* somac tolerance ARGS (argv[0] = "tolerance"); par NULL: one process. */
int tolerance_main(int argc, char **argv, const tolerance_par *par);
/* The somac subcommand (one process). */
int cmd_tolerance(int argc, char **argv);

#endif
