/* bench.c -- timings of the core solves (medians; not a test).
 *
 *   stage t     one advancement stage solve (t = 2..N) from the start value
 *               the advancement uses (eq. 13), averaged over gamma = 0..180 deg
 *               (thread CPU time)
 *   shape       one forward solve, theta = 120 deg, t = N (continuation from 0)
 *   full        stiffness design + advancement for the 19 gammas, new context
 *   reproduce   somac_reproduce(): the whole simulation section (no files)
 *   stage t = N in a source: the same stage solves in a coil pair and an EPM
 *               following the tip (their own advancements' start values)
 *               next to the uniform field, in the same run
 *   process     the command 'somac reproduce --no-figures' end to end, when
 *               the somac binary is given with --somac PATH
 *
 *   Newton step the dense LU (reference) against the O(t) structured step:
 *               per-gamma advancement for N = 2..32 and stage solves per t,
 *               samples of the two taken alternately
 *
 *   batch       somac_batch_stage() / somac_batch_advance() against the scalar
 *               solves, per lane (N = 6, 16, 32)
 *   tolerance   the tolerance study's stage solves, batch against scalar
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
#include "solve/solve_impl.h"       /* private: somac__newton_dense */
#ifndef __EMSCRIPTEN__
#include "mc/mc_impl.h" /* private: somac__tol_scalar */
#endif
#include "bench_util.h"

#define NG 19

/* thread CPU time [s]: the compute comparisons (less noise on a shared machine) */
static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* The paper's design with N segments, the lumen 30 mm beyond the reach. */
static somac *design_n(int N, somac_design *d)
{
    somac_design_default(d);
    d->segments = N;
    double reach = (N - 2) * (somac_design_spring_length(d) + d->magnet_length);
    d->lumen_distance = fmax(d->lumen_distance, reach + 0.03);
    return somac_create(d);
}

/* The 19 stage problems at t of the advancements adv and their start values
 * (those somac_advance_gamma() uses, eq. 13 and somac__advance_start()). */
static void stage_problems(somac *s, const somac_design *d, const double *kb,
                           const somac_advance *adv, int t, somac__problem *p,
                           double (*x0)[SOMAC__NMAX])
{
    for (int g = 0; g < NG; g++) {
        const somac_advance *a = &adv[g];
        p[g] = (somac__problem){.s = s, .kind = SOMAC__ADVANCE, .t = t, .kb = kb,
                                .gamma = a->gamma, .target = {a->target[0], a->target[1]}};
        if (t == 2) {
            x0[g][0] = a->gamma + d->beta * a->gamma / (2 * d->design_angle);
            x0[g][1] = x0[g][2] = 0.5 * a->gamma;
        } else {
            somac__advance_start(t, a->state, x0[g]);
        }
    }
}

/* design_n() with its stiffnesses and the advancements of the 19 gammas. */
static somac *advanced_design(int N, somac_design *d, double *kb, somac_advance *adv)
{
    somac *s = design_n(N, d);
    if (!s || somac_kb(s, kb) != SOMAC_OK) {
        somac_free(s);
        return NULL;
    }
    for (int g = 0; g < NG; g++)
        if (somac_advance_gamma(s, g * 10 * M_PI / 180, &adv[g]) != SOMAC_OK) {
            somac_free(s);
            return NULL;
        }
    return s;
}

/* One sample [us per solve] of the 19 stage solves, reps times; the mean
 * Newton iteration count into *iters if not NULL. */
static double sample_stages(const somac__problem *p, double (*x0)[SOMAC__NMAX], int reps,
                            double *iters)
{
    int it = 0;
    double t0 = cpu_now();
    for (int k = 0; k < reps; k++)
        for (int g = 0; g < NG; g++) {
            double x[SOMAC__NMAX];
            somac_stats st;
            memcpy(x, x0[g], sizeof x);
            if (somac__solve(&p[g], x, &st) != SOMAC_OK)
                return -1.0;
            it += st.iterations;
        }
    double us = (cpu_now() - t0) / (reps * NG) * 1e6;
    if (iters)
        *iters = (double)it / (reps * NG);
    return us;
}

/* One sample [us per advancement] of the 19 gammas, reps times. */
static double sample_advance(somac *s, int reps, somac_advance *adv)
{
    double t0 = cpu_now();
    for (int k = 0; k < reps; k++)
        for (int g = 0; g < NG; g++)
            if (somac_advance_gamma(s, g * 10 * M_PI / 180, &adv[g]) != SOMAC_OK)
                return -1.0;
    return (cpu_now() - t0) / (reps * NG) * 1e6;
}

