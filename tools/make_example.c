/* make_example.c -- writes the synthetic example measurements shipped in
 * data/: example_measurements.csv (x, y, z), and a stereo version of one
 * trial, example_pixels.csv with its example_cameras.txt.
 *
 * The "prototype" differs from the SO-MAC design as a real one would: magnets
 * 5 % weaker, springs 8 % stiffer, the field 1.5 deg off; 0.05 mm noise on
 * every coordinate, 5 trials of 6 field angles x 5 lengths (150 shape samples,
 * as in the paper) and 6 pivot directions.
 *
 * Usage: make_example DIR */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "somac.h"

static void camera(double f, double cx, double cy, const double R[9], const double C[3],
                   double P[12])
{
    /* P = K [R | -R C] */
    double t[3];
    for (int i = 0; i < 3; i++)
        t[i] = -(R[3 * i] * C[0] + R[3 * i + 1] * C[1] + R[3 * i + 2] * C[2]);
    double K[9] = {f, 0, cx, 0, f, cy, 0, 0, 1};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 4; j++) {
            double v = 0;
            for (int k = 0; k < 3; k++)
                v += K[3 * i + k] * (j < 3 ? R[3 * k + j] : t[k]);
            P[4 * i + j] = v;
        }
}

static void proj(const double P[12], const double X[3], double uv[2])
{
    double w = P[8] * X[0] + P[9] * X[1] + P[10] * X[2] + P[11];
    uv[0] = (P[0] * X[0] + P[1] * X[1] + P[2] * X[2] + P[3]) / w;
    uv[1] = (P[4] * X[0] + P[5] * X[1] + P[6] * X[2] + P[7]) / w;
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: make_example DIR\n");
        return 2;
    }
    somac_design d;
    somac_design_default(&d);
    somac *s = somac_create(&d);
    somac_synth_opts o;
    somac_synth_default(&o);
    o.noise = o.noise_base = 0.05e-3;
    o.jitter = 0.003;
    o.remanence_scale = 0.95;
    o.stiffness_scale = 1.08;
    o.theta_offset = 1.5 * M_PI / 180;
    o.seed = 2026;
    somac_measurements *m;
    if (!s || somac_synthesize(s, &o, &m)) {
        fprintf(stderr, "make_example: %s\n", s ? somac_errmsg(s) : "out of memory");
        return 1;
    }
    char path[1024];
    snprintf(path, sizeof path, "%s/example_measurements.csv", argv[1]);
    FILE *f = fopen(path, "w");
    if (!f)
        return 1;
    somac_measurements_write(
        m, f,
        "SYNTHETIC measurements made by tools/make_example.c from the somac model, not lab data.\n"
        "Truth: the SO-MAC with remanence x 0.95, stiffnesses x 1.08, field angle +1.5 deg;\n"
        "Gaussian noise 0.05 mm per coordinate; each trial seen from its own random rigid frame.\n"
        "experiment theta: shape trials (angle = field direction); gamma: pivot trials (angle =\n"
        "target direction, field from the nominal advancement schedule).  point: base1 on the\n"
        "clamp axis behind the base magnet, base2 (+y side) and base3 either side of it, or the\n"
        "magnet index 1..t+1 (1 = tip).  Try: somac validate data/example_measurements.csv --calibrate");
    fclose(f);

    /* stereo: two cameras 300 mm away, 60 mm apart, looking at the catheter */
    gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(g, 7);
    double P[2][12];
    for (int c = 0; c < 2; c++) {
        double a = (c ? -1 : 1) * atan2(30, 300); /* toe-in */
        double R[9] = {cos(a), 0, -sin(a), 0, 1, 0, sin(a), 0, cos(a)};
        double C[3] = {(c ? 30 : -30), 0, -300}; /* mm */
        camera(1500, 960, 540, R, C, P[c]);
    }
    snprintf(path, sizeof path, "%s/example_cameras.txt", argv[1]);
    f = fopen(path, "w");
    if (!f)
        return 1;
    fprintf(f, "# SYNTHETIC stereo pair for data/example_pixels.csv (tools/make_example.c):\n"
               "# two 3x4 projection matrices, row by row, world coordinates in mm.\n"
               "unit: mm\n");
    for (int c = 0; c < 2; c++) {
        fprintf(f, "P%d:", c + 1);
        for (int i = 0; i < 12; i++)
            fprintf(f, " %.10g", P[c][i]);
        fputc('\n', f);
    }
    fclose(f);
    snprintf(path, sizeof path, "%s/example_pixels.csv", argv[1]);
    f = fopen(path, "w");
    if (!f)
        return 1;
    fprintf(f, "# SYNTHETIC pixel coordinates of trial 1 of the shape trials of\n"
               "# example_measurements.csv, seen by the cameras of example_cameras.txt with\n"
               "# 0.2 px noise.  Try: somac validate data/example_pixels.csv --cameras "
               "data/example_cameras.txt\n"
               "experiment,angle [deg],t,trial,point,u1 [px],v1 [px],u2 [px],v2 [px]\n");
    for (int j = 0; j < m->n; j++) {
        const somac_capture *c = &m->cap[j];
        if (c->experiment != SOMAC_EXP_SHAPE || c->trial != 1)
            continue;
        for (int k = 0; k < 3 + c->t + 1; k++) {
            double X[3], uv[2][2];
            const double *Xm = k < 3 ? c->base[k] : c->magnet[k - 3];
            /* the measurement frame is ~100 mm across: centre it in view */
            for (int i = 0; i < 3; i++)
                X[i] = Xm[i] * 1e3;
            for (int q = 0; q < 2; q++) {
                proj(P[q], X, uv[q]);
                uv[q][0] += gsl_ran_gaussian(g, 0.2);
                uv[q][1] += gsl_ran_gaussian(g, 0.2);
            }
            char nb[16];
            if (k < 3)
                snprintf(nb, sizeof nb, "base%d", k + 1);
            else
                snprintf(nb, sizeof nb, "%d", k - 2);
            fprintf(f, "theta,%.10g,%d,1,%s,%.4f,%.4f,%.4f,%.4f\n", c->angle * 180 / M_PI, c->t, nb,
                    uv[0][0], uv[0][1], uv[1][0], uv[1][1]);
        }
    }
    fclose(f);
    gsl_rng_free(g);
    somac_measurements_free(m);
    somac_free(s);
    return 0;
}
