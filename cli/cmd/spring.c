/* cmd_spring.c -- somac spring stiffness|search|measure (paper Section V). */
#include <stdlib.h>
#include <string.h>

#include "cli.h"

static const char help[] =
    "Usage: somac spring stiffness --wire D --outer D --coils C [--E E] [--nu NU] [FILE]\n"
    "       somac spring search [--kb LIST] [--wire LIST] [--outer FROM:TO[:STEP]]\n"
    "                           [--coils FROM:TO[:STEP]] [--top N] [--E E] [--nu NU] [FILE]\n"
    "       somac spring measure --mass M --dl L1,L2,... --wire D --outer D\n"
    "                           [--kb K | --position N] [--gravity G] [--E E] [--nu NU] [FILE]\n"
    "  (each also takes --set S.K=VALUE and --json)\n"
    "\n"
    "Helical springs by Wahl's formulas: k_b = E d^4 / (32 c D) / (1 + E/2G),\n"
    "k_c = G d^4 / (8 c D^3), G = E / (2 + 2 nu), D = outer - wire.  The checks use\n"
    "the design (FILE, default the paper's): outer diameter within the magnet\n"
    "diameter, solid height c d below the spring length l_s, spring index D/d in\n"
    "4..16 (a warning).\n"
    "\n"
    "  stiffness   k_b, k_c, index and checks of one spring\n"
    "  search      feasible springs nearest each target k_b of --kb (a list: one\n"
    "              unit for the list, 1.28e-5,4.77e-5 or 12.8,47.7 uN m/rad), ranked\n"
    "              by relative error;\n"
    "              without --kb, the reachable k_b range.  Defaults from the\n"
    "              design's magnet diameter d_m (the paper's grid for 1.5 mm):\n"
    "              --wire d_m/15,d_m/10 (to 0.01 mm) --outer 2/3 d_m:d_m:d_m/30\n"
    "              --coils 3:7:1 --top 10; for the paper 0.1mm,0.15mm, 1mm:1.5mm:0.05mm\n"
    "  measure     k_c = m g / mean(dl) over the trials (with the standard deviation\n"
    "              of m g / dl_i), k_b from it, and e_kb = |k_b - k_design| / k_design\n"
    "              against --kb or the design's k_b,N at --position N\n"
    "\n"
    "Units: lengths 0.1mm, mass 5g, E 200GPa, k_b 1e-5 N m/rad (bare numbers SI).\n";

static int qty(const char *opt, const char *text, somac_quantity q, double *v)
{
    char msg[256];
    if (somac_parse_quantity(text, q, v, msg, sizeof msg)) {
        cli_error("spring: --%s: %s", opt, msg);
        return EXIT_USAGE;
    }
    /* a bare number is SI: "--wire 0.08" is 80 mm, no catheter spring */
    int bare = cli_bare_number(text);
    if (q == SOMAC_Q_LENGTH && cli_bare_hint("spring", opt, v, &bare, 1, 0.01, "mm", 1e3,
                                             "a catheter spring"))
        return EXIT_USAGE;
    return EXIT_OK;
}

/* FROM:TO[:STEP] */
static int range(const char *opt, const char *text, somac_quantity q, double def_step,
                 double r[3])
{
    char msg[300];
    if (somac_range_parse(text, q, def_step, r, msg, sizeof msg)) {
        cli_error("spring: --%s: %s", opt, msg);
        return EXIT_USAGE;
    }
    /* "--outer 1:1.5" is 1..1.5 m: no catheter spring */
    if (q == SOMAC_Q_LENGTH && cli_bare_text(text) && r[1] > 0.01) {
        cli_error("spring: --%s %s: a bare number is SI (%g..%g mm), implausible for a catheter "
                  "spring; did you mean %smm?", opt, cli_q(text), r[0] * 1e3, r[1] * 1e3,
                  cli_q(text));
        return EXIT_USAGE;
    }
    return EXIT_OK;
}

static json_t *props_json(const somac_spring *sp, const somac_spring_props *p)
{
    return cli_jpack("{s:f, s:f, s:f, s:f, s:f, s:f, s:f, s:f, s:f, s:f, s:b, s:b, s:b}", "wire",
                     sp->wire, "outer", sp->outer, "coils", sp->coils, "E", sp->E, "nu", sp->nu,
                     "D", p->D, "kb", p->kb, "kc", p->kc, "index", p->index, "solid_height",
                     p->solid, "fits", p->fits, "solid_ok", p->solid_ok, "index_ok", p->index_ok);
}

