/* cmd/field.c -- somac field: the field and its gradient of the design's
 * source at a point, or a map of |B| with field lines and the catheter's
 * states over the workspace. */
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "write/figure.h"

static const char help[] =
    "Usage: somac field [FILE] --at X,Y,Z [--theta ANGLE] [--tip Y,Z] [--set S.K=VALUE]...\n"
    "                   [--json]\n"
    "       somac field [FILE] --map --out DIR [--theta ANGLE] [--gamma ANGLE]\n"
    "\n"
    "The field B [mT] and its gradient G = dB/dp [T/m] of the design's [source]\n"
    "(the uniform field.strength without one) at the point X,Y,Z (lengths, e.g.\n"
    "0,-3mm,10mm; x points out of the bending plane) for the commanded direction\n"
    "theta.  With --map: |B| in the bending plane with field lines, and on top the\n"
    "catheter's states t = 2..N advancing toward --gamma (default 90 deg) in the\n"
    "source, written to DIR as field_map.png/.svg/.pdf (+ .gp, .dat).\n"
    "\n"
    "  --at X,Y,Z           evaluation point\n"
    "  --theta ANGLE        commanded field direction [0]\n"
    "  --tip Y,Z            magnet 1 for sources that follow it [straight catheter]\n"
    "  --map, --out DIR     the map (figures need gnuplot)\n"
    "  --gamma ANGLE        the map's advancement [90deg]\n"
    "  FILE, --set, --json  as for 'somac design'; JSON keys B [T], gradient [T/m],\n"
    "                       point, theta, source, status\n"
    "  --help               show this help\n";

/* "a,b[,c]" of lengths into v[0..n-1]; n the count wanted. */
static int parse_lengths(const char *opt, const char *text, int n, double *v)
{
    double w[SOMAC_MAX_LIST];
    int k, bare[SOMAC_MAX_LIST];
    if (cli_list(NULL, opt, text, SOMAC_Q_LENGTH, w, SOMAC_MAX_LIST, &k, bare)
        || cli_bare_hint("field", opt, w, bare, k, 1.0, "mm", 1e3, "a point near the catheter"))
        return EXIT_USAGE;
    if (k != n) {
        cli_error("--%s %s: expected %d comma-separated lengths", opt, cli_q(text), n);
        return EXIT_USAGE;
    }
    memcpy(v, w, sizeof *v * (size_t)n);
    return EXIT_OK;
}

static int write_map(const char *out, const somac *s, const somac_source *src, double theta,
                     double gamma)
{
    const somac_design *d = somac_get_design(s);
    double L = somac_design_total_length(d);
    static somac_advance a;
    somac *sc = somac_create(d);
    if (!sc)
        return EXIT_IO;
    int st = somac_advance_gamma(sc, gamma, &a);
    if (st != SOMAC_OK) {
        cli_error("field: the map's advancement: %s", somac_errmsg(sc));
        somac_free(sc);
        return cli_exit_for(st);
    }
    const somac_state *last = &a.state[d->segments - 2];
    double tip[3] = {0.0, last->pos[0][0], last->pos[0][1]};
    double lo[2] = {-1.1 * L, -0.4 * L}, hi[2] = {0.5 * L, 1.2 * L};
    outdir o;
    int rc;
    if ((rc = outdir_begin(&o, out))) {
        somac_free(sc);
        return rc;
    }
    FILE *f = outdir_open(&o, "field_map.dat");
    if (f) {
        /* block 0: |B| [mT] on the grid */
        const int ny = 90, nz = 90;
        for (int j = 0; j < nz; j++) {
            for (int i = 0; i < ny; i++) {
                double p[3] = {0.0, lo[0] + (hi[0] - lo[0]) * i / (ny - 1),
                               lo[1] + (hi[1] - lo[1]) * j / (nz - 1)}, B[3];
                double b = somac_source_eval(src, theta, tip, p, B, NULL, NULL) ? NAN
                           : sqrt(B[0] * B[0] + B[1] * B[1] + B[2] * B[2]) * 1e3;
                fprintf(f, "%.6g %.6g %.6g\n", p[1] * 1e3, p[2] * 1e3, b);
            }
            fputc('\n', f);
        }
        /* block 1: field lines from seeds on a grid, both ways */
        fprintf(f, "\n\n");
        static double pts[800][2];
        for (int i = 0; i < 7; i++)
            for (int j = 0; j < 7; j++) {
                double s0[2] = {lo[0] + (hi[0] - lo[0]) * (i + 0.5) / 7,
                                lo[1] + (hi[1] - lo[1]) * (j + 0.5) / 7};
                for (int way = -1; way <= 1; way += 2) {
                    int n = somac_field_line(src, theta, tip, s0, way * 0.004 * L, lo, hi, 800, pts);
                    for (int k = 0; k < n; k++)
                        fprintf(f, "%.6g %.6g\n", pts[k][0] * 1e3, pts[k][1] * 1e3);
                    fputc('\n', f);
                }
            }
        /* block 2: the states' centrelines */
        fprintf(f, "\n\n");
        static double cl[4096][2];
        for (int t = 2; t <= d->segments; t++) {
            int n = somac_centreline(sc, &a.state[t - 2], 8, cl, 4096);
            for (int k = 0; k < n; k++)
                fprintf(f, "%.6g %.6g\n", cl[k][0] * 1e3, cl[k][1] * 1e3);
            fputc('\n', f);
        }
        outdir_close(&o, f, "field_map.dat");
    }
    char body[2048];
    snprintf(body, sizeof body,
             "set title \"|B| [mT] of the %s, theta = %.4g deg, with the states toward "
             "gamma = %.4g deg\"\n"
             "set xlabel \"y [mm]\"\nset ylabel \"z [mm]\"\nset size ratio -1\n"
             "set xrange [%g:%g]\nset yrange [%g:%g]\nset cbrange [0:%g]\nunset key\n"
             "plot 'field_map.dat' index 0 u 1:2:3 w image, '' index 1 u 1:2 w l lc rgb "
             "'white' lw 1, '' index 2 u 1:2 w l lc rgb 'black' lw 2\n",
             somac_source_name(src), theta * RAD2DEG, gamma * RAD2DEG, lo[0] * 1e3,
             hi[0] * 1e3, lo[1] * 1e3, hi[1] * 1e3, 3e3 * d->field);
    if (!o.failed && fig_render(&o, "field_map", body, 900, 900))
        outdir_error(&o, "field: the map figure failed");
    somac_free(sc);
    return outdir_commit(&o);
}

