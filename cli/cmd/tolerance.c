/* cmd_tolerance.c -- somac tolerance: the manufacturing tolerance study
 * (issue 14) -- Monte Carlo over prototypes, Sobol indices, and the answer to
 * whether the paper's tolerances explain its measured errors. */
#include <errno.h>
#include <getopt.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "cmd/tolerance.h"
#include "write/figure.h"

#define MM 1e3
#define DEG (180.0 / M_PI)

static const char help[] =
    "Usage: somac tolerance [FILE] [--samples N] [--seed S] [--sobol M] [--threads K]\n"
    "                       [--gamma FROM:TO:STEP] [--scale X] [--out DIR] [--no-figures]\n"
    "                       [--json]\n"
    "                       [--set S.K=VALUE]...\n"
    "\n"
    "Manufacturing tolerance study: N prototypes drawn from the [tolerance] section\n"
    "of FILE (or the paper's default set), each driven open loop by the nominal\n"
    "advancement schedule theta_t(gamma), as in the paper's experiments; the\n"
    "distributions of sigma_gamma, d_gamma,max, the tip error and the shape error\n"
    "against the nominal model, per gamma and per length, and first-order and\n"
    "total Sobol indices per tolerance.\n"
    "\n"
    "  --samples N       Monte Carlo samples (default 10000)\n"
    "  --seed S          random seed (default 1); results depend only on N, S, M\n"
    "  --sobol M         base samples of the Sobol estimators (default min(N, 1000);\n"
    "                    0: none); costs M (factors + 1) more evaluations\n"
    "  --threads K       threads (default: all cores); results do not depend on K\n"
    "  --gamma F:T:S     directions (default 30:180deg:30deg, the paper's experiments,\n"
    "                    cut to the design's range 0..2 alpha_d)\n"
    "  --scale X         multiply every tolerance by X (e.g. 4: which widths would\n"
    "                    reach the measured errors?)\n"
    "  --out DIR         write tolerance.csv, sobol.csv, tolerance.json, tolerance.md\n"
    "                    and the figures (histograms, per-gamma bands, Sobol indices)\n"
    "  --no-figures      with --out: no figures (no gnuplot needed)\n"
    "  --json            JSON (SI units) instead of the table on stdout\n"
    "  FILE, --set       as for 'somac design'; FILE's [tolerance] section, e.g.\n"
    "                      [tolerance]\n"
    "                      stiffness = normal 3.11 %     ; or N comma-separated values\n"
    "                      field = uniform 2 mT          ; half-width\n"
    "                      protractor = normal 1 deg     ; per state\n"
    "                    keys: stiffness remanence magnet_length magnet_diameter\n"
    "                    spring_length field protractor base_position base_angle\n"
    "                    measurement; 'normal SD' or 'uniform HALF-WIDTH', with a unit\n"
    "                    or in % (relative; not for angles, base and measurement)\n";

static const char *const qname[SOMAC_TOLQ_N] = {"sigma", "dmax", "tip", "shape"};
/* the paper's measurements (Section VI-B, VI-C): mean, sd [mm] */
static const double measured[SOMAC_TOLQ_N][2] = {{0.35, 0.10}, {0.89, 0.25},
                                                 {1.26, 0.17}, {1.39, 0.56}};

static int parse_long(const char *opt, const char *text, long lo, long hi, long *v)
{
    char *end;
    errno = 0;
    long x = strtol(text, &end, 10);
    if (errno || *end || end == text || x < lo || x > hi) {
        cli_error("tolerance: %s '%s' is not an integer in %ld..%ld", opt, cli_q(text), lo, hi);
        return EXIT_USAGE;
    }
    *v = x;
    return EXIT_OK;
}

static json_t *stat_json(const somac_tol_stat *s)
{
    json_t *o = cli_jpack("{s:I}", "n", (json_int_t)s->n);
    if (s->n) {
        cli_jset(o, "mean", s->mean);
        cli_jset(o, "sd", s->sd);
        cli_jset(o, "min", s->min);
        cli_jset(o, "max", s->max);
        json_object_set_new(o, "percentiles", cli_jarray(s->pct, SOMAC_TOL_NPCT));
    }
    cli_jset(o, "nominal", s->nominal);
    return o;
}

