/* spring.c -- helical springs (paper Section V): bending and compression
 * stiffness by Wahl's formulas, a spring maker's checks, the measured-k_c
 * workflow, catalogues and the selection of springs for a design. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "somac_internal.h"

void somac_spring_default(somac_spring *sp)
{
    memset(sp, 0, sizeof *sp);
    sp->E = 200e9;
    sp->nu = 0.3;
}

static int bad(char *msg, size_t n, const char *what, double v, const char *unit, double scale)
{
    if (msg && n)
        snprintf(msg, n, "%s = %g%s%s must be positive and finite", what, v * scale,
                 *unit ? " " : "", unit);
    return SOMAC_EINVAL;
}

int somac_spring_eval(const somac_spring *sp, const somac_design *d,
                      somac_spring_props *out, char *msg, size_t n)
{
    memset(out, 0, sizeof *out);
    if (!isfinite(sp->wire) || !(sp->wire > 0))
        return bad(msg, n, "wire diameter", sp->wire, "mm", 1e3);
    if (!isfinite(sp->outer) || !(sp->outer > 0))
        return bad(msg, n, "outer diameter", sp->outer, "mm", 1e3);
    if (!isfinite(sp->coils) || !(sp->coils > 0))
        return bad(msg, n, "active coils", sp->coils, "", 1);
    if (!isfinite(sp->E) || !(sp->E > 0))
        return bad(msg, n, "elastic modulus E", sp->E, "GPa", 1e-9);
    if (!isfinite(sp->nu) || !(sp->nu > -1.0) || !(sp->nu < 0.5)) {
        if (msg && n)
            snprintf(msg, n, "Poisson's ratio %g is outside (-1, 0.5)", sp->nu);
        return SOMAC_EINVAL;
    }
    if (sp->wire >= 0.5 * sp->outer) {
        if (msg && n)
            snprintf(msg, n, "wire diameter %g mm is too thick for an outer diameter of %g mm "
                     "(the mean coil diameter D = outer - wire must exceed the wire)",
                     sp->wire * 1e3, sp->outer * 1e3);
        return SOMAC_EINVAL;
    }
    /* a spring maker's sizes: far outside them Wahl's formulas over- or
     * underflow (wire 1e-300 mm gives k_b = 0) */
    if (sp->wire < 1e-6 || sp->outer > 1.0 || sp->coils > 1e6 || sp->E > 1e13) {
        if (msg && n)
            snprintf(msg, n, "wire %g mm, outer diameter %g mm, %g coils, E = %g GPa: outside "
                     "the sizes of a spring (wire >= 1 um, outer <= 1 m, coils <= 1e6, "
                     "E <= 1e4 GPa)", sp->wire * 1e3, sp->outer * 1e3, sp->coils, sp->E * 1e-9);
        return SOMAC_EINVAL;
    }
    double dw = sp->wire, D = sp->outer - dw, c = sp->coils, E = sp->E;
    double G = E / (2.0 + 2.0 * sp->nu), d4 = dw * dw * dw * dw;
    out->D = D;
    out->G = G;
    out->kb = E * d4 / (32.0 * c * D) / (1.0 + E / (2.0 * G)); /* eq. (16) */
    out->kc = G * d4 / (8.0 * c * D * D * D);
    out->index = D / dw;
    out->solid = c * dw;
    out->index_ok = out->index >= 4.0 && out->index <= 16.0;
    out->fits = out->solid_ok = 1;
    if (d) {
        out->fits = sp->outer <= d->magnet_diameter * (1 + 1e-12);
        out->solid_ok = out->solid < somac_spring_length(d);
    }
    return SOMAC_OK;
}

double somac_spring_ekb(double kb_star, double kb)
{
    return fabs(kb_star - kb) / kb;
}

double somac_spring_kb_from_kc(double kc, double D, double E, double nu)
{
    double G = E / (2.0 + 2.0 * nu);
    return E * D * D / (2.0 * (2.0 * G + E)) * kc; /* eq. (16), right */
}

