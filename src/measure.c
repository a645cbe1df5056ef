/* measure.c -- measured magnet positions: the measurement CSV, stereo
 * cameras and linear triangulation, and synthetic measurements made from the
 * model (for tests and the shipped example). */
#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_linalg.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "somac_internal.h"

void somac_measurements_free(somac_measurements *m)
{
    if (m) {
        free(m->cap);
        free(m);
    }
}

/* ---- an index of captures by key ---------------------------------------- */

int somac__index_init(somac__index *ix, int n)
{
    size_t cap = 16;
    while (cap < 2 * (size_t)(n > 0 ? n : 1))
        cap *= 2;
    ix->mask = cap - 1;
    ix->key = malloc(cap * sizeof *ix->key);
    ix->val = malloc(cap * sizeof *ix->val);
    if (!ix->key || !ix->val) {
        somac__index_free(ix);
        return SOMAC_ENOMEM;
    }
    for (size_t i = 0; i < cap; i++)
        ix->val[i] = -1;
    return SOMAC_OK;
}

void somac__index_free(somac__index *ix)
{
    free(ix->key);
    free(ix->val);
    ix->key = NULL;
    ix->val = NULL;
}

static size_t key_hash(const somac__ckey *k)
{
    double a = k->angle + 0.0; /* -0 and +0 alike */
    unsigned long long bits;
    memcpy(&bits, &a, sizeof bits);
    unsigned long long h = bits * 0x9e3779b97f4a7c15ull;
    h ^= ((unsigned long long)(unsigned)k->experiment << 40) ^ ((unsigned long long)(unsigned)k->t << 20)
         ^ (unsigned long long)(unsigned)k->trial;
    h *= 0xff51afd7ed558ccdull;
    return (size_t)(h ^ (h >> 29));
}

int somac__index_get(somac__index *ix, const somac__ckey *k, int insert)
{
    for (size_t i = key_hash(k) & ix->mask;; i = (i + 1) & ix->mask) {
        if (ix->val[i] < 0) {
            if (insert < 0)
                return -1;
            ix->key[i] = *k;
            return ix->val[i] = insert;
        }
        const somac__ckey *q = &ix->key[i];
        if (q->experiment == k->experiment && q->angle == k->angle && q->t == k->t
            && q->trial == k->trial)
            return ix->val[i];
    }
}

/* ---- triangulation ------------------------------------------------------ */

static void project(const double P[12], const double X[3], double uv[2])
{
    double w = P[8] * X[0] + P[9] * X[1] + P[10] * X[2] + P[11];
    uv[0] = (P[0] * X[0] + P[1] * X[1] + P[2] * X[2] + P[3]) / w;
    uv[1] = (P[4] * X[0] + P[5] * X[1] + P[6] * X[2] + P[7]) / w;
}

/* squared reprojection error in both views */
static double reproj_sse(const double *const P[2], const double *const uv[2], const double X[3])
{
    double e = 0, q[2];
    for (int c = 0; c < 2; c++) {
        project(P[c], X, q);
        e += (q[0] - uv[c][0]) * (q[0] - uv[c][0]) + (q[1] - uv[c][1]) * (q[1] - uv[c][1]);
    }
    return isfinite(e) ? e : HUGE_VAL;
}