static json_t *result_json(const somac_tol_study *st, const somac_tol_opts *o, int N)
{
    json_t *per = json_array();
    for (int g = -1; g < o->ngamma; g++) {
        json_t *e = g < 0 ? cli_jpack("{s:n}", "gamma") : cli_jpack("{s:f}", "gamma", o->gamma[g]);
        for (int q = 0; q < SOMAC_TOLQ_N; q++) {
            somac_tol_stat s;
            somac_tol_stat_of(st, q, g, 0, &s);
            json_t *qo = stat_json(&s);
            if (q >= SOMAC_TOLQ_TIP) {
                json_t *len = json_array();
                for (int t = 2; t <= N; t++) {
                    somac_tol_stat x;
                    somac_tol_stat_of(st, q, g, t, &x);
                    json_array_append_new(len, stat_json(&x));
                }
                json_object_set_new(qo, "per_length", len);
            }
            json_object_set_new(e, qname[q], qo);
        }
        json_array_append_new(per, e);
    }
    json_t *sob = json_array();
    for (int f = 0; f < somac_tol_factors(st); f++) {
        char name[40];
        json_t *e = cli_jpack("{s:s}", "factor", somac_tol_factor_name(st, f, name, sizeof name));
        for (int q = 0; q < SOMAC_TOLQ_N; q++) {
            somac_tol_sobol r;
            somac_tol_sobol_of(st, q, f, &r);
            json_t *x = cli_jpack("{s:b}", "active", r.active);
            if (r.active && isfinite(r.first)) {
                cli_jset(x, "first", r.first);
                cli_jset(x, "first_ci", r.first_ci);
                cli_jset(x, "total", r.total);
                cli_jset(x, "total_ci", r.total_ci);
            }
            json_object_set_new(e, qname[q], x);
        }
        json_array_append_new(sob, e);
    }
    return cli_jpack("{s:s, s:I, s:I, s:I, s:I, s:I, s:o, s:o, s:o}", "status", "ok", "samples",
                     (json_int_t)somac_tol_done(st), "failed", (json_int_t)somac_tol_failed(st),
                     "continuation", (json_int_t)somac_tol_fallbacks(st),
                     "seed", (json_int_t)o->seed, "solves", (json_int_t)somac_tol_solves(st),
                     "percentiles", cli_jarray(somac_tol_percentiles, SOMAC_TOL_NPCT),
                     "statistics", per, "sobol", sob);
}

static void write_stat_row(FILE *f, const char *q, double gamma, int t, const somac_tol_stat *s)
{
    if (gamma < 0)
        fprintf(f, "%s,all,%d,%ld", q, t, s->n);
    else
        fprintf(f, "%s,%.6g,%d,%ld", q, gamma * DEG, t, s->n);
    fprintf(f, ",%.6f,%.6f,%.6f,%.6f", s->mean * MM, s->sd * MM, s->min * MM, s->max * MM);
    for (int k = 0; k < SOMAC_TOL_NPCT; k++)
        fprintf(f, ",%.6f", s->pct[k] * MM);
    fprintf(f, ",%.6f\n", s->nominal * MM);
}

static void write_csv(FILE *f, const somac_tol_study *st, const somac_tol_opts *o, int N)
{
    fprintf(f, "quantity,gamma [deg],t,n,mean [mm],sd [mm],min [mm],max [mm],p5 [mm],p25 [mm],"
               "p50 [mm],p75 [mm],p95 [mm],nominal [mm]\n");
    for (int g = 0; g <= o->ngamma; g++) {
        int gg = g < o->ngamma ? g : -1;
        for (int q = 0; q < SOMAC_TOLQ_N; q++)
            for (int t = 0; t <= (q >= SOMAC_TOLQ_TIP ? N : 0); t++) {
                if (t == 1)
                    continue;
                somac_tol_stat s;
                somac_tol_stat_of(st, q, gg, t, &s);
                write_stat_row(f, qname[q], gg < 0 ? -1.0 : o->gamma[gg], t, &s);
            }
    }
}

