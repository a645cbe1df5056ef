/* test_validate.c -- validation on synthetic data made from the model inside
 * the test: registration, shape and pivot errors at known noise levels,
 * triangulation, calibration, and bad measurement files. */
#include <check.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_rng.h>

#include "somac.h"
#include "testutil.h"

#define DEG (M_PI / 180.0)

static somac *paper(void)
{
    somac_design d;
    somac_design_default(&d);
    return somac_create(&d);
}

static somac_measurements *synth(somac *s, double noise, double noise_base, double jitter)
{
    somac_synth_opts o;
    somac_synth_default(&o);
    o.noise = noise;
    o.noise_base = noise_base;
    o.jitter = jitter;
    o.seed = 11;
    somac_measurements *m;
    ck_assert_msg(somac_synthesize(s, &o, &m) == SOMAC_OK, "%s", somac_errmsg(s));
    ck_assert_int_eq(m->n, (6 + 6) * 5 * 5);
    return m;
}

static void reg(somac_measurements *m, double *rmse)
{
    char msg[200];
    ck_assert_msg(somac_register(m, rmse, msg, sizeof msg) == SOMAC_OK, "%s", msg);
}

/* No noise: every random rigid frame is undone exactly, the magnets land on
 * the model's, and the measured pivot errors are the model's (eq. 14-15). */
START_TEST(noise_free_exact)
{
    somac *s = paper();
    somac_measurements *m = synth(s, 0, 0, 0.01);
    double rmse;
    reg(m, &rmse);
    ck_assert_msg(rmse < 1e-12, "registration %g", rmse);
    somac_validation *v;
    ck_assert_int_eq(somac_validate(s, m, &v), SOMAC_OK);
    ck_assert_int_eq(v->nsamples, 150);
    ck_assert_int_eq(v->ngroups, 30);
    ck_assert_msg(v->shape.mean < 1e-12, "shape %g", v->shape.mean);
    ck_assert(v->tip.mean < 1e-12);
    ck_assert_int_eq(v->npivot, 6);
    static somac_advance a;
    for (int g = 0; g < 6; g++) {
        ck_assert_int_eq(somac_advance_gamma(s, v->pivot[g].gamma, &a), SOMAC_OK);
        ck_assert_int_eq(v->pivot[g].sigma.n, 5);
        ck_assert(fabs(v->pivot[g].sigma.mean - a.sigma) < 1e-12);
        ck_assert(fabs(v->pivot[g].dmax.mean - a.dmax) < 1e-12);
        ck_assert(v->pivot[g].sigma.sd < 1e-12);
    }
    /* the model frame: the base magnet at the origin, the clamp along +z */
    for (int j = 0; j < m->n; j++) {
        const somac_capture *c = &m->cap[j];
        ck_assert(hypot(c->yz[c->t][0], c->yz[c->t][1]) < 1e-12);
    }
    somac_validation_free(v);
    somac_measurements_free(m);
    somac_free(s);
}
END_TEST

/* Noise of sigma on the magnets only: the registration stays exact and the
 * in-plane error of each magnet has two components, so the shape error (an
 * RMSE over magnets) is close to sigma sqrt(2). */
START_TEST(noise_on_magnets)
{
    somac *s = paper();
    double sg = 0.05e-3;
    somac_measurements *m = synth(s, sg, 0, 0.01);
    double rmse;
    reg(m, &rmse);
    ck_assert(rmse < 1e-12);
    somac_validation *v;
    ck_assert_int_eq(somac_validate(s, m, &v), SOMAC_OK);
    double want = sg * sqrt(2.0);
    ck_assert_msg(v->shape.mean > 0.85 * want && v->shape.mean < 1.05 * want, "shape %g vs %g",
                  v->shape.mean, want);
    somac_validation_free(v);
    somac_measurements_free(m);
    somac_free(s);
}
END_TEST

/* Noise of sigma on the base points only: after a least-squares rigid fit of
 * three noisy points onto three noisy points (9 coordinates, 6 degrees of
 * freedom, difference variance 2 sigma^2) the residual RMSE is sigma sqrt(2). */
START_TEST(noise_on_base)
{
    somac *s = paper();
    double sg = 0.02e-3;
    somac_measurements *m = synth(s, 0, sg, 0.01);
    double rmse;
    reg(m, &rmse);
    double want = sg * sqrt(2.0);
    ck_assert_msg(rmse > 0.7 * want && rmse < 1.15 * want, "registration %g vs %g", rmse, want);
    somac_measurements_free(m);
    somac_free(s);
}
END_TEST

/* Calibration from the nominal model recovers a wrong remanence and
 * stiffness scale (and a field-angle offset) of the synthetic prototype. */
