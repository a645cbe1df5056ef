/* cmd_optimize.c -- somac optimize: the best buildable design over free
 * parameters (issue 12), written as an INI file every command reads. */
#include <stdlib.h>
#include <string.h>

#include "cli.h"

static const char help[] =
    "Usage: somac optimize [DESIGN] [--free LIST] [--segments FROM:TO] [--objective pivot|efficiency]\n"
    "                      [--ekb E] [--catalogue FILE.csv] [--maxeval N] [--out DIR]\n"
    "                      [--set S.K=VALUE]... [--json]\n"
    "\n"
    "Chooses the free design parameters to minimise the worst steering-pivot error\n"
    "sigma_gamma (eq. 14) over the design's range gamma = 0..2 alpha_d (or, with\n"
    "--objective efficiency, to maximise the worst mean bending efficiency over\n"
    "gamma >= 30 deg), subject to every designed k_b being buildable: within e_kb of\n"
    "a spring of the design's wire/coil grid ('somac spring search') or of a\n"
    "catalogue unit.  The stiffness design is re-run for every candidate.  NLopt\n"
    "COBYLA on the continuous parameters; an outer loop over N.\n"
    "\n"
    "  --free LIST          free parameters, from field.beta, field.strength,\n"
    "                       spring.bend_radius (default field.beta,field.strength);\n"
    "                       bounds beta 5..45 deg, |B| 0.5..1.5 x, r_d 0.55 d_m..2 x\n"
    "  --segments FROM:TO   also loop over N (default: the design's N)\n"
    "  --objective O        pivot (default) or efficiency\n"
    "  --ekb E              largest e_kb of a buildable spring (default 5%%)\n"
    "  --catalogue FILE     buildable = a catalogue unit (as 'somac select')\n"
    "  --maxeval N          evaluations per N (default 80)\n"
    "  --out DIR            output directory (default somac-optimize): best.ini (the\n"
    "                       best design, read by every command), tradeoff.csv (every\n"
    "                       evaluation), optimize.json\n"
    "  FILE, --set, --json  as for 'somac design'\n"
    "\n"
    "Exit 5 when no buildable design was met (the files are still written).\n";

static int parse_free(const char *text, int *mask)
{
    *mask = 0;
    char buf[200];
    snprintf(buf, sizeof buf, "%s", text);
    for (char *save = NULL, *w = strtok_r(buf, ",", &save); w; w = strtok_r(NULL, ",", &save)) {
        while (*w == ' ')
            w++;
        for (size_t k = strlen(w); k && w[k - 1] == ' '; k--)
            w[k - 1] = '\0';
        if (!strcmp(w, "field.beta") || !strcmp(w, "beta"))
            *mask |= SOMAC_OPT_BETA;
        else if (!strcmp(w, "field.strength") || !strcmp(w, "field"))
            *mask |= SOMAC_OPT_FIELD;
        else if (!strcmp(w, "spring.bend_radius") || !strcmp(w, "bend_radius"))
            *mask |= SOMAC_OPT_BEND_RADIUS;
        else {
            cli_error("optimize: --free: '%s' is not a free parameter (field.beta, "
                      "field.strength, spring.bend_radius; N with --segments)", cli_q(w));
            return EXIT_USAGE;
        }
    }
    if (!*mask) {
        cli_error("optimize: --free is empty");
        return EXIT_USAGE;
    }
    return EXIT_OK;
}

/* The design as an INI file in display units (the recursion designs k_b). */
static void write_ini(FILE *f, const somac_design *d, const somac_optimize_point *p)
{
    fprintf(f, "; somac %s optimize: the best buildable design found\n", SOMAC_VERSION);
    fprintf(f, "; worst sigma_gamma %.6g mm, worst bending efficiency %.4f, worst e_kb %.3g %%\n\n",
            p->sigma_worst * 1e3, p->bending_worst, p->ekb_worst * 100);
    fprintf(f, "[magnet]\nremanence = %.10g T\ndiameter  = %.10g mm\nlength    = %.10g mm\n\n",
            d->remanence, d->magnet_diameter * 1e3, d->magnet_length * 1e3);
    fprintf(f, "[spring]\nbend_radius  = %.10g mm\ndesign_angle = %.10g deg\nsegments     = %d\n\n",
            d->bend_radius * 1e3, d->design_angle * RAD2DEG, d->segments);
    fprintf(f, "[field]\nstrength = %.10g mT\nbeta     = %.10g deg\n\n[lumen]\ndistance = %.10g mm\n",
            d->field * 1e3, d->beta * RAD2DEG, d->lumen_distance * 1e3);
}