double somac_spring_kc_from_kb(double kb, double D, double E, double nu)
{
    double G = E / (2.0 + 2.0 * nu);
    return kb * 2.0 * (2.0 * G + E) / (E * D * D);
}

int somac_spring_measure(double mass, double g, const double *dl, int n, double *kc,
                         double *kc_sd, char *msg, size_t len)
{
    if (!isfinite(mass) || !(mass > 0) || !isfinite(g) || !(g > 0)) {
        if (msg && len)
            snprintf(msg, len, "mass and gravity must be positive");
        return SOMAC_EINVAL;
    }
    if (n < 1) {
        if (msg && len)
            snprintf(msg, len, "no length changes given");
        return SOMAC_EINVAL;
    }
    double mean = 0, m = 0, ss = 0;
    for (int i = 0; i < n; i++) {
        if (!isfinite(dl[i]) || !(dl[i] > 0)) {
            if (msg && len)
                snprintf(msg, len, "length change %d (%g mm) must be positive", i + 1,
                         dl[i] * 1e3);
            return SOMAC_EINVAL;
        }
        mean += dl[i] / n;
        m += mass * g / dl[i] / n;
    }
    for (int i = 0; i < n; i++)
        ss += (mass * g / dl[i] - m) * (mass * g / dl[i] - m);
    double k = mass * g / mean, sd = n > 1 ? sqrt(ss / (n - 1)) : 0.0;
    if (!(k <= 1e12) || !isfinite(sd)) { /* the parser's limit on a spring rate */
        if (msg && len)
            snprintf(msg, len, "k_c = m g / mean(dl) = %g N/m is out of range (at most 1e12 N/m): "
                     "check the mass (%g kg) and the length changes (mean %g mm)", k, mass,
                     mean * 1e3);
        return SOMAC_EINVAL;
    }
    *kc = k;
    *kc_sd = sd;
    return SOMAC_OK;
}

/* ---- catalogue ---------------------------------------------------------- */

