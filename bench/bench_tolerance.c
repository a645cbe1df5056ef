/* bench_tolerance.c -- throughput of the tolerance study (issue 14): stage
 * solves per second per core at 1 and 2 threads (medians of R runs in the
 * same process), the parallel efficiency, and the time 10^8 stage solves
 * would take.  Ranks: time 'mpirun -n 2 somac-mpi tolerance ...' beside
 * 'somac tolerance ... --threads 1' (README, "Tolerance study").
 * Usage: somac_bench_tolerance [SAMPLES [RUNS]] */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "somac.h"
#include "bench_util.h"

static double clk(clockid_t c)
{
    struct timespec t;
    clock_gettime(c, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int main(int argc, char **argv)
{
    long samples = argc > 1 ? atol(argv[1]) : 4000;
    int runs = argc > 2 ? atoi(argv[2]) : 5;
    if (samples < 1 || runs < 1 || runs > 99)
        return 2;
    somac_design d;
    somac_design_default(&d);
    somac *s = somac_create(&d);
    somac_tol_spec sp;
    somac_tol_default(&sp, d.segments);
    double rate[3] = {0};
    for (int threads = 1; threads <= 2; threads++) {
        double r[99], cpu[99];
        long long solves = 0;
        for (int k = 0; k < runs; k++) {
            somac_tol_opts o = {.samples = samples, .sobol = 0, .seed = 1, .threads = threads,
                                .ngamma = 6};
            for (int g = 0; g < 6; g++)
                o.gamma[g] = (30.0 + 30.0 * g) * M_PI / 180.0;
            somac_tol_study *st = somac_tol_create(s, &sp, &o);
            if (!st || somac_tol_status(st) != SOMAC_OK)
                return 1;
            double t0 = now(), c0 = clk(CLOCK_PROCESS_CPUTIME_ID);
            somac_tol_run(st, 0, somac_tol_items(st));
            double dt = now() - t0, dc = clk(CLOCK_PROCESS_CPUTIME_ID) - c0;
            solves = somac_tol_solves(st);
            r[k] = (double)solves / dt;
            cpu[k] = (double)solves / dc;
            somac_tol_free(st);
        }
        qsort(r, (size_t)runs, sizeof r[0], cmp);
        qsort(cpu, (size_t)runs, sizeof cpu[0], cmp);
        rate[threads] = r[runs / 2];
        printf("%d thread%s: %lld stage solves per run, median %.3g solves/s (wall) = %.3g "
               "solves/s/core; per CPU second %.3g (%.2f us per solve)\n",
               threads, threads > 1 ? "s" : " ", solves, rate[threads], rate[threads] / threads,
               cpu[runs / 2], 1e6 / cpu[runs / 2]);
    }
    printf("parallel efficiency at 2 threads: %.2f\n", rate[2] / (2.0 * rate[1]));
    printf("10^8 stage solves at 2 threads: %.0f s (goal < 120 s)\n", 1e8 / rate[2]);
    printf("(load average matters: this machine's 2 vCPUs are shared)\n");
    somac_free(s);
    return 0;
}
