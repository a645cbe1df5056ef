/* cmd_select.c -- somac select: springs from a catalogue for a design, as the
 * paper's Table II, and what the selection costs in pivot error and
 * efficiency. */
#include <stdlib.h>
#include <string.h>

#include "cli.h"

static const char help[] =
    "Usage: somac select --catalogue FILE.csv [--tolerance E] [DESIGN] [--set S.K=VALUE]...\n"
    "                    [--json]   (--catalog is accepted too)\n"
    "\n"
    "For each spring position, the catalogue spring closest to the designed k_b\n"
    "(every stock unit used once; the total relative error is the least possible),\n"
    "reported as the paper's Table II (k_b*, k_c*, e_kb = |k_b* - k_b| / k_b).\n"
    "Then the advancement (gamma = 0..2 alpha_d, the design's range) is re-run with\n"
    "the selected k_b* and its pivot errors and efficiencies are set beside the\n"
    "ideal design's.\n"
    "\n"
    "  --tolerance E        largest acceptable e_kb (default 10%%; '15%%' or 0.15):\n"
    "                       a catalogue that cannot meet every spring within it is an\n"
    "                       error naming the springs (exit 5, nothing on stdout)\n"
    "\n"
    "Catalogue columns (header row, units in brackets): id, wire [mm], outer [mm],\n"
    "coils, and optional stock (units on hand, default 1) and kc [N/m] (measured\n"
    "compression stiffness; k_b* then follows from it by Wahl's relation, else\n"
    "from the geometry).  Springs whose outer diameter exceeds the magnets or whose\n"
    "solid height reaches l_s are skipped.  Example: data/springs_catalog.csv.\n";

/* a number, or null when no gamma gave one (never the +inf / 0 start values) */
static json_t *jmaybe(int have, double v)
{
    return have ? cli_jreal(v) : json_null();
}

static json_t *cost_json(const somac_selection_cost *c)
{
    return cli_jpack("{s:o, s:o, s:o, s:o, s:i}", "sigma_max", jmaybe(c->advanced, c->sigma_max),
                     "dmax_max", jmaybe(c->advanced, c->dmax_max), "bending_min",
                     jmaybe(c->efficient, c->bending_min), "propulsion_min",
                     jmaybe(c->efficient, c->propulsion_min), "failed_gammas", c->failed);
}

/* "%*.*f" of v, or "n/a" when no gamma gave a value */
static const char *cell(char *buf, size_t n, int have, int w, int prec, double v)
{
    if (have)
        snprintf(buf, n, "%*.*f", w, prec, v);
    else
        snprintf(buf, n, "%*s", w, "n/a");
    return buf;
}

