/* plots.c -- see plots.h.  Data in display units (mm, deg, mT). */
#include <stdlib.h>
#include <string.h>

#include "diag.h"
#include "figure.h"
#include "plots.h"

/* The symbol of a design key for an axis label ("|B|", "d_p"), or its name. */
static const char *key_symbol(const char *name)
{
    static const char *const map[][2] = {
        {"field.strength", "|B|"},          {"lumen.distance", "d_p"},
        {"field.beta", "{/Symbol b}"},      {"spring.bend_radius", "r_d"},
        {"spring.design_angle", "{/Symbol a}_d"}, {"magnet.remanence", "B_r"},
        {"magnet.diameter", "d_m"},         {"magnet.length", "l_m"},
        {"spring.segments", "N"}};
    for (size_t i = 0; i < sizeof map / sizeof map[0]; i++)
        if (!strcmp(name, map[i][0]))
            return map[i][1];
    return name;
}

/* A perceptual palette (viridis, five stops) for the heat maps. */
#define VIRIDIS "set palette defined (0 '#440154', 1 '#3b528b', 2 '#21918c', 3 '#5ec962', 4 '#fde725')\n"

/* The display unit and scale of a swept key (the library's key table). */
static const char *key_unit(const somac_axis *ax, double *scale)
{
    somac_key_info k;
    if (somac_key_info_of(ax->key, &k) == SOMAC_OK) {
        *scale = k.scale;
        return k.unit;
    }
    *scale = 1;
    return "SI";
}

#define NUM(ok, v) ((ok) ? (v) : NAN)

/* The design's value of an axis key for the design-point marker: a count key
 * (spring.segments, swept with --redesign) has no real value, so its count
 * (a "nan" in the script would stop gnuplot). */
static double key_point(const somac_design *d, int key)
{
    double v = somac_key_value(d, key);
    return isnan(v) ? (double)d->segments : v;
}

