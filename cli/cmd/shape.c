/* cmd_shape.c -- somac shape: forward solve for a field direction. */
#include <stdlib.h>

#include "cli.h"
#include "write/figure.h"
#include "write/plots.h"

static const char help[] =
    "Usage: somac shape --theta ANGLE --free T [FILE] [--set S.K=VALUE]... [--json]\n"
    "                   [--out DIR]\n"
    "\n"
    "Forward kinetostatic solve (the theoretical shapes of the paper's Fig. 7):\n"
    "the spring angles with T free segments when the field, of the design's\n"
    "strength, is turned from 0 to ANGLE.  Stiffnesses: spring.stiffness if the\n"
    "design gives it, otherwise the recursive design.\n"
    "\n"
    "  --theta ANGLE        field direction, e.g. 120deg (a bare number is rad)\n"
    "  --free T             free segments, 1..N\n"
    "  FILE, --set, --json  as for 'somac design'; JSON keys theta, alpha,\n"
    "                       magnets [[y, z] for magnets 1..T+1], status\n"
    "  --out DIR            also write shape.csv (one row per magnet) and the figure\n"
    "                       shape (.png, .svg, .pdf) into DIR\n"
    "  --help               show this help\n";

int cmd_shape(int argc, char **argv)
{
    cli_common c;
    const char *theta_s = NULL, *free_s = NULL, *out_s = NULL;
    cli_opt ex[] = {{.name = "theta", .dest = &theta_s}, {.name = "free", .dest = &free_s},
                    {.name = "out", .dest = &out_s}};
    int rc = cli_parse(argc, argv, "shape", help, ex, 3, &c);
    if (rc != CLI_CONTINUE)
        return rc;
    if (!theta_s || !free_s) {
        cli_error("shape: --theta and --free are required (try 'somac shape --help')");
        return EXIT_USAGE;
    }
    double theta;
    if ((rc = cli_angle("theta", theta_s, &theta)))
        return rc;
    char *end;
    long t = strtol(free_s, &end, 10);
    if (*end || end == free_s || t < 1 || t > c.design.segments) {
        cli_error("shape: --free '%s' is not a segment count in 1..%d", cli_q(free_s),
                  c.design.segments);
        return EXIT_USAGE;
    }
    if (fabs(theta) > 2.0 * M_PI) {
        cli_error("shape: --theta %s is outside -360..360 deg%s", cli_q(theta_s),
                  fabs(theta) <= 360.0 && cli_bare_number(theta_s) ? "; a bare number is radians: did you mean "
                                         "degrees (e.g. 120deg)?" : "");
        return EXIT_USAGE;
    }
    if (out_s) fig_prefetch(); /* cairo loads while the shape is solved */
    somac *s = somac_create(&c.design);
    if (!s) {
        cli_error("out of memory");
        return EXIT_IO;
    }
    somac_state st;
    int status = somac_shape_state(s, theta, (int)t, &st);
    if (status != SOMAC_OK) {
        cli_error("shape: %s", somac_errmsg(s));
        somac_free(s);
        return cli_exit_for(status);
    }
    somac_state_denoise(&c.design, &st);
    if (out_s) {
        outdir od;
        if ((rc = cli_outdir_figures("shape", out_s, &od))) {
            somac_free(s);
            return rc;
        }
        FILE *f;
        if ((f = outdir_open(&od, "shape.csv"))) {
            fprintf(f, "magnet,y [mm],z [mm],alpha [deg],torque [N m]\n");
            for (int i = 0; i <= t; i++) {
                fprintf(f, "%d,%.10g,%.10g,", i + 1, st.pos[i][0] * 1e3, st.pos[i][1] * 1e3);
                if (i < t)
                    fprintf(f, "%.10g,%.10g", st.alpha[i] * RAD2DEG, st.torque[i]);
                else
                    fputc(',', f);
                fputc('\n', f);
            }
            outdir_close(&od, f, "shape.csv");
        }
        char title[96], ctitle[64];
        snprintf(title, sizeof title, "Forward shape, t = %ld free segments", t);
        snprintf(ctitle, sizeof ctitle, "\xce\xb8 = %.4g\xc2\xb0", theta * RAD2DEG);
        const somac_state *sts[1] = {&st};
        const char *pt[1] = {"model"}, *ct[1] = {ctitle};
        double th[1] = {st.theta};
        plot_shape_opts po = {.theta = th, .title = title, .gamma = NAN};
        plots_draw_in_process(1); /* PNG, SVG and PDF drawn by somac, magnets to scale */
        if (plot_shapes_ex(&od, "shape", s, 1, 1, sts, pt, ct, &po))
            outdir_error(&od, "shape figure failed");
        if ((rc = outdir_commit(&od))) {
            somac_free(s);
            return rc;
        }
    }
    somac_free(s);
    if (c.json) {
        json_t *mag = json_array();
        for (int i = 0; i <= t; i++)
            json_array_append_new(mag, cli_jpoint(st.pos[i]));
        return cli_emit_json(cli_jpack(
            "{s:s, s:f, s:i, s:o, s:o, s:o, s:i, s:o, s:o}", "status", "ok", "theta", st.theta,
            "free", (int)t, "alpha", cli_jarray(st.alpha, (int)t), "magnets", mag,
            "torque", cli_jarray(st.torque, (int)t), "snaps", st.snaps, "solver",
            cli_jstats(&st.stats), "contact",
            st.contact[0] ? cli_jpack("[i, i]", st.contact[0], st.contact[1]) : json_false()));
    }
    cli_out o;
    if ((rc = cli_out_open(&o)))
        return rc;
    fprintf(o.f, "Forward shape: theta = %g deg, %ld free segments\n\n",
            theta * RAD2DEG, t);
    fprintf(o.f, "  spring   alpha [deg]   torque [1e-5 N m]\n");
    for (int i = 0; i < t; i++)
        fprintf(o.f, "  %6d   %11.4f   %17.4f\n", i + 1, st.alpha[i] * RAD2DEG,
                st.torque[i] * 1e5);
    fprintf(o.f, "\n  magnet   y [mm]      z [mm]\n");
    for (int i = 0; i <= t; i++)
        fprintf(o.f, "  %6d   %9.4f   %9.4f%s\n", i + 1, st.pos[i][0] * 1e3,
                st.pos[i][1] * 1e3, i == t ? "   (clamped)" : "");
    if (st.snaps)
        fprintf(o.f, "\n  note: the chain snapped %d time(s) on the way from 0\n",
                st.snaps);
    if (st.contact[0])
        fprintf(o.f, "\n  warning: magnets %d and %d overlap; the model has no contact, so this "
                     "state is not physical\n", st.contact[0], st.contact[1]);
    return cli_out_emit(&o);
}