static void checks_text(FILE *f, const somac_design *d, const somac_spring *sp,
                        const somac_spring_props *p)
{
    fprintf(f, "  outer diameter %.3f mm within the %.3f mm magnets: %s\n", sp->outer * 1e3,
            d->magnet_diameter * 1e3, p->fits ? "yes" : "NO");
    fprintf(f, "  solid height %.3f mm below l_s = %.4f mm: %s\n", p->solid * 1e3,
            somac_design_spring_length(d) * 1e3, p->solid_ok ? "yes" : "NO");
    fprintf(f, "  spring index D/d = %.2f in 4..16: %s\n", p->index,
            p->index_ok ? "yes" : "no (warning: hard to wind or unstable)");
}

/* A comma list (one unit for the list, per-item units; cli_list()); bare
 * lengths above 10 mm refused with the SI hint, stiffnesses kept in (0, 1)
 * N m/rad with the hint of the spring.stiffness key. */
static int parse_list(const char *opt, const char *text, somac_quantity q, double *v, int max,
                      int *n)
{
    int bare[SOMAC_MAX_LIST];
    if (cli_list("spring", opt, text, q, v, max, n, bare))
        return EXIT_USAGE;
    if (q == SOMAC_Q_LENGTH)
        return cli_bare_hint("spring", opt, v, bare, *n, 0.01, "mm", 1e3, "a catheter spring");
    for (int i = 0; q == SOMAC_Q_STIFFNESS && i < *n; i++)
        if (!(v[i] > 0.0 && v[i] < 1.0)) {
            cli_error("spring: --%s: value %d: %g N m/rad is outside (0, 1) N m/rad%s", opt,
                      i + 1, v[i], bare[i] ? " (a bare number is SI; give a unit, e.g. "
                      "'12.7 uN m/rad' or '12.7e-6')" : "");
            return EXIT_USAGE;
        }
    return EXIT_OK;
}

