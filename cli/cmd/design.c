/* cmd_design.c -- somac design: the recursive stiffness design (Table I). */
#include "cli.h"

static const char help[] =
    "Usage: somac design [FILE] [--set SECTION.KEY=VALUE]... [--json]\n"
    "\n"
    "Recursive gradient-stiffness design (paper Section III-C, Table I): the\n"
    "bending stiffness k_b,n of every spring that keeps the steering pivot fixed\n"
    "while the catheter advances toward the largest steering angle 2 alpha_d.\n"
    "\n"
    "  FILE                 INI design file (default: the paper's SO-MAC)\n"
    "  --set S.K=VALUE      override one design key, e.g. --set field.strength=35mT\n"
    "  --json               JSON in SI units: kb, theta, alpha, target, status\n"
    "  --help               show this help\n";

static json_t *to_json(const somac_stiffness_design *r)
{
    json_t *theta = json_array(), *alpha = json_array(), *steps = json_array();
    for (int n = 2; n <= r->segments; n++) {
        const somac_state *st = &r->step[n - 2];
        json_array_append_new(theta, cli_jreal(st->theta));
        json_array_append_new(alpha, cli_jarray(st->alpha, n));
        json_array_append_new(steps, cli_jpack("{s:i, s:o}", "n", n, "solver",
                                               cli_jstats(&st->stats)));
    }
    return cli_jpack("{s:s, s:i, s:o, s:o, s:o, s:o, s:o}", "status", "ok", "segments",
                     r->segments, "kb", cli_jarray(r->kb, r->segments), "theta", theta,
                     "alpha", alpha, "target", cli_jpoint(r->target), "steps", steps);
}

static void to_text(FILE *f, const somac_design *d, const somac_stiffness_design *r)
{
    fprintf(f, "Recursive stiffness design (Table I)\n");
    fprintf(f, "  |B| = %g mT, beta = %g deg, d_p = %g mm, alpha_d = %g deg, N = %d\n",
            d->field * 1e3, d->beta * RAD2DEG, d->lumen_distance * 1e3,
            d->design_angle * RAD2DEG, d->segments);
    fprintf(f, "  lumen centre p_t = (%.4f, %.4f) mm\n\n", r->target[0] * 1e3,
            r->target[1] * 1e3);
    fprintf(f, "   n   k_b [1e-5 N m/rad]   theta*_n [deg]   alpha*_1..n [deg]\n");
    for (int n = 1; n <= r->segments; n++) {
        fprintf(f, "  %2d   %18.4f", n, r->kb[n - 1] * 1e5);
        if (n >= 2) {
            const somac_state *st = &r->step[n - 2];
            fprintf(f, "   %14.4f  ", st->theta * RAD2DEG);
            for (int i = 0; i < n; i++)
                fprintf(f, " %.4f", st->alpha[i] * RAD2DEG);
        }
        fputc('\n', f);
    }
}

int cmd_design(int argc, char **argv)
{
    cli_common c;
    int rc = cli_parse(argc, argv, "design", help, NULL, 0, &c);
    if (rc != CLI_CONTINUE)
        return rc;
    somac *s = somac_create(&c.design);
    if (!s) {
        cli_error("out of memory");
        return EXIT_IO;
    }
    static somac_stiffness_design r;
    int st = somac_stiffness_design_of(s, &r);
    if (st != SOMAC_OK) {
        cli_error("design: %s", somac_errmsg(s));
        somac_free(s);
        return cli_exit_for(st);
    }
    somac_free(s);
    if (c.json)
        return cli_emit_json(to_json(&r));
    cli_out o;
    if ((rc = cli_out_open(&o)))
        return rc;
    to_text(o.f, &c.design, &r);
    return cli_out_emit(&o);
}