static void write_sobol_csv(FILE *f, const somac_tol_study *st)
{
    fprintf(f, "factor,output,n,first,first_ci95,total,total_ci95\n");
    for (int f2 = 0; f2 < somac_tol_factors(st); f2++) {
        char name[40];
        somac_tol_factor_name(st, f2, name, sizeof name);
        for (int q = 0; q < SOMAC_TOLQ_N; q++) {
            somac_tol_sobol r;
            somac_tol_sobol_of(st, q, f2, &r);
            if (!r.active || !isfinite(r.first))
                fprintf(f, "%s,%s,%ld,,,,\n", name, qname[q], r.n);
            else
                fprintf(f, "%s,%s,%ld,%.6f,%.6f,%.6f,%.6f\n", name, qname[q], r.n, r.first,
                        r.first_ci, r.total, r.total_ci);
        }
    }
}

/* The tolerance whose total index for q is largest, or -1. */
static int top_factor(const somac_tol_study *st, int q, double *total)
{
    int best = -1;
    *total = 0.0;
    for (int f = 0; f < somac_tol_factors(st); f++) {
        somac_tol_sobol r;
        somac_tol_sobol_of(st, q, f, &r);
        if (r.active && isfinite(r.total) && r.total > *total) {
            *total = r.total;
            best = f;
        }
    }
    return best;
}

