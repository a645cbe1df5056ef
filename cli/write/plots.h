/* plots.h -- the figures of the simulation section, shared by sweep,
 * efficiency and reproduce. */
#ifndef SOMAC_PLOTS_H
#define SOMAC_PLOTS_H

#include "outdir.h"
#include "somac.h"

/* 1: the figures below are drawn by somac (canvas.h: PNG, SVG and PDF;
 * fig_canvas) instead of by gnuplot (PNG and SVG; fig_render); the .gp
 * script and .dat data are written either way.  Default 0. */
void plots_draw_in_process(int on);

/* Heat maps of sigma, d_max and shape error (Fig. 6 a-f): over gamma x value
 * for one axis, over value1 x value2 (maximum over gamma) for two; the design
 * point (design value, gamma_max) is marked. */
int plot_sweep(outdir *o, const char *name, const somac_sweep *sw, const somac_design *d);

/* Bending and propulsion efficiency, mean +- sd over gamma, for the design and
 * a comparison (Fig. 6 h-i); entries with ok[i] == 0 are left out. */
int plot_efficiency(outdir *o, const char *name, int n, const somac_efficiency *a,
                    const int *oka, const somac_efficiency *b, const int *okb,
                    const char *label_a, const char *label_b);

/* Shapes: npanels x ncurves states (NULL = none), centreline and magnet
 * centres in mm, equal aspect; mark[p] (if not NULL) is a point to mark in
 * panel p (e.g. the pivot) [m]. */
int plot_shapes(outdir *o, const char *name, const somac *s, int npanels, int ncurves,
                const somac_state *const *states, const char *const *panel_titles,
                const char *const *curve_titles, const double (*mark)[2], int w, int h);
/* What plot_shapes_ex draws beyond the curves (every field optional). */
typedef struct plot_shape_opts {
    const double (*mark)[2];  /* per panel: the pivot [m] (NaN: none), or NULL */
    const double (*target)[2]; /* per panel: p_t (y, z) [m] (NaN: none), or NULL */
    double gamma;             /* target direction [rad], an arrow from p_t; NaN none */
    const double *theta;      /* per curve: field direction [rad] (a compass), or NULL */
    const char *title;        /* over the figure, or NULL */
    const char *key_name;     /* many curves: a colour key of key_value, named so */
    const double *key_value;  /* per curve */
} plot_shape_opts;
/* As plot_shapes, sized and laid out by the figure (panels wrap into rows);
 * drawn in process (plots_draw_in_process) with the magnets to scale and
 * the clamp, else by gnuplot.  Titles are UTF-8 with _x subscripts. */
int plot_shapes_ex(outdir *o, const char *name, const somac *s, int npanels, int ncurves,
                   const somac_state *const *states, const char *const *panel_titles,
                   const char *const *curve_titles, const plot_shape_opts *opt);
/* As plot_shapes, with measured points pts[k] (npts[k] of them, [m]) drawn
 * as open markers over each model curve k instead of its magnet centres. */
int plot_shapes_measured(outdir *o, const char *name, const somac *s, int npanels,
                         int ncurves, const somac_state *const *states,
                         const char *const *panel_titles, const char *const *curve_titles,
                         const double (*const *pts)[2], const int *npts, int w, int h);
/* Measured pivot errors and tip error against gamma (Fig. 10). */
int plot_validation_pivot(outdir *o, const char *name, const somac_validation *v);

/* Pivot errors against gamma (Fig. 5). */
int plot_pivot_errors(outdir *o, const char *name, int n, const somac_advance *a);
/* The gradient study of the coil pair (a) and the EPM (b): the torque ratio
 * on the pivot spring and sigma (compensated, open loop, uniform). */
int plot_gradient(outdir *o, const char *name, int n, const somac_gradient_row *a,
                  const somac_gradient_row *b);

#endif
