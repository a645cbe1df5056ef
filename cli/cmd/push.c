/* push.c -- somac push: propulsion transmission of the SO-MAC and of a
 * magnetic ball chain pushed along a frictional substrate (the paper's
 * Discussion, "Comparison of Propulsion Transmission"; somac/push.h). */
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "write/figure.h"

int cmd_push(int argc, char **argv);

static const char help[] =
    "Usage: somac push [FILE] [--chain ball|design|both] [--distance LEN]\n"
    "                  [--friction MU_S,MU_K] [--steps N] [--sweep-friction FROM:TO:STEP]\n"
    "                  [--springs table2|design] [--imperfection LEN] [--seed N]\n"
    "                  [--density RHO] [--ball-remanence B] [--ball-roll MU_R]\n"
    "                  [--set S.K=VALUE]...\n"
    "                  [--out DIR] [--json]\n"
    "\n"
    "Quasi-static incremental push along a substrate with Coulomb friction (static\n"
    "and kinetic), weight as the normal load, no magnetic actuation: the proximal\n"
    "body is driven along the axis in N steps, each an equilibrium with friction.\n"
    "Reports distal against proximal displacement, the transmission ratio (distal /\n"
    "proximal at the end), buckling onset, the largest contact and friction forces,\n"
    "and the friction above which the straight state is unstable.\n"
    "\n"
    "  --chain C            design (the SO-MAC), ball (1 mm magnetic spheres of the\n"
    "                       same length) or both (default)\n"
    "  --distance LEN       proximal push (default 15mm)\n"
    "  --friction S,K       static and kinetic coefficients (default 0.6,0.5)\n"
    "  --steps N            increments (default 150)\n"
    "  --sweep-friction F:T:S  kinetic coefficients F..T (static = kinetic times the\n"
    "                       ratio of --friction): transmission of each catheter\n"
    "  --springs S          table2: the paper's prototype (Table II k_b*, measured\n"
    "                       k_c*; the default for a 6-segment design); design: the\n"
    "                       design's k_b, k_c by Wahl's ratio (coil diameter 1.25 mm)\n"
    "  --imperfection LEN   rms lateral offset of the laid-down row (default 1um)\n"
    "  --seed N             of the imperfection (default 1)\n"
    "  --density RHO        magnet and sphere density in kg/m^3 (default 7500)\n"
    "  --ball-remanence B   sphere remanence (default 1.42T, N52-like)\n"
    "  --ball-roll MU_R     the spheres roll sideways about the chain axis (which\n"
    "                       leaves their dipoles in place) against this rolling\n"
    "                       coefficient (default: they do not roll; isotropic sliding)\n"
    "  --out DIR            also write push.csv, push.json, the figures push_shapes,\n"
    "                       push_displacement (and push_sweep) as PNG/SVG and the\n"
    "                       animation push_anim.gif into DIR\n"
    "  --json               JSON (SI units)\n"
    "  FILE, --set          as for 'somac design'\n";

typedef struct {
    int kind;
    const char *name;
    somac_push_result r;
    double mu_cr;
    int have;
} chain;

static int parse_count(const char *opt, const char *text, int lo, int hi, int *v)
{
    char *end;
    long n = strtol(text, &end, 10);
    if (end == text || *end || n < lo || n > hi) {
        cli_error("push: --%s %s: expected an integer in %d..%d", opt, cli_q(text), lo, hi);
        return EXIT_USAGE;
    }
    *v = (int)n;
    return EXIT_OK;
}

static int parse_plain(const char *opt, const char *text, double *v)
{
    char msg[256];
    if (somac_parse_quantity(text, SOMAC_Q_NUMBER, v, msg, sizeof msg)) {
        cli_error("push: --%s: %s", opt, msg);
        return EXIT_USAGE;
    }
    return EXIT_OK;
}

