/* bench_field.c -- nanoseconds per evaluation of each field source (B, G and
 * dB/dtheta at one point; and with the third derivatives the equilibrium's
 * Jacobian takes, 6 points a call; medians over R samples; not a test).
 *
 * Usage: somac_bench_field [--repeat R]   (R samples, default 15) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "somac/field.h"
#include "bench_util.h"

static volatile double sink;

/* private (src/field/field_jac.h): the field with the in-plane dG that the
 * equilibrium's Jacobian needs, at n points */
int somac__source_eval_dG(const somac_source *s, double theta, const double tip[3], int n,
                          const double (*p)[3], somac_field_value *v, double (*dG)[5][3][3],
                          int *have, char *msg, size_t msglen);

/* The same as time_source() for somac__source_eval_dG at 6 points per call
 * (a t = 6 chain): ns per point. */
static double time_source_dG(const somac_source *s, const double *tip, int R, int n)
{
    double *t = malloc(sizeof *t * (size_t)R);
    for (int r = 0; r < R; r++) {
        double t0 = now(), acc = 0;
        for (int i = 0; i < n; i++) {
            double p[6][3], dG[6][5][3][3];
            somac_field_value v[6];
            int have[6];
            for (int k = 0; k < 6; k++) {
                p[k][0] = 0.0;
                p[k][1] = 0.004 + 1e-6 * i + 1e-3 * k;
                p[k][2] = -0.003 + 2e-6 * i + 4e-3 * k;
            }
            if (somac__source_eval_dG(s, 0.3 + 1e-6 * i, tip, 6, (const double(*)[3])p, v, dG, have,
                                      NULL, 0))
                abort();
            acc += v[5].B[0] + v[3].G[1][2] + dG[4][1][1][2];
        }
        t[r] = (now() - t0) / (6.0 * n) * 1e9;
        sink = acc;
    }
    qsort(t, (size_t)R, sizeof *t, cmp);
    double m = t[R / 2];
    free(t);
    return m;
}

/* Median ns per somac_source_eval over R samples of n evaluations each,
 * at points moving along a short segment (no cache of the previous point). */
static double time_source(const somac_source *s, const double *tip, int R, int n)
{
    double *t = malloc(sizeof *t * (size_t)R), B[3], G[3][3], dB[3];
    for (int r = 0; r < R; r++) {
        double t0 = now(), acc = 0;
        for (int i = 0; i < n; i++) {
            double p[3] = {0.001, 0.004 + 1e-6 * i, -0.003 + 2e-6 * i};
            if (somac_source_eval(s, 0.3 + 1e-6 * i, tip, p, B, G, dB))
                abort();
            acc += B[0] + G[1][2] + dB[2];
        }
        t[r] = (now() - t0) / n * 1e9;
        sink = acc;
    }
    qsort(t, (size_t)R, sizeof *t, cmp);
    double m = t[R / 2];
    free(t);
    return m;
}

int main(int argc, char **argv)
{
    int R = 15;
    if (argc == 3 && !strcmp(argv[1], "--repeat"))
        R = atoi(argv[2]);
    if (R < 1) {
        fprintf(stderr, "somac_bench_field: --repeat needs a positive count\n");
        return 2;
    }
    somac_source *s[8];
    const char *label[8];
    int k = 0;
    double o[3] = {0, 0, 0.05}, ax[3] = {0, 0.3, 1}, pc[3] = {0, 0, 0}, tip[3] = {0, 0.002, 0.01};
    somac_source_uniform(0.04, &s[k], NULL, 0);
    label[k++] = "uniform";
    somac_coil c;
    somac_coil_loop(&c, o, ax, 0.04, 10);
    somac_source_coil(&c, &s[k], NULL, 0);
    label[k++] = "loop";
    c.r_outer = 0.06;
    c.length = 0.03;
    c.turns = 200;
    somac_source_coil(&c, &s[k], NULL, 0);
    label[k++] = "thick coil 6x6";
    somac_source_coil_pair(0.03, 0.06, pc, 0.04, &s[k], NULL, 0);
    label[k++] = "coil pair";
    somac_coil ring[8];
    for (int i = 0; i < 8; i++) {
        double a = 2 * M_PI * i / 8, el = i % 2 ? 0.5 : -0.5;
        double d[3] = {sin(el), cos(el) * cos(a), cos(el) * sin(a)};
        double cc[3] = {0.12 * d[0], 0.12 * d[1], 0.12 * d[2]}, aa[3] = {-d[0], -d[1], -d[2]};
        somac_coil_loop(&ring[i], cc, aa, 0.04, 100);
        ring[i].turns = 300;
    }
    somac_coil_system_spec sp = {8, ring, {0, 0, 0}, 0.04, 0, {{0}}};
    somac_source_coil_system(&sp, &s[k], NULL, 0);
    label[k++] = "coil system (8 loops)";
    somac_magnet m = {1.45, 0.05, 0.05, SOMAC_MAGNET_CYLINDER};
    double h;
    somac_epm_height(&m, 0.04, &h, NULL, 0);
    somac_source_epm(&m, h, NULL, &s[k], NULL, 0);
    label[k++] = "epm cylinder (exact)";
    m.model = SOMAC_MAGNET_DIPOLE;
    somac_epm_height(&m, 0.04, &h, NULL, 0);
    somac_source_epm(&m, h, NULL, &s[k], NULL, 0);
    label[k++] = "epm dipole";
    for (int i = 0; i < k; i++)
        if (!s[i]) {
            fprintf(stderr, "somac_bench_field: could not make %s\n", label[i]);
            return 1;
        }
    printf("source                    ns/eval (B, G, dB/dtheta; median of %d)   with dG, per point "
           "of 6\n", R);
    for (int i = 0; i < k; i++) {
        int n = 20000;
        double ns = time_source(s[i], tip, 1, 200); /* warm up, size the sample */
        if (ns > 0)
            n = (int)fmax(50, fmin(200000, 2e7 / ns));
        double plain = time_source(s[i], tip, R, n);
        printf("%-25s %10.0f   %10.0f\n", label[i], plain,
               time_source_dG(s[i], tip, R, (int)fmax(10, n / 6)));
    }
    for (int i = 0; i < k; i++)
        somac_source_free(s[i]);
    return 0;
}
