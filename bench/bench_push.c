/* bench_push.c -- one 15 mm push (150 increments, mu_s 0.6, mu_k 0.5) of the
 * paper's SO-MAC (Table II springs) and of the 1 mm ball chain, and the
 * critical-friction bisection of each; medians over R samples (not a test).
 *
 * Usage: somac_bench_push [--repeat R]   (default 7) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "somac.h"
#include "bench_util.h"

int main(int argc, char **argv)
{
    int R = 7;
    if (argc == 3 && !strcmp(argv[1], "--repeat"))
        R = atoi(argv[2]);
    if (R < 1 || R > 1000) {
        fprintf(stderr, "somac_bench_push: --repeat R with R in 1..1000\n");
        return 2;
    }
    double *t = malloc(sizeof *t * (size_t)R);
    if (!t)
        return 1;
    printf("15 mm push, 150 increments, mu_s 0.6, mu_k 0.5 (medians of %d)\n", R);
    for (int kind = 0; kind < 2; kind++) {
        somac_design d;
        somac_push_opts o;
        somac_design_default(&d);
        somac_push_default(&o);
        somac_push_table2(&d, &o);
        o.kind = kind;
        somac_push_result r;
        int it = 0;
        double T = 0;
        for (int i = 0; i < R; i++) {
            double t0 = now();
            if (somac_push_run(&d, d.stiffness, &o, &r) != SOMAC_OK) {
                fprintf(stderr, "somac_bench_push: %s\n", r.msg);
                return 1;
            }
            t[i] = now() - t0;
            it = r.iterations;
            T = r.transmission;
            somac_push_free(&r);
        }
        qsort(t, (size_t)R, sizeof *t, cmp);
        double run = t[R / 2];
        for (int i = 0; i < R; i++) {
            double mu, t0 = now();
            somac_push_critical_mu(&d, d.stiffness, &o, 20, &mu);
            t[i] = now() - t0;
        }
        qsort(t, (size_t)R, sizeof *t, cmp);
        printf("  %-10s push %8.2f ms (%d Newton iterations, transmission %.4f)   critical mu %8.2f ms\n",
               kind ? "ball chain" : "SO-MAC", run * 1e3, it, T, t[R / 2] * 1e3);
    }
    free(t);
    return 0;
}