START_TEST(calibration_recovers_truth)
{
    somac *s = paper();
    for (int withoff = 0; withoff < 2; withoff++) {
        somac_synth_opts o;
        somac_synth_default(&o);
        o.ngamma = 0;
        o.trials = 1;
        o.remanence_scale = 0.9;
        o.stiffness_scale = 1.15;
        o.theta_offset = withoff ? 2 * DEG : 0;
        somac_measurements *m;
        ck_assert_int_eq(somac_synthesize(s, &o, &m), SOMAC_OK);
        double rmse;
        reg(m, &rmse);
        somac_calibration cal;
        ck_assert_msg(somac_calibrate(s, m, withoff, &cal) == SOMAC_OK, "%s", somac_errmsg(s));
        ck_assert_msg(fabs(cal.remanence_scale - 0.9) < 1e-6, "remanence %g", cal.remanence_scale);
        ck_assert_msg(fabs(cal.stiffness_scale - 1.15) < 1e-6, "stiffness %g", cal.stiffness_scale);
        ck_assert(fabs(cal.ratio - 0.9 / 1.15) < 1e-6);
        if (withoff)
            ck_assert(fabs(cal.theta_offset - 2 * DEG) < 1e-8);
        ck_assert(cal.error_before > 0.1e-3 && cal.error_after < 1e-9);
        somac_measurements_free(m);
    }
    somac_free(s);
}
END_TEST

