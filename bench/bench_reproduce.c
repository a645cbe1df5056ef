/* bench_reproduce.c -- the parts of `somac reproduce` in the library, for
 * bench/bench_reproduce.py (issue 15): somac_reproduce() for the paper's
 * design, and within it the gradient study (somac_gradient_study() in the
 * coil pair and the EPM, gamma = 10..180 deg, as reproduce.c calls it), which
 * the SciPy reference does not compute.  Prints the medians of R runs, wall
 * clock and CPU time (of the thread; of the process for 2 threads), as
 * "reproduce X ms gradient Y ms cpu reproduce A ms gradient B ms"
 * (somac_reproduce() on one thread), then somac_reproduce() on 1 and on 2
 * threads in the same runs (alternating which goes first) with the ratio of
 * the medians, the load average, and the gradient study's CPU time per setup
 * (coil pair, EPM). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "somac.h"
#include "bench_util.h"

/* CPU seconds of the process (the 2-thread runs: both threads) or of the
 * calling thread (the 1-thread runs: all their work, and nothing of another
 * thread of the process) */
static double cpu_clock(clockid_t c)
{
    struct timespec ts;
    clock_gettime(c, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

int main(int argc, char **argv)
{
    int R = argc > 1 ? atoi(argv[1]) : 21;
    if (R < 1 || R > 1000)
        R = 21;
    double *tr = malloc(sizeof *tr * R), *tg = malloc(sizeof *tg * R);
    double *cr = malloc(sizeof *cr * R), *cg = malloc(sizeof *cg * R);
    double *t2w = malloc(sizeof *t2w * R), *t2c = malloc(sizeof *t2c * R);
    double *cs[2] = {malloc(sizeof(double) * R), malloc(sizeof(double) * R)}; /* per setup */
    if (!tr || !tg || !cr || !cg || !t2w || !t2c || !cs[0] || !cs[1])
        return 1;
    somac_design d;
    somac_design_default(&d);
    double gg[18];
    for (int g = 0; g < 18; g++)
        gg[g] = (g + 1) * 10.0 * (3.14159265358979323846 / 180.0);
    somac_gradient_row rows[18];
    double load[2][3] = {{0}};
    if (getloadavg(load[0], 3) < 0)
        load[0][0] = -1.0;
    for (int r = 0; r < R; r++) {
        for (int q = 0; q < 2; q++) {
            int nt = (q + r) % 2 ? 2 : 1; /* 1 then 2 threads, then 2 then 1 */
            somac *s = somac_create(&d);
            somac_reproduction *rep;
            clockid_t clk = nt == 1 ? CLOCK_THREAD_CPUTIME_ID : CLOCK_PROCESS_CPUTIME_ID;
            double ca = cpu_clock(clk), ta = now();
            int rc = s ? somac_reproduce(s, nt, NULL, NULL, &rep) : SOMAC_ENOMEM;
            double tb = now(), cb = cpu_clock(clk);
            if (rc) {
                fprintf(stderr, "bench_reproduce: reproduce failed\n");
                return 1;
            }
            somac_reproduction_free(rep);
            somac_free(s);
            if (nt == 1) {
                tr[r] = tb - ta;
                cr[r] = cb - ca;
            } else {
                t2w[r] = tb - ta;
                t2c[r] = cb - ca;
            }
        }
        double t1 = now(), c1 = cpu_clock(CLOCK_THREAD_CPUTIME_ID); /* the gradient study */
        char why[256];
        for (int k = 0; k < 2; k++) {
            double ck = cpu_clock(CLOCK_THREAD_CPUTIME_ID);
            somac_design dg = d;
            if (k == 0)
                somac_setup_coils_paper(&dg.source);
            else
                somac_setup_epm_ur5e(&dg.source);
            if (somac_gradient_study(&dg, 18, gg, rows, why, sizeof why)) {
                fprintf(stderr, "bench_reproduce: %s\n", why);
                return 1;
            }
            cs[k][r] = cpu_clock(CLOCK_THREAD_CPUTIME_ID) - ck;
        }
        double t2 = now(), c2 = cpu_clock(CLOCK_THREAD_CPUTIME_ID);
        tg[r] = t2 - t1;
        cg[r] = c2 - c1;
    }
    if (getloadavg(load[1], 3) < 0)
        load[1][0] = -1.0;
    double w1 = median(tr, R), w2 = median(t2w, R);
    printf("reproduce %.4f ms gradient %.4f ms cpu reproduce %.4f ms gradient %.4f ms\n",
           1e3 * w1, 1e3 * median(tg, R), 1e3 * median(cr, R), 1e3 * median(cg, R));
    printf("reproduce threads 1 wall %.4f ms threads 2 wall %.4f ms cpu %.4f ms "
           "ratio %.2fx (medians of %d, the same runs)\n",
           1e3 * w1, 1e3 * w2, 1e3 * median(t2c, R), w1 / w2, R);
    printf("load average before %.2f %.2f %.2f after %.2f %.2f %.2f\n", load[0][0], load[0][1],
           load[0][2], load[1][0], load[1][1], load[1][2]);
    printf("gradient study cpu: coil pair %.4f ms, EPM %.4f ms (medians of %d)\n",
           1e3 * median(cs[0], R), 1e3 * median(cs[1], R), R);
    free(cs[0]);
    free(cs[1]);
    free(t2w);
    free(t2c);
    free(tr);
    free(tg);
    free(cr);
    free(cg);
    return 0;
}
