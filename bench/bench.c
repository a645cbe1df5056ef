/* bench.c -- timings of the core solves (medians; not a test).
 *
 *   stage t     one advancement stage solve (t = 2..N) from the start value
 *               the advancement uses (eq. 13), averaged over gamma = 0..180 deg
 *   shape       one forward solve, theta = 120 deg, t = N (continuation from 0)
 *   full        stiffness design + advancement for the 19 gammas, new context
 *   reproduce   somac_reproduce(): the whole simulation section (no files)
 *   stage t = N in a source: the same stage solves in a coil pair and an EPM
 *               following the tip (their own advancements' start values)
 *               next to the uniform field, in the same run
 *   process     the command 'somac reproduce --no-figures' end to end, when
 *               the somac binary is given with --somac PATH
 *
 * Usage: somac_bench [--repeat R] [--somac PATH]   (R samples, default 31)
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include "somac.h"
#include "analysis/analysis_impl.h" /* private: one stage solve */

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

/* Median time [us] of one advancement stage solve at t in context c (start
 * values as the advancement's, eq. 13, from c's own advancement), over the
 * 19 gammas; *iters gets the mean Newton iterations.  -1 on a failure. */
static double stage_median(somac *c, int t, int R, double *sample, double *iters)
{
    static somac_advance a[NG];
    const somac_design *d = somac_get_design(c);
    double kb[SOMAC_MAX_SEGMENTS];
    if (somac_kb(c, kb) != SOMAC_OK)
        return -1;
    somac__problem p[NG];
    double x0[NG][SOMAC__NMAX];
    for (int g = 0; g < NG; g++) {
        if (somac_advance_gamma(c, g * 10 * M_PI / 180, &a[g]) != SOMAC_OK)
            return -1;
        p[g] = (somac__problem){.s = c, .kind = SOMAC__ADVANCE, .t = t, .kb = kb,
                                .gamma = a[g].gamma,
                                .target = {a[g].target[0], a[g].target[1]}};
        x0[g][0] = a[g].state[t - 3].theta;
        x0[g][1] = SOMAC__DELTA;
        memcpy(&x0[g][2], a[g].state[t - 3].alpha, sizeof(double) * (size_t)(t - 1));
    }
    (void)d;
    int it = 0, reps = 50;
    for (int r = 0; r < R; r++) {
        double t0 = now();
        for (int k = 0; k < reps; k++)
            for (int g = 0; g < NG; g++) {
                double x[SOMAC__NMAX];
                somac_stats st;
                memcpy(x, x0[g], sizeof x);
                if (somac__solve(&p[g], x, &st) != SOMAC_OK)
                    return -1;
                if (r == 0 && k == 0)
                    it += st.iterations;
            }
        sample[r] = (now() - t0) / (reps * NG) * 1e6;
    }
    *iters = (double)it / NG;
    return median(sample, R);
}

/* The t = N stage solve in the shipped non-uniform setups (a coil pair
 * fitted to 42/38/42 mT, an N52 EPM 40 mT below it following the tip) next
 * to the uniform field, same run. */
static int bench_sources(const somac_design *d, int R, double *sample)
{
    somac_magnet mag = {1.44, 50e-3, 50e-3, SOMAC_MAGNET_CYLINDER};
    double h, c[3] = {0, 0, 0}, it;
    somac_source *pair = NULL, *epm = NULL;
    if (somac_source_coil_pair(60e-3, 90e-3, c, d->field, &pair, NULL, 0)
        || somac_epm_height(&mag, d->field, &h, NULL, 0)
        || somac_source_epm(&mag, h, NULL, &epm, NULL, 0))
        return 1;
    const char *name[3] = {"uniform", "coil pair", "EPM (tip)"};
    somac_source *src[3] = {NULL, pair, epm};
    double base = 0;
    for (int k = 0; k < 3; k++) {
        somac *c2 = somac_create(d);
        somac_set_source(c2, src[k]);
        double med = stage_median(c2, d->segments, R, sample, &it);
        somac_free(c2);
        if (med < 0) {
            fprintf(stderr, "somac_bench: %s stage solve failed\n", name[k]);
            return 1;
        }
        if (k == 0)
            base = med;
        printf("stage t = %d, %-10s %8.3f us   (%.1f Newton iterations, %.2fx uniform)\n",
               d->segments, name[k], med, it, med / base);
    }
    return 0;
}

int main(int argc, char **argv)
{
    int R = 31;
    const char *exe = NULL;
    for (int i = 1; i + 1 < argc; i += 2) {
        if (!strcmp(argv[i], "--repeat"))
            R = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--somac"))
            exe = argv[i + 1];
    }
    if (R < 1 || R > 10000) {
        fprintf(stderr, "somac_bench: --repeat takes 1..10000\n");
        return 2;
    }
    somac_design d;
    somac_design_default(&d);
    somac *s = somac_create(&d);
    double kb[SOMAC_MAX_SEGMENTS];
    if (!s || somac_kb(s, kb) != SOMAC_OK) {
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
            somac_shape_state(s, 120 * M_PI / 180, N, &st);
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
    /* the whole simulation section */
    for (int r = 0; r < R; r++) {
        double t0 = now();
        somac *c = somac_create(&d);
        somac_reproduction *rep;
        if (somac_reproduce(c, 0, NULL, NULL, &rep) != SOMAC_OK) {
            fprintf(stderr, "somac_bench: reproduce failed\n");
            return 1;
        }
        somac_reproduction_free(rep);
        somac_free(c);
        sample[r] = (now() - t0) * 1e3;
    }
    printf("reproduce (compute)    %8.3f ms\n", median(sample, R));
    if (bench_sources(&d, R, sample))
        return 1;
    if (exe) {
        char dir[] = "/tmp/somac-bench-XXXXXX", out[64];
        if (!mkdtemp(dir))
            return 1;
        snprintf(out, sizeof out, "%s/o", dir);
        for (int r = 0; r < R; r++) {
            double t0 = now();
            pid_t pid = fork();
            if (pid == 0) {
                int fd = open("/dev/null", O_WRONLY);
                dup2(fd, 1);
                execl(exe, exe, "reproduce", "--no-figures", "--out", out, (char *)NULL);
                _exit(127);
            }
            int st;
            if (pid < 0 || waitpid(pid, &st, 0) < 0 || !WIFEXITED(st) || WEXITSTATUS(st)) {
                fprintf(stderr, "somac_bench: %s reproduce failed\n", exe);
                return 1;
            }
            sample[r] = (now() - t0) * 1e3;
        }
        printf("reproduce (process)    %8.3f ms   (somac reproduce --no-figures, fork+exec)\n",
               median(sample, R));
        char cmd[200];
        snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
        if (system(cmd) != 0)
            return 1;
    }
    free(sample);
    somac_free(s);
    return 0;
}
