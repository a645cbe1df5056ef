/* cmd_efficiency.c -- somac efficiency: bending and propulsion efficiency of
 * the design against a comparison stiffness (Fig. 6 g-i). */
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "write/figure.h"
#include "write/plots.h"

static const char help[] =
    "Usage: somac efficiency [--stiffness LIST | --nonoptimised] [--gamma FROM:TO:STEP]\n"
    "                        [FILE] [--set S.K=VALUE]... [--json] [--out DIR]\n"
    "\n"
    "Bending efficiency (alpha_t + alpha_t-1) / sum alpha per length and propulsion\n"
    "efficiency (tip advance along gamma per push l_s + l_m) per push, as mean and\n"
    "sample standard deviation, for the design and for a comparison stiffness\n"
    "(paper Section IV-C).\n"
    "\n"
    "  --nonoptimised       compare with [k1, k2, 2k6, 2k6, 4k6, 4k6] (the default;\n"
    "                       --nonoptimized is accepted too)\n"
    "  --stiffness LIST     compare with this k_b list (N values, units allowed)\n"
    "  --gamma FROM:TO:STEP target directions (default 0 .. 2 alpha_d, the design's\n"
    "                       range; a warning past it)\n"
    "  --out DIR            also write efficiency.csv and the figure into DIR\n"
    "  --json               JSON (SI units)\n"
    "  FILE, --set          as for 'somac design'\n"
    "\n"
    "At gamma = 0 the chain is straight and the bending efficiency is undefined\n"
    "(shown as '-', null in JSON).\n";

static void cell(FILE *f, int ok, double m, double sd)
{
    if (ok)
        fprintf(f, "  %6.3f +- %5.3f", m, sd);
    else
        fprintf(f, "  %15s", "-");
}