static json_t *point_json(const somac_optimize_point *p)
{
    json_t *o = cli_jpack("{s:i, s:f, s:f, s:f, s:s, s:b}", "segments", p->segments, "beta",
                          p->beta, "field", p->field, "bend_radius", p->bend_radius, "status",
                          somac_strerror(p->status), "buildable", p->buildable);
    if (p->status == SOMAC_OK) {
        cli_jset(o, "sigma_worst", p->sigma_worst);
        cli_jset(o, "bending_worst", p->bending_worst);
        if (isfinite(p->ekb_worst))
            cli_jset(o, "ekb_worst", p->ekb_worst);
    }
    return o;
}

int cmd_optimize(int argc, char **argv)
{
    cli_common c;
    const char *free_s = NULL, *seg_s = NULL, *obj_s = NULL, *ekb_s = NULL, *cat_s = NULL,
               *max_s = NULL, *out_s = "somac-optimize";
    cli_opt ex[] = {{.name = "free", .dest = &free_s},   {.name = "segments", .dest = &seg_s},
                    {.name = "objective", .dest = &obj_s}, {.name = "ekb", .dest = &ekb_s},
                    {.name = "catalogue", .dest = &cat_s}, {.name = "catalog", .dest = &cat_s},
                    {.name = "maxeval", .dest = &max_s},   {.name = "out", .dest = &out_s}};
    int rc = cli_parse(argc, argv, "optimize", help, ex, 8, &c);
    if (rc != CLI_CONTINUE)
        return rc;
    somac_optimize_opts o;
    memset(&o, 0, sizeof o);
    if (free_s && (rc = parse_free(free_s, &o.free)))
        return rc;
    if (seg_s) {
        char tail;
        if (sscanf(seg_s, "%d:%d%c", &o.seg_min, &o.seg_max, &tail) != 2 || o.seg_min < 2
            || o.seg_max > SOMAC_MAX_SEGMENTS || o.seg_min > o.seg_max) {
            cli_error("optimize: --segments '%s': expected FROM:TO, whole numbers in 2..%d",
                      cli_q(seg_s), SOMAC_MAX_SEGMENTS);
            return EXIT_USAGE;
        }
    }
    if (obj_s) {
        if (!strcmp(obj_s, "pivot"))
            o.objective = SOMAC_OPT_PIVOT;
        else if (!strcmp(obj_s, "efficiency"))
            o.objective = SOMAC_OPT_EFFICIENCY;
        else {
            cli_error("optimize: --objective '%s': expected pivot or efficiency", cli_q(obj_s));
            return EXIT_USAGE;
        }
    }
    if (ekb_s && (rc = cli_relative("optimize", "ekb", ekb_s, "5% or 0.05", &o.ekb_max)))
        return rc;
    if (max_s) {
        char *end;
        long m = strtol(max_s, &end, 10);
        if (end == max_s || *end || m < 1 || m > 100000) {
            cli_error("optimize: --maxeval '%s' is not a count in 1..100000", cli_q(max_s));
            return EXIT_USAGE;
        }
        o.maxeval = (int)m;
    }
    somac_catalogue_item *items = NULL;
    char msg[400];
    if (cat_s) {
        int st = somac_catalogue_read(cat_s, &items, &o.ncatalogue, msg, sizeof msg);
        if (st) {
            cli_error("optimize: %s", msg);
            return cli_exit_for(st);
        }
        o.catalogue = items;
    }
    somac_optimize_result r;
    int st = somac_optimize(&c.design, &o, &r, msg, sizeof msg);
    somac_catalogue_free(items);
    if (st) {
        cli_error("optimize: %s", msg);
        return cli_exit_for(st);
    }
    /* the start design, evaluated as the optimiser's first point of its N */
    const somac_optimize_point *start = r.ntrace ? &r.trace[0] : NULL;
    json_t *trace = json_array();
    for (int i = 0; i < r.ntrace; i++)
        json_array_append_new(trace, point_json(&r.trace[i]));
    json_t *root = cli_jpack("{s:s, s:b, s:o, s:o, s:o}", "status", "ok", "found", r.found,
                             "best", r.found ? point_json(&r.best_point) : json_null(),
                             "best_design", cli_design_json(&r.best), "trace", trace);
    outdir od;
    if ((rc = outdir_begin(&od, out_s))) {
        json_decref(root);
        somac_optimize_free(&r);
        return rc;
    }
    FILE *f;
    if (r.found && (f = outdir_open(&od, "best.ini"))) {
        write_ini(f, &r.best, &r.best_point);
        outdir_close(&od, f, "best.ini");
    }
    if ((f = outdir_open(&od, "tradeoff.csv"))) {
        fprintf(f, "segments,beta [deg],field.strength [mT],bend_radius [mm],status,"
                   "sigma_worst [mm],bending_worst,ekb_worst [%%],buildable\n");
        for (int i = 0; i < r.ntrace; i++) {
            const somac_optimize_point *p = &r.trace[i];
            fprintf(f, "%d,%.10g,%.10g,%.10g,%s,", p->segments, p->beta * RAD2DEG, p->field * 1e3,
                    p->bend_radius * 1e3, somac_strerror(p->status));
            if (p->status == SOMAC_OK && isfinite(p->ekb_worst))
                fprintf(f, "%.10g,%.10g,%.10g,%d\n", p->sigma_worst * 1e3, p->bending_worst,
                        p->ekb_worst * 100, p->buildable);
            else
                fprintf(f, ",,,0\n");
        }
        outdir_close(&od, f, "tradeoff.csv");
    }
    if (c.json)
        json_incref(root);
    cli_write_json(&od, "optimize.json", root);
    if ((rc = outdir_commit(&od))) {
        if (c.json)
            json_decref(root);
        somac_optimize_free(&r);
        return rc;
    }
    int found = r.found;
    if (!found) {
        /* a failure prints only its one line (the files are written) */
        json_decref(c.json ? root : NULL);
        somac_optimize_free(&r);
        cli_error("optimize: no buildable design within e_kb %.3g %% was met in %d evaluations "
                  "(see %s/tradeoff.csv); widen --ekb, --free or the bounds",
                  (o.ekb_max ? o.ekb_max : 0.05) * 100, r.ntrace, out_s);
        return EXIT_DESIGN;
    }
    if (c.json) {
        rc = cli_emit_json(root);
    } else {
        cli_out out;
        if ((rc = cli_out_open(&out)) == 0) {
            fprintf(out.f, "Buildable-design optimisation (%d evaluations; e_kb <= %.3g %%%s)\n\n",
                    r.ntrace, (o.ekb_max ? o.ekb_max : 0.05) * 100,
                    cat_s ? ", catalogue" : ", the design's spring grid");
            fprintf(out.f, "                        N   beta [deg]   |B| [mT]   r_d [mm]   "
                           "max sigma [mm]   min bending   max e_kb [%%]\n");
            const somac_optimize_point *rows[2] = {start, found ? &r.best_point : NULL};
            const char *name[2] = {seg_s ? "first point" : "start", "best buildable"};
            for (int k = 0; k < 2; k++) {
                const somac_optimize_point *p = rows[k];
                if (!p) {
                    fprintf(out.f, "  %-18s  none met\n", name[k]);
                    continue;
                }
                if (p->status != SOMAC_OK) {
                    fprintf(out.f, "  %-18s %3d   %10.3f   %8.3f   %8.4f   %s\n", name[k],
                            p->segments, p->beta * RAD2DEG, p->field * 1e3, p->bend_radius * 1e3,
                            somac_strerror(p->status));
                    continue;
                }
                fprintf(out.f, "  %-18s %3d   %10.3f   %8.3f   %8.4f   %14.5f   %11.3f   %12.2f\n",
                        name[k], p->segments, p->beta * RAD2DEG, p->field * 1e3,
                        p->bend_radius * 1e3, p->sigma_worst * 1e3, p->bending_worst,
                        p->ekb_worst * 100);
            }
            fprintf(out.f, "\n  written: %s/best.ini, tradeoff.csv, optimize.json\n", out_s);
            rc = cli_out_emit(&out);
        }
    }
    somac_optimize_free(&r);
    return rc;
}
