/* cmd_advance.c -- somac advance: steering-pivot advancement toward gamma. */
#include "cli.h"
#include <string.h>

#include "write/figure.h"
#include "write/plots.h"

static const char help[] =
    "Usage: somac advance --gamma ANGLE [FILE] [--open-loop] [--set S.K=VALUE]... [--json]\n"
    "                     [--out DIR]\n"
    "\n"
    "Steering-pivot advancement (paper Section IV-A): for t = 2..N free segments,\n"
    "the field direction theta and spring angles that keep the tip aligned with\n"
    "the lumen centre in direction gamma, the pivot (magnet t) positions, and the\n"
    "pivot errors sigma_gamma (eq. 14) and d_gamma,max (eq. 15).\n"
    "\n"
    "  --gamma ANGLE        target direction in 0..180 deg, e.g. 130deg\n"
    "                       (a bare number is rad)\n"
    "  FILE, --set, --json  as for 'somac design'; JSON keys gamma, theta, alpha,\n"
    "                       magnets, pivot, sigma, dmax, status (SI units)\n"
    "  --open-loop          with a [source]: apply the uniform model's theta\n"
    "                       schedule in the source (forward solves) instead of\n"
    "                       solving the compensated schedule in it\n"
    "  With a [source] (or --open-loop) the output adds the shift from the uniform\n"
    "  model (JSON: tip_shift, loads per state and magnet, source).\n"
    "  --out DIR            also write advance.csv (one row per state and magnet),\n"
    "                       advance.json and the figure advance (.png, .svg, .pdf) into DIR\n"
    "  --help               show this help\n";

/* One row per state t and magnet i: the shape, alpha_i and theta. */
static void write_csv(FILE *f, const somac_advance *a)
{
    fprintf(f, "t,magnet,y [mm],z [mm],alpha [deg],theta [deg],pivot\n");
    for (int t = 2; t <= a->segments; t++) {
        const somac_state *st = &a->state[t - 2];
        for (int i = 0; i <= t; i++) {
            fprintf(f, "%d,%d,%.10g,%.10g,", t, i + 1, st->pos[i][0] * 1e3, st->pos[i][1] * 1e3);
            if (i < t)
                fprintf(f, "%.10g", st->alpha[i] * RAD2DEG);
            fprintf(f, ",%.10g,%d\n", st->theta * RAD2DEG, i + 1 == t);
        }
    }
}

int cli_gamma(const char *cmd, const char *gamma_s, double *gamma)
{
    int rc;
    if (!gamma_s) {
        cli_error("%s: --gamma is required (try 'somac %s --help')", cmd, cmd);
        return EXIT_USAGE;
    }
    if ((rc = cli_angle("gamma", gamma_s, gamma)))
        return rc;
    if (*gamma < 0.0 || *gamma > M_PI) {
        if (*gamma > M_PI && *gamma <= 180.0 && cli_bare_number(gamma_s))
            cli_error("%s: --gamma %s is outside 0..pi rad; a bare number is "
                      "radians: did you mean --gamma %sdeg?", cmd, cli_q(gamma_s), cli_q(gamma_s));
        else
            cli_error("%s: --gamma %s is outside 0..180 deg", cmd, cli_q(gamma_s));
        return EXIT_USAGE;
    }
    return EXIT_OK;
}