static int run_one(const somac_design *d, const somac_push_opts *o, chain *c, int crit)
{
    somac_push_opts t = *o;
    t.kind = c->kind;
    int st = somac_push_run(d, d->stiffness, &t, &c->r);
    c->have = 1;
    if (st == SOMAC_EINVAL) {
        cli_error("push: %s", c->r.msg);
        return EXIT_INPUT;
    }
    if (st != SOMAC_OK) {
        cli_error("push: %s: %s", c->name, c->r.msg);
        return cli_exit_for(st);
    }
    c->mu_cr = NAN;
    if (crit && somac_push_critical_mu(d, d->stiffness, &t, 20, &c->mu_cr))
        c->mu_cr = NAN;
    return EXIT_OK;
}

static json_t *jnum_or_null(double v)
{
    return isfinite(v) ? json_real(v) : json_null();
}

static json_t *chain_json(const chain *c)
{
    const somac_push_result *r = &c->r;
    int K = r->steps;
    json_t *o = cli_jpack("{s:s, s:s, s:f, s:b, s:i, s:f, s:f, s:f, s:f, s:f, s:f, s:i}",
                          "chain", c->name, "status", "ok", "transmission", r->transmission,
                          "buckled", r->buckled, "bodies", r->nbodies, "length",
                          r->total_length, "weight", r->weight, "max_contact", r->max_contact,
                          "max_friction", r->max_friction, "max_penetration",
                          r->max_penetration, "energy_error", r->energy_error, "iterations",
                          r->iterations);
    json_object_set_new(o, "distal", cli_jarray(r->distal, K + 1));
    json_object_set_new(o, "proximal", cli_jarray(r->proximal, K + 1));
    json_object_set_new(o, "force", cli_jarray(r->force, K + 1));
    json_object_set_new(o, "buckle_push", r->buckled ? json_real(r->buckle_push) : json_null());
    json_object_set_new(o, "lambda_straight", jnum_or_null(r->lambda0));
    json_object_set_new(o, "mu_critical", jnum_or_null(c->mu_cr));
    json_t *sh = json_array();
    for (int i = 0; i < r->nbodies; i++) {
        const double *p = r->shape + (size_t)K * 3 * r->nbodies + 3 * i;
        json_array_append_new(sh, cli_jpoint(p));
    }
    json_object_set_new(o, "final_shape", sh);
    if (r->buckled) { /* the shape at buckling onset */
        json_t *bs = json_array();
        for (int i = 0; i < r->nbodies; i++)
            json_array_append_new(
                bs, cli_jpoint(r->shape + (size_t)r->buckle_step * 3 * r->nbodies + 3 * i));
        json_object_set_new(o, "buckle_shape", bs);
    } else {
        json_object_set_new(o, "buckle_shape", json_null());
    }
    return o;
}

/* Every step'th increment's centres: x [mm], y [um], one block per increment. */
static void write_shapes(FILE *f, const somac_push_result *r, int every)
{
    for (int k = 0; k <= r->steps; k += every) {
        fprintf(f, "# push %.4f mm\n", r->proximal[k] * 1e3);
        for (int i = 0; i < r->nbodies; i++) {
            const double *p = r->shape + (size_t)k * 3 * r->nbodies + 3 * i;
            fprintf(f, "%.8g %.8g\n", p[0] * 1e3, p[1] * 1e6);
        }
        fputs("\n\n", f);
    }
}