/* Medians of R samples of dense (somac__newton_dense = 1) and structured,
 * taken alternately so that load on the machine hits both alike. */
typedef struct dpair {
    double dense, structured;
} dpair;

static int pair_stages(const somac__problem *p, double (*x0)[SOMAC__NMAX], int t, int R,
                       double *sa, double *sb, dpair *out, double *iters)
{
    int reps = t <= 8 ? 100 : t <= 16 ? 30 : 10;
    for (int r = 0; r < R; r++) {
        somac__newton_dense = 1;
        sa[r] = sample_stages(p, x0, reps, NULL);
        somac__newton_dense = 0;
        sb[r] = sample_stages(p, x0, reps, iters);
        if (sa[r] < 0 || sb[r] < 0)
            return -1;
    }
    out->dense = median(sa, R);
    out->structured = median(sb, R);
    return 0;
}

/* Dense LU (the reference) against the O(t) structured step, same run. */
static int bench_structured(int R)
{
    static const int Ns[] = {2, 3, 4, 6, 8, 12, 16, 24, 32};
    static somac_advance adv[NG];
    double *sa = malloc(sizeof(double) * (size_t)R), *sb = malloc(sizeof(double) * (size_t)R);
    int rc = -1;
    if (!sa || !sb)
        goto out;
    printf("\nNewton step: dense LU (reference) vs structured O(t); thread CPU time,\n"
           "medians of %d alternating samples\n", R);
    printf("per-gamma advancement (19 gammas, states t = 2..N)\n");
    printf("  N    dense us   structured us   speedup\n");
    double at16[2] = {0, 0}, at32[2] = {0, 0}; /* dense, structured at N = 16, 32 */
    for (size_t i = 0; i < sizeof Ns / sizeof *Ns; i++) {
        somac_design d;
        double kb[SOMAC_MAX_SEGMENTS];
        int N = Ns[i], reps = N <= 8 ? 10 : N <= 16 ? 3 : 1;
        somac *s = design_n(N, &d);
        if (!s || somac_kb(s, kb) != SOMAC_OK)
            goto out;
        for (int r = 0; r < R; r++) {
            somac__newton_dense = 1;
            sa[r] = sample_advance(s, reps, adv);
            somac__newton_dense = 0;
            sb[r] = sample_advance(s, reps, adv);
            if (sa[r] < 0 || sb[r] < 0)
                goto out;
        }
        double td = median(sa, R), ts = median(sb, R);
        printf("  %2d  %10.3f  %14.3f   %6.2fx\n", N, td, ts, td / ts);
        if (N == 16 || N == 32) {
            double *q = N == 16 ? at16 : at32;
            q[0] = td;
            q[1] = ts;
        }
        somac_free(s);
    }
    /* the growth with N (issue 15: no faster than N^2) */
    printf("  exponent 16 -> 32: dense %.2f, structured %.2f\n", log(at32[0] / at16[0]) / log(2.0),
           log(at32[1] / at16[1]) / log(2.0));
    /* the whole simulation section */
    {
        somac_design d;
        somac_design_default(&d);
        for (int r = 0; r < R; r++)
            for (int dense = 1; dense >= 0; dense--) {
                somac__newton_dense = dense;
                double t0 = cpu_now();
                somac *c = somac_create(&d);
                somac_reproduction *rep;
                if (!c || somac_reproduce(c, 0, NULL, NULL, &rep) != SOMAC_OK)
                    goto out;
                somac_reproduction_free(rep);
                somac_free(c);
                (dense ? sa : sb)[r] = (cpu_now() - t0) * 1e3;
            }
        somac__newton_dense = 0;
        double td = median(sa, R), ts = median(sb, R);
        printf("reproduce (compute): dense %.3f ms, structured %.3f ms   %.2fx\n", td, ts,
               td / ts);
    }
    static const int Nt[] = {6, 32};
    for (size_t j = 0; j < 2; j++) {
        int N = Nt[j];
        somac_design d;
        double kb[SOMAC_MAX_SEGMENTS];
        somac *s = advanced_design(N, &d, kb, adv);
        if (!s)
            goto out;
        printf("stage solve in the N = %d design (mean over 19 gammas)\n", N);
        printf("  t    dense us   structured us   speedup   iterations\n");
        for (int t = 2; t <= N; t += (N <= 8 || t < 8) ? 1 : 4 + 4 * (t >= 16)) {
            somac__problem p[NG];
            double x0[NG][SOMAC__NMAX], it;
            dpair q;
            stage_problems(s, &d, kb, adv, t, p, x0);
            if (pair_stages(p, x0, t, R, sa, sb, &q, &it) != 0)
                goto out;
            printf("  %2d  %10.3f  %14.3f   %6.2fx   %5.1f\n", t, q.dense, q.structured,
                   q.dense / q.structured, it);
        }
        somac_free(s);
    }
    rc = 0;
out:
    free(sa);
    free(sb);
    return rc;
}