int somac_triangulate(const double P1[12], const double P2[12], const double uv1[2],
                      const double uv2[2], double X[3], double *reproj)
{
    /* rows u P_3 - P_1 and v P_3 - P_2 of both cameras: A X~ = 0 (DLT) */
    double A[16], V[16], S[4], work[4];
    const double *P[2] = {P1, P2}, *uv[2] = {uv1, uv2};
    for (int c = 0; c < 2; c++)
        for (int k = 0; k < 2; k++)
            for (int j = 0; j < 4; j++)
                A[(2 * c + k) * 4 + j] = uv[c][k] * P[c][8 + j] - P[c][4 * k + j];
    /* scale rows for conditioning */
    for (int r = 0; r < 4; r++) {
        double nr = 0;
        for (int j = 0; j < 4; j++)
            nr += A[r * 4 + j] * A[r * 4 + j];
        nr = sqrt(nr);
        if (!(nr > 0))
            return SOMAC_EINVAL;
        for (int j = 0; j < 4; j++)
            A[r * 4 + j] /= nr;
    }
    gsl_matrix_view a = gsl_matrix_view_array(A, 4, 4), v = gsl_matrix_view_array(V, 4, 4);
    gsl_vector_view sv = gsl_vector_view_array(S, 4), wv = gsl_vector_view_array(work, 4);
    if (gsl_linalg_SV_decomp(&a.matrix, &v.matrix, &sv.vector, &wv.vector))
        return SOMAC_EINVAL;
    double w = V[3 * 4 + 3]; /* last column: smallest singular value */
    if (!(fabs(w) > 1e-300))
        return SOMAC_EINVAL; /* point at infinity */
    for (int i = 0; i < 3; i++)
        X[i] = V[i * 4 + 3] / w;
    /* DLT minimises an algebraic error; a few Gauss-Newton steps on the
     * reprojection error give the maximum-likelihood point under pixel noise */
    for (int it = 0; it < 20; it++) {
        double JtJ[9] = {0}, Jtr[3] = {0}, dx[3];
        for (int c = 0; c < 2; c++) {
            const double *M = P[c];
            double wc = M[8] * X[0] + M[9] * X[1] + M[10] * X[2] + M[11], q[2];
            if (!(fabs(wc) > 1e-300))
                return SOMAC_EINVAL;
            project(M, X, q);
            for (int k = 0; k < 2; k++) {
                double J[3], r = q[k] - uv[c][k];
                for (int j = 0; j < 3; j++)
                    J[j] = (M[4 * k + j] - q[k] * M[8 + j]) / wc;
                for (int a2 = 0; a2 < 3; a2++) {
                    Jtr[a2] += J[a2] * r;
                    for (int b2 = 0; b2 < 3; b2++)
                        JtJ[3 * a2 + b2] += J[a2] * J[b2];
                }
            }
        }
        if (somac__dense_solve(3, JtJ, Jtr, dx) != 0)
            break; /* keep the point we have */
        /* dense_solve gives dx = -(J^T J)^-1 J^T r: step, halved until better */
        double e0 = reproj_sse((const double *const *)P, (const double *const *)uv, X), lam = 1, Xt[3];
        for (; lam > 1e-6; lam *= 0.5) {
            for (int j = 0; j < 3; j++)
                Xt[j] = X[j] + lam * dx[j];
            if (reproj_sse((const double *const *)P, (const double *const *)uv, Xt) < e0)
                break;
        }
        if (lam <= 1e-6)
            break; /* no descent: at the minimum */
        double big = 0, size = 0;
        for (int j = 0; j < 3; j++) {
            big = fmax(big, fabs(Xt[j] - X[j]));
            size = fmax(size, fabs(Xt[j]));
            X[j] = Xt[j];
        }
        if (big <= 1e-13 * (1 + size))
            break;
    }
    /* in front of both cameras, and seen from two directions: the camera
     * centres C = -M^-1 p4 of P = [M | p4] and the angle between the rays */
    double ray[2][3];
    for (int c = 0; c < 2; c++) {
        const double *M = P[c];
        double A3[9], b3[3], C[3];
        if (M[8] * X[0] + M[9] * X[1] + M[10] * X[2] + M[11] <= 0)
            return SOMAC_EINVAL; /* behind the camera */
        for (int i = 0; i < 3; i++) {
            for (int j = 0; j < 3; j++)
                A3[3 * i + j] = M[4 * i + j];
            b3[i] = M[4 * i + 3];
        }
        if (somac__dense_solve(3, A3, b3, C) != 0)
            return SOMAC_EINVAL;
        for (int i = 0; i < 3; i++)
            ray[c][i] = X[i] - C[i];
    }
    double cr[3];
    somac__cross(ray[0], ray[1], cr);
    double sn = sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]);
    double n0 = sqrt(ray[0][0] * ray[0][0] + ray[0][1] * ray[0][1] + ray[0][2] * ray[0][2]);
    double n1 = sqrt(ray[1][0] * ray[1][0] + ray[1][1] * ray[1][1] + ray[1][2] * ray[1][2]);
    if (!(sn > 1.7e-4 * n0 * n1)) /* under 0.01 deg */
        return SOMAC_EINVAL;
    *reproj = sqrt(reproj_sse((const double *const *)P, (const double *const *)uv, X) / 2);
    /* reproj_sse() gives HUGE_VAL for an overflow: no result, not an inf error */
    return isfinite(X[0]) && isfinite(X[1]) && isfinite(X[2]) && isfinite(*reproj)
           ? SOMAC_OK : SOMAC_EINVAL;
}