static void write_md(FILE *f, const somac_tol_study *st, const somac_tol_opts *o,
                     const somac_tol_spec *sp, int from_file, int N)
{
    fprintf(f, "# Manufacturing tolerance study\n\n");
    fprintf(f, "%ld prototypes (seed %llu, %ld failed to solve), driven open loop by the "
               "nominal advancement schedule, as in the paper's experiments (Section VI-C); "
               "directions gamma =",
            somac_tol_done(st), (unsigned long long)o->seed, somac_tol_failed(st));
    for (int g = 0; g < o->ngamma; g++)
        fprintf(f, " %.4g", o->gamma[g] * DEG);
    fprintf(f, " deg.  Tolerances (%s):\n\n| tolerance | distribution | value |\n|---|---|---|\n",
            from_file ? "from the design file's [tolerance] section"
                      : "the paper's default set, justified in src/mc/spec.c");
    for (int n = 0; n < N; n++)
        if (sp->kb[n].dist)
            fprintf(f, "| stiffness.%d | %s | %.3g %% |\n", n + 1,
                    sp->kb[n].dist == SOMAC_TOL_NORMAL ? "normal sd" : "uniform +-",
                    sp->kb[n].relative ? sp->kb[n].value * 100 : sp->kb[n].value);
    static const char *unit[SOMAC_TOL_NPARAMS] = {"mT", "mm", "mm", "mm", "mT", "deg", "mm", "deg", "mm"};
    static const double scale[SOMAC_TOL_NPARAMS] = {1e3, 1e3, 1e3, 1e3, 1e3, DEG, 1e3, DEG, 1e3};
    for (int p = 0; p < SOMAC_TOL_NPARAMS; p++) {
        const somac_tol *t = &sp->param[p];
        if (!t->dist)
            continue;
        fprintf(f, "| %s | %s | %.3g %s |\n", somac_tol_param_name(p),
                t->dist == SOMAC_TOL_NORMAL ? "normal sd" : "uniform +-",
                t->relative ? t->value * 100 : t->value * scale[p], t->relative ? "%" : unit[p]);
    }
    if (somac_tol_failed(st))
        fprintf(f, "\n%ld prototypes have a state without a contact-free equilibrium near the "
                   "nominal one or on the way from theta = 0 (typically gamma = 180 deg, t = 2 "
                   "with soft tip springs: the tip folds onto the chain); they are left out of "
                   "every statistic, which understates the errors.\n",
                somac_tol_failed(st));
    fprintf(f, "\n## Do these tolerances explain the measured errors?\n\n"
               "Pooled over the directions (the paper's measured numbers are means +- sd over "
               "trials and directions):\n\n"
               "| quantity | nominal model [mm] | simulated mean +- sd [mm] | 5-95 %% [mm] | "
               "measured [mm] | reached? |\n|---|---|---|---|---|---|\n");
    double ratio[SOMAC_TOLQ_N];
    for (int q = 0; q < SOMAC_TOLQ_N; q++) {
        somac_tol_stat s;
        somac_tol_stat_of(st, q, -1, 0, &s);
        ratio[q] = s.n ? measured[q][0] / (s.mean * MM) : NAN;
        fprintf(f, "| %s | %.3f | %.3f +- %.3f | %.3f - %.3f | %.2f +- %.2f | %s |\n", qname[q],
                s.nominal * MM, s.mean * MM, s.sd * MM, s.pct[0] * MM, s.pct[4] * MM,
                measured[q][0], measured[q][1],
                !s.n ? "-" : s.mean * MM >= measured[q][0] ? "yes (mean)"
                : s.pct[4] * MM >= measured[q][0]        ? "within the 95th percentile"
                                                          : "no");
    }
    fprintf(f, "\nShape error per length t (mean +- sd [mm]; the paper: rising with length):\n\n"
               "| t |");
    for (int t = 2; t <= N; t++)
        fprintf(f, " %d |", t);
    fprintf(f, "\n|---|");
    for (int t = 2; t <= N; t++)
        fprintf(f, "---|");
    for (int q = SOMAC_TOLQ_TIP; q <= SOMAC_TOLQ_SHAPE; q++) {
        fprintf(f, "\n| %s |", qname[q]);
        for (int t = 2; t <= N; t++) {
            somac_tol_stat s;
            somac_tol_stat_of(st, q, -1, t, &s);
            fprintf(f, " %.3f +- %.3f |", s.mean * MM, s.sd * MM);
        }
    }
    fprintf(f, "\n\n## Which tolerance matters (Sobol indices, per-sample mean over gamma)\n\n"
               "| output | largest total index | S_T | measured / simulated mean |\n"
               "|---|---|---|---|\n");
    for (int q = 0; q < SOMAC_TOLQ_N; q++) {
        double tot;
        int b = top_factor(st, q, &tot);
        char name[40] = "-";
        if (b >= 0)
            somac_tol_factor_name(st, b, name, sizeof name);
        fprintf(f, "| %s | %s | %.2f | %.2f |\n", qname[q], name, tot, ratio[q]);
    }
    fprintf(f, "\nThe tip and shape errors grow about linearly with the tolerances' widths "
               "(sigma and d_max from their nominal values), so a ratio r above 1 means "
               "every tolerance about r times wider would reach the measured mean; check it "
               "with 'somac tolerance --scale r', or widen only the factors with the largest "
               "total indices.  Full tables: tolerance.csv, sobol.csv; figures "
               "tolerance_hist, tolerance_gamma, tolerance_sobol.\n");
}

