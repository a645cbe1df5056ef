/* cmd_sweep.c -- somac sweep: sensitivity to design parameters (Fig. 6 a-f). */
#define _GNU_SOURCE /* fopencookie() */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>

#include "cli.h"
#include "write/figure.h"
#include "write/plots.h"

static const char help[] =
    "Usage: somac sweep --vary S.K=FROM:TO:STEP [--vary ...] [--gamma FROM:TO:STEP]\n"
    "                   [FILE] [--set S.K=VALUE]... [--json] [--out DIR] [--threads N]\n"
    "\n"
    "Sensitivity of the steering pivot and of the shape (paper Section IV-B): for\n"
    "every value of one or two design keys and every gamma, the advancement with\n"
    "the design's stiffnesses held fixed; sigma_gamma, d_gamma,max and the shape\n"
    "error against the standard shape (the design's own advancement).\n"
    "\n"
    "  --vary S.K=FROM:TO:STEP  a real-valued design key, e.g.\n"
    "                       field.strength=35mT:45mT:1mT (once or twice)\n"
    "  --gamma FROM:TO:STEP target directions (default 0 .. 2 alpha_d, the design's\n"
    "                       range, in steps of at most 10 deg; a warning past it)\n"
    "  --redesign           re-run the stiffness design for every case, so any design\n"
    "                       key can be swept (spring.segments, magnet.*, spring.*,\n"
    "                       field.*, lumen.distance); an infeasible case keeps its\n"
    "                       row with the reason in the status column\n"
    "  --out DIR            also write sweep.csv, sweep.json and the heat maps\n"
    "                       (sweep.png, .svg, .pdf, with sweep.gp and sweep.dat) into DIR,\n"
    "                       with provenance.json (somac version, full design)\n"
    "  --threads N          threads (default: all cores); results do not depend on N\n"
    "  --json               JSON (SI units) instead of CSV on stdout\n"
    "  FILE, --set          as for 'somac design'\n"
    "\n"
    "CSV columns: the swept keys, gamma [deg], sigma [mm], dmax [mm],\n"
    "shape_error [mm], status; a case that did not converge has empty numbers and\n"
    "its reason; a case whose standard shape failed has shape_error '-'.  Numbers\n"
    "are the shortest decimals that read back exactly; lengths below the solver's\n"
    "resolution (ftol x total length, about 3e-11 mm for the paper's design) are 0.\n";

/* The CSV text in memory, as a cli_out: an unbuffered stream appending to
 * one buffer grown by realloc() (a large one grows by moving pages).
 * open_memstream() copies its whole buffer at each doubling, which for a
 * 10^5-case sweep's 8 MB is another 16 MB of copying and fresh pages, on
 * the thread writing the finished blocks in order. */
typedef struct {
    cli_out *o;
    size_t cap;
    int nomem;
} text_sink;

static ssize_t text_write(void *cookie, const char *p, size_t n)
{
    text_sink *t = cookie;
    cli_out *o = t->o;
    if (o->len + n + 1 > t->cap) {
        size_t cap = t->cap ? t->cap : (size_t)1 << 16;
        while (cap < o->len + n + 1)
            cap *= 2;
        char *b = realloc(o->buf, cap);
        if (!b) {
            t->nomem = 1;
            return 0; /* an error: the stream's error flag */
        }
        o->buf = b;
        t->cap = cap;
    }
    memcpy(o->buf + o->len, p, n);
    o->len += n;
    o->buf[o->len] = '\0';
    return (ssize_t)n;
}

static int text_open(cli_out *o, text_sink *t)
{
    *o = (cli_out){NULL, 0, NULL};
    *t = (text_sink){o, 0, 0};
    o->f = fopencookie(t, "w", (cookie_io_functions_t){.write = text_write});
    if (!o->f || setvbuf(o->f, NULL, _IONBF, 0)) {
        if (o->f)
            fclose(o->f);
        cli_error("out of memory");
        return EXIT_IO;
    }
    return EXIT_OK;
}

