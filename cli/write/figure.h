/* figure.h -- figures through gnuplot: the data (NAME.dat) and the script
 * (NAME.gp, terminal-free, so a user can restyle and re-run it) are written
 * beside NAME.png and NAME.svg, which gnuplot renders through a pipe. */
#ifndef SOMAC_FIGURE_H
#define SOMAC_FIGURE_H

#include "outdir.h"

/* Write NAME.gp with body, then render NAME.png and NAME.svg at w x h px.
 * Returns 0, or -1 after a message (gnuplot missing or failing). */
int fig_render(outdir *o, const char *name, const char *body, int w, int h);
/* 1 if gnuplot can be run. */
int fig_available(void);

#endif
