/* bench_sweep.c -- a 10^5-case sweep on 1 and 2 threads, in the same run
 * (issue 15): field.strength 30..49.8 mT (100) x lumen.distance 50..149 mm
 * (100) x gamma 0..90 deg (10), the paper's design.
 *
 *   somac_bench_sweep [--repeat R] [--cli PATH] [--base PATH] [--idle]
 *
 * 1. the library: somac_sweep_run() and somac_sweep_write_csv_threads() into
 *    a memory stream, each timed, on 1 and 2 threads; and
 *    somac_sweep_run_csv(), which formats the rows as the cases are solved;
 * 2. the CLI as a process: `somac sweep ... --threads N` writing the CSV to
 *    a file (posix_spawn, no shell); with --base, a second CLI (e.g. one
 *    built from an older commit) the same way, interleaved with the first
 *    (which of the two goes first alternates every second sample).
 * Wall-clock medians over R samples, 1 and 2 threads interleaved, the order
 * alternating from sample to sample (the machine is shared; the load average
 * is printed before and after).  The speedups: the ratio of the medians, the
 * median of the ratios of each sample's adjacent 1- and 2-thread runs, and
 * the ratio of the fastest runs (the least disturbed).  Wall speedups need
 * two idle cores: with other sessions busy the scheduler (autogroups) gives
 * this session the same share with 1 or 2 threads.  So also the CPU time over
 * all threads (the work, and any threading overhead), the serial part
 * measured on its own, and the speedup they imply on two idle cores.  Also
 * the number printer per value (fast path and search).  --idle waits
 * before each measurement until the machine's cores were idle for 200 ms
 * (at most 20 s; the waits are reported).
 */
#include <fcntl.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "somac.h"
#include "util/util_impl.h"
#include "bench_util.h"

extern char **environ;

#ifndef SOMAC_CLI_PATH
#define SOMAC_CLI_PATH "build/somac"
#endif

static const char *VARY1 = "field.strength=30mT:49.8mT:0.2mT";
static const char *VARY2 = "lumen.distance=50mm:149mm:1mm";
static const char *GAMMA = "0:90deg:10deg";
static const char *ONE1 = "field.strength=40mT:40mT:1mT"; /* the serial part */
static const char *ONE2 = "lumen.distance=80mm:80mm:1mm";

/* CPU seconds of this process (all threads) */
static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static void load(const char *when)
{
    FILE *f = fopen("/proc/loadavg", "r");
    char s[128] = "?";
    if (f) {
        if (!fgets(s, sizeof s, f))
            strcpy(s, "?\n");
        fclose(f);
    }
    printf("load average %s: %s", when, s);
}

/* idle and total jiffies of all CPUs (/proc/stat); 0 when unreadable */
static int cpu_jiffies(unsigned long long *idle, unsigned long long *total)
{
    FILE *f = fopen("/proc/stat", "r");
    unsigned long long v[8] = {0};
    int n = f ? fscanf(f, "cpu %llu %llu %llu %llu %llu %llu %llu %llu", &v[0], &v[1], &v[2],
                       &v[3], &v[4], &v[5], &v[6], &v[7])
              : 0;
    if (f)
        fclose(f);
    *idle = v[3] + v[4];
    *total = 0;
    for (int i = 0; i < 8; i++)
        *total += v[i];
    return n == 8;
}

/* --idle: wait (at most 20 s) until both cores were at least 90 % idle over
 * 200 ms, so a sample runs on two free cores; the seconds waited */
static double wait_idle(void)
{
    double t0 = now();
    while (now() - t0 < 20.0) {
        unsigned long long i0, n0, i1, n1;
        if (!cpu_jiffies(&i0, &n0))
            break;
        struct timespec ts = {0, 200000000};
        nanosleep(&ts, NULL);
        if (!cpu_jiffies(&i1, &n1) || n1 <= n0 || (i1 - i0) >= 0.9 * (n1 - n0))
            break;
    }
    return now() - t0;
}

/* 20 ms asleep before a CLI sample, so that this process's OpenMP threads
 * (from the library samples) have stopped spinning and parked: they would
 * take a core from the child */
static void park(void)
{
    struct timespec ts = {0, 20000000};
    nanosleep(&ts, NULL);
}