/* a camera about 300 mm in front of the scene, centred near x = cx [mm] */
static void random_camera(gsl_rng *g, double cx, double P[12])
{
    double f = 1000 + 1000 * gsl_rng_uniform(g), a = 0.3 * (gsl_rng_uniform(g) - 0.5);
    double R[9] = {cos(a), 0, -sin(a), 0, 1, 0, sin(a), 0, cos(a)};
    double C[3] = {cx + 20 * (gsl_rng_uniform(g) - 0.5), 20 * gsl_rng_uniform(g), -300};
    double K[9] = {f, 0, 960, 0, f, 540, 0, 0, 1}, t[3];
    for (int i = 0; i < 3; i++)
        t[i] = -(R[3 * i] * C[0] + R[3 * i + 1] * C[1] + R[3 * i + 2] * C[2]);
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

/* Noise-free projections triangulate exactly; pixel noise shows in the
 * reprojection error. */
START_TEST(triangulation)
{
    gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
    for (int rep = 0; rep < 100; rep++) {
        double P1[12], P2[12], X[3], Y[3], a[2], b[2], e;
        random_camera(g, -40, P1); /* a baseline of 60..100 mm */
        random_camera(g, 40, P2);
        for (int i = 0; i < 3; i++)
            X[i] = 60 * (gsl_rng_uniform(g) - 0.5);
        proj(P1, X, a);
        proj(P2, X, b);
        ck_assert_int_eq(somac_triangulate(P1, P2, a, b, Y, &e), SOMAC_OK);
        for (int i = 0; i < 3; i++)
            ck_assert_msg(fabs(Y[i] - X[i]) < 1e-8, "X %g vs %g", Y[i], X[i]);
        ck_assert(e < 1e-7);
        /* 0.5 px in one view: the true point already reprojects with RMS
         * sqrt(0.5^2 / 2), so the best point does no worse */
        a[1] += 0.5;
        ck_assert_int_eq(somac_triangulate(P1, P2, a, b, Y, &e), SOMAC_OK);
        ck_assert_msg(e < sqrt(0.125) + 1e-3, "reprojection %g", e);
    }
    /* a rectified pair (second camera 60 mm to the side): epipolar lines are
     * the image rows, so a 0.5 px shift across them is split between the two
     * views, 0.25 px each */
    double K[12] = {1500, 0, 960, 0, 0, 1500, 540, 0, 0, 0, 1, 0}, K2[12];
    memcpy(K2, K, sizeof K);
    K2[3] = -1500 * 60; /* P2 = K [I | -C], C = (60, 0, 0) */
    double X[3] = {5, -3, 300}, a[2], b[2], Y[3], e;
    proj(K, X, a);
    proj(K2, X, b);
    a[1] += 0.5;
    ck_assert_int_eq(somac_triangulate(K, K2, a, b, Y, &e), SOMAC_OK);
    ck_assert_msg(fabs(e - 0.25) < 0.01, "rectified reprojection %g", e);
    /* one camera twice: no depth; a point behind the cameras */
    ck_assert_int_eq(somac_triangulate(K, K, a, a, Y, &e), SOMAC_EINVAL);
    double Z[3] = {0, 0, -400};
    proj(K, Z, a);
    proj(K2, Z, b);
    ck_assert_int_eq(somac_triangulate(K, K2, a, b, Y, &e), SOMAC_EINVAL);
    gsl_rng_free(g);
}
END_TEST

static char dir[] = "/tmp/somac-validate-XXXXXX";

static const char *path_of(const char *name)
{
    static char p[256];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    return p;
}

/* Write synthetic data, read it back; and the same points through two
 * cameras as pixels, read back triangulated. */
START_TEST(files_round_trip)
{
    somac *s = paper();
    somac_measurements *m = synth(s, 0, 0, 0.01), *r, *q;
    FILE *f = fopen(path_of("m.csv"), "w");
    ck_assert_int_eq(somac_measurements_write(m, f, "synthetic\nfor a test"), SOMAC_OK);
    fclose(f);
    char msg[300];
    ck_assert_msg(somac_measurements_read(path_of("m.csv"), NULL, 0, &r, msg, sizeof msg) == 0, "%s", msg);
    ck_assert_int_eq(r->n, m->n);
    for (int j = 0; j < m->n; j++)
        for (int i = 0; i <= m->cap[j].t; i++)
            for (int k = 0; k < 3; k++)
                ck_assert(fabs(r->cap[j].magnet[i][k] - m->cap[j].magnet[i][k]) < 1e-9);
    double P[24];
    gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
    random_camera(g, -40, P);
    random_camera(g, 40, P + 12);
    f = fopen(path_of("cams.txt"), "w");
    fprintf(f, "# test cameras\nunit: mm\nP1:");
    for (int i = 0; i < 12; i++)
        fprintf(f, " %.17g", P[i]);
    fprintf(f, "\nP2:");
    for (int i = 0; i < 12; i++)
        fprintf(f, " %.17g", P[12 + i]);
    fprintf(f, "\n");
    fclose(f);
    f = fopen(path_of("px.csv"), "w");
    fprintf(f, "experiment,angle [deg],t,trial,point,u1 [px],v1 [px],u2 [px],v2 [px]\n");
    for (int j = 0; j < 20; j++) {
        const somac_capture *c = &m->cap[j];
        for (int k = 0; k < 3 + c->t + 1; k++) {
            double X[3], a[2], b[2];
            const double *Xm = k < 3 ? c->base[k] : c->magnet[k - 3];
            for (int i = 0; i < 3; i++)
                X[i] = Xm[i] * 1e3;
            proj(P, X, a);
            proj(P + 12, X, b);
            char nb[24];
            if (k < 3)
                snprintf(nb, sizeof nb, "base%d", k + 1);
            else
                snprintf(nb, sizeof nb, "%d", k - 2);
            fprintf(f, "theta,%.17g,%d,%d,%s,%.12f,%.12f,%.12f,%.12f\n", c->angle / DEG, c->t,
                    c->trial, nb, a[0], a[1], b[0], b[1]);
        }
    }
    fclose(f);
    double Q[24], unit;
    ck_assert_int_eq(somac_cameras_read(path_of("cams.txt"), Q, &unit, msg, sizeof msg), SOMAC_OK);
    ck_assert(unit == 1e-3 && Q[5] == P[5]);
    ck_assert_msg(somac_measurements_read(path_of("px.csv"), Q, unit, &q, msg, sizeof msg) == 0, "%s", msg);
    ck_assert_int_eq(q->n, 20);
    ck_assert(q->triangulated);
    for (int j = 0; j < 20; j++)
        for (int i = 0; i <= m->cap[j].t; i++)
            for (int k = 0; k < 3; k++)
                ck_assert_msg(fabs(q->cap[j].magnet[i][k] - m->cap[j].magnet[i][k]) < 1e-9,
                              "triangulated %g vs %g", q->cap[j].magnet[i][k], m->cap[j].magnet[i][k]);
    gsl_rng_free(g);
    somac_measurements_free(q);
    somac_measurements_free(r);
    somac_measurements_free(m);
    somac_free(s);
}
END_TEST

static const char HEAD[] = "experiment,angle [deg],t,trial,point,x [mm],y [mm],z [mm]\n";
#define CAPTURE(t1)                                                        \
    "theta,30,1,1,base1,0,0,-4\ntheta,30,1,1,base2,0,3,0\ntheta,30,1,1,base3,0,-3,0\n" \
    "theta,30,1,1,1,0,-1,5\n" t1

static const struct {
    const char *body, *needle;
} bad[] = {
    {CAPTURE(""), "m.csv:2: (theta 30 deg, t 1, trial 1) has no magnet 2"},
    {CAPTURE("theta,30,1,1,2,0,0,0\ntheta,30,1,1,1,0,-1,5\n"),
     "m.csv:7: duplicate magnet 1 of (theta 30 deg, t 1, trial 1), first on line 5"},
    {CAPTURE("theta,30,1,1,2,0,abc,0\n"), "m.csv:6: column 'y': 'abc' is not a number"},
    {CAPTURE("theta,30,1,1,3,0,0,0\n"), "m.csv:6: column 'point': '3' is not base1..base3 or a magnet 1..2"},
    {CAPTURE("rho,30,1,1,2,0,0,0\n"), "m.csv:6: column 'experiment': 'rho' is not theta or gamma"},
    {CAPTURE("theta,30,0,1,2,0,0,0\n"), "m.csv:6: column 't': 0 is not a segment count"},
    {CAPTURE("theta,30,1,1.5,2,0,0,0\n"), "m.csv:6: column 'trial': 1.5 is not a whole number"},
    {CAPTURE("theta,30,1,1,2,0,0\n"), "m.csv:6: 7 cells, the header has 8"},
};

START_TEST(bad_files)
{
    FILE *f = fopen(path_of("m.csv"), "w");
    fputs(HEAD, f);
    fputs(bad[_i].body, f);
    fclose(f);
    somac_measurements *m = (void *)1;
    char msg[300] = "";
    ck_assert_int_eq(somac_measurements_read(path_of("m.csv"), NULL, 0, &m, msg, sizeof msg), SOMAC_EINVAL);
    ck_assert_msg(strstr(msg, bad[_i].needle) != NULL, "case %d: '%s' lacks '%s'", _i, msg, bad[_i].needle);
    ck_assert_ptr_null(m);
}
END_TEST

START_TEST(bad_other)
{
    somac_measurements *m;
    char msg[300];
    FILE *f = fopen(path_of("m.csv"), "w");
    fputs("experiment,angle [deg],t,trial,point,x [mm],y [mm]\n", f);
    fclose(f);
    ck_assert_int_eq(somac_measurements_read(path_of("m.csv"), NULL, 0, &m, msg, sizeof msg), SOMAC_EINVAL);
    ck_assert_ptr_nonnull(strstr(msg, "missing column 'z'"));
    /* collinear base points */
    f = fopen(path_of("m.csv"), "w");
    fputs(HEAD, f);
    fputs("theta,30,1,1,base1,0,0,-4\ntheta,30,1,1,base2,0,0,3\ntheta,30,1,1,base3,0,0,-3\n"
          "theta,30,1,1,1,0,-1,5\ntheta,30,1,1,2,0,0,0\n", f);
    fclose(f);
    ck_assert_int_eq(somac_measurements_read(path_of("m.csv"), NULL, 0, &m, msg, sizeof msg), SOMAC_OK);
    double rmse;
    ck_assert_int_eq(somac_register(m, &rmse, msg, sizeof msg), SOMAC_EINVAL);
    ck_assert_ptr_nonnull(strstr(msg, "line 2: the base points of this capture are collinear"));
    somac_measurements_free(m);
    /* a length the design does not have */
    f = fopen(path_of("m.csv"), "w");
    fputs(HEAD, f);
    fputs("theta,30,7,1,base1,0,0,-4\ntheta,30,7,1,base2,0,3,0\ntheta,30,7,1,base3,0,-3,0\n", f);
    for (int i = 1; i <= 8; i++)
        fprintf(f, "theta,30,7,1,%d,0,0,%d\n", i, 5 * i);
    fclose(f);
    ck_assert_int_eq(somac_measurements_read(path_of("m.csv"), NULL, 0, &m, msg, sizeof msg), SOMAC_OK);
    ck_assert_int_eq(somac_register(m, &rmse, msg, sizeof msg), SOMAC_OK);
    somac *s = paper();
    somac_validation *v;
    ck_assert_int_eq(somac_validate(s, m, &v), SOMAC_EINVAL);
    ck_assert_ptr_nonnull(strstr(somac_errmsg(s), "line 2: t = 7 does not fit the design's 6"));
    somac_free(s);
    somac_measurements_free(m);
    ck_assert_int_eq(somac_cameras_read(path_of("nothere"), (double[24]){0}, &rmse, msg, sizeof msg), SOMAC_EINVAL);
    f = fopen(path_of("cams.txt"), "w");
    fputs("unit: mm\nP1: 1 2 3\n", f);
    fclose(f);
    ck_assert_int_eq(somac_cameras_read(path_of("cams.txt"), (double[24]){0}, &rmse, msg, sizeof msg), SOMAC_EINVAL);
    ck_assert_ptr_nonnull(strstr(msg, "cams.txt:2: P1 needs 12 numbers"));
}
END_TEST


/* Issue 8, item 9: no OK status with an infinite error. */
START_TEST(no_infinite_results)
{
    /* a camera with 9e300 in it (what "9e300-5" once parsed to) */
    double K[12] = {1500, 0, 960, 0, 0, 1500, 540, 0, 0, 0, 1, 0}, K2[12], X[3], e = 0;
    memcpy(K2, K, sizeof K);
    K2[1] = 9e300;
    K2[3] = -1500 * 60;
    double a[2] = {975, 530}, b[2] = {675, 530};
    int rc = somac_triangulate(K, K2, a, b, X, &e);
    ck_assert_msg(rc != SOMAC_OK || (isfinite(e) && isfinite(X[0])), "OK with error %g", e);
    /* captures with coordinates near 1e300 */
    somac *s = paper();
    somac_measurements *m = synth(s, 0, 0, 0.01);
    for (int k = 0; k < 3; k++)
        m->cap[5].base[k][0] = 1e300 * (k + 1);
    double rmse = 0;
    char msg[200] = "";
    rc = somac_register(m, &rmse, msg, sizeof msg);
    ck_assert_msg(rc != SOMAC_OK || isfinite(rmse), "OK with RMSE %g", rmse);
    if (rc != SOMAC_OK)
        ck_assert(strlen(msg) > 10);
    somac_measurements_free(m);
    somac_free(s);
}
END_TEST

/* Issue 8, item 11: the captures' grouping is by key, not by position --
 * the same data in reverse order give the same groups and statistics. */
START_TEST(grouping_by_key)
{
    somac *s = paper();
    somac_measurements *m = synth(s, 2e-5, 1e-5, 0.01);
    somac_measurements *r = malloc(sizeof *r);
    ck_assert_ptr_nonnull(r);
    *r = *m;
    r->cap = malloc(sizeof *r->cap * (size_t)m->n);
    ck_assert_ptr_nonnull(r->cap);
    for (int j = 0; j < m->n; j++)
        r->cap[j] = m->cap[m->n - 1 - j];
    double e1, e2;
    reg(m, &e1);
    reg(r, &e2);
    ck_assert(fabs(e1 - e2) < 1e-12 * (1 + e1));
    somac_validation *v1, *v2;
    ck_assert_int_eq(somac_validate(s, m, &v1), SOMAC_OK);
    ck_assert_int_eq(somac_validate(s, r, &v2), SOMAC_OK);
    ck_assert_int_eq(v1->ngroups, 30);
    ck_assert_int_eq(v2->ngroups, 30);
    ck_assert_int_eq(v1->npivot, v2->npivot);
    ck_assert_int_eq(v1->nsamples, v2->nsamples);
    ck_assert(fabs(v1->shape.mean - v2->shape.mean) < 1e-12);
    ck_assert(fabs(v1->sigma.mean - v2->sigma.mean) < 1e-12);
    ck_assert(fabs(v1->dmax.mean - v2->dmax.mean) < 1e-12);
    ck_assert_int_eq(v1->sigma.n, v2->sigma.n);
    /* every group (theta, t) is found in both, with the same samples */
    for (int g = 0; g < v1->ngroups; g++) {
        int found = 0;
        for (int h = 0; h < v2->ngroups; h++)
            if (v2->groups[h].theta == v1->groups[g].theta && v2->groups[h].t == v1->groups[g].t) {
                found = 1;
                ck_assert_int_eq(v2->groups[h].error.n, v1->groups[g].error.n);
                ck_assert(fabs(v2->groups[h].error.mean - v1->groups[g].error.mean) < 1e-12);
            }
        ck_assert(found);
    }
    somac_validation_free(v1);
    somac_validation_free(v2);
    somac_measurements_free(m);
    somac_measurements_free(r);
    somac_free(s);
}
END_TEST

static Suite *suite(void)
{
    Suite *s = suite_create("validate");
    TCase *tc = tcase_create("synthetic");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, noise_free_exact);
    tcase_add_test(tc, noise_on_magnets);
    tcase_add_test(tc, no_infinite_results);
    tcase_add_test(tc, grouping_by_key);
    tcase_add_test(tc, noise_on_base);
    tcase_add_test(tc, calibration_recovers_truth);
    tcase_add_test(tc, triangulation);
    tcase_add_test(tc, files_round_trip);
    tcase_add_loop_test(tc, bad_files, 0, (int)(sizeof bad / sizeof bad[0]));
    tcase_add_test(tc, bad_other);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    return test_run_in_tmpdir(suite(), dir);
}
