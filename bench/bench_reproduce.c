/* bench_reproduce.c -- the parts of `somac reproduce` in the library, for
 * bench/bench_reproduce.py (issue 15): somac_reproduce() for the paper's
 * design, and within it the gradient study (somac_gradient_study() in the
 * coil pair and the EPM, gamma = 10..180 deg, as reproduce.c calls it), which
 * the SciPy reference does not compute.  Prints the wall-clock medians of R
 * runs as "reproduce X ms gradient Y ms". */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "somac.h"
#include "bench_util.h"

int main(int argc, char **argv)
{
    int R = argc > 1 ? atoi(argv[1]) : 21;
    if (R < 1 || R > 1000)
        R = 21;
    double *tr = malloc(sizeof *tr * R), *tg = malloc(sizeof *tg * R);
    if (!tr || !tg)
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
        double t0 = now();
        int rc = s ? somac_reproduce(s, 1, NULL, NULL, &rep) : SOMAC_ENOMEM;
        double t1 = now();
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
        double t2 = now();
        tr[r] = t1 - t0;
        tg[r] = t2 - t1;
    }
    printf("reproduce %.4f ms gradient %.4f ms\n", 1e3 * median(tr, R), 1e3 * median(tg, R));
    free(tr);
    free(tg);
    return 0;
}