int somac_cameras_read(const char *path, double P[24], double *unit, char *msg, size_t n)
{
    char *text, *cur, *line;
    size_t size;
    int rc = somac__text_read(path, "camera file", SOMAC_INI_MAX_BYTES, &text, &size, msg, n);
    if (rc)
        return rc;
    int have[2] = {0, 0}, lineno = 0, have_unit = 0;
    rc = SOMAC_EINVAL;
    *unit = 1e-3;
    cur = text;
    while ((line = somac__text_line(&cur))) {
        lineno++;
        char *p = line;
        while (isspace((unsigned char)*p))
            p++;
        if (!*p || *p == '#')
            continue;
        if (!strncmp(p, "unit:", 5)) {
            char sub[400];
            char txt[64];
            snprintf(txt, sizeof txt, "1 %s", p + 5);
            txt[strcspn(txt, "\r\n")] = '\0';
            if (somac_parse_quantity(txt, SOMAC_Q_LENGTH, unit, sub, sizeof sub)) {
                if (msg && n)
                    snprintf(msg, n, "%s:%d: unit: %s", path, lineno, sub);
                goto done;
            }
            have_unit = 1;
            continue;
        }
        int k = !strncmp(p, "P1:", 3) ? 0 : !strncmp(p, "P2:", 3) ? 1 : -1;
        if (k < 0) {
            if (msg && n)
                snprintf(msg, n, "%s:%d: expected 'P1:', 'P2:' or 'unit:'", path, lineno);
            goto done;
        }
        p += 3;
        for (int i = 0; i < 12; i++) {
            char *end, sub[400];
            while (*p == ',' || isspace((unsigned char)*p))
                p++;
            P[12 * k + i] = strtod(p, &end);
            /* numbers end at a comma, a blank or the line's end: "9e300-5" is
             * one bad cell, not two numbers */
            if (end == p) {
                if (msg && n)
                    snprintf(msg, n, "%s:%d: P%d needs 12 numbers (3x4, row by row)", path,
                             lineno, k + 1);
                goto done;
            }
            if (*end && *end != ',' && !isspace((unsigned char)*end)) {
                p[strcspn(p, ", \t\r")] = '\0';
                if (msg && n)
                    snprintf(msg, n, "%s:%d: P%d, number %d: '%s' is not a number", path,
                             lineno, k + 1, i + 1, somac_sanitize(p, sub, sizeof sub));
                goto done;
            }
            char save = *end;
            *end = '\0';
            if (somac__check_magnitude(P[12 * k + i], SOMAC_Q_NUMBER, p, sub, sizeof sub)
                || !isfinite(P[12 * k + i])) {
                if (msg && n)
                    snprintf(msg, n, "%s:%d: P%d, number %d: %s", path, lineno, k + 1, i + 1,
                             sub);
                goto done;
            }
            *end = save;
            p = end;
        }
        while (*p == ',' || isspace((unsigned char)*p))
            p++;
        if (*p) {
            if (msg && n)
                snprintf(msg, n, "%s:%d: P%d has more than 12 numbers", path, lineno, k + 1);
            goto done;
        }
        have[k] = 1;
    }
    if (!have[0] || !have[1] || !have_unit) {
        if (msg && n)
            snprintf(msg, n, "%s: needs lines 'P1: ...', 'P2: ...' and 'unit: mm'", path);
        goto done;
    }
    rc = SOMAC_OK;
done:
    free(text);
    return rc;
}

