/* sum.c -- superposition of sources: every output is the sum of the parts'. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "field_impl.h"

typedef struct {
    somac_source base;
    int n;
    somac_source **parts; /* owned */
} sum_src;

static int sum_eval(const somac_source *s, double theta, const double tip[3],
                    const double p[3], somac_field_value *v, char *msg, size_t msglen)
{
    const sum_src *g = (const sum_src *)s;
    memset(v, 0, sizeof *v);
    for (int k = 0; k < g->n; k++) {
        somac_field_value w;
        int rc = g->parts[k]->type->eval(g->parts[k], theta, tip, p, &w, msg, msglen);
        if (rc)
            return rc;
        somac__value_add(v, &w);
    }
    return SOMAC_FIELD_OK;
}

/* The parts' dG add, 8 points at a time; none where a part has none. */
static int sum_eval_dG(const somac_source *s, double theta, const double tip[3], int n,
                       const double (*p)[3], somac_field_value *v, double (*dG)[5][3][3],
                       int *have, char *msg, size_t msglen)
{
    enum { CH = 8 };
    const sum_src *g = (const sum_src *)s;
    for (int i0 = 0; i0 < n; i0 += CH) {
        int m = n - i0 < CH ? n - i0 : CH;
        for (int i = i0; i < i0 + m; i++) {
            memset(&v[i], 0, sizeof v[i]);
            if (dG) {
                memset(dG[i], 0, sizeof dG[i]);
                have[i] = 1;
            }
        }
        for (int k = 0; k < g->n; k++) {
            somac_field_value w[CH];
            double d[CH][5][3][3];
            int hv[CH];
            int rc = somac__source_eval_dG(g->parts[k], theta, tip, m, p + i0, w, dG ? d : NULL,
                                           dG ? hv : NULL, msg, msglen);
            if (rc)
                return rc;
            for (int i = 0; i < m; i++) {
                somac__value_add(&v[i0 + i], &w[i]);
                if (!dG)
                    continue;
                have[i0 + i] &= hv[i];
                if (hv[i])
                    for (int a = 0; a < 5; a++)
                        for (int r = 0; r < 3; r++)
                            for (int q = 0; q < 3; q++)
                                dG[i0 + i][a][r][q] += d[i][a][r][q];
            }
        }
    }
    return SOMAC_FIELD_OK;
}

static void sum_free(somac_source *s)
{
    sum_src *g = (sum_src *)s;
    for (int k = 0; k < g->n; k++)
        somac_source_free(g->parts[k]);
    free(g->parts);
}

static int sum_contact(const somac_source *s, double theta, const double tip[3], int n,
                       const double (*p)[3], double r, char *what, size_t len)
{
    const sum_src *g = (const sum_src *)s;
    char w[96];
    int k = 0, i = somac__parts_contact(g->parts, g->n, theta, tip, n, p, r, &k, w, sizeof w);
    if (i)
        snprintf(what, len, "%s (part %d of the sum, %s)", w, k, somac_source_name(g->parts[k - 1]));
    return i;
}

static const somac__source_type sum_type = {"sum", sum_eval, sum_free, sum_eval_dG,
                                            sum_contact};

int somac_source_sum(somac_source *const *parts, int n, somac_source **out,
                     char *msg, size_t msglen)
{
    *out = NULL;
    if (!parts || n < 1)
        return somac__msg(msg, msglen, "sum: needs at least one source (got %d)", n);
    int n_tip = 0;
    for (int k = 0; k < n; k++) {
        if (!parts[k])
            return somac__msg(msg, msglen, "sum: source %d is missing", k + 1);
        for (int j = 0; j < k; j++)
            if (parts[j] == parts[k])
                return somac__msg(msg, msglen, "sum: source %d is given twice", k + 1);
        n_tip += parts[k]->tip != SOMAC_TIP_NONE;
    }
    int all = 1;
    for (int k = 0; k < n; k++)
        all &= parts[k]->tip == SOMAC_TIP_TRANSLATES;
    somac_tip_dependence tip = all ? SOMAC_TIP_TRANSLATES : n_tip ? SOMAC_TIP_PARTLY : SOMAC_TIP_NONE;
    sum_src *g = (sum_src *)somac__source_alloc(sizeof *g, &sum_type, tip);
    somac_source **copy = malloc(sizeof *copy * (size_t)n);
    if (!g || !copy) {
        free(g);
        free(copy);
        return SOMAC_FIELD_ENOMEM;
    }
    memcpy(copy, parts, sizeof *copy * (size_t)n);
    g->n = n;
    g->parts = copy;
    *out = &g->base;
    return SOMAC_FIELD_OK;
}