/* The source's settings, as the design file gives them (SI). */
json_t *cli_source_json(const somac_design *d)
{
    const somac_source_spec *sp = &d->source;
    if (sp->kind == SOMAC_SOURCE_COILS)
        return cli_jpack("{s:s, s:f, s:f, s:o, s:f}", "type", "coils", "radius", sp->radius,
                         "separation", sp->separation, "centre", cli_jpoint(sp->centre),
                         "strength", d->field);
    if (sp->kind == SOMAC_SOURCE_MAGNET)
        return cli_jpack("{s:s, s:f, s:f, s:f, s:f, s:o, s:s}", "type", "magnet", "remanence",
                         sp->remanence, "diameter", sp->diameter, "length", sp->length,
                         "height", sp->height,
                         "aim", sp->aim_tip ? json_string("tip") : cli_jpoint(sp->aim),
                         "model", sp->dipole ? "dipole" : "cylinder");
    if (sp->kind == SOMAC_SOURCE_SYSTEM) {
        json_t *coils = json_array();
        for (int k = 0; k < SOMAC_SPEC_MAX_COILS && sp->coil[k].radius > 0.0; k++)
            json_array_append_new(coils, cli_jpack("{s:o, s:o, s:f, s:f, s:f}", "centre",
                                                   cli_jarray(sp->coil[k].centre, 3), "axis",
                                                   cli_jarray(sp->coil[k].axis, 3), "radius",
                                                   sp->coil[k].radius, "turns",
                                                   sp->coil[k].turns > 0 ? sp->coil[k].turns : 1.0,
                                                   "current_bound", sp->coil[k].current));
        return cli_jpack("{s:s, s:o, s:o, s:f, s:f}", "type", "system", "coils", coils, "aim",
                         cli_jpoint(sp->aim), "gradient_weight", sp->gradient_weight,
                         "strength", d->field);
    }
    return cli_jpack("{s:s, s:f}", "type", "uniform", "strength", d->field);
}

static json_t *loads_json(const somac_source_advance *r)
{
    json_t *all = json_array();
    for (int t = 2; t <= r->adv.segments; t++) {
        const somac_loads *L = &r->loads[t - 2];
        json_t *B = json_array(), *F = json_array(), *oop = json_array(), *tq = json_array();
        for (int i = 0; i < t; i++) {
            json_array_append_new(B, cli_jarray(L->B[i], 3));
            json_array_append_new(F, cli_jarray(L->force[i], 3));
            json_array_append_new(oop, cli_jreal(L->force[i][0]));
            json_array_append_new(tq, cli_jarray(L->torque[i], 3));
        }
        json_array_append_new(all, cli_jpack("{s:i, s:o, s:o, s:o, s:o, s:o, s:o}", "t", t,
                                             "B", B, "force", F, "out_of_plane_force", oop,
                                             "field_torque", tq, "spring_field_torque",
                                             cli_jarray(L->field_torque, t),
                                             "spring_gradient_torque",
                                             cli_jarray(L->force_torque, t)));
    }
    return all;
}

static json_t *to_json(const somac_advance *a)
{
    json_t *theta = json_array(), *alpha = json_array(), *mags = json_array(),
           *pivot = json_array(), *solver = json_array();
    for (int t = 2; t <= a->segments; t++) {
        const somac_state *st = &a->state[t - 2];
        json_t *m = json_array();
        for (int i = 0; i <= t; i++)
            json_array_append_new(m, cli_jpoint(st->pos[i]));
        json_array_append_new(theta, cli_jreal(st->theta));
        json_array_append_new(alpha, cli_jarray(st->alpha, t));
        json_array_append_new(mags, m);
        json_array_append_new(pivot, cli_jpoint(a->pivot[t - 2]));
        json_t *js = cli_jstats(&st->stats);
        json_object_set_new(js, "contact", st->contact[0]
                                               ? cli_jpack("[i, i]", st->contact[0], st->contact[1])
                                               : json_false());
        json_array_append_new(solver, js);
    }
    return cli_jpack("{s:s, s:f, s:o, s:o, s:o, s:o, s:f, s:f, s:o, s:o}", "status", "ok",
                     "gamma", a->gamma, "theta", theta, "alpha", alpha, "magnets", mags,
                     "pivot", pivot, "sigma", a->sigma, "dmax", a->dmax, "target",
                     cli_jpoint(a->target), "solver", solver);
}