int plot_sweep(outdir *o, const char *name, const somac_sweep *sw, const somac_design *d)
{
    char file[256], body[4096];
    double s0, s1 = 1;
    const char *u0 = key_unit(&sw->axis[0], &s0), *u1 = "";
    if (sw->naxes == 2)
        u1 = key_unit(&sw->axis[1], &s1);
    snprintf(file, sizeof file, "%s.dat", name);
    FILE *f = outdir_open(o, file);
    if (!f)
        return -1;
    int ng = sw->gamma.n, n0 = sw->axis[0].n, n1 = sw->naxes == 2 ? sw->axis[1].n : 1;
    if (sw->naxes == 1) {
        fprintf(f, "# gamma [deg]  %s [%s]  sigma [mm]  dmax [mm]  shape_error [mm]\n",
                sw->axis[0].name, u0);
        for (int i = 0; i < n0; i++) {
            for (int g = 0; g < ng; g++) {
                const somac_sweep_case *c = &sw->cases[i * ng + g];
                int ok = c->status == SOMAC_OK;
                fprintf(f, "%.10g %.10g %.10g %.10g %.10g\n", c->gamma * RAD2DEG,
                        c->value[0] * s0, NUM(ok, c->sigma * 1e3), NUM(ok, c->dmax * 1e3),
                        NUM(ok, c->shape_error * 1e3));
            }
            fputc('\n', f);
        }
    } else {
        fprintf(f, "# %s [%s]  %s [%s]  max over gamma of: sigma dmax shape_error [mm]\n",
                sw->axis[0].name, u0, sw->axis[1].name, u1);
        for (int j = 0; j < n1; j++) {
            for (int i = 0; i < n0; i++) {
                double ms = 0, md = 0, me = 0;
                int ok = 1;
                for (int g = 0; g < ng; g++) {
                    const somac_sweep_case *c = &sw->cases[(j * n0 + i) * ng + g];
                    ok &= c->status == SOMAC_OK;
                    ms = fmax(ms, c->sigma);
                    md = fmax(md, c->dmax);
                    me = fmax(me, c->shape_error);
                }
                fprintf(f, "%.10g %.10g %.10g %.10g %.10g\n",
                        somac_axis_value(&sw->axis[0], i) * s0,
                        somac_axis_value(&sw->axis[1], j) * s1, NUM(ok, ms * 1e3),
                        NUM(ok, md * 1e3), NUM(ok, me * 1e3));
            }
            fputc('\n', f);
        }
    }
    if (outdir_close(o, f, file))
        return -1;
    double mx, my;
    char xl[128], yl[128];
    if (sw->naxes == 1) {
        mx = 2 * d->design_angle * RAD2DEG;
        my = key_point(d, sw->axis[0].key) * s0;
        snprintf(xl, sizeof xl, "target direction {/Symbol g} [deg]");
        snprintf(yl, sizeof yl, "%s [%s]", key_symbol(sw->axis[0].name), u0);
    } else {
        mx = key_point(d, sw->axis[0].key) * s0;
        my = key_point(d, sw->axis[1].key) * s1;
        snprintf(xl, sizeof xl, "%s [%s]", key_symbol(sw->axis[0].name), u0);
        snprintf(yl, sizeof yl, "%s [%s]", key_symbol(sw->axis[1].name), u1);
    }
    snprintf(body, sizeof body,
             "set multiplot layout 1,3 title \"Sensitivity%s: design point marked (o)\"\n"
             "set xlabel \"%s\"\nset ylabel \"%s\"\n" VIRIDIS
             "set label 1 at %.10g,%.10g point pt 6 ps 2.5 lw 2 lc rgb 'white' front\n"
             "unset key\nset tics out\nset autoscale xfix\nset autoscale yfix\n"
             "set title \"{/Symbol s}_{/Symbol g} [mm]\"\n"
             "plot '%s.dat' using 1:2:3 with image\n"
             "set title \"d_{{/Symbol g},max} [mm]\"\n"
             "plot '%s.dat' using 1:2:4 with image\n"
             "set title \"shape error [mm]\"\n"
             "plot '%s.dat' using 1:2:5 with image\n"
             "unset multiplot\n",
             sw->naxes == 2 ? " (max over {/Symbol g})" : "", xl, yl, mx, my, name, name, name);
    return fig_render(o, name, body, 1500, 480);
}

int plot_efficiency(outdir *o, const char *name, int n, const somac_efficiency *a,
                    const int *oka, const somac_efficiency *b, const int *okb,
                    const char *label_a, const char *label_b)
{
    char file[256], body[4096];
    snprintf(file, sizeof file, "%s.dat", name);
    FILE *f = outdir_open(o, file);
    if (!f)
        return -1;
    fprintf(f, "# gamma [deg]  %s: bending mean sd  propulsion mean sd  |  %s: same\n",
            label_a, label_b);
    for (int i = 0; i < n; i++) {
        int ba = oka[i] && a[i].bending_defined, bb = okb[i] && b[i].bending_defined;
        fprintf(f, "%.10g %.10g %.10g %.10g %.10g %.10g %.10g %.10g %.10g\n", a[i].gamma * RAD2DEG,
                NUM(ba, a[i].bending_mean), NUM(ba, a[i].bending_sd),
                NUM(oka[i], a[i].propulsion_mean), NUM(oka[i], a[i].propulsion_sd),
                NUM(bb, b[i].bending_mean), NUM(bb, b[i].bending_sd),
                NUM(okb[i], b[i].propulsion_mean), NUM(okb[i], b[i].propulsion_sd));
    }
    if (outdir_close(o, f, file))
        return -1;
    snprintf(body, sizeof body,
             "set multiplot layout 1,2 title \"Bending and propulsion efficiency (mean \xc2\xb1 sd over lengths)\"\n"
             "set xlabel \"target direction {/Symbol g} [deg]\"\nset xrange [-5:%g]\n"
             "set yrange [0:1.25]\nset grid\nset key bottom left opaque box\n"
             "set title \"bending efficiency\"\nset ylabel \"({/Symbol a}_t + {/Symbol a}_{t-1}) / {/Symbol S}{/Symbol a}\"\n"
             "plot '%s.dat' u 1:2:3 w yerrorlines pt 7 lw 2 title \"%s\", "
             "'' u ($1+1):6:7 w yerrorlines pt 5 lw 2 title \"%s\"\n"
             "set title \"propulsion efficiency\"\nset ylabel \"tip advance along {/Symbol g} / push\"\n"
             "plot '%s.dat' u 1:4:5 w yerrorlines pt 7 lw 2 title \"%s\", "
             "'' u ($1+1):8:9 w yerrorlines pt 5 lw 2 title \"%s\"\n"
             "unset multiplot\n",
             (n > 0 ? a[n - 1].gamma * RAD2DEG : 180.0) + 5.0, name, label_a, label_b, name,
             label_a, label_b);
    return fig_render(o, name, body, 1200, 500);
}