int somac_catalog_read(const char *path, somac_catalog_item **items, int *nitems,
                       char *msg, size_t n)
{
    *items = NULL;
    *nitems = 0;
    somac_csv *c;
    int rc = somac_csv_read(path, &c, msg, n);
    if (rc)
        return rc;
    static const char *need[] = {"id", "wire", "outer", "coils"};
    int col[4];
    for (int k = 0; k < 4; k++)
        if ((col[k] = somac_csv_find(c, need[k])) < 0) {
            if (msg && n)
                snprintf(msg, n, "%s: missing column '%s' (need id, wire [mm], outer [mm], "
                         "coils; optional stock, kc [N/m])", path, need[k]);
            somac_csv_free(c);
            return SOMAC_EINVAL;
        }
    int cstock = somac_csv_find(c, "stock"), ckc = somac_csv_find(c, "kc");
    int rows = somac_csv_rows(c);
    /* the items, then their ids, in one block: free(items) frees both */
    size_t idbytes = 0;
    for (int i = 0; i < rows; i++)
        idbytes += strlen(somac_csv_cell(c, i, col[0])) + 1;
    size_t nit = rows > 0 ? (size_t)rows : 1;
    /* within the file's size, which somac_csv_read() bounds */
    somac_catalog_item *it = idbytes <= SOMAC_CSV_MAX_BYTES && nit <= SOMAC_CSV_MAX_BYTES
                             ? calloc(1, nit * sizeof *it + idbytes) : NULL;
    if (!it) {
        somac_csv_free(c);
        if (msg && n)
            snprintf(msg, n, "%s: out of memory", path);
        return SOMAC_ENOMEM;
    }
    char *idp = (char *)(it + nit);
    for (int i = 0; i < rows; i++) {
        somac_catalog_item *x = &it[i];
        somac_spring_default(&x->spring);
        x->line = somac_csv_line(c, i);
        const char *id = somac_csv_cell(c, i, col[0]);
        char t[SOMAC_SANITIZE_MAX];
        rc = SOMAC_EINVAL;
        if (!*id) {
            if (msg && n)
                snprintf(msg, n, "%s:%d: column 'id': empty id", path, x->line);
            goto fail;
        }
        for (const char *p = id; *p; p++)
            if ((unsigned char)*p < 0x20 || *p == 0x7f) {
                if (msg && n)
                    snprintf(msg, n, "%s:%d: column 'id': '%s' holds a control character", path,
                             x->line, somac_sanitize(id, t, sizeof t));
                goto fail;
            }
        size_t idlen = strlen(id) + 1;
        memcpy(idp, id, idlen);
        x->id = idp;
        idp += idlen;
        double v;
        if ((rc = somac_csv_number(c, i, col[1], SOMAC_Q_LENGTH, &x->spring.wire, msg, n))
            || (rc = somac_csv_number(c, i, col[2], SOMAC_Q_LENGTH, &x->spring.outer, msg, n))
            || (rc = somac_csv_number(c, i, col[3], SOMAC_Q_NUMBER, &x->spring.coils, msg, n)))
            goto fail;
        x->stock = 1;
        if (cstock >= 0) {
            if ((rc = somac_csv_number(c, i, cstock, SOMAC_Q_NUMBER, &v, msg, n)))
                goto fail;
            if (v < 0 || v != floor(v) || v > 1e6) {
                if (msg && n)
                    snprintf(msg, n, "%s:%d: column 'stock': %g is not a count", path,
                             x->line, v);
                rc = SOMAC_EINVAL;
                goto fail;
            }
            x->stock = (int)v;
        }
        if (ckc >= 0 && *somac_csv_cell(c, i, ckc)) {
            if ((rc = somac_csv_number(c, i, ckc, SOMAC_Q_SPRING_RATE, &x->kc_measured, msg, n)))
                goto fail;
            if (!(x->kc_measured > 0)) {
                if (msg && n)
                    snprintf(msg, n, "%s:%d: column 'kc': must be positive", path, x->line);
                rc = SOMAC_EINVAL;
                goto fail;
            }
        }
        somac_spring_props pr;
        char sub[256];
        if (somac_spring_eval(&x->spring, NULL, &pr, sub, sizeof sub)) {
            if (msg && n)
                snprintf(msg, n, "%s:%d: spring '%s': %s", path, x->line,
                         somac_sanitize(x->id, t, sizeof t), sub);
            rc = SOMAC_EINVAL;
            goto fail;
        }
        x->kc = x->kc_measured > 0 ? x->kc_measured : pr.kc;
        x->kb = x->kc_measured > 0 ? somac_spring_kb_from_kc(x->kc_measured, pr.D, x->spring.E,
                                                             x->spring.nu)
                                   : pr.kb;
        for (int j = 0; j < i; j++)
            if (!strcmp(it[j].id, x->id)) {
                if (msg && n)
                    snprintf(msg, n, "%s:%d: spring id '%s' already on line %d", path, x->line,
                             somac_sanitize(x->id, t, sizeof t), it[j].line);
                rc = SOMAC_EINVAL;
                goto fail;
            }
    }
    somac_csv_free(c);
    *items = it;
    *nitems = rows;
    return SOMAC_OK;
fail:
    free(it);
    somac_csv_free(c);
    return rc;
}

/* ---- selection: rectangular assignment (Hungarian method) --------------- */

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
                         const somac_catalog_item *items, int nitems, int *choice,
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
        if (msg && n)
            snprintf(msg, n, "the catalogue has %d usable springs (fitting the %g mm magnets, "
                     "solid height below l_s = %.4g mm) for %d positions", m,
                     d->magnet_diameter * 1e3, somac_spring_length(d) * 1e3, N);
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
    if (rc == SOMAC_ENOMEM && msg && n)
        snprintf(msg, n, "out of memory");
    free(unit);
    free(rc_col);
    free(cost);
    return rc;
}