/* The K lanes of bench_batch(): lane k the stage problem p[k % NG] from
 * its start value x0[k % NG] (t free segments). */
static void batch_lanes(somac *s, const double *kb, const somac__problem *p,
                        double (*x0)[SOMAC__NMAX], int t, int K, somac_batch_lane *lane)
{
    for (int k = 0; k < K; k++) {
        const somac__problem *pk = &p[k % NG];
        lane[k] = (somac_batch_lane){.s = s, .kb = kb, .gamma = pk->gamma,
                                    .target = {pk->target[0], pk->target[1]}};
        memcpy(lane[k].x, x0[k % NG], sizeof(double) * (size_t)(t + 1));
    }
}

/* The batch kernel against the scalar path, per lane, same run. */
static int bench_batch(int R)
{
    enum { REP = 8, KL = NG * REP };
    static somac_advance adv[NG], advb[KL];
    static somac_batch_lane lane[KL];
    double *sa = malloc(sizeof(double) * (size_t)R), *sb = malloc(sizeof(double) * (size_t)R);
    double *sk = malloc(sizeof(double) * (size_t)R);
    int rc = -1;
    if (!sa || !sb || !sk)
        goto out;
    /* the cost of one timed region's two clock reads (a thread CPU clock
     * read is a system call here, about 0.6 us): subtracted from each of the
     * kernel column's regions, one per call of somac_batch_stage() */
    for (int r = 0; r < R; r++) {
        double t0 = cpu_now();
        sk[r] = cpu_now() - t0;
    }
    double clk = median(sk, R);
    printf("\nbatch kernel (somac_batch_*) vs scalar, per lane; thread CPU time, medians of %d "
           "alternating samples\n", R);
    printf("stage solves, %d lanes (19 gammas x %d); batch: with the lanes' setup (filling "
           "somac_batch_lane), kernel: somac_batch_stage() alone (a clock pair of %.2f us "
           "subtracted per call)\n", KL, REP, clk * 1e6);
    printf("  N   t   scalar us   batch us/lane   speedup   kernel us/lane   setup\n");
    static const int Nt[] = {6, 16, 32};
    for (size_t j = 0; j < 3; j++) {
        int N = Nt[j];
        somac_design d;
        double kb[SOMAC_MAX_SEGMENTS];
        somac *s = advanced_design(N, &d, kb, adv);
        if (!s)
            goto out;
        for (int t = 2; t <= N; t = t < 6 ? t + 2 : t == 6 ? (N > 6 ? 16 : N + 1) : t + 16) {
            somac__problem p[NG];
            double x0[NG][SOMAC__NMAX];
            stage_problems(s, &d, kb, adv, t, p, x0);
            int reps = t <= 8 ? 10 : 3;
            for (int r = 0; r < R; r++) {
                sa[r] = sample_stages(p, x0, reps * REP, NULL);
                double t0 = cpu_now();
                for (int q = 0; q < reps; q++) {
                    batch_lanes(s, kb, p, x0, t, KL, lane);
                    if (somac_batch_stage(SOMAC_BATCH_ADVANCE, t, KL, lane) != SOMAC_OK)
                        goto out;
                }
                sb[r] = (cpu_now() - t0) / (reps * KL) * 1e6;
                /* the same solves, the setup outside the timed regions */
                double tk = 0.0;
                for (int q = 0; q < reps; q++) {
                    batch_lanes(s, kb, p, x0, t, KL, lane);
                    double t1 = cpu_now();
                    int st = somac_batch_stage(SOMAC_BATCH_ADVANCE, t, KL, lane);
                    tk += cpu_now() - t1 - clk;
                    if (st != SOMAC_OK)
                        goto out;
                }
                sk[r] = tk / (reps * KL) * 1e6;
                if (sa[r] < 0)
                    goto out;
            }
            double ts = median(sa, R), tb = median(sb, R), tk = median(sk, R);
            printf("  %2d  %2d  %10.3f  %14.3f   %6.2fx   %14.3f   %4.1f %%\n", N, t, ts, tb,
                   ts / tb, tk, 100.0 * (tb - tk) / tb);
        }
        /* whole advancements */
        double gam[KL];
        for (int k = 0; k < KL; k++)
            gam[k] = (k % NG) * 10 * M_PI / 180;
        int reps = N <= 8 ? 2 : 1;
        for (int r = 0; r < R; r++) {
            double t0 = cpu_now();
            for (int q = 0; q < reps; q++)
                for (int k = 0; k < KL; k++)
                    if (somac_advance_gamma(s, gam[k], &advb[k]) != SOMAC_OK)
                        goto out;
            sa[r] = (cpu_now() - t0) / (reps * KL) * 1e6;
            t0 = cpu_now();
            for (int q = 0; q < reps; q++)
                if (somac_batch_advance(s, KL, gam, advb) != SOMAC_OK)
                    goto out;
            sb[r] = (cpu_now() - t0) / (reps * KL) * 1e6;
        }
        double ts = median(sa, R), tb = median(sb, R);
        printf("  %2d  advancement per gamma: scalar %8.3f us, batch %8.3f us   %6.2fx\n", N,
               ts, tb, ts / tb);
        somac_free(s);
    }
    rc = 0;
out:
    free(sa);
    free(sb);
    free(sk);
    return rc;
}

