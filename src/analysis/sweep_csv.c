/* sweep_csv.c -- a sweep as CSV: one row per case, display units in the
 * header ("field.strength [mT]"), empty numbers and the status for a case
 * without a result. */
#include <math.h>
#include <stdio.h>

#include "io/io_impl.h"
#include "analysis_impl.h"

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
            fprintf(f, "%.12g,", c->value[a] * sc[a]);
        fprintf(f, "%.12g,", c->gamma * 180.0 / M_PI);
        if (c->status == SOMAC_OK && isfinite(c->shape_error))
            fprintf(f, "%.12g,%.12g,%.12g,ok\n", c->sigma * 1e3, c->dmax * 1e3,
                    c->shape_error * 1e3);
        else if (c->status == SOMAC_OK) /* no standard shape at this gamma (or another N) */
            fprintf(f, "%.12g,%.12g,-,ok\n", c->sigma * 1e3, c->dmax * 1e3);
        else if (c->reason >= 0 && c->reason < sw->nreasons) {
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