int cmd_select(int argc, char **argv)
{
    cli_common c;
    const char *cat_s = NULL, *tol_s = NULL;
    cli_opt ex[] = {{.name = "catalogue", .dest = &cat_s},
                    {.name = "catalog", .dest = &cat_s}, /* the old spelling */
                    {.name = "tolerance", .dest = &tol_s}};
    int rc = cli_parse(argc, argv, "select", help, ex, 3, &c);
    if (rc != CLI_CONTINUE)
        return rc;
    if (!cat_s) {
        cli_error("select: --catalogue is required (try 'somac select --help')");
        return EXIT_USAGE;
    }
    double tol = 0.10;
    if (tol_s && (rc = cli_relative("select", "tolerance", tol_s, "10% or 0.1", &tol)))
        return rc;
    const somac_design *d = &c.design;
    int N = d->segments;
    double kb[SOMAC_MAX_SEGMENTS], kstar[SOMAC_MAX_SEGMENTS];
    somac *s = somac_create(d);
    int st = s ? somac_kb(s, kb) : SOMAC_ENOMEM;
    if (st) {
        cli_error("select: %s", s ? somac_errmsg(s) : "out of memory");
        somac_free(s);
        return cli_exit_for(st);
    }
    somac_free(s);
    somac_catalogue_item *items;
    int nitems, choice[SOMAC_MAX_SEGMENTS];
    char msg[400];
    if ((st = somac_catalogue_read(cat_s, &items, &nitems, msg, sizeof msg))) {
        cli_error("select: %s", msg);
        return cli_exit_for(st);
    }
    if ((st = somac_select_springs(d, kb, N, items, nitems, choice, msg, sizeof msg))) {
        cli_error("select: %s", msg);
        somac_catalogue_free(items);
        return cli_exit_for(st);
    }
    for (int n = 0; n < N; n++)
        kstar[n] = items[choice[n]].kb;
    {
        char bad[1024] = "";
        size_t len = 0;
        int nbad = 0;
        for (int n = 0; n < N; n++) {
            double e = somac_spring_ekb(kstar[n], kb[n]);
            if (e > tol && len < sizeof bad - 64) {
                len += (size_t)snprintf(bad + len, sizeof bad - len, "%s spring %d %.4g%% (%s)",
                                        nbad ? "," : "", n + 1, e * 100,
                                        cli_q(items[choice[n]].id));
                nbad++;
            }
        }
        if (nbad) {
            cli_error("select: the catalogue cannot meet %d spring%s within e_kb %.4g%%:%s; "
                      "widen it, or run 'somac spring search' for springs to order "
                      "(--tolerance sets the bound)",
                      nbad, nbad > 1 ? "s" : "", tol * 100, bad);
            somac_catalogue_free(items);
            return EXIT_DESIGN;
        }
    }
    somac_selection_cost ideal, sel;
    if (somac_selection_cost_of(d, kb, &ideal) || somac_selection_cost_of(d, kstar, &sel)) {
        somac_catalogue_free(items);
        cli_error("out of memory");
        return EXIT_IO;
    }
    if (c.json) {
        json_t *rows = json_array();
        for (int n = 0; n < N; n++) {
            const somac_catalogue_item *it = &items[choice[n]];
            json_array_append_new(
                rows, cli_jpack("{s:i, s:f, s:s, s:f, s:f, s:f, s:f, s:f, s:f, s:b}", "n", n + 1,
                                "kb", kb[n], "id", it->id, "wire", it->spring.wire, "outer",
                                it->spring.outer, "coils", it->spring.coils, "kb_star", it->kb,
                                "kc_star", it->kc, "e_kb", somac_spring_ekb(it->kb, kb[n]),
                                "measured", it->kc_measured > 0));
        }
        somac_catalogue_free(items);
        return cli_emit_json(cli_jpack("{s:s, s:o, s:o, s:o}", "status", "ok", "selection", rows,
                                       "ideal", cost_json(&ideal), "selected",
                                       cost_json(&sel)));
    }
    cli_out o;
    if ((rc = cli_out_open(&o))) {
        somac_catalogue_free(items);
        return rc;
    }
    fprintf(o.f, "Spring selection from %s (%d catalogue rows), as Table II\n\n", cat_s, nitems);
    fprintf(o.f, "   n   k_b [1e-5]   spring           wire    outer   coils   k_b* [1e-5]   "
                 "k_c* [N/m]   e_kb [%%]\n");
    for (int n = 0; n < N; n++) {
        const somac_catalogue_item *it = &items[choice[n]];
        fprintf(o.f, "  %2d   %10.4f   %-15s  %5.3f   %5.3f   %5g   %11.4f   %10.3f   %8.2f%s\n",
                n + 1, kb[n] * 1e5, it->id, it->spring.wire * 1e3, it->spring.outer * 1e3,
                it->spring.coils, it->kb * 1e5, it->kc, somac_spring_ekb(it->kb, kb[n]) * 100,
                it->kc_measured > 0 ? "  (measured k_c)" : "");
    }
    fprintf(o.f, "\n  order list (units):");
    for (int n = 0; n < N; n++) {
        int first = 1, cnt = 0;
        for (int k = 0; k < N; k++)
            if (choice[k] == choice[n]) {
                cnt++;
                if (k < n)
                    first = 0;
            }
        if (first)
            fprintf(o.f, " %s x %d%s", items[choice[n]].id, cnt, "");
    }
    double gmax = somac_design_gamma_max(d) * RAD2DEG;
    fprintf(o.f, "\n\nWhat the selection costs (gamma = 0..%.4g deg, efficiencies over 30..%.4g deg)\n\n",
            gmax, gmax);
    fprintf(o.f, "                              ideal k_b    selected k_b*\n");
    char b1[40], b2[40];
    fprintf(o.f, "  max sigma_gamma [mm]        %s    %s\n",
            cell(b1, sizeof b1, ideal.advanced, 9, 4, ideal.sigma_max * 1e3),
            cell(b2, sizeof b2, sel.advanced, 13, 4, sel.sigma_max * 1e3));
    fprintf(o.f, "  max d_gamma,max [mm]        %s    %s\n",
            cell(b1, sizeof b1, ideal.advanced, 9, 4, ideal.dmax_max * 1e3),
            cell(b2, sizeof b2, sel.advanced, 13, 4, sel.dmax_max * 1e3));
    fprintf(o.f, "  min bending efficiency      %s    %s\n",
            cell(b1, sizeof b1, ideal.efficient, 9, 3, ideal.bending_min),
            cell(b2, sizeof b2, sel.efficient, 13, 3, sel.bending_min));
    fprintf(o.f, "  min propulsion efficiency   %s    %s\n",
            cell(b1, sizeof b1, ideal.efficient, 9, 3, ideal.propulsion_min),
            cell(b2, sizeof b2, sel.efficient, 13, 3, sel.propulsion_min));
    if (sel.failed)
        fprintf(o.f, "  (%d gammas did not converge with the selected springs)\n", sel.failed);
    somac_catalogue_free(items);
    return cli_out_emit(&o);
}