/* Median time [us] of one advancement stage solve at t in context c (start
 * values as the advancement's, eq. 13, from c's own advancement), over the
 * gammas g * 10 deg with use[g] set; *iters gets the mean Newton iterations.
 * -1 on a failure. */
static double stage_median(somac *c, int t, int R, const int *use, double *sample,
                           double *iters)
{
    static somac_advance a[NG];
    double kb[SOMAC_MAX_SEGMENTS];
    if (somac_kb(c, kb) != SOMAC_OK)
        return -1;
    somac__problem p[NG];
    double x0[NG][SOMAC__NMAX];
    int ng = 0;
    for (int g = 0; g < NG; g++) {
        if (!use[g])
            continue;
        if (somac_advance_gamma(c, g * 10 * M_PI / 180, &a[ng]) != SOMAC_OK)
            return -1;
        p[ng] = (somac__problem){.s = c, .kind = SOMAC__ADVANCE, .t = t, .kb = kb,
                                 .gamma = a[ng].gamma,
                                 .target = {a[ng].target[0], a[ng].target[1]}};
        somac__advance_start(t, a[ng].state, x0[ng]);
        ng++;
    }
    if (!ng)
        return -1;
    int it = 0, reps = 50;
    for (int r = 0; r < R; r++) {
        double t0 = cpu_now();
        for (int k = 0; k < reps; k++)
            for (int g = 0; g < ng; g++) {
                double x[SOMAC__NMAX];
                somac_stats st;
                memcpy(x, x0[g], sizeof x);
                if (somac__solve(&p[g], x, &st) != SOMAC_OK)
                    return -1;
                if (r == 0 && k == 0)
                    it += st.iterations;
            }
        sample[r] = (cpu_now() - t0) / (reps * ng) * 1e6;
    }
    *iters = (double)it / ng;
    return median(sample, R);
}

/* The t = N stage solve in the shipped non-uniform setups next to the
 * uniform field, same run, thread CPU time: data/coils_paper.ini (a pair of
 * radius 30 mm, 42.80 mm apart, centred at (0, 15 mm), fitted to 42/38/42
 * mT) and data/epm_ur5e.ini (an N52 cylinder 50 x 50 mm 40 mT below it,
 * following the tip).  All three over the gammas (0..180 deg by 10) that
 * every setup advances to (the pair's wires stop the catheter near 180). */
