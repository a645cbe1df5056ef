/* cmd/actuate.c -- somac actuate: the commands (EPM pose, coil pair angle
 * and current) that drive the advancement toward gamma in the design's
 * source. */
#include "cli.h"

static const char help[] =
    "Usage: somac actuate --gamma ANGLE [FILE] [--set S.K=VALUE]... [--json]\n"
    "\n"
    "Per state t = 2..N of the advancement toward gamma, solved in the design's\n"
    "[source] (compensated): for a magnet (EPM) its centre and north axis, and the\n"
    "same as position + unit quaternion (w, x, y, z; +z onto the axis) for a robot\n"
    "controller; for a coil pair the pair's angle theta, its axis and the current\n"
    "(A per one-turn loop); the field B and gradient G at every magnet.\n"
    "\n"
    "  --gamma ANGLE        target direction in 0..180 deg\n"
    "  FILE, --set, --json  as for 'somac design'; JSON keys gamma, states [{t,\n"
    "                       theta, centre, axis, quaternion, current, B, gradient}],\n"
    "                       source, status (SI units)\n"
    "  --help               show this help\n";

int cmd_actuate(int argc, char **argv)
{
    cli_common c;
    const char *gamma_s = NULL;
    cli_opt ex[] = {{.name = "gamma", .dest = &gamma_s}};
    int rc = cli_parse(argc, argv, "actuate", help, ex, 1, &c);
    if (rc != CLI_CONTINUE)
        return rc;
    double gamma;
    if ((rc = cli_gamma("actuate", gamma_s, &gamma)))
        return rc;
    somac *s = somac_create(&c.design);
    if (!s) {
        cli_error("out of memory");
        return EXIT_IO;
    }
    static somac_advance a;
    static somac_actuation act[SOMAC_MAX_SEGMENTS];
    int st = somac_advance_gamma(s, gamma, &a);
    for (int t = 2; st == SOMAC_OK && t <= a.segments; t++)
        st = somac_actuation_of(s, &a.state[t - 2], &act[t - 2]);
    if (st != SOMAC_OK) {
        cli_error("actuate: %s", somac_errmsg(s));
        somac_free(s);
        return cli_exit_for(st);
    }
    somac_free(s);
    int kind = c.design.source.kind;
    if (c.json) {
        json_t *states = json_array();
        for (int t = 2; t <= a.segments; t++) {
            const somac_actuation *x = &act[t - 2];
            json_t *B = json_array(), *G = json_array();
            for (int i = 0; i < t; i++) {
                json_array_append_new(B, cli_jarray(x->loads.B[i], 3));
                json_t *g = json_array();
                for (int r = 0; r < 3; r++)
                    json_array_append_new(g, cli_jarray(x->loads.G[i][r], 3));
                json_array_append_new(G, g);
            }
            json_t *o = cli_jpack("{s:i, s:f, s:o, s:o, s:o, s:o}", "t", t, "theta", x->theta,
                                  "axis", cli_jarray(x->axis, 3), "centre",
                                  cli_jarray(x->centre, 3), "B", B, "gradient", G);
            if (kind == SOMAC_SOURCE_MAGNET)
                json_object_set_new(o, "quaternion", cli_jarray(x->quat, 4));
            if (kind == SOMAC_SOURCE_COILS)
                cli_jset(o, "current", x->current);
            if (kind == SOMAC_SOURCE_SYSTEM) {
                json_object_set_new(o, "currents", cli_jarray(x->currents, x->n_coils));
                cli_jset(o, "residual", x->residual);
                json_object_set_new(o, "at_bound", json_integer(x->n_bound));
            }
            json_array_append_new(states, o);
        }
        return cli_emit_json(cli_jpack("{s:s, s:f, s:o, s:o}", "status", "ok", "gamma", gamma,
                                       "states", states, "source", cli_source_json(&c.design)));
    }
    cli_out o;
    if ((rc = cli_out_open(&o)))
        return rc;
    fprintf(o.f, "Actuation toward gamma = %g deg (%s)\n\n", gamma * RAD2DEG,
            kind == SOMAC_SOURCE_MAGNET   ? "EPM"
            : kind == SOMAC_SOURCE_COILS  ? "coil pair"
            : kind == SOMAC_SOURCE_SYSTEM ? "coil system"
                                          : "uniform field");
    if (kind == SOMAC_SOURCE_MAGNET)
        fprintf(o.f, "   t   theta [deg]   EPM centre x, y, z [mm]          axis (north)"
                     "                quaternion w, x, y, z\n");
    else if (kind == SOMAC_SOURCE_COILS)
        fprintf(o.f, "   t   theta [deg]   pair angle [deg]   current [A]   axis\n");
    else if (kind == SOMAC_SOURCE_SYSTEM)
        fprintf(o.f, "   t   theta [deg]   residual [mT]   at bound   currents [A]\n");
    else
        fprintf(o.f, "   t   theta [deg]   field direction\n");
    for (int t = 2; t <= a.segments; t++) {
        const somac_actuation *x = &act[t - 2];
        fprintf(o.f, "  %2d   %11.4f", t, x->theta * RAD2DEG);
        if (kind == SOMAC_SOURCE_MAGNET)
            fprintf(o.f, "   (%8.3f, %8.3f, %8.3f)   (%7.4f, %7.4f, %7.4f)   (%7.4f, %7.4f, "
                         "%7.4f, %7.4f)", x->centre[0] * 1e3, x->centre[1] * 1e3,
                    x->centre[2] * 1e3, x->axis[0], x->axis[1], x->axis[2], x->quat[0],
                    x->quat[1], x->quat[2], x->quat[3]);
        else if (kind == SOMAC_SOURCE_COILS)
            fprintf(o.f, "   %16.4f   %11.2f   (%.4f, %.4f, %.4f)", x->theta * RAD2DEG,
                    x->current, x->axis[0], x->axis[1], x->axis[2]);
        else if (kind == SOMAC_SOURCE_SYSTEM) {
            fprintf(o.f, "   %13.6f   %8d  ", x->residual * 1e3, x->n_bound);
            for (int k = 0; k < x->n_coils; k++)
                fprintf(o.f, " %.2f", x->currents[k]);
        }
        else
            fprintf(o.f, "   (%.4f, %.4f, %.4f)", x->axis[0], x->axis[1], x->axis[2]);
        fputc('\n', o.f);
    }
    fprintf(o.f, "\n  |B| [mT] at magnets 1..t:\n");
    for (int t = 2; t <= a.segments; t++) {
        const somac_actuation *x = &act[t - 2];
        fprintf(o.f, "  t = %d:", t);
        for (int i = 0; i < t; i++) {
            const double *B = x->loads.B[i];
            fprintf(o.f, " %.3f", sqrt(B[0] * B[0] + B[1] * B[1] + B[2] * B[2]) * 1e3);
        }
        fputc('\n', o.f);
    }
    return cli_out_emit(&o);
}