/* ---- reading -------------------------------------------------------------- */

static const char *exp_name(int e)
{
    return e == SOMAC_EXP_SHAPE ? "theta" : "gamma";
}

static int point_index(const char *p, int t)
{
    if (!strcmp(p, "base1")) return 0;
    if (!strcmp(p, "base2")) return 1;
    if (!strcmp(p, "base3")) return 2;
    char *end;
    long k = strtol(p, &end, 10);
    if (*end || end == p || k < 1 || k > t + 1)
        return -1;
    return 2 + (int)k;
}

static const char *point_name(int k, char *buf)
{
    if (k < 3)
        sprintf(buf, "base%d", k + 1);
    else
        sprintf(buf, "magnet %d", k - 2);
    return buf;
}

#define MAXPTS (3 + SOMAC_MAX_SEGMENTS + 1)

int somac_measurements_read(const char *path, const double *cameras, double unit,
                            somac_measurements **out, char *msg, size_t n)
{
    *out = NULL;
    somac_csv *c;
    int rc = somac_csv_read(path, &c, msg, n);
    if (rc)
        return rc;
    const char *need[9] = {"experiment", "angle", "t", "trial", "point", "x", "y", "z", NULL};
    if (cameras) {
        need[5] = "u1";
        need[6] = "v1";
        need[7] = "u2";
        need[8] = "v2";
    }
    int col[9], ncol = cameras ? 9 : 8;
    for (int k = 0; k < ncol; k++)
        if ((col[k] = somac_csv_find(c, need[k])) < 0) {
            if (msg && n)
                snprintf(msg, n, "%s: missing column '%s' (need experiment, angle [deg], t, "
                         "trial, point, %s)", path, need[k],
                         cameras ? "u1, v1, u2, v2 [px]" : "x, y, z [mm]");
            somac_csv_free(c);
            return SOMAC_EINVAL;
        }
    int rows = somac_csv_rows(c);
    somac__index ix = {0};
    somac_measurements *m = calloc(1, sizeof *m);
    int (*seen)[MAXPTS] = calloc(rows ? (size_t)rows : 1, sizeof *seen);
    if (m)
        m->cap = calloc(rows ? (size_t)rows : 1, sizeof *m->cap);
    rc = SOMAC_ENOMEM;
    if (!m || !m->cap || !seen || somac__index_init(&ix, rows))
        goto fail;
    m->triangulated = cameras != NULL;
    rc = SOMAC_EINVAL;
    for (int i = 0; i < rows; i++) {
        int line = somac_csv_line(c, i);
        const char *e = somac_csv_cell(c, i, col[0]);
        int ex = !strcmp(e, "theta") ? SOMAC_EXP_SHAPE : !strcmp(e, "gamma") ? SOMAC_EXP_PIVOT : -1;
        char san[SOMAC_SANITIZE_MAX];
        if (ex < 0) {
            if (msg && n)
                snprintf(msg, n, "%s:%d: column 'experiment': '%s' is not theta or gamma", path,
                         line, somac_sanitize(e, san, sizeof san));
            goto fail;
        }
        double angle, tv, trv, v[4];
        if (somac_csv_number(c, i, col[1], SOMAC_Q_ANGLE, &angle, msg, n)
            || somac_csv_number(c, i, col[2], SOMAC_Q_NUMBER, &tv, msg, n)
            || somac_csv_number(c, i, col[3], SOMAC_Q_NUMBER, &trv, msg, n))
            goto fail;
        /* the angles the model takes: forward shapes -360..360 deg (somac_shape),
         * advancement 0..180 deg (somac_advance_gamma) */
        if (ex == SOMAC_EXP_SHAPE ? !(fabs(angle) <= 2.0 * M_PI) : !(angle >= 0.0 && angle <= M_PI)) {
            if (msg && n)
                snprintf(msg, n, "%s:%d: column 'angle': %g deg is outside %s deg for a %s trial",
                         path, line, angle * 180 / M_PI, ex == SOMAC_EXP_SHAPE ? "-360..360" : "0..180",
                         exp_name(ex));
            goto fail;
        }
        if (tv != floor(tv) || tv < 1 || tv > SOMAC_MAX_SEGMENTS) {
            if (msg && n)
                snprintf(msg, n, "%s:%d: column 't': %g is not a segment count in 1..%d", path,
                         line, tv, SOMAC_MAX_SEGMENTS);
            goto fail;
        }
        if (trv != floor(trv) || fabs(trv) > 1e9) {
            if (msg && n)
                snprintf(msg, n, "%s:%d: column 'trial': %g is not a whole number", path, line, trv);
            goto fail;
        }
        int t = (int)tv, trial = (int)trv;
        int k = point_index(somac_csv_cell(c, i, col[4]), t);
        if (k < 0) {
            if (msg && n)
                snprintf(msg, n, "%s:%d: column 'point': '%s' is not base1..base3 or a magnet "
                         "1..%d", path, line, somac_sanitize(somac_csv_cell(c, i, col[4]), san, sizeof san),
                         t + 1);
            goto fail;
        }
        for (int q = 0; q < ncol - 5; q++)
            if (somac_csv_number(c, i, col[5 + q], cameras ? SOMAC_Q_PIXEL : SOMAC_Q_LENGTH, &v[q],
                                 msg, n))
                goto fail;
        double X[3], rep = 0;
        if (cameras) {
            if (somac_triangulate(cameras, cameras + 12, v, v + 2, X, &rep)) {
                if (msg && n)
                    snprintf(msg, n, "%s:%d: the point cannot be triangulated (behind a camera, "
                             "or the two rays are nearly parallel)", path, line);
                goto fail;
            }
            for (int q = 0; q < 3; q++)
                X[q] *= unit;
        } else {
            memcpy(X, v, sizeof X);
        }
        somac__ckey key = {ex, angle, t, trial};
        int ci = somac__index_get(&ix, &key, m->n);
        if (ci == m->n) {
            m->n++;
            somac_capture *p = &m->cap[ci];
            p->experiment = ex;
            p->angle = angle;
            p->t = t;
            p->trial = trial;
            p->line = line;
        }
        somac_capture *p = &m->cap[ci];
        if (seen[ci][k]) {
            char nb[32];
            if (msg && n)
                snprintf(msg, n, "%s:%d: duplicate %s of (%s %g deg, t %d, trial %d), first on "
                         "line %d", path, line, point_name(k, nb), exp_name(ex),
                         angle * 180 / M_PI, t, trial, seen[ci][k]);
            goto fail;
        }
        seen[ci][k] = line;
        double *dst = k < 3 ? p->base[k] : p->magnet[k - 3];
        memcpy(dst, X, sizeof X);
        p->reproj[k] = rep;
    }
    for (int j = 0; j < m->n; j++) {
        const somac_capture *p = &m->cap[j];
        for (int k = 0; k < 3 + p->t + 1; k++)
            if (!seen[j][k]) {
                char nb[32];
                if (msg && n)
                    snprintf(msg, n, "%s:%d: (%s %g deg, t %d, trial %d) has no %s", path,
                             p->line, exp_name(p->experiment), p->angle * 180 / M_PI, p->t,
                             p->trial, point_name(k, nb));
                goto fail;
            }
    }
    if (m->n == 0) {
        if (msg && n)
            snprintf(msg, n, "%s: no measurements", path);
        goto fail;
    }
    free(seen);
    somac__index_free(&ix);
    somac_csv_free(c);
    *out = m;
    return SOMAC_OK;
fail:
    if (rc == SOMAC_ENOMEM && msg && n)
        snprintf(msg, n, "%s: out of memory", path);
    free(seen);
    somac__index_free(&ix);
    somac_measurements_free(m);
    somac_csv_free(c);
    return rc;
}