/* one library sweep: compute and CSV seconds; the CSV size */
static int lib_once(const char *v1, const char *v2, int nt, int fused, double *t_run,
                    double *t_csv, double *cpu, size_t *bytes)
{
    somac_design d;
    somac_design_default(&d);
    somac *s = somac_create(&d);
    somac_axis ax[2], g;
    char msg[200];
    if (!s || somac_axis_parse(v1, &ax[0], msg, sizeof msg)
        || somac_axis_parse(v2, &ax[1], msg, sizeof msg)
        || somac_gamma_axis_parse(GAMMA, &g, msg, sizeof msg)) {
        fprintf(stderr, "bench_sweep: setup failed\n");
        return -1;
    }
    somac_sweep *sw;
    char *buf = NULL;
    size_t len = 0;
    FILE *f = NULL;
    double c0 = cpu_now(), t0 = now();
    int rc = fused ? (f = open_memstream(&buf, &len))
                         ? somac_sweep_run_csv(s, ax, 2, &g, 0, nt, NULL, NULL, f, &sw)
                         : SOMAC_ENOMEM
                   : somac_sweep_run(s, ax, 2, &g, nt, NULL, NULL, &sw);
    double t1 = now();
    if (rc) {
        fprintf(stderr, "bench_sweep: %s\n", somac_errmsg(s));
        if (f)
            fclose(f);
        free(buf);
        somac_free(s);
        return -1;
    }
    if (!fused) {
        f = open_memstream(&buf, &len);
        rc = f ? somac_sweep_write_csv_threads(sw, f, nt) : SOMAC_ENOMEM;
    }
    if (f)
        fclose(f);
    double t2 = now();
    *cpu = cpu_now() - c0;
    *t_run = t1 - t0;
    *t_csv = t2 - t1;
    *bytes = len;
    free(buf);
    somac_sweep_free(sw);
    somac_free(s);
    return rc ? -1 : 0;
}

/* one CLI process writing the CSV to out; wall seconds or -1 */
static double cli_once(const char *cli, const char *v1, const char *v2, int nt,
                       const char *out, double *cpu)
{
    char threads[8];
    snprintf(threads, sizeof threads, "%d", nt);
    char *argv[] = {(char *)cli, "sweep", "--vary", (char *)v1, "--vary", (char *)v2,
                    "--gamma", (char *)GAMMA, "--threads", threads, NULL};
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, out, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    pid_t pid;
    double t0 = now();
    int rc = posix_spawn(&pid, cli, &fa, NULL, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc)
        return -1;
    int st;
    struct rusage ru;
    if (wait4(pid, &st, 0, &ru) < 0 || !WIFEXITED(st) || WEXITSTATUS(st))
        return -1;
    double t1 = now();
    *cpu = ru.ru_utime.tv_sec + 1e-6 * ru.ru_utime.tv_usec + ru.ru_stime.tv_sec
           + 1e-6 * ru.ru_stime.tv_usec;
    return t1 - t0;
}

static void printer(void)
{
    enum { N = 200000 };
    double *v = malloc(sizeof *v * N);
    char b[SOMAC__FMT_DOUBLE_MAX];
    if (!v)
        return;
    unsigned x = 12345;
    for (int i = 0; i < N; i++) { /* values like a sweep's: 1e-3..1e2 */
        x = x * 1103515245u + 12345u;
        v[i] = pow(10.0, -3.0 + 5.0 * (x >> 8) / 16777216.0);
    }
    size_t sink = 0;
    double t0 = now();
    for (int i = 0; i < N; i++)
        sink += (size_t)somac__fmt_double(b, sizeof b, v[i]);
    double t1 = now();
    for (int i = 0; i < N; i++)
        sink += (size_t)somac__fmt_double_reference(b, sizeof b, v[i]);
    double t2 = now();
    for (int i = 0; i < N; i++)
        sink += (size_t)snprintf(b, sizeof b, "%.12g", v[i]);
    double t3 = now();
    printf("number printer, ns per value: shortest round trip %.0f (the plain snprintf/strtod "
           "search %.0f; %%.12g %.0f) [%zu]\n",
           (t1 - t0) * 1e9 / N, (t2 - t1) * 1e9 / N, (t3 - t2) * 1e9 / N, sink % 10);
    free(v);
}

/* median of v[0..n-1] (a copy: v keeps its order) */
static double med(const double *v, int n)
{
    double w[64];
    memcpy(w, v, sizeof *w * (size_t)n);
    return median(w, n);
}

