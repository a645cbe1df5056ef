/* sweep_csv.c -- a sweep as CSV: one row per case, display units in the
 * header ("field.strength [mT]"), empty numbers and the status for a case
 * without a result. */
#include <math.h>
#include <stdio.h>

#include "io/io_impl.h"
#include "analysis_impl.h"

/* Numbers print as %.12g, the format of the shipped data and the tests.
 * Building with SOMAC__CSV_EXACT=1 switches to the shortest decimal that
 * reads back bit for bit (util/numfmt.c); that changes the CSV text (the
 * expected outputs would need regenerating), so it is off. */
#ifndef SOMAC__CSV_EXACT
#define SOMAC__CSV_EXACT 0
#endif
static void put_num(FILE *f, double v, const char *after)
{
#if SOMAC__CSV_EXACT
    char buf[SOMAC__FMT_DOUBLE_MAX];
    somac__fmt_double(buf, sizeof buf, v);
    fputs(buf, f);
    fputs(after, f);
#else
    fprintf(f, "%.12g%s", v, after);
#endif
}

/* display unit and scale of a swept key */
static void axis_unit(const somac_axis *ax, const char **unit, double *scale)
{
    if (ax->key < 0) {
        *unit = "deg";
        *scale = 180.0 / M_PI;
    } else {
        *unit = somac__keys[ax->key].unit;
        *scale = somac__keys[ax->key].scale;
    }
}

int somac_sweep_write_csv(const somac_sweep *sw, FILE *f)
{
    const char *u[2];
    double sc[2];
    for (int a = 0; a < sw->naxes; a++) {
        axis_unit(&sw->axis[a], &u[a], &sc[a]);
        fprintf(f, "%s [%s],", sw->axis[a].name, u[a]);
    }
    fprintf(f, "gamma [deg],sigma [mm],dmax [mm],shape_error [mm],status\n");
    for (int i = 0; i < sw->ncases; i++) {
        const somac_sweep_case *c = &sw->cases[i];
        for (int a = 0; a < sw->naxes; a++)
            put_num(f, c->value[a] * sc[a], ",");
        put_num(f, c->gamma * 180.0 / M_PI, ",");
        if (c->status == SOMAC_OK && isfinite(c->shape_error)) {
            put_num(f, c->sigma * 1e3, ",");
            put_num(f, c->dmax * 1e3, ",");
            put_num(f, c->shape_error * 1e3, ",ok\n");
        } else if (c->status == SOMAC_OK) { /* no standard shape at this gamma (or another N) */
            put_num(f, c->sigma * 1e3, ",");
            put_num(f, c->dmax * 1e3, ",-,ok\n");
        } else if (c->reason >= 0 && c->reason < sw->nreasons) {
            /* the reason, quoted as CSV (RFC 4180) */
            fprintf(f, ",,,\"%s: ", somac_strerror(c->status));
            for (const char *p = sw->reasons[c->reason]; *p; p++)
                fputs(*p == '"' ? "\"\"" : (char[2]){*p, 0}, f);
            fputs("\"\n", f);
        } else
            fprintf(f, ",,,%s\n", somac_strerror(c->status));
    }
    return ferror(f) ? SOMAC_EINVAL : SOMAC_OK;
}
