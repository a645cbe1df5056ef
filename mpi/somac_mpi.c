/* somac_mpi.c -- somac-mpi: the tolerance study over MPI ranks (issue 14).
 *
 *   mpirun -n K somac-mpi tolerance [same arguments as 'somac tolerance']
 *
 * Every rank parses the same arguments and evaluates the work items i with
 * i % K == rank (Philox draws are keyed by the sample, so which rank draws a
 * sample does not matter); the accumulators -- 128-bit fixed-point sums,
 * histogram counts, min/max, Sobol sums -- are reduced exactly onto rank 0 by
 * an MPI_Reduce with a commutative user operation, so the output is
 * bit-identical to one process.  No sample is ever sent.  Only rank 0 writes;
 * the other ranks' stderr goes to /dev/null after MPI_Init so that a bad
 * argument is reported once.  The core library does not link MPI.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <mpi.h>

#include "cmd/tolerance.h"
#include "somac.h"
#include "write/diag.h"

static MPI_Datatype raw_type;

static void merge_op(void *in, void *inout, int *len, MPI_Datatype *dt)
{
    (void)dt;
    MPI_Aint lb, extent;
    MPI_Type_get_extent(raw_type, &lb, &extent);
    for (int i = 0; i < *len; i++)
        somac_tol_merge_raw((char *)inout + i * extent, (char *)in + i * extent);
}

static int reduce(void *raw, size_t n, void *ctx)
{
    (void)ctx;
    int rank, rc = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    /* the buffer as one element of a contiguous byte type */
    if (n > (size_t)0x7fffffff)
        return -1;
    MPI_Type_contiguous((int)n, MPI_BYTE, &raw_type);
    MPI_Type_commit(&raw_type);
    MPI_Op op;
    MPI_Op_create(merge_op, 1, &op);
    void *sum = NULL;
    if (rank == 0 && !(sum = aligned_alloc(16, (n + 15) & ~(size_t)15)))
        rc = -1;
    int ok = rc == 0, all = 0;
    MPI_Allreduce(&ok, &all, 1, MPI_INT, MPI_LAND, MPI_COMM_WORLD);
    if (all) {
        MPI_Reduce(raw, sum, 1, raw_type, op, 0, MPI_COMM_WORLD);
        if (rank == 0)
            memcpy(raw, sum, n);
    } else {
        rc = -1;
    }
    free(sum);
    MPI_Op_free(&op);
    MPI_Type_free(&raw_type);
    return rc;
}

static const char usage[] =
    "Usage: mpirun -n K somac-mpi tolerance [FILE] [--samples N] [--seed S] ...\n"
    "The tolerance study of 'somac tolerance' split over MPI ranks; the same\n"
    "arguments and the same output (see 'somac tolerance --help').\n";

int main(int argc, char **argv)
{
    MPI_Init(&argc, &argv);
    int rank, size;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    if (rank != 0 && !freopen("/dev/null", "w", stderr))
        fclose(stderr);
    int rc;
    if (argc < 2 || strcmp(argv[1], "tolerance")) {
        if (argc >= 2 && (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h"))) {
            if (rank == 0)
                fputs(usage, stdout);
            rc = EXIT_OK;
        } else {
            if (rank == 0)
                fputs(usage, stderr);
            rc = EXIT_USAGE;
        }
    } else {
        tolerance_par par = {.rank = rank, .size = size, .reduce = reduce};
        rc = tolerance_main(argc - 1, argv + 1, &par);
    }
    if (rank == 0)
        fflush(stdout);
    MPI_Finalize();
    return rc;
}
