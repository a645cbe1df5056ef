/* measurements.c -- measured magnet positions: the measurement CSV (read,
 * from positions or, with cameras, from pixels triangulated by
 * triangulate.c) and its writer. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "measure_impl.h"

void somac_measurements_free(somac_measurements *m)
{
    if (m) {
        free(m->cap);
        free(m);
    }
}

const char *somac__exp_name(int e)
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
            somac__msg(msg, n, "%s: missing column '%s' (need experiment, angle [deg], t, "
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
            somac__msg(msg, n, "%s:%d: column 'experiment': '%s' is not theta or gamma", path,
                       line, somac_sanitize(e, san, sizeof san));
            goto fail;
        }
        double angle, tv, trv, v[4];
        if (somac_csv_number(c, i, col[1], SOMAC_Q_ANGLE, &angle, msg, n)
            || somac_csv_number(c, i, col[2], SOMAC_Q_NUMBER, &tv, msg, n)
            || somac_csv_number(c, i, col[3], SOMAC_Q_NUMBER, &trv, msg, n))
            goto fail;
        /* the angles the model takes: forward shapes -360..360 deg (somac_shape_state),
         * advancement 0..180 deg (somac_advance_gamma) */
        if (ex == SOMAC_EXP_SHAPE ? !(fabs(angle) <= 2.0 * M_PI) : !(angle >= 0.0 && angle <= M_PI)) {
            somac__msg(msg, n, "%s:%d: column 'angle': %g deg is outside %s deg for a %s trial",
                       path, line, angle * 180 / M_PI, ex == SOMAC_EXP_SHAPE ? "-360..360" : "0..180",
                       somac__exp_name(ex));
            goto fail;
        }
        if (tv != floor(tv) || tv < 1 || tv > SOMAC_MAX_SEGMENTS) {
            somac__msg(msg, n, "%s:%d: column 't': %g is not a segment count in 1..%d", path,
                       line, tv, SOMAC_MAX_SEGMENTS);
            goto fail;
        }
        if (trv != floor(trv) || fabs(trv) > 1e9) {
            somac__msg(msg, n, "%s:%d: column 'trial': %g is not a whole number", path, line, trv);
            goto fail;
        }
        int t = (int)tv, trial = (int)trv;
        int k = point_index(somac_csv_cell(c, i, col[4]), t);
        if (k < 0) {
            somac__msg(msg, n, "%s:%d: column 'point': '%s' is not base1..base3 or a magnet "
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
                somac__msg(msg, n, "%s:%d: the point cannot be triangulated (behind a camera, "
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
            somac__msg(msg, n, "%s:%d: duplicate %s of (%s %g deg, t %d, trial %d), first on "
                       "line %d", path, line, point_name(k, nb), somac__exp_name(ex),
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
                somac__msg(msg, n, "%s:%d: (%s %g deg, t %d, trial %d) has no %s", path,
                           p->line, somac__exp_name(p->experiment), p->angle * 180 / M_PI, p->t,
                           p->trial, point_name(k, nb));
                goto fail;
            }
    }
    if (m->n == 0) {
        somac__msg(msg, n, "%s: no measurements", path);
        goto fail;
    }
    free(seen);
    somac__index_free(&ix);
    somac_csv_free(c);
    *out = m;
    return SOMAC_OK;
fail:
    if (rc == SOMAC_ENOMEM)
        somac__msg(msg, n, "%s: out of memory", path);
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
            fprintf(f, "%s,%.10g,%d,%d,%s,%.6f,%.6f,%.6f\n", somac__exp_name(p->experiment),
                    p->angle * 180 / M_PI, p->t, p->trial, nb, X[0] * 1e3, X[1] * 1e3, X[2] * 1e3);
        }
    }
    return ferror(f) ? SOMAC_EINVAL : SOMAC_OK;
}
