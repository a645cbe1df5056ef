/* results.c -- the JSON and CSV forms of results that several commands
 * write (sweeps: sweep, reproduce; efficiency tables: efficiency,
 * reproduce), so that no command reaches into another. */
#include <stdlib.h>
#include <string.h>

#include "cli.h"

json_t *sweep_json(const somac_sweep *sw)
{
    json_t *axes = json_array(), *cases = json_array();
    for (int a = 0; a < sw->naxes; a++)
        json_array_append_new(axes, cli_jpack("{s:s, s:f, s:f, s:f, s:i}", "name",
                                              sw->axis[a].name, "from", sw->axis[a].from,
                                              "to", sw->axis[a].to, "step", sw->axis[a].step,
                                              "n", sw->axis[a].n));
    for (int i = 0; i < sw->ncases; i++) {
        const somac_sweep_case *c = &sw->cases[i];
        json_t *v = cli_jarray(c->value, sw->naxes);
        json_t *o = cli_jpack("{s:o, s:f, s:s}", "value", v, "gamma", c->gamma, "status",
                              somac_strerror(c->status));
        if (c->status == SOMAC_OK) {
            cli_jset(o, "sigma", c->sigma);
            cli_jset(o, "dmax", c->dmax);
            if (isfinite(c->shape_error))
                cli_jset(o, "shape_error", c->shape_error);
            else
                json_object_set_new(o, "shape_error", json_null());
        }
        if (c->reason >= 0 && c->reason < sw->nreasons)
            json_object_set_new(o, "reason", json_string(sw->reasons[c->reason]));
        if (sw->redesign) {
            json_object_set_new(o, "segments", json_integer(c->segments));
            if (c->status == SOMAC_OK)
                json_object_set_new(o, "kb", cli_jarray(&sw->case_kb[(size_t)i * SOMAC_MAX_SEGMENTS],
                                                        c->segments));
        }
        json_array_append_new(cases, o);
    }
    return cli_jpack("{s:s, s:o, s:o, s:b, s:o}", "status", "ok", "axes", axes, "kb",
                     cli_jarray(sw->kb, sw->segments), "redesign", sw->redesign, "cases", cases);
}

/* key: v */
static void jw_kreal(cli_jw *w, const char *key, double v)
{
    cli_jw_key(w, key);
    cli_jw_real(w, v);
}

void sweep_jw(cli_jw *w, const somac_sweep *sw)
{
    cli_jw_open(w, '{');
    cli_jw_key(w, "status");
    cli_jw_str(w, "ok");
    cli_jw_key(w, "axes");
    cli_jw_open(w, '[');
    for (int a = 0; a < sw->naxes; a++) {
        cli_jw_open(w, '{');
        cli_jw_key(w, "name");
        cli_jw_str(w, sw->axis[a].name);
        jw_kreal(w, "from", sw->axis[a].from);
        jw_kreal(w, "to", sw->axis[a].to);
        jw_kreal(w, "step", sw->axis[a].step);
        cli_jw_key(w, "n");
        cli_jw_int(w, sw->axis[a].n);
        cli_jw_close(w);
    }
    cli_jw_close(w);
    cli_jw_key(w, "kb");
    cli_jw_reals(w, sw->kb, sw->segments);
    cli_jw_key(w, "redesign");
    cli_jw_bool(w, sw->redesign);
    cli_jw_key(w, "cases");
    cli_jw_open(w, '[');
    for (int i = 0; i < sw->ncases; i++) {
        const somac_sweep_case *c = &sw->cases[i];
        cli_jw_open(w, '{');
        cli_jw_key(w, "value");
        cli_jw_reals(w, c->value, sw->naxes);
        jw_kreal(w, "gamma", c->gamma);
        cli_jw_key(w, "status");
        cli_jw_str(w, somac_strerror(c->status));
        if (c->status == SOMAC_OK) {
            jw_kreal(w, "sigma", c->sigma);
            jw_kreal(w, "dmax", c->dmax);
            cli_jw_key(w, "shape_error");
            if (isfinite(c->shape_error))
                cli_jw_real(w, c->shape_error);
            else
                cli_jw_null(w);
        }
        if (c->reason >= 0 && c->reason < sw->nreasons) {
            cli_jw_key(w, "reason");
            cli_jw_str(w, sw->reasons[c->reason]);
        }
        if (sw->redesign) {
            cli_jw_key(w, "segments");
            cli_jw_int(w, c->segments);
            if (c->status == SOMAC_OK) {
                cli_jw_key(w, "kb");
                cli_jw_reals(w, &sw->case_kb[(size_t)i * SOMAC_MAX_SEGMENTS], c->segments);
            }
        }
        cli_jw_close(w);
    }
    cli_jw_close(w);
    cli_jw_close(w);
}

/* v as the shortest decimal that reads back bit for bit, after a comma
 * unless first */
static void put_num(FILE *f, double v, int comma)
{
    char b[SOMAC_FORMAT_DOUBLE_MAX + 1];
    b[0] = ',';
    somac_format_double(b + 1, SOMAC_FORMAT_DOUBLE_MAX, v);
    fputs(comma ? b : b + 1, f);
}