static int figures(outdir *od, chain *ch, int nch, int K, const double *sw_mu,
                   double (*sw_t)[2], int nsw)
{
    char body[8192];
    FILE *f;
    int every = K >= 5 ? K / 5 : 1;
    /* shapes */
    for (int c = 0; c < nch; c++) {
        char file[64];
        snprintf(file, sizeof file, "push_shapes_%s.dat", ch[c].name);
        if (!(f = outdir_open(od, file)))
            return -1;
        write_shapes(f, &ch[c].r, every);
        if (outdir_close(od, f, file))
            return -1;
        snprintf(file, sizeof file, "push_anim_%s.dat", ch[c].name);
        if (!(f = outdir_open(od, file)))
            return -1;
        write_shapes(f, &ch[c].r, K >= 60 ? K / 60 : 1);
        if (outdir_close(od, f, file))
            return -1;
    }
    int n = 0;
    n += snprintf(body + n, sizeof body - n,
                  "set multiplot layout %d,1 title \"Shapes over the push (every %d of %d "
                  "increments; lateral offset in um, exaggerated)\"\n"
                  "set xlabel \"x along the push [mm]\"\nset ylabel \"y [um]\"\n"
                  "set key outside right\nset grid\n",
                  nch, every, K);
    for (int c = 0; c < nch; c++)
        n += snprintf(body + n, sizeof body - n,
                      "set title \"%s: transmission %.3f%s\"\n"
                      "plot for [k=0:%d] 'push_shapes_%s.dat' index k using 1:2 with "
                      "linespoints pt 7 ps 0.5 title sprintf('push %%.1f mm', k*%.6g)\n",
                      ch[c].kind == SOMAC_PUSH_DESIGN ? "SO-MAC (magnets and springs)"
                                                      : "magnetic ball chain",
                      ch[c].r.transmission, ch[c].r.buckled ? ", buckled" : "", K / every,
                      ch[c].name, ch[c].r.proximal[every] * 1e3);
    n += snprintf(body + n, sizeof body - n, "unset multiplot\n");
    if (fig_render(od, "push_shapes", body, 1100, 380 * nch))
        return -1;

    /* distal against proximal */
    if (!(f = outdir_open(od, "push_displacement.dat")))
        return -1;
    fprintf(f, "# proximal [mm]");
    for (int c = 0; c < nch; c++)
        fprintf(f, "  distal_%s [mm]", ch[c].name);
    fputc('\n', f);
    for (int k = 0; k <= K; k++) {
        fprintf(f, "%.8g", ch[0].r.proximal[k] * 1e3);
        for (int c = 0; c < nch; c++)
            fprintf(f, " %.8g", ch[c].r.distal[k] * 1e3);
        fputc('\n', f);
    }
    if (outdir_close(od, f, "push_displacement.dat"))
        return -1;
    n = snprintf(body, sizeof body,
                 "set title \"Propulsion transmission: distal against proximal displacement\"\n"
                 "set xlabel \"proximal (pushed) displacement [mm]\"\n"
                 "set ylabel \"distal tip displacement [mm]\"\nset key left top\nset grid\n"
                 "plot x with lines dt 2 lc rgb 'gray' title 'full transmission'");
    for (int c = 0; c < nch; c++)
        n += snprintf(body + n, sizeof body - n,
                      ", 'push_displacement.dat' using 1:%d with lines lw 2 title '%s (%.3f)'",
                      c + 2, ch[c].kind == SOMAC_PUSH_DESIGN ? "SO-MAC" : "ball chain",
                      ch[c].r.transmission);
    snprintf(body + n, sizeof body - n, "\n");
    if (fig_render(od, "push_displacement", body, 800, 560))
        return -1;

    /* animation: one panel per catheter, one frame per multiplot */
    int ev = K >= 60 ? K / 60 : 1;
    n = snprintf(body, sizeof body,
                 "set xlabel \"x along the push [mm]\"\nset ylabel \"y [um]\"\nset grid\n"
                 "unset key\nset xrange [-1:%.6g]\n"
                 "do for [k=0:%d] {\n  set multiplot layout %d,1 title sprintf('push %%.2f mm', k*%.6g)\n",
                 (ch[0].r.total_length + ch[0].r.proximal[K]) * 1e3 + 1, K / ev, nch,
                 ch[0].r.proximal[ev] * 1e3);
    for (int c = 0; c < nch; c++)
        n += snprintf(body + n, sizeof body - n,
                      "  set title '%s'\n  plot 'push_anim_%s.dat' index k using 1:2 with "
                      "linespoints pt 7 ps 1.2 lw 2\n",
                      ch[c].kind == SOMAC_PUSH_DESIGN ? "SO-MAC (magnet centres)" : "ball chain",
                      ch[c].name);
    snprintf(body + n, sizeof body - n, "  unset multiplot\n}\n");
    if (fig_render_gif(od, "push_anim", body, 800, 300 * nch, 8))
        return -1;

    if (nsw) {
        if (!(f = outdir_open(od, "push_sweep.dat")))
            return -1;
        fprintf(f, "# mu_k  transmission: design  ball\n");
        for (int i = 0; i < nsw; i++)
            fprintf(f, "%.8g %.8g %.8g\n", sw_mu[i], sw_t[i][0], sw_t[i][1]);
        if (outdir_close(od, f, "push_sweep.dat"))
            return -1;
        char vline[256] = "";
        for (int c = 0; c < nch; c++)
            if (ch[c].kind == SOMAC_PUSH_BALL && isfinite(ch[c].mu_cr))
                snprintf(vline, sizeof vline,
                         ", '+' using (%.6g):($0 == 0 ? 0 : 1.1) every ::0::1 with lines dt 3 "
                         "lc rgb 'black' title 'ball chain straight state unstable above'",
                         ch[c].mu_cr);
        snprintf(body, sizeof body,
                 "set title \"Transmission ratio against kinetic friction\"\n"
                 "set xlabel \"kinetic friction coefficient {/Symbol m}_k\"\n"
                 "set ylabel \"distal / proximal displacement\"\nset yrange [0:1.1]\n"
                 "set key left bottom\nset grid\n"
                 "plot 'push_sweep.dat' using 1:2 with linespoints pt 7 lw 2 title 'SO-MAC', "
                 "'push_sweep.dat' using 1:3 with linespoints pt 5 lw 2 title 'ball chain', "
                 "3.0/15 with lines dt 2 title 'paper: ball chain about 3/15'%s\n", vline);
        if (fig_render(od, "push_sweep", body, 800, 560))
            return -1;
    }
    return 0;
}