int cmd_field(int argc, char **argv)
{
    cli_common c;
    const char *at_s = NULL, *theta_s = NULL, *tip_s = NULL, *out_s = NULL, *gamma_s = NULL;
    int map = 0;
    cli_opt ex[] = {{.name = "at", .dest = &at_s},       {.name = "theta", .dest = &theta_s},
                    {.name = "tip", .dest = &tip_s},     {.name = "map", .flag = &map},
                    {.name = "out", .dest = &out_s},     {.name = "gamma", .dest = &gamma_s}};
    int rc = cli_parse(argc, argv, "field", help, ex, 6, &c);
    if (rc != CLI_CONTINUE)
        return rc;
    if (!at_s && !map) {
        cli_error("field: --at X,Y,Z or --map is required (try 'somac field --help')");
        return EXIT_USAGE;
    }
    if (map && !out_s) {
        cli_error("field: --map needs --out DIR");
        return EXIT_USAGE;
    }
    double theta = 0.0, gamma = M_PI / 2, p[3] = {0, 0, 0}, tipyz[2];
    if ((theta_s && (rc = cli_angle("theta", theta_s, &theta)))
        || (gamma_s && (rc = cli_angle("gamma", gamma_s, &gamma)))
        || (at_s && (rc = parse_lengths("at", at_s, 3, p))))
        return rc;
    const somac_design *d = &c.design;
    double tip[3] = {0.0, 0.0, d->segments * (somac_design_spring_length(d) + d->magnet_length)};
    if (tip_s) {
        if ((rc = parse_lengths("tip", tip_s, 2, tipyz)))
            return rc;
        tip[1] = tipyz[0];
        tip[2] = tipyz[1];
    }
    somac *s = somac_create(d);
    if (!s) {
        cli_error("out of memory");
        return EXIT_IO;
    }
    if (somac_status_of(s) != SOMAC_OK) {
        cli_error("field: %s", somac_errmsg(s));
        somac_free(s);
        return cli_exit_for(somac_status_of(s));
    }
    somac_source *own = NULL;
    const somac_source *src = somac_get_source(s);
    char msg[256];
    if (!src) {
        if (somac_source_uniform(d->field, &own, msg, sizeof msg)) {
            cli_error("field: %s", msg);
            somac_free(s);
            return EXIT_INPUT;
        }
        src = own;
    }
    if (map) {
        rc = write_map(out_s, s, src, theta, gamma);
        somac_source_free(own);
        somac_free(s);
        return rc;
    }
    somac_field_value v;
    char name[64];
    snprintf(name, sizeof name, "%s", somac_source_name(src));
    int st = somac_source_eval_full(src, theta, tip, p, &v, msg, sizeof msg);
    somac_source_free(own);
    somac_free(s);
    if (st != SOMAC_FIELD_OK) {
        cli_error("field: %s", msg);
        return EXIT_INPUT;
    }
    if (c.json) {
        json_t *G = json_array();
        for (int i = 0; i < 3; i++)
            json_array_append_new(G, cli_jarray(v.G[i], 3));
        return cli_emit_json(cli_jpack("{s:s, s:o, s:o, s:o, s:f, s:o}", "status", "ok", "B",
                                       cli_jarray(v.B, 3), "gradient", G, "point",
                                       cli_jarray(p, 3), "theta", theta, "source",
                                       cli_source_json(d)));
    }
    cli_out o;
    if ((rc = cli_out_open(&o)))
        return rc;
    double b = sqrt(v.B[0] * v.B[0] + v.B[1] * v.B[1] + v.B[2] * v.B[2]);
    fprintf(o.f, "Field of the %s at (%.4f, %.4f, %.4f) mm, theta = %g deg\n", name,
            p[0] * 1e3, p[1] * 1e3, p[2] * 1e3, theta * RAD2DEG);
    fprintf(o.f, "  B = (%.6f, %.6f, %.6f) mT   |B| = %.6f mT\n", v.B[0] * 1e3, v.B[1] * 1e3,
            v.B[2] * 1e3, b * 1e3);
    fprintf(o.f, "  G = dB/dp [T/m]:\n");
    for (int i = 0; i < 3; i++)
        fprintf(o.f, "      %12.6f %12.6f %12.6f\n", v.G[i][0], v.G[i][1], v.G[i][2]);
    return cli_out_emit(&o);
}
