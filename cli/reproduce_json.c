/* reproduce_json.c -- results.json of somac reproduce, written straight from
 * the somac_reproduction as text (cli_jw): the bytes cli_json_dumps() gives
 * for the tree this once built (tests/test_reproduce_json.c builds that tree
 * and compares), without the tree's ~40,000 allocations. */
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

char *reproduce_json(const somac_reproduction *r, int N, int indent, size_t *len,
                     char *err, size_t errn)
{
    cli_jw w;
    cli_jw_init(&w, indent);
    int oka[64], okb[64];
    for (int g = 0; g < r->ngamma && g < 64; g++) {
        oka[g] = 1; /* the design's advancements all converged, or reproduce failed */
        okb[g] = r->nonopt_status[g] == SOMAC_OK;
    }
    cli_jw_open(&w, '{');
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
    cli_jw_key(&w, "field_sweep");
    sweep_jw(&w, r->field_sweep);
    cli_jw_key(&w, "distance_sweep");
    sweep_jw(&w, r->distance_sweep);
    cli_jw_key(&w, "kb_nonoptimized");
    cli_jw_reals(&w, r->kb_nonopt, N);
    cli_jw_key(&w, "efficiency");
    efficiency_jw(&w, r->ngamma, r->eff, oka);
    cli_jw_key(&w, "efficiency_nonoptimized");
    efficiency_jw(&w, r->ngamma, r->eff_nonopt, okb);
    cli_jw_provenance(&w);
    cli_jw_close(&w);
    if (w.err[0])
        snprintf(err, errn, "%s", w.err);
    else
        err[0] = '\0';
    return cli_jw_finish(&w, len);
}