static int shapes(outdir *o, const char *name, const somac *s, int npanels, int ncurves,
                  const somac_state *const *states, const char *const *panel_titles,
                  const char *const *curve_titles, const double (*mark)[2],
                  const double (*const *pts)[2], const int *npts, int w, int h);

int plot_shapes(outdir *o, const char *name, const somac *s, int npanels, int ncurves,
                const somac_state *const *states, const char *const *panel_titles,
                const char *const *curve_titles, const double (*mark)[2], int w, int h)
{
    return shapes(o, name, s, npanels, ncurves, states, panel_titles, curve_titles, mark, NULL,
                  NULL, w, h);
}

int plot_shapes_measured(outdir *o, const char *name, const somac *s, int npanels,
                         int ncurves, const somac_state *const *states,
                         const char *const *panel_titles, const char *const *curve_titles,
                         const double (*const *pts)[2], const int *npts, int w, int h)
{
    return shapes(o, name, s, npanels, ncurves, states, panel_titles, curve_titles, NULL, pts,
                  npts, w, h);
}

static int shapes(outdir *o, const char *name, const somac *s, int npanels, int ncurves,
                  const somac_state *const *states, const char *const *panel_titles,
                  const char *const *curve_titles, const double (*mark)[2],
                  const double (*const *pts)[2], const int *npts, int w, int h)
{
    char file[256];
    snprintf(file, sizeof file, "%s.dat", name);
    FILE *f = outdir_open(o, file);
    if (!f)
        return -1;
    static double cl[4096][2]; /* centreline */
    fprintf(f, "# y [mm] z [mm]; blocks: for each panel and curve, the centreline,\n"
               "# then the magnet centres (gnuplot index 2k and 2k+1, k = panel*%d + curve)\n",
            ncurves);
    for (int k = 0; k < npanels * ncurves; k++) {
        const somac_state *st = states[k];
        int np = st ? somac_centreline(s, st, 12, cl, 4096) : -1;
        if (np < 0)
            fprintf(f, "NaN NaN\n");
        for (int i = 0; i < np; i++)
            fprintf(f, "%.6f %.6f\n", cl[i][0] * 1e3, cl[i][1] * 1e3);
        fprintf(f, "\n\n");
        if (pts) { /* measured points */
            if (!npts[k])
                fprintf(f, "NaN NaN\n");
            for (int i = 0; i < npts[k]; i++)
                fprintf(f, "%.6f %.6f\n", pts[k][i][0] * 1e3, pts[k][i][1] * 1e3);
        } else {
            if (!st)
                fprintf(f, "NaN NaN\n");
            for (int i = 0; st && i <= st->t; i++)
                fprintf(f, "%.6f %.6f\n", st->pos[i][0] * 1e3, st->pos[i][1] * 1e3);
        }
        fprintf(f, "\n\n");
    }
    if (outdir_close(o, f, file))
        return -1;
    size_t cap = 8192 + (size_t)(npanels * ncurves) * 256;
    char *body = malloc(cap), *p = body;
    if (!body)
        return -1;
    size_t left = cap;
#define ADD(...)                                      \
    do {                                              \
        int k_ = snprintf(p, left, __VA_ARGS__);      \
        if (k_ < 0 || (size_t)k_ >= left)             \
            goto toolong;                             \
        p += k_;                                      \
        left -= (size_t)k_;                           \
    } while (0)
    ADD("set multiplot layout 1,%d\nset size ratio -1\nset grid\nset key outside bottom center horizontal\n"
        "set xlabel \"y [mm]\"\nset ylabel \"z [mm]\"\n",
        npanels);
    for (int pnl = 0; pnl < npanels; pnl++) {
        ADD("set title \"%s\"\n", panel_titles[pnl]);
        if (mark && (mark[pnl][0] == mark[pnl][0]))
            ADD("set label 1 at %.6f,%.6f point pt 4 ps 2.5 lw 2 lc rgb 'black' front\n",
                mark[pnl][0] * 1e3, mark[pnl][1] * 1e3);
        else
            ADD("unset label 1\n");
        ADD("plot ");
        for (int c = 0; c < ncurves; c++) {
            int k = pnl * ncurves + c;
            ADD("%s'%s.dat' index %d w l lw 2 lc %d title \"%s\", '' index %d w p pt %d ps %s lc %d notitle",
                c ? ", " : "", name, 2 * k, c + 1, curve_titles[c], 2 * k + 1, pts ? 6 : 7,
                pts ? "0.9" : "0.6", c + 1);
        }
        ADD("\n");
    }
    ADD("unset multiplot\n");
    int rc = fig_render(o, name, body, w, h);
    free(body);
    return rc;
toolong:
    free(body);
    outdir_error(o, "%s: figure script too long", name);
    return -1;
#undef ADD
}