int cmd_sweep(int argc, char **argv)
{
    cli_common c;
    const char *vary[2], *gamma_s = NULL, *out_s = NULL, *threads_s = NULL;
    int nvary = 0, redesign = 0;
    cli_opt ex[] = {{.name = "vary", .list = vary, .count = &nvary, .max = 2},
                    {.name = "gamma", .dest = &gamma_s},
                    {.name = "out", .dest = &out_s},
                    {.name = "threads", .dest = &threads_s},
                    {.name = "redesign", .flag = &redesign}};
    int rc = cli_parse(argc, argv, "sweep", help, ex, 5, &c);
    if (rc != CLI_CONTINUE)
        return rc;
    if (nvary == 0) {
        cli_error("sweep: --vary is required (try 'somac sweep --help')");
        return EXIT_USAGE;
    }
    somac_axis axes[2], gam;
    char msg[300];
    for (int i = 0; i < nvary; i++)
        if ((redesign ? somac_axis_parse_any : somac_axis_parse)(vary[i], &axes[i], msg,
                                                                   sizeof msg)) {
            cli_error("sweep: --vary %s", msg);
            return EXIT_USAGE;
        }
    for (int i = 0; i < nvary && !redesign; i++) /* issue 12: beta enters only the design */
        if (axes[i].key == somac_key_index("field.beta"))
            cli_warn("sweep: field.beta enters only the stiffness design: with k_b held at "
                     "the design's the rows do not change; --redesign re-runs the design per case");
    if (nvary == 2 && axes[0].key == axes[1].key) {
        cli_error("sweep: --vary names %s twice", axes[0].name);
        return EXIT_USAGE;
    }
    if ((rc = cli_gamma_range("sweep", gamma_s, &c.design, &gam)))
        return rc;
    int nthreads;
    if ((rc = cli_threads(threads_s, &nthreads)))
        return rc;
    if (out_s && !fig_available()) {
        cli_error("sweep: gnuplot not found on PATH (install gnuplot-nox); --out draws the heat maps with it");
        return EXIT_IO;
    }
    somac *s = somac_create(&c.design);
    if (!s) {
        cli_error("out of memory");
        return EXIT_IO;
    }
    /* the CSV (unless only JSON is wanted) into memory, formatted by the
     * threads as they solve; written out only when all of it is there */
    cli_out text = {0};
    text_sink ts;
    int want_csv = out_s || !c.json;
    if (want_csv && (rc = text_open(&text, &ts))) {
        somac_free(s);
        return rc;
    }
    somac_sweep *sw;
    int st = somac_sweep_run_csv(s, axes, nvary, &gam, redesign ? SOMAC_SWEEP_REDESIGN : 0,
                                 nthreads, cli_progress, "sweep", want_csv ? text.f : NULL, &sw);
    if (st != SOMAC_OK) {
        int nomem = want_csv && ts.nomem; /* the CSV text did not fit in memory */
        cli_error("sweep: %s", nomem ? "out of memory" : somac_errmsg(s));
        somac_free(s);
        if (want_csv) {
            fclose(text.f);
            free(text.buf);
        }
        return nomem ? EXIT_IO : cli_exit_for(st);
    }
    somac_free(s);
    if (out_s) {
        outdir o;
        int bad = fclose(text.f) != 0;
        if ((rc = outdir_begin(&o, out_s))) {
            free(text.buf);
            somac_sweep_free(sw);
            return rc;
        }
        FILE *f = outdir_open(&o, "sweep.csv");
        if (f) {
            if (bad)
                outdir_error(&o, "out of memory while formatting sweep.csv");
            else /* a write error is recorded by outdir_close() */
                fwrite(text.buf, 1, text.len, f);
            outdir_close(&o, f, "sweep.csv");
        }
        free(text.buf);
        cli_write_json(&o, "sweep.json", sweep_json(sw));
        if (plot_sweep(&o, "sweep", sw, &c.design))
            outdir_error(&o, "sweep figure failed");
        int nok = 0, n = sw->ncases;
        for (int i = 0; i < n; i++)
            nok += sw->cases[i].status == SOMAC_OK;
        somac_sweep_free(sw);
        if ((rc = outdir_commit(&o)))
            return rc;
        if (!c.json) {
            printf("sweep: %d cases (%d solved, %d kept with their status), written to %s/: "
                   "sweep.csv, sweep.json, sweep.png, sweep.svg, sweep.pdf, provenance.json\n", n, nok, n - nok, out_s);
            return fflush(stdout) ? EXIT_IO : EXIT_OK;
        }
        return EXIT_OK;
    }
    if (c.json) {
        rc = cli_emit_json(sweep_json(sw));
        somac_sweep_free(sw);
        return rc;
    }
    somac_sweep_free(sw);
    return cli_out_emit(&text);
}