static int plots(outdir *od, const somac_tol_study *st, const somac_tol_opts *o)
{
    char body[4096];
    /* histograms, pooled over gamma */
    FILE *f = outdir_open(od, "tolerance_hist.dat");
    if (!f)
        return -1;
    const int64_t *h[SOMAC_TOLQ_N];
    int nb = 0;
    double w = 0;
    for (int q = 0; q < SOMAC_TOLQ_N; q++)
        somac_tol_hist(st, q, -1, 0, &h[q], &nb, &w);
    int last = 0;
    for (int b = 0; b < nb; b++)
        for (int q = 0; q < SOMAC_TOLQ_N; q++)
            if (h[q][b])
                last = b;
    fprintf(f, "# bin centre [mm], then counts of sigma, dmax, tip, shape (pooled over gamma)\n");
    int group = (last + 1 + 59) / 60; /* about 60 bars */
    for (int b = 0; b <= last; b += group) {
        fprintf(f, "%.6g", (b + 0.5 * group) * w * MM);
        for (int q = 0; q < SOMAC_TOLQ_N; q++) {
            long long c = 0;
            for (int k = b; k < b + group && k < nb; k++)
                c += h[q][k];
            fprintf(f, " %lld", c);
        }
        fputc('\n', f);
    }
    if (outdir_close(od, f, "tolerance_hist.dat"))
        return -1;
    snprintf(body, sizeof body,
             "set multiplot layout 2,2 title \"Tolerance study: distributions pooled over gamma "
             "(measured value dashed)\"\nset style fill solid 0.5\nset boxwidth %.6g\n"
             "set xlabel \"[mm]\"\nset ylabel \"samples\"\nset grid\nunset key\nset xrange [0:*]\n"
             "set arrow 1 from %.3f, graph 0 to %.3f, graph 1 nohead dt 2 lw 2\n"
             "set title \"{/Symbol s}_{/Symbol g}\"\nplot 'tolerance_hist.dat' u 1:2 w boxes\n"
             "set arrow 1 from %.3f, graph 0 to %.3f, graph 1 nohead dt 2 lw 2\n"
             "set title \"d_{{/Symbol g},max}\"\nplot '' u 1:3 w boxes\n"
             "set arrow 1 from %.3f, graph 0 to %.3f, graph 1 nohead dt 2 lw 2\n"
             "set title \"tip error\"\nplot '' u 1:4 w boxes\n"
             "set arrow 1 from %.3f, graph 0 to %.3f, graph 1 nohead dt 2 lw 2\n"
             "set title \"shape error\"\nplot '' u 1:5 w boxes\nunset multiplot\n",
             group * w * MM, measured[0][0], measured[0][0], measured[1][0], measured[1][0],
             measured[2][0], measured[2][0], measured[3][0], measured[3][0]);
    if (fig_render(od, "tolerance_hist", body, 1000, 800))
        return -1;
    /* per-gamma bands */
    if (!(f = outdir_open(od, "tolerance_gamma.dat")))
        return -1;
    fprintf(f, "# gamma [deg], then per quantity (sigma, dmax, tip, shape): mean sd p5 p95 nominal [mm]\n");
    for (int g = 0; g < o->ngamma; g++) {
        fprintf(f, "%.6g", o->gamma[g] * DEG);
        for (int q = 0; q < SOMAC_TOLQ_N; q++) {
            somac_tol_stat s;
            somac_tol_stat_of(st, q, g, 0, &s);
            fprintf(f, " %.6g %.6g %.6g %.6g %.6g", s.mean * MM, s.sd * MM, s.pct[0] * MM,
                    s.pct[4] * MM, s.nominal * MM);
        }
        fputc('\n', f);
    }
    if (outdir_close(od, f, "tolerance_gamma.dat"))
        return -1;
    size_t k = (size_t)snprintf(body, sizeof body,
                                "set multiplot layout 2,2 title \"Per-gamma bands: 5-95 %% "
                                "(shaded), mean, nominal model; measured mean dashed\"\n"
                                "set style fill transparent solid 0.3 noborder\nset grid\n"
                                "set xlabel \"{/Symbol g} [deg]\"\nset ylabel \"[mm]\"\n"
                                "set key top left\n");
    static const char *title[SOMAC_TOLQ_N] = {"{/Symbol s}_{/Symbol g}", "d_{{/Symbol g},max}",
                                              "tip error", "shape error"};
    for (int q = 0; q < SOMAC_TOLQ_N && k < sizeof body; q++) {
        int c = 2 + 5 * q;
        double top = measured[q][0];
        for (int g = 0; g < o->ngamma; g++) {
            somac_tol_stat s;
            somac_tol_stat_of(st, q, g, 0, &s);
            top = fmax(top, s.pct[4] * MM);
        }
        k += (size_t)snprintf(body + k, sizeof body - k,
                              "set yrange [0:%.4g]\nset title \"%s\"\nplot 'tolerance_gamma.dat' u 1:%d:%d w filledcurves "
                              "title \"5-95 %%\", '' u 1:%d w lp pt 7 title \"mean\", '' u 1:%d w l "
                              "dt 3 title \"nominal\", %.3f w l dt 2 lw 2 title \"measured\"\n",
                              1.5 * top, title[q], c + 2, c + 3, c, c + 4, measured[q][0]);
    }
    if (k < sizeof body)
        snprintf(body + k, sizeof body - k, "unset multiplot\n");
    if (fig_render(od, "tolerance_gamma", body, 1000, 800))
        return -1;
    /* Sobol indices */
    somac_tol_sobol r0;
    somac_tol_sobol_of(st, 0, 0, &r0);
    if (r0.n < 2)
        return 0;
    if (!(f = outdir_open(od, "tolerance_sobol.dat")))
        return -1;
    fprintf(f, "# factor, then per output (sigma, dmax, tip, shape): first ci total ci\n");
    for (int fa = 0; fa < somac_tol_factors(st); fa++) {
        char name[40];
        fprintf(f, "\"%s\"", somac_tol_factor_name(st, fa, name, sizeof name));
        for (int q = 0; q < SOMAC_TOLQ_N; q++) {
            somac_tol_sobol r;
            somac_tol_sobol_of(st, q, fa, &r);
            int ok = r.active && isfinite(r.first);
            fprintf(f, " %.6g %.6g %.6g %.6g", ok ? r.first : 0.0, ok ? r.first_ci : 0.0,
                    ok ? r.total : 0.0, ok ? r.total_ci : 0.0);
        }
        fputc('\n', f);
    }
    if (outdir_close(od, f, "tolerance_sobol.dat"))
        return -1;
    k = (size_t)snprintf(body, sizeof body,
                         "set multiplot layout 2,2 title \"Sobol indices per tolerance (95 %% CI)\"\n"
                         "set style data histograms\nset style histogram errorbars gap 1 lw 1\n"
                         "set style fill solid 0.6\nset xtics rotate by -45 font \",8\" noenhanced\n"
                         "set yrange [0:1.1]\nset grid y\nset key top right\n");
    for (int q = 0; q < SOMAC_TOLQ_N && k < sizeof body; q++) {
        int c = 2 + 4 * q;
        k += (size_t)snprintf(body + k, sizeof body - k,
                              "set title \"%s\"\nplot 'tolerance_sobol.dat' u %d:%d:xtic(1) "
                              "title \"first order\", '' u %d:%d title \"total\"\n",
                              title[q], c, c + 1, c + 2, c + 3);
    }
    if (k < sizeof body)
        snprintf(body + k, sizeof body - k, "unset multiplot\n");
    return fig_render(od, "tolerance_sobol", body, 1100, 850);
}