int plot_pivot_errors(outdir *o, const char *name, int n, const somac_advance *a)
{
    char file[256], body[2048];
    snprintf(file, sizeof file, "%s.dat", name);
    FILE *f = outdir_open(o, file);
    if (!f)
        return -1;
    fprintf(f, "# gamma [deg]  sigma [mm]  dmax [mm]\n");
    for (int i = 0; i < n; i++)
        fprintf(f, "%.10g %.10g %.10g\n", a[i].gamma * RAD2DEG, a[i].sigma * 1e3,
                a[i].dmax * 1e3);
    if (outdir_close(o, f, file))
        return -1;
    snprintf(body, sizeof body,
             "set title \"Steering-pivot errors during advancement (Fig. 5)\"\n"
             "set xlabel \"target direction {/Symbol g} [deg]\"\nset ylabel \"pivot error [mm]\"\n"
             "set xrange [-5:185]\nset yrange [0:*]\nset grid\nset key top left\n"
             "plot '%s.dat' u 1:2 w lp pt 7 lw 2 title \"{/Symbol s}_{/Symbol g}\", "
             "'' u 1:3 w lp pt 5 lw 2 title \"d_{{/Symbol g},max}\"\n",
             name);
    return fig_render(o, name, body, 800, 500);
}

int plot_validation_pivot(outdir *o, const char *name, const somac_validation *v)
{
    char file[256], body[2048];
    snprintf(file, sizeof file, "%s.dat", name);
    FILE *f = outdir_open(o, file);
    if (!f)
        return -1;
    fprintf(f, "# gamma [deg]  sigma mean sd  dmax mean sd  tip mean sd [mm]  trials\n");
    for (int g = 0; g < v->npivot; g++) {
        const somac_pivot_group *p = &v->pivot[g];
        fprintf(f, "%.10g %.10g %.10g %.10g %.10g %.10g %.10g %d\n", p->gamma * RAD2DEG,
                p->sigma.mean * 1e3, p->sigma.sd * 1e3, p->dmax.mean * 1e3, p->dmax.sd * 1e3,
                p->tip.n ? p->tip.mean * 1e3 : NAN, p->tip.sd * 1e3, p->sigma.n);
    }
    if (outdir_close(o, f, file))
        return -1;
    snprintf(body, sizeof body,
             "set title \"Measured steering-pivot errors (Fig. 10): mean \xc2\xb1 sd over trials\"\n"
             "set xlabel \"target direction {/Symbol g} [deg]\"\nset ylabel \"error [mm]\"\n"
             "set xrange [0:190]\nset yrange [0:*]\nset grid\nset key top left\n"
             "plot '%s.dat' u ($1-2):4:5 w yerrorbars pt 5 ps 1.2 lw 2 lc rgb '#d62728' title \"d_{{/Symbol g},max}\", "
             "'' u 1:2:3 w yerrorbars pt 7 ps 1.2 lw 2 lc rgb '#1f77b4' title \"{/Symbol s}_{/Symbol g}\", "
             "'' u ($1+2):6:7 w yerrorbars pt 9 ps 1.4 lw 2 lc rgb '#2ca02c' title \"tip position error\"\n",
             name);
    return fig_render(o, name, body, 800, 500);
}