static void to_text(FILE *f, const somac_advance *a)
{
    fprintf(f, "Steering-pivot advancement toward gamma = %g deg\n", a->gamma * RAD2DEG);
    fprintf(f, "  lumen centre p_t = (%.4f, %.4f) mm\n\n", a->target[0] * 1e3,
            a->target[1] * 1e3);
    fprintf(f, "   t   theta [deg]   pivot y [mm]   pivot z [mm]   alpha_1..t [deg]\n");
    for (int t = 2; t <= a->segments; t++) {
        const somac_state *st = &a->state[t - 2];
        fprintf(f, "  %2d   %11.4f   %12.4f   %12.4f  ", t, st->theta * RAD2DEG,
                a->pivot[t - 2][0] * 1e3, a->pivot[t - 2][1] * 1e3);
        for (int i = 0; i < t; i++)
            fprintf(f, " %.4f", st->alpha[i] * RAD2DEG);
        fputc('\n', f);
    }
    fprintf(f, "\n  sigma_gamma = %.4f mm   d_gamma,max = %.4f mm\n", a->sigma * 1e3,
            a->dmax * 1e3);
    for (int t = 2; t <= a->segments; t++)
        if (a->state[t - 2].contact[0])
            fprintf(f, "  warning: at t = %d magnets %d and %d overlap (no contact in the model)\n",
                    t, a->state[t - 2].contact[0], a->state[t - 2].contact[1]);
    fprintf(f, "\n  magnet centres (y, z) [mm], magnet 1 (tip) first:\n");
    for (int t = 2; t <= a->segments; t++) {
        const somac_state *st = &a->state[t - 2];
        fprintf(f, "  t = %d:", t);
        for (int i = 0; i <= t; i++)
            fprintf(f, " (%.3f, %.3f)", st->pos[i][0] * 1e3, st->pos[i][1] * 1e3);
        fputc('\n', f);
    }
}