static void print_table(FILE *f, const somac_tol_study *st, const somac_tol_opts *o)
{
    fprintf(f, "Tolerance study: %ld prototypes (%ld failed), seed %llu, %lld stage solves\n\n",
            somac_tol_done(st), somac_tol_failed(st), (unsigned long long)o->seed,
            somac_tol_solves(st));
    fprintf(f, "  gamma [deg]   quantity   nominal [mm]   mean [mm]   sd [mm]   p5 [mm]   "
               "p95 [mm]\n");
    for (int g = 0; g <= o->ngamma; g++) {
        int gg = g < o->ngamma ? g : -1;
        for (int q = 0; q < SOMAC_TOLQ_N; q++) {
            somac_tol_stat s;
            somac_tol_stat_of(st, q, gg, 0, &s);
            char gs[16];
            if (gg < 0)
                snprintf(gs, sizeof gs, "all");
            else
                snprintf(gs, sizeof gs, "%.4g", o->gamma[gg] * DEG);
            fprintf(f, "  %11s   %8s   %12.4f   %9.4f   %7.4f   %7.4f   %8.4f\n", q ? "" : gs,
                    qname[q], s.nominal * MM, s.mean * MM, s.sd * MM, s.pct[0] * MM,
                    s.pct[4] * MM);
        }
    }
    fprintf(f, "\n  measured (paper): sigma 0.35 +- 0.10, d_max 0.89 +- 0.25, tip 1.26 +- 0.17, "
               "shape 1.39 +- 0.56 mm\n");
}