int cmd_spring(int argc, char **argv)
{
    if (argc < 2 || argv[1][0] == '-') {
        if (argc >= 2 && (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h"))) {
            fputs(help, stdout);
            return EXIT_OK;
        }
        cli_error("spring: expected stiffness, search or measure (try 'somac spring --help')");
        return EXIT_USAGE;
    }
    const char *sub = argv[1];
    int which = !strcmp(sub, "stiffness") ? 0 : !strcmp(sub, "search") ? 1
              : !strcmp(sub, "measure") ? 2 : -1;
    if (which < 0) {
        cli_error("spring: unknown subcommand '%s' (stiffness, search, measure)", cli_q(sub));
        return EXIT_USAGE;
    }
    cli_common c;
    const char *wire_s = NULL, *outer_s = NULL, *coils_s = NULL, *E_s = NULL, *nu_s = NULL,
               *kb_s = NULL, *top_s = NULL, *mass_s = NULL, *dl_s = NULL, *pos_s = NULL,
               *g_s = NULL;
    cli_opt ex[] = {{.name = "wire", .dest = &wire_s},   {.name = "outer", .dest = &outer_s},
                    {.name = "coils", .dest = &coils_s}, {.name = "E", .dest = &E_s},
                    {.name = "nu", .dest = &nu_s},       {.name = "kb", .dest = &kb_s},
                    {.name = "top", .dest = &top_s},     {.name = "mass", .dest = &mass_s},
                    {.name = "dl", .dest = &dl_s},       {.name = "position", .dest = &pos_s},
                    {.name = "gravity", .dest = &g_s}};
    int rc = cli_parse(argc - 1, argv + 1, "spring", help, ex, 11, &c);
    if (rc != CLI_CONTINUE)
        return rc;
    somac_spring sp;
    somac_spring_default(&sp);
    if ((E_s && (rc = qty("E", E_s, SOMAC_Q_MODULUS, &sp.E)))
        || (nu_s && (rc = qty("nu", nu_s, SOMAC_Q_NUMBER, &sp.nu))))
        return rc;
    const somac_design *d = &c.design;
    char msg[300];
    somac_spring_props p;

    if (which == 0) { /* stiffness */
        if (!wire_s || !outer_s || !coils_s) {
            cli_error("spring stiffness: --wire, --outer and --coils are required");
            return EXIT_USAGE;
        }
        if ((rc = qty("wire", wire_s, SOMAC_Q_LENGTH, &sp.wire))
            || (rc = qty("outer", outer_s, SOMAC_Q_LENGTH, &sp.outer))
            || (rc = qty("coils", coils_s, SOMAC_Q_NUMBER, &sp.coils)))
            return rc;
        if (somac_spring_eval(&sp, d, &p, msg, sizeof msg)) {
            cli_error("spring stiffness: %s", msg);
            return EXIT_INPUT;
        }
        if (c.json)
            return cli_emit_json(props_json(&sp, &p));
        cli_out o;
        if ((rc = cli_out_open(&o)))
            return rc;
        fprintf(o.f, "Spring: wire %.3f mm, outer %.3f mm, %g active coils, E = %g GPa, nu = %g\n\n",
                sp.wire * 1e3, sp.outer * 1e3, sp.coils, sp.E * 1e-9, sp.nu);
        fprintf(o.f, "  mean coil diameter D = %.3f mm\n", p.D * 1e3);
        fprintf(o.f, "  k_b = %.4f e-5 N m/rad\n  k_c = %.3f N/m\n\n", p.kb * 1e5, p.kc);
        checks_text(o.f, d, &sp, &p);
        return cli_out_emit(&o);
    }
    if (which == 2) { /* measure */
        if (!mass_s || !dl_s || !wire_s || !outer_s) {
            cli_error("spring measure: --mass, --dl, --wire and --outer are required");
            return EXIT_USAGE;
        }
        if (kb_s && pos_s) {
            cli_error("spring measure: --kb and --position exclude each other");
            return EXIT_USAGE;
        }
        double mass, g = 9.80665, dl[256], kc, sd, kdes = 0;
        int n;
        if ((rc = qty("mass", mass_s, SOMAC_Q_MASS, &mass))
            || (g_s && (rc = qty("gravity", g_s, SOMAC_Q_NUMBER, &g)))
            || (rc = parse_list("dl", dl_s, SOMAC_Q_LENGTH, dl, 256, &n))
            || (rc = qty("wire", wire_s, SOMAC_Q_LENGTH, &sp.wire))
            || (rc = qty("outer", outer_s, SOMAC_Q_LENGTH, &sp.outer)))
            return rc;
        if (somac_spring_measure(mass, g, dl, n, &kc, &sd, msg, sizeof msg)) {
            cli_error("spring measure: %s", msg);
            return EXIT_INPUT;
        }
        sp.coils = 1; /* unused: D only */
        if (somac_spring_eval(&sp, d, &p, msg, sizeof msg)) {
            cli_error("spring measure: %s", msg);
            return EXIT_INPUT;
        }
        double kb = somac_spring_kb_from_kc(kc, p.D, sp.E, sp.nu);
        double kbsd = somac_spring_kb_from_kc(sd, p.D, sp.E, sp.nu);
        int one;
        if (kb_s && (rc = parse_list("kb", kb_s, SOMAC_Q_STIFFNESS, &kdes, 1, &one)))
            return rc;
        if (pos_s) {
            char *end;
            long k = strtol(pos_s, &end, 10);
            if (*end || k < 1 || k > d->segments) {
                cli_error("spring measure: --position '%s' is not a spring 1..%d", cli_q(pos_s),
                          d->segments);
                return EXIT_USAGE;
            }
            somac *s = somac_create(d);
            double kbd[SOMAC_MAX_SEGMENTS];
            int st = s ? somac_kb(s, kbd) : SOMAC_ENOMEM;
            if (st) {
                cli_error("spring measure: %s", s ? somac_errmsg(s) : "out of memory");
                somac_free(s);
                return cli_exit_for(st);
            }
            somac_free(s);
            kdes = kbd[k - 1];
        }
        double e = kdes > 0 ? somac_spring_ekb(kb, kdes) : 0;
        if (c.json) {
            json_t *j = cli_jpack("{s:f, s:f, s:i, s:f, s:f, s:f, s:f}", "kc", kc, "kc_sd", sd,
                                  "trials", n, "D", p.D, "kb", kb, "kb_sd", kbsd, "mass", mass);
            if (kdes > 0) {
                cli_jset(j, "kb_design", kdes);
                cli_jset(j, "e_kb", e);
            }
            return cli_emit_json(j);
        }
        cli_out o;
        if ((rc = cli_out_open(&o)))
            return rc;
        fprintf(o.f, "Measured spring: m = %g g, %d trials, D = %.3f mm\n\n", mass * 1e3, n,
                p.D * 1e3);
        fprintf(o.f, "  k_c = m g / mean(dl) = %.3f N/m  (sd over trials %.3f N/m)\n", kc, sd);
        fprintf(o.f, "  k_b = %.4f e-5 N m/rad  (sd %.4f e-5)\n", kb * 1e5, kbsd * 1e5);
        if (kdes > 0)
            fprintf(o.f, "  design k_b = %.4f e-5 N m/rad: e_kb = %.2f %%\n", kdes * 1e5, e * 100);
        return cli_out_emit(&o);
    }
    /* search: one ranking per --kb target */
    double target[SOMAC_MAX_SEGMENTS] = {0};
    int ntarget = 1;
    somac_spring_grid grid;
    somac_spring_grid_for(d, &grid);
    int top = 10;
    if ((kb_s && (rc = parse_list("kb", kb_s, SOMAC_Q_STIFFNESS, target, SOMAC_MAX_SEGMENTS,
                                  &ntarget)))
        || (wire_s && (rc = parse_list("wire", wire_s, SOMAC_Q_LENGTH, grid.wire,
                                       SOMAC_SPRING_MAX_WIRES, &grid.nwire)))
        || (outer_s && (rc = range("outer", outer_s, SOMAC_Q_LENGTH, 0.05e-3, grid.outer)))
        || (coils_s && (rc = range("coils", coils_s, SOMAC_Q_NUMBER, 1, grid.coils))))
        return rc;
    if (top_s) {
        char *end;
        long t = strtol(top_s, &end, 10);
        if (*end || t < 1 || t > 10000) {
            cli_error("spring search: --top '%s' is not a count in 1..10000", cli_q(top_s));
            return EXIT_USAGE;
        }
        top = (int)t;
    }
    json_t *searches = c.json ? json_array() : NULL, *j = NULL;
    cli_out o = {0};
    if (!c.json && (rc = cli_out_open(&o)))
        return rc;
    for (int t = 0; t < ntarget; t++) {
        somac_spring_candidate *cs;
        int nc;
        if ((rc = somac_spring_search(&sp, d, &grid, target[t], &cs, &nc, msg, sizeof msg))) {
            cli_error("spring search: %s", msg);
            json_decref(searches);
            if (!c.json) {
                fclose(o.f);
                free(o.buf);
            }
            return rc == SOMAC_EINVAL ? EXIT_USAGE : cli_exit_for(rc);
        }
        j = c.json ? json_array() : NULL;
        if (target[t] > 0) {
            if (!c.json)
                fprintf(o.f, "%sSprings nearest k_b = %.4f e-5 N m/rad (%d feasible of the grid)\n\n"
                             "  rank  wire [mm]  outer [mm]  coils  k_b [1e-5 N m/rad]  k_c [N/m]  error\n",
                        t ? "\n" : "", target[t] * 1e5, nc);
            for (int i = 0; i < nc && i < top; i++) {
                if (c.json) {
                    json_t *e = props_json(&cs[i].spring, &cs[i].props);
                    cli_jset(e, "error", cs[i].error);
                    json_array_append_new(j, e);
                } else {
                    fprintf(o.f, "  %4d  %9.3f  %10.3f  %5g  %18.4f  %9.3f  %5.2f %%%s\n", i + 1,
                            cs[i].spring.wire * 1e3, cs[i].spring.outer * 1e3, cs[i].spring.coils,
                            cs[i].props.kb * 1e5, cs[i].props.kc, cs[i].error * 100,
                            cs[i].props.index_ok ? "" : "  (index outside 4..16)");
                }
            }
            if (c.json)
                json_array_append_new(searches, cli_jpack("{s:f, s:O}", "kb", target[t], "springs", j));
        } else {
            const somac_spring_candidate *lo = &cs[0], *hi = &cs[nc - 1];
            if (c.json) {
                json_array_append_new(j, props_json(&lo->spring, &lo->props));
                json_array_append_new(j, props_json(&hi->spring, &hi->props));
            } else {
                fprintf(o.f, "Reachable k_b over %d feasible springs: %.2f .. %.2f e-5 N m/rad\n",
                        nc, lo->props.kb * 1e5, hi->props.kb * 1e5);
                fprintf(o.f, "  lowest:  wire %.3f mm, outer %.3f mm, %g coils\n",
                        lo->spring.wire * 1e3, lo->spring.outer * 1e3, lo->spring.coils);
                fprintf(o.f, "  highest: wire %.3f mm, outer %.3f mm, %g coils\n",
                        hi->spring.wire * 1e3, hi->spring.outer * 1e3, hi->spring.coils);
            }
        }
        somac_spring_candidates_free(cs);
        if (ntarget > 1) {
            json_decref(j);
            j = NULL;
        }
    }
    if (c.json) {
        /* "searches": one ranking per --kb target; "springs": the ranking of a
         * single target; "range": without --kb */
        json_t *root = j ? cli_jpack("{s:s, s:o}", "status", "ok",
                                     target[0] > 0 ? "springs" : "range", j)
                         : cli_jpack("{s:s}", "status", "ok");
        if (target[0] > 0)
            json_object_set_new(root, "searches", searches);
        else
            json_decref(searches);
        return cli_emit_json(root);
    }
    return cli_out_emit(&o);
}
