/* select.c -- springs for a design from a catalogue: each position gets the
 * stock unit closest in relative k_b error, every unit used at most once,
 * the total error least (rectangular assignment by the Hungarian method);
 * and what a selection costs in pivot error and efficiency. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "spring_impl.h"
#include "somac/sweep.h"

/* Least-cost assignment of n rows to distinct columns of the n x m cost
 * matrix (n <= m), by the shortest augmenting path form of the Hungarian
 * method (Jonker-Volgenant potentials); O(n^2 m). */
static int assign(int n, int m, const double *cost, int *row_to_col)
{
    double *u = calloc((size_t)n + 1, sizeof *u), *v = calloc((size_t)m + 1, sizeof *v);
    double *minv = malloc(sizeof(double) * ((size_t)m + 1));
    int *p = calloc((size_t)m + 1, sizeof *p), *way = calloc((size_t)m + 1, sizeof *way);
    char *used = malloc((size_t)m + 1);
    int rc = -1;
    if (!u || !v || !minv || !p || !way || !used)
        goto done;
    for (int i = 1; i <= n; i++) {
        p[0] = i;
        int j0 = 0;
        for (int j = 0; j <= m; j++) {
            minv[j] = HUGE_VAL;
            used[j] = 0;
        }
        do {
            used[j0] = 1;
            int i0 = p[j0], j1 = 0;
            double delta = HUGE_VAL;
            for (int j = 1; j <= m; j++)
                if (!used[j]) {
                    double cur = cost[(size_t)(i0 - 1) * m + (j - 1)] - u[i0] - v[j];
                    if (cur < minv[j]) {
                        minv[j] = cur;
                        way[j] = j0;
                    }
                    if (minv[j] < delta) {
                        delta = minv[j];
                        j1 = j;
                    }
                }
            if (j1 == 0)
                goto done; /* no column left */
            for (int j = 0; j <= m; j++)
                if (used[j]) {
                    u[p[j]] += delta;
                    v[j] -= delta;
                } else {
                    minv[j] -= delta;
                }
            j0 = j1;
        } while (p[j0] != 0);
        do {
            int j1 = way[j0];
            p[j0] = p[j1];
            j0 = j1;
        } while (j0);
    }
    for (int j = 1; j <= m; j++)
        if (p[j])
            row_to_col[p[j] - 1] = j - 1;
    rc = 0;
done:
    free(u);
    free(v);
    free(minv);
    free(p);
    free(way);
    free(used);
    return rc;
}

int somac_select_springs(const somac_design *d, const double *kb, int N,
                         const somac_catalogue_item *items, int nitems, int *choice,
                         char *msg, size_t n)
{
    /* one column per usable stock unit (at most N of any one spring) */
    int m = 0;
    for (int i = 0; i < nitems; i++) {
        somac_spring_props pr;
        if (somac_spring_eval(&items[i].spring, d, &pr, NULL, 0) || !pr.fits || !pr.solid_ok)
            continue;
        m += items[i].stock < N ? items[i].stock : N;
    }
    if (m < N) {
        somac__msg(msg, n, "the catalogue has %d usable springs (fitting the %g mm magnets, "
                   "solid height below l_s = %.4g mm) for %d positions", m,
                   d->magnet_diameter * 1e3, somac_design_spring_length(d) * 1e3, N);
        return SOMAC_EDESIGN;
    }
    int *unit = malloc(sizeof(int) * (size_t)m), *rc_col = malloc(sizeof(int) * (size_t)N);
    double *cost = malloc(sizeof(double) * (size_t)N * (size_t)m);
    int rc = SOMAC_ENOMEM;
    if (!unit || !rc_col || !cost)
        goto done;
    m = 0;
    for (int i = 0; i < nitems; i++) {
        somac_spring_props pr;
        if (somac_spring_eval(&items[i].spring, d, &pr, NULL, 0) || !pr.fits || !pr.solid_ok)
            continue;
        for (int k = 0; k < items[i].stock && k < N; k++)
            unit[m++] = i;
    }
    for (int r = 0; r < N; r++)
        for (int j = 0; j < m; j++)
            cost[(size_t)r * m + j] = somac_spring_ekb(items[unit[j]].kb, kb[r]);
    if (assign(N, m, cost, rc_col) != 0)
        goto done;
    for (int r = 0; r < N; r++)
        choice[r] = unit[rc_col[r]];
    rc = SOMAC_OK;
done:
    if (rc == SOMAC_ENOMEM)
        somac__msg(msg, n, "out of memory");
    free(unit);
    free(rc_col);
    free(cost);
    return rc;
}

int somac_selection_cost_of(const somac_design *d, const double *kb, somac_selection_cost *out)
{
    somac *s = somac__create_with_kb(d, kb, NULL);
    somac_advance *a = malloc(sizeof *a);
    if (!s || !a) {
        somac_free(s);
        free(a);
        return SOMAC_ENOMEM;
    }
    memset(out, 0, sizeof *out);
    out->bending_min = out->propulsion_min = HUGE_VAL;
    somac_axis gax; /* the design's range 0..2 alpha_d */
    somac_gamma_axis_default(d, &gax);
    for (int gi = 0; gi < gax.n; gi++) {
        double g = somac_axis_value(&gax, gi);
        if (somac_advance_gamma(s, g, a) != SOMAC_OK) {
            out->failed++;
            continue;
        }
        out->sigma_max = fmax(out->sigma_max, a->sigma);
        out->dmax_max = fmax(out->dmax_max, a->dmax);
        out->advanced++;
        somac_efficiency ef;
        if (g >= M_PI / 6 * (1 - 1e-12) && somac_efficiency_of(s, a, &ef) == SOMAC_OK) {
            out->bending_min = fmin(out->bending_min, ef.bending_mean);
            out->propulsion_min = fmin(out->propulsion_min, ef.propulsion_mean);
            out->efficient++;
        }
    }
    free(a);
    somac_free(s);
    return SOMAC_OK;
}