int plot_gradient(outdir *o, const char *name, int n, const somac_gradient_row *a,
                  const somac_gradient_row *b)
{
    char file[256], body[3072];
    snprintf(file, sizeof file, "%s.dat", name);
    FILE *f = outdir_open(o, file);
    if (!f)
        return -1;
    fprintf(f, "# gamma [deg]; coils: ratio sigma sigma_open sigma_uniform [mm]; epm: the same "
               "(NaN where a gamma failed)\n");
    for (int i = 0; i < n; i++) {
        fprintf(f, "%.10g", a[i].gamma * RAD2DEG);
        const somac_gradient_row *x[2] = {&a[i], &b[i]};
        for (int k = 0; k < 2; k++) {
            int ok = x[k]->status == SOMAC_OK;
            fprintf(f, " %.10g %.10g %.10g %.10g", ok ? x[k]->ratio : NAN,
                    ok ? x[k]->sigma * 1e3 : NAN, ok ? x[k]->sigma_open * 1e3 : NAN,
                    ok ? x[k]->sigma_uniform * 1e3 : NAN);
        }
        fputc('\n', f);
    }
    if (outdir_close(o, f, file))
        return -1;
    snprintf(body, sizeof body,
             "set multiplot layout 1,2 title \"Gradients in the paper's setups\"\n"
             "set xlabel \"target direction {/Symbol g} [deg]\"\nset grid\nset key top left\n"
             "set xrange [5:185]\nset yrange [0:*]\n"
             "set title \"gradient-force / field torque, pivot spring\"\nset ylabel \"ratio\"\n"
             "plot '%s.dat' u 1:2 w lp pt 7 lw 2 title \"coil pair\", '' u 1:6 w lp pt 5 lw 2 "
             "title \"EPM\", 0.1 w l dt 2 lc rgb 'black' title \"paper: an order below\"\n"
             "set title \"pivot fluctuation {/Symbol s}_{/Symbol g}\"\nset ylabel \"[mm]\"\n"
             "plot '%s.dat' u 1:3 w lp pt 7 lw 2 title \"coil pair\", '' u 1:4 w lp pt 6 dt 2 "
             "title \"coil pair, open loop\", '' u 1:7 w lp pt 5 lw 2 title \"EPM\", '' u 1:8 "
             "w lp pt 4 dt 2 title \"EPM, open loop\", '' u 1:9 w l lw 2 lc rgb 'black' title "
             "\"uniform\", 0.22 w l dt 3 lc rgb 'red' title \"paper, measured\"\n"
             "unset multiplot\n",
             name, name);
    return fig_render(o, name, body, 1200, 500);
}
