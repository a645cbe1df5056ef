/* bench.c -- timings of the core solves (medians; not a test).
 *
 *   stage t     one advancement stage solve (t = 2..N) from the start value
 *               the advancement uses (eq. 13), averaged over gamma = 0..180 deg
 *   shape       one forward solve, theta = 120 deg, t = N (continuation from 0)
 *   full        stiffness design + advancement for the 19 gammas, new context
 *
 * Usage: somac_bench [--repeat R]   (R samples per figure, default 31)
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "somac.h"
#include "somac_internal.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

#define NG 19

int main(int argc, char **argv)
{
    int R = 31;
    if (argc == 3 && !strcmp(argv[1], "--repeat"))
        R = atoi(argv[2]);
    if (R < 1 || R > 10000) {
        fprintf(stderr, "somac_bench: --repeat takes 1..10000\n");
        return 2;
    }
    somac_design d;
    somac_design_default(&d);
    somac *s = somac_create(&d);
    double kb[SOMAC_MAX_SEGMENTS];
    if (!s || somac_stiffness(s, kb) != SOMAC_OK) {
        fprintf(stderr, "somac_bench: design failed\n");
        return 1;
    }
    int N = d.segments;
    double *sample = malloc(sizeof(double) * (size_t)R);
    static somac_advance adv[NG];
    for (int g = 0; g < NG; g++)
        somac_advance_gamma(s, g * 10 * M_PI / 180, &adv[g]);

    printf("somac %s benchmark, medians of %d samples\n", SOMAC_VERSION, R);
    /* stage solves: rebuild the problem and start value of each state */
    for (int t = 2; t <= N; t++) {
        somac__problem p[NG];
        double x0[NG][SOMAC__NMAX];
        for (int g = 0; g < NG; g++) {
            const somac_advance *a = &adv[g];
            p[g] = (somac__problem){.s = s, .kind = SOMAC__ADVANCE, .t = t, .kb = kb,
                                    .gamma = a->gamma,
                                    .target = {a->target[0], a->target[1]}};
            if (t == 2) {
                x0[g][0] = a->gamma + d.beta * a->gamma / (2 * d.design_angle);
                x0[g][1] = x0[g][2] = 0.5 * a->gamma;
            } else {
                x0[g][0] = a->state[t - 3].theta;
                x0[g][1] = SOMAC__DELTA;
                memcpy(&x0[g][2], a->state[t - 3].alpha, sizeof(double) * (size_t)(t - 1));
            }
        }
        int iters = 0, reps = 200;
        for (int r = 0; r < R; r++) {
            double t0 = now();
            for (int k = 0; k < reps; k++)
                for (int g = 0; g < NG; g++) {
                    double x[SOMAC__NMAX];
                    somac_stats st;
                    memcpy(x, x0[g], sizeof x);
                    if (somac__solve(&p[g], x, &st) != SOMAC_OK) {
                        fprintf(stderr, "somac_bench: stage t=%d failed\n", t);
                        return 1;
                    }
                    if (r == 0 && k == 0)
                        iters += st.iterations;
                }
            sample[r] = (now() - t0) / (reps * NG) * 1e6;
        }
        printf("stage solve t = %d     %8.3f us   (%.1f Newton iterations)\n", t,
               median(sample, R), (double)iters / NG);
    }
    /* forward solve */
    for (int r = 0; r < R; r++) {
        somac_state st;
        int reps = 20;
        double t0 = now();
        for (int k = 0; k < reps; k++)
            somac_shape(s, 120 * M_PI / 180, N, &st);
        sample[r] = (now() - t0) / reps * 1e6;
    }
    printf("forward shape t = %d   %8.3f us   (theta = 120 deg from 0)\n", N, median(sample, R));
    /* design + 19 gammas, new context each time */
    for (int r = 0; r < R; r++) {
        double t0 = now();
        somac *c = somac_create(&d);
        for (int g = 0; g < NG; g++)
            somac_advance_gamma(c, g * 10 * M_PI / 180, &adv[g]);
        somac_free(c);
        sample[r] = (now() - t0) * 1e6;
    }
    printf("design + 19 gammas     %8.3f us\n", median(sample, R));
    free(sample);
    somac_free(s);
    return 0;
}