int cmd_push(int argc, char **argv)
{
    cli_common c;
    const char *chain_s = "both", *dist_s = "15mm", *fric_s = "0.6,0.5", *steps_s = NULL;
    const char *sweep_s = NULL, *springs_s = NULL, *imp_s = NULL, *seed_s = NULL;
    const char *dens_s = NULL, *brem_s = NULL, *out_s = NULL, *roll_s = NULL;
    cli_opt ex[] = {{.name = "chain", .dest = &chain_s},
                    {.name = "distance", .dest = &dist_s},
                    {.name = "friction", .dest = &fric_s},
                    {.name = "steps", .dest = &steps_s},
                    {.name = "sweep-friction", .dest = &sweep_s},
                    {.name = "springs", .dest = &springs_s},
                    {.name = "imperfection", .dest = &imp_s},
                    {.name = "seed", .dest = &seed_s},
                    {.name = "density", .dest = &dens_s},
                    {.name = "ball-remanence", .dest = &brem_s},
                    {.name = "ball-roll", .dest = &roll_s},
                    {.name = "out", .dest = &out_s}};
    int rc = cli_parse(argc, argv, "push", help, ex, (int)(sizeof ex / sizeof ex[0]), &c);
    if (rc != CLI_CONTINUE)
        return rc;
    somac_push_opts o;
    somac_push_default(&o);
    char msg[300];
    chain ch[2];
    int nch = 0;
    memset(ch, 0, sizeof ch);
    if (!strcmp(chain_s, "design") || !strcmp(chain_s, "both"))
        ch[nch++] = (chain){.kind = SOMAC_PUSH_DESIGN, .name = "design"};
    if (!strcmp(chain_s, "ball") || !strcmp(chain_s, "both"))
        ch[nch++] = (chain){.kind = SOMAC_PUSH_BALL, .name = "ball"};
    if (!nch) {
        cli_error("push: --chain %s: expected ball, design or both", cli_q(chain_s));
        return EXIT_USAGE;
    }
    if (cli_bare_number(dist_s)) {
        cli_error("push: --distance %s: give a unit, e.g. %smm", cli_q(dist_s), cli_q(dist_s));
        return EXIT_USAGE;
    }
    if (somac_parse_quantity(dist_s, SOMAC_Q_LENGTH, &o.distance, msg, sizeof msg)) {
        cli_error("push: --distance: %s", msg);
        return EXIT_USAGE;
    }
    const char *comma = strchr(fric_s, ',');
    if (!comma) {
        cli_error("push: --friction %s: expected MU_S,MU_K", cli_q(fric_s));
        return EXIT_USAGE;
    }
    char mus[64];
    snprintf(mus, sizeof mus, "%.*s", (int)(comma - fric_s) < 63 ? (int)(comma - fric_s) : 63,
             fric_s);
    if ((rc = parse_plain("friction", mus, &o.mu_s)) || (rc = parse_plain("friction", comma + 1, &o.mu_k)))
        return rc;
    if (steps_s && (rc = parse_count("steps", steps_s, 1, 100000, &o.steps)))
        return rc;
    if (seed_s) {
        int sd;
        if ((rc = parse_count("seed", seed_s, 0, 2147483647, &sd)))
            return rc;
        o.seed = (unsigned)sd;
    }
    if (imp_s && somac_parse_quantity(imp_s, SOMAC_Q_LENGTH, &o.imperfection, msg, sizeof msg)) {
        cli_error("push: --imperfection: %s", msg);
        return EXIT_USAGE;
    }
    if (dens_s && (rc = parse_plain("density", dens_s, &o.density)))
        return rc;
    if (brem_s && somac_parse_quantity(brem_s, SOMAC_Q_FIELD, &o.ball_remanence, msg, sizeof msg)) {
        cli_error("push: --ball-remanence: %s", msg);
        return EXIT_USAGE;
    }
    if (roll_s) {
        if ((rc = parse_plain("ball-roll", roll_s, &o.ball_roll)))
            return rc;
        if (o.ball_roll < 0) {
            cli_error("push: --ball-roll %s: the rolling coefficient must be >= 0", cli_q(roll_s));
            return EXIT_INPUT;
        }
    }
    if (somac_push_check(&o, msg, sizeof msg)) {
        cli_error("push: %s", msg);
        return EXIT_INPUT;
    }
    int table2 = c.design.segments == 6;
    if (springs_s && !strcmp(springs_s, "design"))
        table2 = 0;
    else if (springs_s && strcmp(springs_s, "table2")) {
        cli_error("push: --springs %s: expected table2 or design", cli_q(springs_s));
        return EXIT_USAGE;
    } else if (springs_s && c.design.segments != 6) {
        cli_error("push: --springs table2 needs the paper's 6 segments, the design has %d",
                  c.design.segments);
        return EXIT_INPUT;
    }
    somac_design d = c.design;
    if (table2) {
        somac_push_table2(&d, &o);
    } else {
        somac *s = somac_create(&c.design);
        if (!s) {
            cli_error("out of memory");
            return EXIT_IO;
        }
        int st = somac_kb(s, d.stiffness);
        if (st != SOMAC_OK) {
            cli_error("push: %s", somac_errmsg(s));
            somac_free(s);
            return cli_exit_for(st);
        }
        somac_free(s);
        d.n_stiffness = d.segments;
    }
    /* the friction sweep: kinetic values, static by the ratio of --friction */
    double sw_from = 0, sw_to = 0, sw_step = 0, ratio = o.mu_k > 0 ? o.mu_s / o.mu_k : 1;
    int nsw = 0;
    double *sw_mu = NULL, (*sw_t)[2] = NULL;
    if (sweep_s) {
        char *e1, *e2, *e3;
        sw_from = strtod(sweep_s, &e1);
        sw_to = *e1 == ':' ? strtod(e1 + 1, &e2) : (e2 = e1, NAN);
        sw_step = *e2 == ':' ? strtod(e2 + 1, &e3) : (e3 = e2, NAN);
        if (e1 == sweep_s || *e3 || !(sw_step > 0) || !(sw_from >= 0) || !(sw_to >= sw_from)
            || (sw_to - sw_from) / sw_step > 1000) {
            cli_error("push: --sweep-friction %s: expected FROM:TO:STEP with 0 <= FROM <= TO, "
                      "STEP > 0, at most 1000 values", cli_q(sweep_s));
            return EXIT_USAGE;
        }
        nsw = (int)floor((sw_to - sw_from) / sw_step + 1e-9) + 1;
    }
    if (out_s && !fig_available()) {
        cli_error("push: gnuplot not found on PATH (install gnuplot-nox); --out draws the figures with it");
        return EXIT_IO;
    }
    for (int i = 0; i < nch; i++)
        if ((rc = run_one(&d, &o, &ch[i], 1)))
            goto done;
    if (nsw) {
        sw_mu = calloc((size_t)nsw, sizeof *sw_mu);
        sw_t = calloc((size_t)nsw, sizeof *sw_t);
        if (!sw_mu || !sw_t) {
            cli_error("out of memory");
            rc = EXIT_IO;
            goto done;
        }
        for (int i = 0; i < nsw; i++) {
            somac_push_opts t = o;
            t.mu_k = sw_from + i * sw_step;
            t.mu_s = t.mu_k * ratio;
            sw_mu[i] = t.mu_k;
            sw_t[i][0] = sw_t[i][1] = NAN;
            for (int kk = 0; kk < 2; kk++) {
                chain one = {.kind = kk ? SOMAC_PUSH_BALL : SOMAC_PUSH_DESIGN,
                             .name = kk ? "ball" : "design"};
                rc = run_one(&d, &t, &one, 0);
                if (!rc)
                    sw_t[i][kk] = one.r.transmission;
                somac_push_free(&one.r);
                if (rc)
                    goto done;
            }
        }
    }
    if (c.json || out_s) {
        json_t *root = cli_jpack("{s:s, s:f, s:f, s:f, s:i, s:f}", "status", "ok", "mu_s",
                                 o.mu_s, "mu_k", o.mu_k, "distance", o.distance, "steps",
                                 o.steps, "imperfection", o.imperfection);
        for (int i = 0; i < nch; i++)
            json_object_set_new(root, ch[i].name, chain_json(&ch[i]));
        if (nch == 1) { /* one catheter: its keys at the top as well */
            json_t *one = json_object_get(root, ch[0].name);
            const char *keys[] = {"transmission", "distal", "proximal", "buckled"};
            for (int k = 0; k < 4; k++)
                json_object_set(root, keys[k], json_object_get(one, keys[k]));
        }
        if (nsw) {
            json_t *a = json_array();
            for (int i = 0; i < nsw; i++)
                json_array_append_new(a, json_pack("{s:f, s:f, s:o, s:o}", "mu_k", sw_mu[i],
                                                   "mu_s", sw_mu[i] * ratio, "design",
                                                   jnum_or_null(sw_t[i][0]), "ball",
                                                   jnum_or_null(sw_t[i][1])));
            json_object_set_new(root, "sweep", a);
        }
        if (!out_s) {
            rc = cli_emit_json(root);
            goto done;
        }
        json_t *copy = c.json && root ? json_deep_copy(root) : NULL;
        outdir od;
        if ((rc = outdir_begin(&od, out_s))) {
            json_decref(root);
            json_decref(copy);
            goto done;
        }
        cli_write_json(&od, "push.json", root);
        FILE *f;
        if ((f = outdir_open(&od, "push.csv"))) {
            fprintf(f, "step,proximal [mm]");
            for (int i = 0; i < nch; i++)
                fprintf(f, ",distal_%s [mm],force_%s [mN]", ch[i].name, ch[i].name);
            fputc('\n', f);
            for (int k = 0; k <= o.steps; k++) {
                fprintf(f, "%d,%.10g", k, ch[0].r.proximal[k] * 1e3);
                for (int i = 0; i < nch; i++)
                    fprintf(f, ",%.10g,%.10g", ch[i].r.distal[k] * 1e3, ch[i].r.force[k] * 1e3);
                fputc('\n', f);
            }
            outdir_close(&od, f, "push.csv");
        }
        if (figures(&od, ch, nch, o.steps, sw_mu, sw_t, nsw))
            outdir_error(&od, "push figures failed");
        if ((rc = outdir_commit(&od))) {
            json_decref(copy);
            goto done;
        }
        if (c.json) { /* then the summary on stdout */
            rc = cli_emit_json(copy);
            goto done;
        }
    }
    cli_out out;
    if ((rc = cli_out_open(&out)))
        goto done;
    fprintf(out.f, "Propulsion transmission: push %.3f mm in %d steps, mu_s = %.3g, mu_k = %.3g\n",
            o.distance * 1e3, o.steps, o.mu_s, o.mu_k);
    fprintf(out.f, "  (quasi-static, Coulomb friction regularised over %.3g nm; weight %g kg/m^3;"
                   " imperfection %.3g um rms, seed %u)\n\n",
            o.eps * 1e9, o.density, o.imperfection * 1e6, o.seed);
    for (int i = 0; i < nch; i++) {
        const somac_push_result *r = &ch[i].r;
        fprintf(out.f, "  %s: %d bodies, length %.3f mm, weight %.4g mN%s\n",
                ch[i].kind == SOMAC_PUSH_DESIGN ? "SO-MAC" : "ball chain", r->nbodies,
                r->total_length * 1e3, r->weight * 1e3,
                ch[i].kind == SOMAC_PUSH_DESIGN ? (table2 ? " (Table II springs)" : " (design springs)")
                                                : "");
        fprintf(out.f, "    distal %.4f mm for proximal %.4f mm: transmission %.4f\n",
                r->distal[o.steps] * 1e3, r->proximal[o.steps] * 1e3, r->transmission);
        if (r->buckled) {
            const double *b = r->shape + (size_t)r->buckle_step * 3 * r->nbodies;
            double off = 0;
            int at = 0;
            for (int k = 0; k < r->nbodies; k++)
                if (fabs(b[3 * k + 1]) > off) {
                    off = fabs(b[3 * k + 1]);
                    at = k;
                }
            fprintf(out.f, "    buckled at push %.3f mm (a centre %.2f diameters off the axis;"
                           " body %d of %d from the rod, %.3f mm off)\n",
                    r->buckle_push * 1e3, o.buckle_offset, at, r->nbodies - 1, off * 1e3);
        }
        else
            fprintf(out.f, "    not buckled (every centre within %.2f diameters of the axis)\n",
                    o.buckle_offset);
        if (isfinite(ch[i].mu_cr))
            fprintf(out.f, "    straight state unstable above mu_k = %.4g (its lowest stiffness at this mu_k: %.4g N/m)\n",
                    ch[i].mu_cr, r->lambda0);
        else
            fprintf(out.f, "    straight state stable up to mu_k = 20\n");
        fprintf(out.f, "    largest contact %.4g mN, friction on one body %.4g mN, overlap %.3g um; energy balance %.2g\n",
                r->max_contact * 1e3, r->max_friction * 1e3, r->max_penetration * 1e6,
                r->energy_error);
    }
    if (nsw) {
        fprintf(out.f, "\n  friction sweep (mu_s = %.3g mu_k)\n     mu_k   SO-MAC   ball chain\n", ratio);
        for (int i = 0; i < nsw; i++)
            fprintf(out.f, "   %6.3f   %6.4f   %6.4f\n", sw_mu[i], sw_t[i][0], sw_t[i][1]);
    }
    rc = cli_out_emit(&out);
done:
    for (int i = 0; i < nch; i++)
        somac_push_free(&ch[i].r);
    free(sw_mu);
    free(sw_t);
    return rc;
}
