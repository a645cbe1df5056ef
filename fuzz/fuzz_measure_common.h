/* fuzz_measure_common.h -- the validate pipeline on a fuzzed measurement
 * file: read (somac_measurements_read), write back, register, validate, as
 * `somac validate` does.  Shared by fuzz_measure.c (x, y, z columns) and
 * fuzz_pixels.c (u1, v1, u2, v2 columns, triangulated). */
#ifndef SOMAC_FUZZ_MEASURE_COMMON_H
#define SOMAC_FUZZ_MEASURE_COMMON_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "somac.h"
#include "fuzz.h"

/* Returns 0; aborts through FUZZ_CHECK on a broken contract. */
static int fuzz_measure_one(const uint8_t *data, size_t size, const double *cameras,
                            double unit)
{
    static somac *s;      /* the paper's design, made once */
    static FILE *devnull;
    if (!s) {
        somac_design d;
        somac_design_default(&d);
        s = somac_create(&d);
        devnull = fopen("/dev/null", "w");
        FUZZ_CHECK(s && devnull && somac_status_of(s) == SOMAC_OK);
    }
    const char *path = fuzz_file(data, size);
    somac_measurements *m = (somac_measurements *)&m; /* must be reset to NULL */
    char msg[FUZZ_MSG];
    fuzz_msg_reset(msg, sizeof msg);
    int rc = somac_measurements_read(path, cameras, unit, &m, msg, sizeof msg);
    FUZZ_CHECK(rc == SOMAC_OK || rc == SOMAC_EINVAL);
    if (rc) {
        fuzz_msg_check(msg, sizeof msg);
        FUZZ_CHECK(m == NULL);
        return 0;
    }
    FUZZ_CHECK(m->n >= 1 && m->triangulated == (cameras != NULL));
    for (int j = 0; j < m->n; j++) {
        const somac_capture *c = &m->cap[j];
        FUZZ_CHECK(c->experiment == SOMAC_EXP_SHAPE || c->experiment == SOMAC_EXP_PIVOT);
        FUZZ_CHECK(c->t >= 1 && c->t <= SOMAC_MAX_SEGMENTS && c->line >= 2);
        FUZZ_CHECK(!isnan(c->angle));
        for (int k = 0; k < 3; k++)
            for (int q = 0; q < 3; q++)
                FUZZ_CHECK(!isnan(c->base[k][q]));
        for (int k = 0; k <= c->t; k++)
            for (int q = 0; q < 3; q++)
                FUZZ_CHECK(!isnan(c->magnet[k][q]));
    }
    FUZZ_CHECK(somac_measurements_write(m, devnull, "fuzz\ncomment") == SOMAC_OK);
    double rmse = -1;
    fuzz_msg_reset(msg, sizeof msg);
    rc = somac_register(m, &rmse, msg, sizeof msg);
    if (rc) {
        fuzz_msg_check(msg, sizeof msg);
    } else {
        FUZZ_CHECK(!(rmse < 0));
        if (fuzz_strict("finite")) /* issue 8: OK with a NaN or inf RMSE for huge coordinates */
            FUZZ_CHECK(isfinite(rmse));
        somac_validation *v = NULL;
        rc = somac_validate(s, m, &v);
        if (rc) {
            FUZZ_CHECK(v == NULL && somac_errmsg(s) && *somac_errmsg(s));
        } else {
            FUZZ_CHECK(v != NULL);
            somac_validation_free(v);
        }
    }
    somac_measurements_free(m);
    return 0;
}

#endif