int somac_measurements_write(const somac_measurements *m, FILE *f, const char *comment)
{
    if (comment)
        for (const char *p = comment; *p;) {
            const char *e = strchr(p, '\n');
            int len = e ? (int)(e - p) : (int)strlen(p);
            fprintf(f, "# %.*s\n", len, p);
            p += len + (e != NULL);
        }
    fprintf(f, "experiment,angle [deg],t,trial,point,x [mm],y [mm],z [mm]\n");
    for (int j = 0; j < m->n; j++) {
        const somac_capture *p = &m->cap[j];
        for (int k = 0; k < 3 + p->t + 1; k++) {
            const double *X = k < 3 ? p->base[k] : p->magnet[k - 3];
            char nb[16];
            if (k < 3)
                sprintf(nb, "base%d", k + 1);
            else
                sprintf(nb, "%d", k - 2);
            fprintf(f, "%s,%.10g,%d,%d,%s,%.6f,%.6f,%.6f\n", exp_name(p->experiment),
                    p->angle * 180 / M_PI, p->t, p->trial, nb, X[0] * 1e3, X[1] * 1e3, X[2] * 1e3);
        }
    }
    return ferror(f) ? SOMAC_EINVAL : SOMAC_OK;
}

/* ---- synthesis ------------------------------------------------------------ */