int tolerance_main(int argc, char **argv, const tolerance_par *par)
{
    cli_common c;
    const char *samples_s = "10000", *seed_s = "1", *sobol_s = NULL, *threads_s = NULL,
               *gamma_s = NULL, *out_s = NULL, *scale_s = NULL;
    int nofig = 0;
    cli_opt ex[] = {{.name = "samples", .dest = &samples_s}, {.name = "seed", .dest = &seed_s},
                    {.name = "sobol", .dest = &sobol_s},     {.name = "threads", .dest = &threads_s},
                    {.name = "gamma", .dest = &gamma_s},     {.name = "out", .dest = &out_s},
                    {.name = "no-figures", .flag = &nofig}, {.name = "scale", .dest = &scale_s}};
    int rc = cli_parse(argc, argv, "tolerance", help, ex, 8, &c);
    if (rc != CLI_CONTINUE)
        return rc;
    /* getopt has moved the positional FILE (if any) to argv[optind] */
    const char *file = optind < argc ? argv[optind] : NULL;
    long samples, seed, sobol;
    if ((rc = parse_long("--samples", samples_s, 1, 1000000000L, &samples))
        || (rc = parse_long("--seed", seed_s, 0, 0x7fffffffffffffffL, &seed)))
        return rc;
    sobol = samples < 1000 ? samples : 1000;
    if (sobol_s && (rc = parse_long("--sobol", sobol_s, 0, samples < (1L << 20) ? samples : (1L << 20), &sobol)))
        return rc;
    somac_tol_opts o = {.samples = samples, .sobol = sobol, .seed = (uint64_t)seed};
    if ((rc = cli_threads(threads_s, &o.threads)))
        return rc;
    somac_axis gam;
    char msg[400], defgam[80];
    double gmax = somac_design_gamma_max(&c.design);
    if (!gamma_s) { /* the paper's experiments, 30..180 deg in 30 deg steps, within 0..2 alpha_d */
        double to = 30.0 * floor(fmin(180.0, gmax * RAD2DEG) / 30.0 + 1e-9);
        if (to < 30.0)
            snprintf(defgam, sizeof defgam, "%.17gdeg:%.17gdeg:1deg", gmax * RAD2DEG, gmax * RAD2DEG);
        else
            snprintf(defgam, sizeof defgam, "30deg:%.17gdeg:30deg", to);
        gamma_s = defgam;
    }
    if (somac_gamma_axis_parse(gamma_s, &gam, msg, sizeof msg)) {
        cli_error("tolerance: --gamma %s", msg);
        return EXIT_USAGE;
    }
    if (gam.to > gmax * (1.0 + 1e-9) || somac_axis_value(&gam, 0) > gmax * (1.0 + 1e-9))
        cli_warn("tolerance: gamma up to %.4g deg is past this design's range 0..%.4g deg "
                 "(2 alpha_d): the tip springs bend past alpha_d there",
                 fmax(gam.to, somac_axis_value(&gam, 0)) * RAD2DEG, gmax * RAD2DEG);
    if (gam.n > SOMAC_TOL_MAX_GAMMA) {
        cli_error("tolerance: --gamma gives %d directions (at most %d)", gam.n, SOMAC_TOL_MAX_GAMMA);
        return EXIT_USAGE;
    }
    o.ngamma = gam.n;
    for (int i = 0; i < gam.n; i++)
        o.gamma[i] = somac_axis_value(&gam, i);
    somac_tol_spec sp;
    somac_tol_default(&sp, c.design.segments);
    int from_file = 0;
    if (file && somac_tol_load(&sp, c.design.segments, file, &from_file, msg, sizeof msg)) {
        cli_error("%s", msg);
        return EXIT_INPUT;
    }
    if (scale_s) {
        double x;
        if (somac_parse_quantity(scale_s, SOMAC_Q_NUMBER, &x, msg, sizeof msg) || !(x >= 0.0)
            || x > 100.0) {
            cli_error("tolerance: --scale '%s' is not a factor in 0..100", cli_q(scale_s));
            return EXIT_USAGE;
        }
        for (int n = 0; n < sp.segments; n++)
            sp.kb[n].value *= x;
        for (int p = 0; p < SOMAC_TOL_NPARAMS; p++)
            sp.param[p].value *= x;
    }
    if (out_s && !nofig && !fig_available()) {
        cli_error("tolerance: gnuplot not found on PATH (install gnuplot-nox, or --no-figures)");
        return EXIT_IO;
    }
    somac *s = somac_create(&c.design);
    if (!s) {
        cli_error("out of memory");
        return EXIT_IO;
    }
    somac_tol_study *st = somac_tol_create(s, &sp, &o);
    somac_free(s);
    if (!st) {
        cli_error("out of memory");
        return EXIT_IO;
    }
    if (somac_tol_status(st) != SOMAC_OK) {
        cli_error("tolerance: %s", somac_tol_errmsg(st));
        rc = cli_exit_for(somac_tol_status(st));
        somac_tol_free(st);
        return rc;
    }
    int st_rc = par ? somac_tol_run_strided(st, par->rank, par->size)
                    : somac_tol_run(st, 0, somac_tol_items(st));
    if (st_rc == SOMAC_OK && par && par->reduce(somac_tol_raw(st), somac_tol_raw_size(st), par->ctx))
        st_rc = SOMAC_ENOMEM;
    if (st_rc != SOMAC_OK) {
        cli_error("tolerance: %s", somac_strerror(st_rc));
        somac_tol_free(st);
        return cli_exit_for(st_rc);
    }
    if (par && par->rank != 0) {
        somac_tol_free(st);
        return EXIT_OK;
    }
    if (somac_tol_failed(st) == somac_tol_done(st)) {
        cli_error("tolerance: no prototype solved (every sample failed to converge)");
        somac_tol_free(st);
        return EXIT_NOCONV;
    }
    int N = c.design.segments;
    if (out_s) {
        outdir od;
        if ((rc = outdir_begin(&od, out_s))) {
            somac_tol_free(st);
            return rc;
        }
        FILE *f;
        if ((f = outdir_open(&od, "tolerance.csv"))) {
            write_csv(f, st, &o, N);
            outdir_close(&od, f, "tolerance.csv");
        }
        if ((f = outdir_open(&od, "sobol.csv"))) {
            write_sobol_csv(f, st);
            outdir_close(&od, f, "sobol.csv");
        }
        if ((f = outdir_open(&od, "tolerance.md"))) {
            write_md(f, st, &o, &sp, from_file, N);
            outdir_close(&od, f, "tolerance.md");
        }
        cli_write_json(&od, "tolerance.json", result_json(st, &o, N));
        if (!nofig && plots(&od, st, &o))
            outdir_error(&od, "tolerance figures failed");
        rc = outdir_commit(&od);
        somac_tol_free(st);
        return rc;
    }
    if (c.json) {
        rc = cli_emit_json(result_json(st, &o, N));
        somac_tol_free(st);
        return rc;
    }
    cli_out co;
    if ((rc = cli_out_open(&co))) {
        somac_tol_free(st);
        return rc;
    }
    print_table(co.f, st, &o);
    somac_tol_free(st);
    return cli_out_emit(&co);
}

int cmd_tolerance(int argc, char **argv)
{
    return tolerance_main(argc, argv, NULL);
}
