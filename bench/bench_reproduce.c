/* bench_reproduce.c -- the parts of `somac reproduce` in the library, for
 * bench/bench_reproduce.py (issue 15): somac_reproduce() for the paper's
 * design, and within it the gradient study (somac_gradient_study() in the
 * coil pair and the EPM, gamma = 10..180 deg, as reproduce.c calls it), which
 * the SciPy reference does not compute.  Prints the medians of R runs, wall
 * clock and process CPU time, as
 * "reproduce X ms gradient Y ms cpu reproduce A ms gradient B ms". */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "somac.h"
#include "bench_util.h"

static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

int main(int argc, char **argv)
{
    int R = argc > 1 ? atoi(argv[1]) : 21;
    if (R < 1 || R > 1000)
        R = 21;
    double *tr = malloc(sizeof *tr * R), *tg = malloc(sizeof *tg * R);
    double *cr = malloc(sizeof *cr * R), *cg = malloc(sizeof *cg * R);
    if (!tr || !tg || !cr || !cg)
        return 1;
    somac_design d;
    somac_design_default(&d);
    double gg[18];
    for (int g = 0; g < 18; g++)
        gg[g] = (g + 1) * 10.0 * (3.14159265358979323846 / 180.0);
    somac_gradient_row rows[18];
    for (int r = 0; r < R; r++) {
        somac *s = somac_create(&d);
        somac_reproduction *rep;
        double c0 = cpu_now(), t0 = now();
        int rc = s ? somac_reproduce(s, 1, NULL, NULL, &rep) : SOMAC_ENOMEM;
        double t1 = now(), c1 = cpu_now();
        if (rc) {
            fprintf(stderr, "bench_reproduce: reproduce failed\n");
            return 1;
        }
        somac_reproduction_free(rep);
        somac_free(s);
        char why[256];
        for (int k = 0; k < 2; k++) {
            somac_design dg = d;
            if (k == 0)
                somac_setup_coils_paper(&dg.source);
            else
                somac_setup_epm_ur5e(&dg.source);
            if (somac_gradient_study(&dg, 18, gg, rows, why, sizeof why)) {
                fprintf(stderr, "bench_reproduce: %s\n", why);
                return 1;
            }
        }
        double t2 = now(), c2 = cpu_now();
        tr[r] = t1 - t0;
        tg[r] = t2 - t1;
        cr[r] = c1 - c0;
        cg[r] = c2 - c1;
    }
    printf("reproduce %.4f ms gradient %.4f ms cpu reproduce %.4f ms gradient %.4f ms\n",
           1e3 * median(tr, R), 1e3 * median(tg, R), 1e3 * median(cr, R), 1e3 * median(cg, R));
    free(tr);
    free(tg);
    free(cr);
    free(cg);
    return 0;
}
