/* triangulate.c -- stereo cameras: the camera file and the triangulation of
 * one point from its pixels in two views (DLT, then Gauss-Newton on the
 * reprojection error). */
#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_linalg.h>

#include "measure_impl.h"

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
                somac__msg(msg, n, "%s:%d: unit: %s", path, lineno, sub);
                goto done;
            }
            have_unit = 1;
            continue;
        }
        int k = !strncmp(p, "P1:", 3) ? 0 : !strncmp(p, "P2:", 3) ? 1 : -1;
        if (k < 0) {
            somac__msg(msg, n, "%s:%d: expected 'P1:', 'P2:' or 'unit:'", path, lineno);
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
                somac__msg(msg, n, "%s:%d: P%d needs 12 numbers (3x4, row by row)", path,
                           lineno, k + 1);
                goto done;
            }
            if (*end && *end != ',' && !isspace((unsigned char)*end)) {
                p[strcspn(p, ", \t\r")] = '\0';
                somac__msg(msg, n, "%s:%d: P%d, number %d: '%s' is not a number", path,
                           lineno, k + 1, i + 1, somac_sanitize(p, sub, sizeof sub));
                goto done;
            }
            char save = *end;
            *end = '\0';
            if (somac__check_magnitude(P[12 * k + i], SOMAC_Q_NUMBER, p, sub, sizeof sub)
                || !isfinite(P[12 * k + i])) {
                somac__msg(msg, n, "%s:%d: P%d, number %d: %s", path, lineno, k + 1, i + 1,
                           sub);
                goto done;
            }
            *end = save;
            p = end;
        }
        while (*p == ',' || isspace((unsigned char)*p))
            p++;
        if (*p) {
            somac__msg(msg, n, "%s:%d: P%d has more than 12 numbers", path, lineno, k + 1);
            goto done;
        }
        have[k] = 1;
    }
    if (!have[0] || !have[1] || !have_unit) {
        somac__msg(msg, n, "%s: needs lines 'P1: ...', 'P2: ...' and 'unit: mm'", path);
        goto done;
    }
    rc = SOMAC_OK;
done:
    free(text);
    return rc;
}