int cmd_advance(int argc, char **argv)
{
    cli_common c;
    const char *gamma_s = NULL, *out_s = NULL;
    int open_loop = 0;
    cli_opt ex[] = {{.name = "gamma", .dest = &gamma_s}, {.name = "open-loop", .flag = &open_loop},
                    {.name = "out", .dest = &out_s}};
    int rc = cli_parse(argc, argv, "advance", help, ex, 3, &c);
    if (rc != CLI_CONTINUE)
        return rc;
    double gamma;
    if ((rc = cli_gamma("advance", gamma_s, &gamma)))
        return rc;
    if (gamma > somac_design_gamma_max(&c.design) * (1.0 + 1e-9))
        cli_warn("advance: --gamma %.4g deg is past this design's range 0..%.4g deg (2 alpha_d): "
                 "the tip springs must bend past alpha_d = %.4g deg",
                 gamma * RAD2DEG, somac_design_gamma_max(&c.design) * RAD2DEG,
                 c.design.design_angle * RAD2DEG);
    if (out_s) fig_prefetch(); /* cairo loads while the advance is solved */
    somac *s = somac_create(&c.design);
    if (!s) {
        cli_error("out of memory");
        return EXIT_IO;
    }
    static somac_advance a;
    static somac_source_advance r;
    int in_source = open_loop || c.design.source.kind != SOMAC_SOURCE_UNIFORM
                    || c.design.gravity * c.design.magnet_density != 0.0;
    int status = in_source ? somac_advance_source(s, gamma, open_loop, &r)
                           : somac_advance_gamma(s, gamma, &a);
    if (in_source)
        a = r.adv;
    if (status != SOMAC_OK) {
        cli_error("advance: %s", somac_errmsg(s));
        somac_free(s);
        return cli_exit_for(status);
    }
    somac_advance_denoise(&c.design, &a);
    if (out_s) {
        outdir od;
        if ((rc = cli_outdir_figures("advance", out_s, &od))) {
            somac_free(s);
            return rc;
        }
        FILE *f;
        if ((f = outdir_open(&od, "advance.csv"))) {
            write_csv(f, &a);
            outdir_close(&od, f, "advance.csv");
        }
        cli_write_json(&od, "advance.json", to_json(&a));
        const somac_state *st[SOMAC_MAX_SEGMENTS];
        char tt[SOMAC_MAX_SEGMENTS][48], title[128];
        const char *ct[SOMAC_MAX_SEGMENTS];
        double th[SOMAC_MAX_SEGMENTS], tv[SOMAC_MAX_SEGMENTS];
        for (int t = 2; t <= a.segments; t++) {
            st[t - 2] = &a.state[t - 2];
            snprintf(tt[t - 2], sizeof tt[t - 2], "t = %d, \xce\xb8 = %.1f\xc2\xb0", t,
                     a.state[t - 2].theta * RAD2DEG);
            ct[t - 2] = tt[t - 2];
            th[t - 2] = a.state[t - 2].theta;
            tv[t - 2] = t;
        }
        snprintf(title, sizeof title, "Advancement toward \xce\xb3 = %.4g\xc2\xb0, lengths t = 2..%d%s",
                 gamma * RAD2DEG, a.segments, open_loop ? " (open loop)" : "");
        const char *pt[1] = {in_source ? "in the design's field source" : "uniform field"};
        double mark[1][2] = {{a.pivot[0][0], a.pivot[0][1]}};
        double tg[1][2] = {{a.target[0], a.target[1]}};
        plot_shape_opts po = {.mark = (const double (*)[2])mark, .target = (const double (*)[2])tg,
                              .gamma = gamma, .theta = th, .title = title,
                              .key_name = "free segments t", .key_value = tv};
        plots_draw_in_process(1); /* PNG, SVG and PDF drawn by somac, magnets to scale */
        if (plot_shapes_ex(&od, "advance", s, 1, a.segments - 1, st, pt, ct, &po))
            outdir_error(&od, "advance figure failed");
        if ((rc = outdir_commit(&od))) {
            somac_free(s);
            return rc;
        }
    }
    somac_free(s);
    {
        int tw = 2; /* one warning: the state with the largest bend */
        double big = 0.0, al[SOMAC_MAX_SEGMENTS] = {0};
        for (int t = 2; t <= a.segments; t++)
            for (int i = 0; i < t; i++)
                if (fabs(a.state[t - 2].alpha[i]) > big) {
                    big = fabs(a.state[t - 2].alpha[i]);
                    tw = t;
                }
        memcpy(al, a.state[tw - 2].alpha, sizeof(double) * (size_t)tw);
        char where[32];
        snprintf(where, sizeof where, "state t = %d", tw);
        cli_warn_alpha("advance", &c.design, al, tw, where);
    }
    if (c.json) {
        json_t *j = to_json(&a);
        if (in_source) {
            json_object_set_new(j, "open_loop", json_boolean(open_loop));
            cli_jset(j, "tip_shift", r.tip_shift);
            cli_jset(j, "shape_shift", r.shape_shift);
            cli_jset(j, "gradient_ratio", r.gradient_ratio);
            json_object_set_new(j, "loads", loads_json(&r));
            json_object_set_new(j, "source", cli_source_json(&c.design));
        }
        return cli_emit_json(j);
    }
    cli_out o;
    if ((rc = cli_out_open(&o)))
        return rc;
    to_text(o.f, &a);
    if (in_source) {
        fprintf(o.f, "\n  in the source (%s, %s): largest shift from the uniform model: tip "
                "%.4f mm, any magnet %.4f mm\n", c.design.source.kind == SOMAC_SOURCE_COILS    ? "coil pair"
                : c.design.source.kind == SOMAC_SOURCE_MAGNET ? "magnet"
                : c.design.source.kind == SOMAC_SOURCE_SYSTEM ? "coil system"
                                                              : "uniform field",
                open_loop ? "open loop" : "compensated", r.tip_shift * 1e3, r.shape_shift * 1e3);
        fprintf(o.f, "  gradient-force / field torque on the pivot spring: up to %.4f; "
                "out-of-plane force up to %.4g mN\n", r.gradient_ratio, r.out_of_plane * 1e3);
    }
    return cli_out_emit(&o);
}