int cmd_efficiency(int argc, char **argv)
{
    cli_common c;
    const char *kb_s = NULL, *gamma_s = NULL, *out_s = NULL;
    int nonopt = 0;
    cli_opt ex[] = {{.name = "stiffness", .dest = &kb_s},
                    {.name = "nonoptimised", .flag = &nonopt},
                    {.name = "nonoptimized", .flag = &nonopt}, /* the old spelling */
                    {.name = "gamma", .dest = &gamma_s},
                    {.name = "out", .dest = &out_s}};
    int rc = cli_parse(argc, argv, "efficiency", help, ex, 5, &c);
    if (rc != CLI_CONTINUE)
        return rc;
    if (kb_s && nonopt) {
        cli_error("efficiency: --stiffness and --nonoptimised exclude each other");
        return EXIT_USAGE;
    }
    if (out_s && !fig_available()) {
        cli_error("efficiency: gnuplot not found on PATH (install gnuplot-nox); --out draws the figure with it");
        return EXIT_IO;
    }
    somac_axis gam;
    char msg[300];
    if ((rc = cli_gamma_range("efficiency", gamma_s, &c.design, &gam)))
        return rc;
    int N = c.design.segments;
    double kb[SOMAC_MAX_SEGMENTS], kc[SOMAC_MAX_SEGMENTS];
    somac_efficiency *ea = NULL, *eb = NULL;
    int *oka = NULL, *okb = NULL;
    double *gv = NULL;
    somac *s = somac_create(&c.design);
    if (!s) {
        cli_error("out of memory");
        return EXIT_IO;
    }
    int st = somac_kb(s, kb);
    if (st != SOMAC_OK) {
        cli_error("efficiency: %s", somac_errmsg(s));
        rc = cli_exit_for(st);
        goto done;
    }
    const char *label = "non-optimised";
    if (kb_s) {
        somac_design tmp = c.design;
        char set[1200];
        snprintf(set, sizeof set, "spring.stiffness=%s", kb_s);
        if (somac_design_set(&tmp, set, msg, sizeof msg)) {
            cli_error("efficiency: --stiffness: %s", msg);
            rc = EXIT_INPUT;
            goto done;
        }
        if (tmp.n_stiffness != N) {
            cli_error("efficiency: --stiffness has %d values; the design has %d springs",
                      tmp.n_stiffness, N);
            rc = EXIT_INPUT;
            goto done;
        }
        memcpy(kc, tmp.stiffness, sizeof(double) * (size_t)N);
        label = "comparison";
    } else {
        somac_nonoptimised_stiffness(N, kb, kc);
    }
    ea = calloc((size_t)gam.n, sizeof *ea);
    eb = calloc((size_t)gam.n, sizeof *eb);
    oka = calloc((size_t)gam.n, sizeof *oka);
    okb = calloc((size_t)gam.n, sizeof *okb);
    gv = calloc((size_t)gam.n, sizeof *gv);
    if (!ea || !eb || !oka || !okb || !gv) {
        cli_error("out of memory");
        rc = EXIT_IO;
        goto done;
    }
    for (int i = 0; i < gam.n; i++)
        gv[i] = somac_axis_value(&gam, i);
    if ((st = somac_efficiency_compare(s, kc, gam.n, gv, ea, oka, eb, okb))) {
        cli_error("efficiency: %s", somac_errmsg(s));
        rc = cli_exit_for(st);
        goto done;
    }
    if (c.json || out_s) {
        json_t *root = cli_jpack("{s:s, s:o, s:o, s:o, s:o}", "status", "ok", "kb",
                                 cli_jarray(kb, N), "kb_comparison", cli_jarray(kc, N),
                                 "design", efficiency_json(gam.n, ea, oka), "comparison",
                                 efficiency_json(gam.n, eb, okb));
        if (!out_s) {
            rc = cli_emit_json(root);
            goto done;
        }
        outdir o;
        if ((rc = outdir_begin(&o, out_s))) {
            json_decref(root);
            goto done;
        }
        cli_write_json(&o, "efficiency.json", root);
        FILE *f;
        if ((f = outdir_open(&o, "efficiency.csv"))) {
            efficiency_write_csv(f, gam.n, ea, oka, eb, okb, kb_s ? "cmp" : "nonopt");
            outdir_close(&o, f, "efficiency.csv");
        }
        if (plot_efficiency(&o, "efficiency", gam.n, ea, oka, eb, okb, "optimised", label))
            outdir_error(&o, "efficiency figure failed");
        rc = outdir_commit(&o);
        goto done;
    }
    cli_out o;
    if ((rc = cli_out_open(&o)))
        goto done;
    fprintf(o.f, "Bending and propulsion efficiency (mean +- sd over lengths / pushes)\n\n");
    fprintf(o.f, "  gamma    design: bending      propulsion   %13s: bending      propulsion\n",
            label);
    for (int i = 0; i < gam.n; i++) {
        fprintf(o.f, "  %5.1f", ea[i].gamma * RAD2DEG);
        cell(o.f, oka[i] && ea[i].bending_defined, ea[i].bending_mean, ea[i].bending_sd);
        cell(o.f, oka[i], ea[i].propulsion_mean, ea[i].propulsion_sd);
        fputs("   ", o.f);
        cell(o.f, okb[i] && eb[i].bending_defined, eb[i].bending_mean, eb[i].bending_sd);
        cell(o.f, okb[i], eb[i].propulsion_mean, eb[i].propulsion_sd);
        fputc('\n', o.f);
    }
    int nfail = 0, nover = 0, nstraight = 0;
    double over_g = 0.0;
    for (int i = 0; i < gam.n; i++) {
        nfail += !oka[i] + !okb[i];
        nstraight += (oka[i] && !ea[i].bending_defined) + (okb[i] && !eb[i].bending_defined);
        for (int k = 0; k < 2; k++) {
            const somac_efficiency *e = k ? &eb[i] : &ea[i];
            if ((k ? okb[i] : oka[i]) && e->propulsion_mean > 1.0 + 5e-4) {
                if (!nover++)
                    over_g = e->gamma;
            }
        }
    }
    if (nfail)
        fprintf(o.f, "\n  '-': the advancement did not converge (%d cases)%s\n", nfail,
                gam.to > somac_design_gamma_max(&c.design) * (1 + 1e-9)
                    ? "; gamma past 2 alpha_d is outside the design's range" : "");
    if (nstraight)
        fprintf(o.f, "\n  '-' bending: the catheter stays straight there (as at gamma = 0), so the bending\n"
                     "  efficiency is 0/0, undefined (%d cases)\n", nstraight);
    if (nover)
        fprintf(o.f, "\n  propulsion efficiency above 1 (first at gamma = %.1f deg): the tip moves along\n"
                     "  gamma by more than the push l_s + l_m there, because the bent section still\n"
                     "  swings toward gamma as it grows (it is a ratio of displacements, not an energy\n"
                     "  efficiency)%s\n", over_g * RAD2DEG,
                gam.to > somac_design_gamma_max(&c.design) * (1 + 1e-9)
                    ? "; near or past 2 alpha_d the tip springs bend past alpha_d" : "");
    rc = cli_out_emit(&o);
done:
    somac_free(s);
    free(gv);
    free(ea);
    free(eb);
    free(oka);
    free(okb);
    return rc;
}