void efficiency_write_csv(FILE *f, int n, const somac_efficiency *ea, const int *oka,
                          const somac_efficiency *eb, const int *okb, const char *cmp)
{
    fprintf(f, "gamma [deg],bending_mean,bending_sd,propulsion_mean,propulsion_sd,"
               "%s_bending_mean,%s_bending_sd,%s_propulsion_mean,%s_propulsion_sd\n",
            cmp, cmp, cmp, cmp);
    for (int i = 0; i < n; i++) {
        const somac_efficiency *e[2] = {&ea[i], &eb[i]};
        int ok[2] = {oka[i], okb[i]};
        put_num(f, ea[i].gamma * RAD2DEG, 0);
        for (int k = 0; k < 2; k++) {
            if (ok[k] && e[k]->bending_defined) {
                put_num(f, e[k]->bending_mean, 1);
                put_num(f, e[k]->bending_sd, 1);
            } else
                fputs(",,", f);
            if (ok[k]) {
                put_num(f, e[k]->propulsion_mean, 1);
                put_num(f, e[k]->propulsion_sd, 1);
            } else
                fputs(",,", f);
        }
        fputc('\n', f);
    }
}

json_t *efficiency_json(int n, const somac_efficiency *e, const int *ok)
{
    json_t *a = json_array();
    for (int i = 0; i < n; i++) {
        json_t *o = cli_jpack("{s:f, s:s}", "gamma", e[i].gamma, "status",
                              ok[i] ? "ok" : somac_strerror(SOMAC_ENOCONV));
        if (ok[i]) {
            if (e[i].bending_defined) {
                json_object_set_new(o, "bending", cli_jarray(e[i].bending, e[i].lengths));
                cli_jset(o, "bending_mean", e[i].bending_mean);
                cli_jset(o, "bending_sd", e[i].bending_sd);
            } else {
                json_object_set_new(o, "bending_mean", json_null());
            }
            json_object_set_new(o, "propulsion", cli_jarray(e[i].propulsion, e[i].lengths - 1));
            cli_jset(o, "propulsion_mean", e[i].propulsion_mean);
            cli_jset(o, "propulsion_sd", e[i].propulsion_sd);
        }
        json_array_append_new(a, o);
    }
    return a;
}

void efficiency_jw(cli_jw *w, int n, const somac_efficiency *e, const int *ok)
{
    cli_jw_open(w, '[');
    for (int i = 0; i < n; i++) {
        cli_jw_open(w, '{');
        jw_kreal(w, "gamma", e[i].gamma);
        cli_jw_key(w, "status");
        cli_jw_str(w, ok[i] ? "ok" : somac_strerror(SOMAC_ENOCONV));
        if (ok[i]) {
            if (e[i].bending_defined) {
                cli_jw_key(w, "bending");
                cli_jw_reals(w, e[i].bending, e[i].lengths);
                jw_kreal(w, "bending_mean", e[i].bending_mean);
                jw_kreal(w, "bending_sd", e[i].bending_sd);
            } else {
                cli_jw_key(w, "bending_mean");
                cli_jw_null(w);
            }
            cli_jw_key(w, "propulsion");
            cli_jw_reals(w, e[i].propulsion, e[i].lengths - 1);
            jw_kreal(w, "propulsion_mean", e[i].propulsion_mean);
            jw_kreal(w, "propulsion_sd", e[i].propulsion_sd);
        }
        cli_jw_close(w);
    }
    cli_jw_close(w);
}

int cli_csv_provenance(outdir *o)
{
    int have = 0, ncsv = 0;
    for (int i = 0; i < o->nfiles; i++) {
        const char *n = o->files[i];
        size_t len = strlen(n);
        if (!strcmp(n, "provenance.json"))
            have = 1;
        else if (len > 4 && !strcmp(n + len - 4, ".csv"))
            ncsv++;
    }
    if (have || ncsv == 0)
        return 0;
    /* {"csv": [...], "provenance": {"somac_version", "design"}}, written as
     * it goes (cli_jw: the text cli_write_json() gave for that tree) */
    cli_jw w;
    cli_jw_init(&w, 1);
    cli_jw_open(&w, '{');
    cli_jw_key(&w, "csv");
    cli_jw_open(&w, '[');
    for (int i = 0; i < o->nfiles; i++) {
        const char *n = o->files[i];
        size_t len = strlen(n);
        if (len > 4 && !strcmp(n + len - 4, ".csv"))
            cli_jw_str(&w, n);
    }
    cli_jw_close(&w);
    cli_jw_provenance(&w);
    cli_jw_close(&w);
    size_t len;
    char *text = cli_jw_finish(&w, &len);
    if (!text) {
        outdir_error(o, w.err[0] ? "cannot write provenance.json: %s" : "cannot format provenance.json",
                     w.err);
        return -1;
    }
    text[len] = '\n'; /* over its NUL */
    outdir_write(o, "provenance.json", text, len + 1);
    free(text);
    return o->failed ? -1 : 0;
}