static int bench_sources(const somac_design *d, int R, double *sample)
{
    somac_magnet mag = {1.44, 50e-3, 50e-3, SOMAC_MAGNET_CYLINDER};
    double h, c[3] = {0, 0, 15e-3}, it;
    somac_source *pair = NULL, *epm = NULL;
    if (somac_source_coil_pair(30e-3, 42.80e-3, c, d->field, &pair, NULL, 0)
        || somac_epm_height(&mag, d->field, &h, NULL, 0)
        || somac_source_epm(&mag, h, NULL, &epm, NULL, 0))
        return 1;
    const char *name[3] = {"uniform", "coil pair", "EPM (tip)"};
    somac_source *src[3] = {NULL, pair, epm};
    somac *c2[3];
    int use[NG], nuse = 0;
    for (int k = 0; k < 3; k++) {
        c2[k] = somac_create(d);
        somac_set_source(c2[k], src[k]);
    }
    for (int g = 0; g < NG; g++) {
        static somac_advance a;
        use[g] = 1;
        for (int k = 0; k < 3; k++)
            use[g] &= somac_advance_gamma(c2[k], g * 10 * M_PI / 180, &a) == SOMAC_OK;
        nuse += use[g];
    }
    double base = 0;
    int rc = 0;
    for (int k = 0; k < 3 && !rc; k++) {
        double med = stage_median(c2[k], d->segments, R, use, sample, &it);
        if (med < 0) {
            fprintf(stderr, "somac_bench: %s stage solve failed\n", name[k]);
            rc = 1;
            break;
        }
        if (k == 0)
            base = med;
        printf("stage t = %d, %-10s %8.3f us   (%.1f Newton iterations, %.2fx uniform; %d gammas)\n",
               d->segments, name[k], med, it, med / base, nuse);
    }
    for (int k = 0; k < 3; k++)
        somac_free(c2[k]);
    return rc;
}

#ifndef __EMSCRIPTEN__ /* src/mc/ is not in the wasm build */
/* The tolerance study (somac__tol_eval) with the G directions of each stage
 * in the batch kernel against one direction at a time, same run. */
static int bench_tolerance(int R)
{
    somac_design d;
    somac_design_default(&d);
    somac *s = somac_create(&d);
    somac_tol_spec sp;
    somac_tol_default(&sp, d.segments);
    somac_tol_opts o;
    memset(&o, 0, sizeof o);
    o.samples = 400;
    o.sobol = 0;
    o.seed = 1;
    o.threads = 1;
    o.ngamma = 6; /* the paper's 30:180deg:30deg */
    for (int g = 0; g < o.ngamma; g++)
        o.gamma[g] = (g + 1) * 30.0 * M_PI / 180.0;
    double *sa = malloc(sizeof(double) * (size_t)R), *sb = malloc(sizeof(double) * (size_t)R);
    int rc = -1;
    long long solves = 0;
    if (!s || !sa || !sb)
        goto out;
    for (int r = 0; r < R; r++)
        for (int scalar = 1; scalar >= 0; scalar--) {
            somac__tol_scalar = scalar;
            double t0 = cpu_now();
            somac_tol_study *st = somac_tol_create(s, &sp, &o);
            if (!st || somac_tol_status(st) != SOMAC_OK
                || somac_tol_run(st, 0, somac_tol_items(st)) != SOMAC_OK) {
                somac_tol_free(st);
                goto out;
            }
            solves = somac_tol_solves(st);
            somac_tol_free(st);
            (scalar ? sa : sb)[r] = (cpu_now() - t0) / (double)solves * 1e6;
        }
    somac__tol_scalar = 0;
    double ts = median(sa, R), tb = median(sb, R);
    printf("\ntolerance study (%ld samples x %d gammas, 1 thread, %lld stage solves): "
           "per solve scalar %.3f us, batch %.3f us   %.2fx\n", o.samples, o.ngamma, solves, ts,
           tb, ts / tb);
    rc = 0;
out:
    free(sa);
    free(sb);
    somac_free(s);
    return rc;
}
#endif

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
        double x0[NG][SOMAC__NMAX], iters = 0.0;
        stage_problems(s, &d, kb, adv, t, p, x0);
        for (int r = 0; r < R; r++)
            if ((sample[r] = sample_stages(p, x0, 200, &iters)) < 0) {
                fprintf(stderr, "somac_bench: stage t=%d failed\n", t);
                return 1;
            }
        printf("stage solve t = %d     %8.3f us   (%.1f Newton iterations)\n", t,
               median(sample, R), iters);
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
    if (bench_batch(R) != 0) {
        fprintf(stderr, "somac_bench: batch comparison failed\n");
        return 1;
    }
#ifndef __EMSCRIPTEN__
    if (bench_tolerance(R) != 0) {
        fprintf(stderr, "somac_bench: tolerance comparison failed\n");
        return 1;
    }
#endif
    if (bench_structured(R) != 0) {
        fprintf(stderr, "somac_bench: structured comparison failed\n");
        return 1;
    }
    free(sample);
    somac_free(s);
    return 0;
}
