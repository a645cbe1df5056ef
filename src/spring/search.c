/* search.c -- the helical springs of a grid (wire list x outer range x coil
 * range) that a spring maker can wind for a design, ranked by how close
 * their k_b (Wahl, wahl.c) comes to a target (Section V). */
#include <stdlib.h>
#include <string.h>

#include "spring_impl.h"

void somac_spring_grid_default(somac_spring_grid *g)
{
    memset(g, 0, sizeof *g);
    g->nwire = 2;
    g->wire[0] = 0.1e-3;
    g->wire[1] = 0.15e-3;
    g->outer[0] = 1e-3;
    g->outer[1] = 1.5e-3;
    g->outer[2] = 0.05e-3;
    g->coils[0] = 3;
    g->coils[1] = 7;
    g->coils[2] = 1;
}

void somac_spring_grid_for(const somac_design *d, somac_spring_grid *g)
{
    /* the paper's grid scaled by d_m / 1.5 mm: wire d_m/15 and d_m/10 (rounded
     * to 0.01 mm, a stock step), outer 2/3 d_m .. d_m in d_m/30 steps */
    somac_spring_grid_default(g);
    double dm = d->magnet_diameter;
    if (dm == 1.5e-3)
        return; /* the paper's grid, value for value */
    for (int i = 0; i < 2; i++) {
        double w = dm / (i ? 10.0 : 15.0);
        g->wire[i] = fmax(1.0, round(w * 1e5)) / 1e5;
    }
    if (g->wire[0] == g->wire[1])
        g->nwire = 1;
    g->outer[0] = dm * 2.0 / 3.0;
    g->outer[1] = dm;
    g->outer[2] = dm / 30.0;
}

static int by_error(const void *a, const void *b)
{
    double x = ((const somac_spring_candidate *)a)->error,
           y = ((const somac_spring_candidate *)b)->error;
    return (x > y) - (x < y);
}

/* values from r[0] to r[1] in steps r[2] (the end included within 1e-9 steps) */
static int grid_count(const double r[3])
{
    return (int)floor((r[1] - r[0]) / r[2] + 1e-9) + 1;
}

static int range_ok(const double r[3])
{
    return isfinite(r[0]) && isfinite(r[1]) && isfinite(r[2]) && r[0] <= r[1] && r[2] > 0;
}

int somac_spring_search(const somac_spring *base, const somac_design *d,
                        const somac_spring_grid *g, double target,
                        somac_spring_candidate **out, int *n, char *msg, size_t msglen)
{
    *out = NULL;
    *n = 0;
    if (!(target >= 0) || !isfinite(target))
        return somac__msg(msg, msglen, "target k_b must be positive or 0");
    if (g->nwire < 1 || g->nwire > SOMAC_SPRING_MAX_WIRES || !range_ok(g->outer)
        || !range_ok(g->coils))
        return somac__msg(msg, msglen, "grid: need 1..%d wires, FROM <= TO and STEP > 0",
                          SOMAC_SPRING_MAX_WIRES);
    int no = grid_count(g->outer), ncl = grid_count(g->coils);
    if ((double)g->nwire * no * ncl > 1e6)
        return somac__msg(msg, msglen, "more than a million combinations");
    somac_spring_candidate *cs = malloc(sizeof *cs * (size_t)(g->nwire * no * ncl));
    if (!cs) {
        somac__msg(msg, msglen, "out of memory");
        return SOMAC_ENOMEM;
    }
    int nc = 0;
    for (int i = 0; i < g->nwire; i++)
        for (int j = 0; j < no; j++)
            for (int k = 0; k < ncl; k++) {
                somac_spring_candidate x;
                x.spring = *base;
                x.spring.wire = g->wire[i];
                x.spring.outer = g->outer[0] + j * g->outer[2];
                x.spring.coils = g->coils[0] + k * g->coils[2];
                if (somac_spring_eval(&x.spring, d, &x.props, NULL, 0) || !x.props.fits
                    || !x.props.solid_ok)
                    continue;
                x.error = target > 0 ? fabs(x.props.kb - target) / target : x.props.kb;
                cs[nc++] = x;
            }
    if (nc == 0) {
        free(cs);
        somac__msg(msg, msglen, "no feasible spring in the given ranges");
        return SOMAC_EDESIGN;
    }
    qsort(cs, (size_t)nc, sizeof *cs, by_error);
    *out = cs;
    *n = nc;
    return SOMAC_OK;
}

void somac_spring_candidates_free(somac_spring_candidate *c)
{
    free(c);
}
