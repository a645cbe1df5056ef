/* figure.c -- see figure.h. */
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "cli.h"
#include "figure.h"

int fig_available(void)
{
    return system("gnuplot --version >/dev/null 2>&1") == 0;
}

int fig_render(outdir *o, const char *name, const char *body, int w, int h)
{
    char file[256], path[1400];
    snprintf(file, sizeof file, "%s.gp", name);
    FILE *f = outdir_open(o, file);
    if (!f)
        return -1;
    fprintf(f, "# %s.gp -- made by somac; render with e.g.\n"
               "#   gnuplot -e \"set term pngcairo size %d,%d; set output '%s.png'\" %s.gp\n"
               "# (run in this directory: the data files are named relative to it)\n\n"
               "set encoding utf8\n%s",
            name, w, h, name, name, body);
    if (outdir_close(o, f, file))
        return -1;

    /* gnuplot runs in the staging directory and loads the script twice */
    char cmd[1500];
    snprintf(cmd, sizeof cmd, "cd '%s' && gnuplot 1>&2", o->tmp);
    FILE *g = popen(cmd, "w");
    if (!g) {
        outdir_error(o, "cannot run gnuplot");
        return -1;
    }
    fprintf(g, "set terminal pngcairo size %d,%d font 'Sans,11'\nset output '%s.png'\n"
               "load '%s.gp'\nunset output\n"
               "set terminal svg size %d,%d font 'Sans,11' dynamic\nset output '%s.svg'\n"
               "load '%s.gp'\nunset output\n",
            w, h, name, name, w, h, name, name);
    int st = pclose(g);
    if (st == -1 || !WIFEXITED(st) || WEXITSTATUS(st) != 0) {
        outdir_error(o, "gnuplot failed on %s.gp", name);
        return -1;
    }
    snprintf(file, sizeof file, "%s.png", name);
    outdir_add(o, file);
    snprintf(file, sizeof file, "%s.svg", name);
    outdir_add(o, file);
    (void)path;
    return 0;
}
