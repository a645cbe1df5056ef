/* figure.h -- figures: the data (NAME.dat) and the script (NAME.gp,
 * terminal-free, so a user can restyle and re-run it) are written beside
 * NAME.png and NAME.svg, which gnuplot (found on PATH, started without a
 * shell in the staging directory) renders from commands on a pipe
 * (fig_render), or beside NAME.png, NAME.svg and NAME.pdf drawn by somac
 * itself (fig_canvas, canvas.h). */
#ifndef SOMAC_FIGURE_H
#define SOMAC_FIGURE_H

#include "outdir.h"

/* Write NAME.gp with body and queue NAME.png and NAME.svg at w x h px; NAME
 * is a plain name ([A-Za-z0-9_]).  All figures queued for o are rendered by
 * one gnuplot at outdir_commit(), which fails (a one-line message, nothing
 * written) unless gnuplot exited 0 and every file is complete (PNG through
 * its IEND chunk, SVG through </svg>).  Returns 0, or -1 after a one-line
 * message (a bad name, disk full). */
int fig_render(outdir *o, const char *name, const char *body, int w, int h);
/* As fig_render, for an animation: NAME.gp (each plot command a frame) is
 * rendered to NAME.gif with gnuplot's animated gif terminal, delay in 1/100 s;
 * complete when the file ends with the GIF trailer. */
int fig_render_gif(outdir *o, const char *name, const char *body, int w, int h, int delay);
/* A figure drawn by somac (canvas.h), which takes fig (NULL: out of memory,
 * a message): NAME.gp with body (the same figure for gnuplot, to edit and
 * re-render) is written now; NAME.png (RGB, run-length deflate), NAME.svg and NAME.pdf
 * (cairo) are rendered on two threads at outdir_commit(), while one gnuplot
 * runs every such script to its dumb terminal as a check (a script that
 * fails fails the output, as for fig_render).  Returns 0 or -1 after a
 * message. */
struct cv_fig;
int fig_canvas(outdir *o, const char *name, const char *body, struct cv_fig *fig);
/* outdir_open/outdir_close for the data and scripts of canvas figures (the
 * figure queue taken over for o); every staged file is synced at once at
 * outdir_commit(). */
FILE *fig_open(outdir *o, const char *name);
int fig_close(outdir *o, FILE *f, const char *name);
/* Load cairo (canvas.h, cv_load) on a background thread now, so that it is
 * ready when the first canvas figure is drawn (a command that will draw
 * figures calls this before its computation); a failure is reported by
 * that figure. */
void fig_prefetch(void);
/* 1 if an executable gnuplot is on PATH (no shell, nothing run). */
int fig_available(void);

#endif