static double minimum(const double *v, int n)
{
    double m = v[0];
    for (int i = 1; i < n; i++)
        m = v[i] < m ? v[i] : m;
    return m;
}

/* a row of 1- and 2-thread wall samples: medians, the speedup as the ratio
 * of the medians, the median of the per-sample ratios, the ratio of minima */
static void row(const char *what, double (*w)[64], int R)
{
    double q[64];
    for (int r = 0; r < R; r++)
        q[r] = w[0][r] / w[1][r];
    printf("%-34s %9.1f %9.1f %7.2fx %7.2fx %7.2fx\n", what, 1e3 * med(w[0], R),
           1e3 * med(w[1], R), med(w[0], R) / med(w[1], R), med(q, R),
           minimum(w[0], R) / minimum(w[1], R));
}

int main(int argc, char **argv)
{
    int R = 7;
    const char *cli = SOMAC_CLI_PATH, *base = NULL;
    int idle = 0;
    double waited = 0.0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--repeat") && i + 1 < argc)
            R = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--cli") && i + 1 < argc)
            cli = argv[++i];
        else if (!strcmp(argv[i], "--base") && i + 1 < argc)
            base = argv[++i];
        else if (!strcmp(argv[i], "--idle"))
            idle = 1;
        else {
            fprintf(stderr, "usage: %s [--repeat R] [--cli PATH] [--base PATH] [--idle]\n", argv[0]);
            return 2;
        }
    }
    if (R < 1)
        R = 1;
    if (R > 64)
        R = 64;
    printer();
    load("before");
    /* [1 or 2 threads][sample]: library run, CSV, run + CSV, fused run_csv,
     * the CLI, the base CLI; CPU seconds of the library and the CLIs */
    static double run[2][64], csv[2][64], tot[2][64], fus[2][64], proc[2][64], bproc[2][64];
    static double lcpu[2][64], pcpu[2][64], bcpu[2][64], fcpu[2][64];
    size_t bytes = 0, fbytes = 0;
    char out[] = "/tmp/somac_bench_sweep_XXXXXX";
    int fd = mkstemp(out);
    if (fd < 0) {
        perror("mkstemp");
        return 1;
    }
    close(fd);
    int cli_ok = access(cli, X_OK) == 0, base_ok = base && access(base, X_OK) == 0;
    if (base && !base_ok)
        fprintf(stderr, "bench_sweep: %s is not executable\n", base);
    for (int r = 0; r < R; r++)
        for (int k = 0; k < 2; k++) {
            int t = r % 2 ? 1 - k : k; /* 1, 2 threads; 2, 1 on odd samples */
            double w;
            if (idle)
                waited += wait_idle();
            if (lib_once(VARY1, VARY2, t + 1, 0, &run[t][r], &csv[t][r], &lcpu[t][r], &bytes)
                || lib_once(VARY1, VARY2, t + 1, 1, &fus[t][r], &w, &fcpu[t][r], &fbytes)) {
                unlink(out);
                return 1;
            }
            fus[t][r] += w;
            tot[t][r] = run[t][r] + csv[t][r];
            /* the CLI and the base CLI, which first alternating every
             * second sample (the slot right after the library's runs read
             * slower: with the two CLIs' roles swapped, 283 against 256 ms of
             * CPU on 1 thread, 2026-12) */
            int bfirst = ((r / 2) + k) & 1;
            for (int c = 0; c < 2; c++) {
                int isbase = c ^ bfirst;
                if (isbase && !base_ok) {
                    bproc[t][r] = -1;
                    continue;
                }
                if (idle)
                    waited += wait_idle();
                else
                    park();
                if (!isbase) {
                    proc[t][r] = cli_ok ? cli_once(cli, VARY1, VARY2, t + 1, out, &pcpu[t][r]) : -1;
                    if (cli_ok && proc[t][r] < 0) {
                        fprintf(stderr, "bench_sweep: %s sweep failed\n", cli);
                        cli_ok = 0;
                    }
                } else {
                    bproc[t][r] = cli_once(base, VARY1, VARY2, t + 1, out, &bcpu[t][r]);
                    if (bproc[t][r] < 0) {
                        fprintf(stderr, "bench_sweep: %s sweep failed\n", base);
                        base_ok = 0;
                    }
                }
            }
        }
    if (fbytes != bytes) {
        fprintf(stderr, "bench_sweep: somac_sweep_run_csv wrote %zu bytes, the CSV writer %zu\n",
                fbytes, bytes);
        unlink(out);
        return 1;
    }
    /* The serial part, measured (CPU time, 1 thread): the same process and
     * library call with one value per axis (10 cases: start, design, the
     * standard shapes, exit), and the write of the CSV bytes to a file (the
     * CLI's stdout) */
    double s_lib[64], s_cli[64], s_wr[64];
    size_t b1;
    char *blob = calloc(bytes ? bytes : 1, 1);
    for (int r = 0; r < R; r++) {
        double w0, w1;
        lib_once(ONE1, ONE2, 1, 0, &w0, &w1, &s_lib[r], &b1);
        s_cli[r] = 0.0;
        if (cli_ok && cli_once(cli, ONE1, ONE2, 1, out, &s_cli[r]) < 0)
            s_cli[r] = NAN;
        double t0 = now();
        FILE *f = fopen(out, "w");
        if (f && blob) {
            fwrite(blob, 1, bytes, f);
            fclose(f);
        } else if (f)
            fclose(f);
        s_wr[r] = now() - t0;
    }
    free(blob);
    unlink(out);
    load("after");
    if (idle)
        printf("waited %.1f s in all for idle cores (--idle)\n", waited);
    printf("10^5-case sweep (100 x 100 x 10 gamma), CSV %.1f MB; %d samples, wall ms:\n",
           bytes / 1e6, R);
    printf("%-34s %9s %9s %8s %8s %8s\n", "", "1 thread", "2 threads", "speedup",
           "per-pair", "fastest");
    printf("%-34s %9s %9s %8s %8s %8s\n", "", "(median)", "(median)", "(medians)",
           "(median)", "runs");
    row("library: somac_sweep_run", run, R);
    row("library: CSV (memory stream)", csv, R);
    row("library: run + CSV", tot, R);
    row("library: run_csv (rows as solved)", fus, R);
    if (cli_ok)
        row("CLI process (CSV to a file)", proc, R);
    if (base_ok)
        row("base CLI process (--base)", bproc, R);
    /* CPU time summed over threads: 2 threads doing the same work need the
     * same CPU time (ratio 1.00); more means overhead (spinning, contention)
     * that no idle core can hide.  Less sensitive to other load than wall. */
    printf("CPU ms (all threads), 1 thread / 2 threads (medians):\n");
    double m[4][2];
    for (int t = 0; t < 2; t++) {
        m[0][t] = med(lcpu[t], R);
        m[1][t] = med(fcpu[t], R);
        m[2][t] = cli_ok ? med(pcpu[t], R) : NAN;
        m[3][t] = base_ok ? med(bcpu[t], R) : NAN;
    }
    const char *what[4] = {"library: run + CSV", "library: run_csv", "CLI process",
                           "base CLI process"};
    for (int k = 0; k < 4; k++)
        if (k < 2 || (k == 2 && cli_ok) || (k == 3 && base_ok))
            printf("%-34s %9.1f %9.1f %7.2f\n", what[k], 1e3 * m[k][0], 1e3 * m[k][1],
                   m[k][0] / m[k][1]);
    /* Amdahl with what was measured: on two idle cores the 2-thread wall
     * time is the serial part plus half the rest of the 2-thread CPU time
     * (the blocks are scheduled dynamically, 1563 blocks of 64 cases) */
    double sl = med(s_lib, R), sc = cli_ok ? med(s_cli, R) + med(s_wr, R) : NAN;
    printf("serial part, ms: library %.1f (10 cases), CLI %.1f (10-case process %.1f + "
           "writing %.1f MB %.1f)\n", 1e3 * sl, 1e3 * sc, 1e3 * med(s_cli, R), bytes / 1e6,
           1e3 * med(s_wr, R));
    printf("2-thread speedup on two idle cores from CPU times (serial + (CPU_2 - serial) / 2):\n"
           "  library run + CSV %.2fx, run_csv %.2fx, CLI process %.2fx\n",
           m[0][0] / (sl + (m[0][1] - sl) / 2), m[1][0] / (sl + (m[1][1] - sl) / 2),
           m[2][0] / (sc + (m[2][1] - sc) / 2));
    return 0;
}
