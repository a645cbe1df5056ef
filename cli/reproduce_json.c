/* reproduce_json.c -- results.json of somac reproduce, written straight from
 * the somac_reproduction as text (cli_jw): the bytes cli_json_dumps() gives
 * for the tree this once built (tests/test_reproduce_json.c builds that tree
 * and compares), without the tree's ~40,000 allocations. */
#include <stdlib.h>
#include <string.h>

#include "cli.h"

static void kreal(cli_jw *w, const char *key, double v)
{
    cli_jw_key(w, key);
    cli_jw_real(w, v);
}

static void advance_jw(cli_jw *w, const somac_advance *a)
{
    cli_jw_open(w, '{');
    kreal(w, "gamma", a->gamma);
    cli_jw_key(w, "theta");
    cli_jw_open(w, '[');
    for (int t = 2; t <= a->segments; t++)
        cli_jw_real(w, a->state[t - 2].theta);
    cli_jw_close(w);
    cli_jw_key(w, "alpha");
    cli_jw_open(w, '[');
    for (int t = 2; t <= a->segments; t++)
        cli_jw_reals(w, a->state[t - 2].alpha, t);
    cli_jw_close(w);
    cli_jw_key(w, "pivot");
    cli_jw_open(w, '[');
    for (int t = 2; t <= a->segments; t++)
        cli_jw_reals(w, a->pivot[t - 2], 2);
    cli_jw_close(w);
    kreal(w, "sigma", a->sigma);
    kreal(w, "dmax", a->dmax);
    cli_jw_close(w);
}

/* the root object's members in parts: 0 the design's results (Table I,
 * Fig. 5, 7), 1 and 2 the sweeps, 3 the efficiencies and provenance */
char *reproduce_json_part(const somac_reproduction *r, int N, int indent, int part,
                          size_t *len, char *err, size_t errn)
{
    cli_jw w;
    cli_jw_init(&w, indent);
    if (part == 0)
        cli_jw_open(&w, '{');
    else
        cli_jw_resume(&w, '{');
    switch (part) {
    case 0:
        cli_jw_key(&w, "status");
        cli_jw_str(&w, "ok");
        cli_jw_key(&w, "kb");
        cli_jw_reals(&w, r->design.kb, N);
        cli_jw_key(&w, "target");
        cli_jw_reals(&w, r->design.target, 2);
        cli_jw_key(&w, "advance");
        cli_jw_open(&w, '[');
        for (int g = 0; g < r->ngamma; g++)
            advance_jw(&w, &r->advance[g]);
        cli_jw_close(&w);
        kreal(&w, "sigma_max", r->sigma_max);
        kreal(&w, "dmax_max", r->dmax_max);
        cli_jw_key(&w, "shapes");
        cli_jw_open(&w, '[');
        for (int k = 0; k < r->nshape_t * r->nshape_theta; k++) {
            const somac_state *st = &r->shapes[k];
            cli_jw_open(&w, '{');
            cli_jw_key(&w, "free");
            cli_jw_int(&w, 2 + k / r->nshape_theta);
            kreal(&w, "theta", r->shape_theta[k % r->nshape_theta]);
            cli_jw_key(&w, "status");
            cli_jw_str(&w, somac_strerror(r->shape_status[k]));
            if (r->shape_status[k] == SOMAC_OK) {
                cli_jw_key(&w, "alpha");
                cli_jw_reals(&w, st->alpha, st->t);
                cli_jw_key(&w, "magnets");
                cli_jw_open(&w, '[');
                for (int i = 0; i <= st->t; i++)
                    cli_jw_reals(&w, st->pos[i], 2);
                cli_jw_close(&w);
            }
            cli_jw_close(&w);
        }
        cli_jw_close(&w);
        break;
    case 1:
        cli_jw_key(&w, "field_sweep");
        sweep_jw(&w, r->field_sweep);
        break;
    case 2:
        cli_jw_key(&w, "distance_sweep");
        sweep_jw(&w, r->distance_sweep);
        break;
    default: {
        int oka[64], okb[64];
        for (int g = 0; g < r->ngamma && g < 64; g++) {
            oka[g] = 1; /* the design's advancements all converged, or reproduce failed */
            okb[g] = r->nonopt_status[g] == SOMAC_OK;
        }
        cli_jw_key(&w, "kb_nonoptimized");
        cli_jw_reals(&w, r->kb_nonopt, N);
        cli_jw_key(&w, "efficiency");
        efficiency_jw(&w, r->ngamma, r->eff, oka);
        cli_jw_key(&w, "efficiency_nonoptimized");
        efficiency_jw(&w, r->ngamma, r->eff_nonopt, okb);
        cli_jw_provenance(&w);
    }
    }
    if (part == REPRODUCE_JSON_PARTS - 1)
        cli_jw_close(&w);
    else
        cli_jw_suspend(&w);
    if (w.err[0])
        snprintf(err, errn, "%s", w.err);
    else
        err[0] = '\0';
    return cli_jw_finish(&w, len);
}

char *reproduce_json_join(char *const *part, const size_t *n, size_t *len)
{
    size_t total = 0;
    for (int k = 0; k < REPRODUCE_JSON_PARTS; k++) {
        if (!part[k])
            return NULL;
        total += n[k];
    }
    char *text = malloc(total + 1);
    if (!text)
        return NULL;
    size_t at = 0;
    for (int k = 0; k < REPRODUCE_JSON_PARTS; k++) {
        memcpy(text + at, part[k], n[k]);
        at += n[k];
    }
    text[at] = '\0';
    *len = at;
    return text;
}

char *reproduce_json(const somac_reproduction *r, int N, int indent, size_t *len,
                     char *err, size_t errn)
{
    char *part[REPRODUCE_JSON_PARTS];
    size_t n[REPRODUCE_JSON_PARTS];
    err[0] = '\0';
    for (int k = 0; k < REPRODUCE_JSON_PARTS; k++) {
        char e[160];
        part[k] = reproduce_json_part(r, N, indent, k, &n[k], e, sizeof e);
        if (!part[k] && e[0] && !err[0]) /* the first in the text's order */
            snprintf(err, errn, "%s", e);
    }
    char *text = reproduce_json_join(part, n, len);
    for (int k = 0; k < REPRODUCE_JSON_PARTS; k++)
        free(part[k]);
    return text;
}