void somac_synth_default(somac_synth_opts *o)
{
    memset(o, 0, sizeof *o);
    o->ntheta = 6;
    o->ngamma = 6;
    for (int i = 0; i < 6; i++)
        o->theta[i] = o->gamma[i] = (i + 1) * 30.0 * M_PI / 180.0;
    o->trials = 5;
    o->noise = 0.0;
    o->remanence_scale = 1.0;
    o->stiffness_scale = 1.0;
    o->jitter = 0.0;
    o->seed = 1;
}

/* rotation matrix for axis-angle */
static void axis_angle(const double u[3], double a, double R[9])
{
    double c = cos(a), s = sin(a), C = 1 - c, x = u[0], y = u[1], z = u[2];
    double r[9] = {c + x * x * C,     x * y * C - z * s, x * z * C + y * s,
                   y * x * C + z * s, c + y * y * C,     y * z * C - x * s,
                   z * x * C - y * s, z * y * C + x * s, c + z * z * C};
    memcpy(R, r, sizeof r);
}

static void random_rotation(gsl_rng *g, double amax, double R[9])
{
    double u[3];
    gsl_ran_dir_3d(g, &u[0], &u[1], &u[2]);
    axis_angle(u, amax * gsl_rng_uniform(g), R);
}

static void mul33(const double A[9], const double B[9], double C[9])
{
    double T[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            T[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
    memcpy(C, T, sizeof T);
}

/* model frame (x, y, z) -> measurement frame, plus noise */
static void place(gsl_rng *g, const double R[9], const double tr[3], double noise,
                  const double Xm[3], double X[3])
{
    for (int i = 0; i < 3; i++)
        X[i] = R[3 * i] * Xm[0] + R[3 * i + 1] * Xm[1] + R[3 * i + 2] * Xm[2] + tr[i]
               + (noise > 0 ? gsl_ran_gaussian(g, noise) : 0.0);
}

int somac_synthesize(somac *s, const somac_synth_opts *o, somac_measurements **out)
{
    *out = NULL;
    if (!s->valid)
        return SOMAC_EINVAL;
    int N = s->d.segments, rc;
    if (o->trials < 1 || o->ntheta < 0 || o->ntheta > 16 || o->ngamma < 0 || o->ngamma > 16
        || !(o->noise >= 0) || !(o->noise_base >= 0) || !(o->remanence_scale > 0)
        || !(o->stiffness_scale > 0))
        return somac__fail(s, SOMAC_EINVAL, "synthesis options out of range");
    double kb[SOMAC_MAX_SEGMENTS];
    if ((rc = somac_stiffness(s, kb)))
        return rc;
    /* the truth: the prototype's remanence and springs, the real field angle */
    somac_design td = s->d;
    td.remanence *= o->remanence_scale;
    td.n_stiffness = N;
    for (int i = 0; i < N; i++)
        td.stiffness[i] = kb[i] * o->stiffness_scale;
    somac *truth = somac_create(&td);
    int total = (o->ntheta + o->ngamma) * o->trials * (N - 1);
    somac_measurements *m = calloc(1, sizeof *m);
    gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
    somac_advance *adv = malloc(sizeof *adv);
    if (m)
        m->cap = calloc(total ? (size_t)total : 1, sizeof *m->cap);
    rc = SOMAC_ENOMEM;
    if (!truth || !m || !m->cap || !g || !adv)
        goto fail;
    if (somac_status_of(truth) != SOMAC_OK) {
        rc = somac__fail(s, SOMAC_EINVAL, "synthesis: %s", somac_errmsg(truth));
        goto fail;
    }
    gsl_rng_set(g, o->seed);
    const double base[3][3] = {{0, 0, -4e-3}, {0, 3e-3, 0}, {0, -3e-3, 0}};
    for (int ex = 0; ex < 2; ex++) {
        int na = ex == SOMAC_EXP_SHAPE ? o->ntheta : o->ngamma;
        for (int a = 0; a < na; a++) {
            double angle = ex == SOMAC_EXP_SHAPE ? o->theta[a] : o->gamma[a];
            if (ex == SOMAC_EXP_PIVOT && (rc = somac_advance_gamma(s, angle, adv))) {
                somac__fail(s, rc, "synthesis: advance at %g deg did not converge",
                            angle * 180 / M_PI);
                goto fail;
            }
            for (int trial = 1; trial <= o->trials; trial++) {
                /* one camera pose per group, jittered per capture */
                double R0[9], t0[3];
                random_rotation(g, M_PI, R0);
                for (int i = 0; i < 3; i++)
                    t0[i] = 0.1 * (gsl_rng_uniform(g) - 0.5);
                for (int t = 2; t <= N; t++) {
                    somac_state st;
                    if (ex == SOMAC_EXP_SHAPE) {
                        rc = somac_shape(truth, angle + o->theta_offset, t, &st);
                    } else {
                        /* open loop: the nominal schedule theta, the real chain;
                         * its state is the equilibrium next to the nominal one */
                        const somac_state *nom = &adv->state[t - 2];
                        somac__problem p = {.s = truth, .kind = SOMAC__FORWARD, .t = t,
                                            .kb = truth->kb,
                                            .theta = nom->theta + o->theta_offset};
                        double x[SOMAC__NMAX];
                        memcpy(x, nom->alpha, sizeof(double) * (size_t)t);
                        rc = somac__solve_state(&p, x, &st);
                    }
                    if (rc) {
                        somac__fail(s, rc, "synthesis: no equilibrium at %s %g deg, t %d",
                                    exp_name(ex), angle * 180 / M_PI, t);
                        goto fail;
                    }
                    double Rj[9], R[9], tr[3];
                    random_rotation(g, o->jitter, Rj);
                    mul33(R0, Rj, R);
                    for (int i = 0; i < 3; i++)
                        tr[i] = t0[i] + o->jitter * (gsl_rng_uniform(g) - 0.5);
                    somac_capture *c = &m->cap[m->n++];
                    c->experiment = ex;
                    c->angle = angle;
                    c->t = t;
                    c->trial = trial;
                    for (int k = 0; k < 3; k++)
                        place(g, R, tr, o->noise_base, base[k], c->base[k]);
                    for (int i = 0; i <= t; i++) {
                        double Xm[3] = {0, st.pos[i][0], st.pos[i][1]};
                        place(g, R, tr, o->noise, Xm, c->magnet[i]);
                    }
                }
            }
        }
    }
    free(adv);
    gsl_rng_free(g);
    somac_free(truth);
    *out = m;
    return somac__ok(s);
fail:
    if (rc == SOMAC_ENOMEM)
        somac__fail(s, rc, "out of memory");
    free(adv);
    gsl_rng_free(g);
    somac_free(truth);
    somac_measurements_free(m);
    return rc;
}
