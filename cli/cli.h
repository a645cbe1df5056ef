/* cli.h -- shared pieces of the somac command-line tool. */
#ifndef SOMAC_CLI_H
#define SOMAC_CLI_H

#include <math.h>
#include <stdio.h>

#include <jansson.h>

#include "write/diag.h"
#include "write/outdir.h"
#include "somac.h"

/* text cut and escaped for echoing in a message (somac_sanitize(); four
 * rotating buffers, so up to four per message). */
const char *cli_q(const char *text);
/* Exit code for a library status. */
int cli_exit_for(int status);

/* Options every analysis command takes: [FILE] --set S.K=V... --json. */
typedef struct {
    somac_design design;
    int json;
} cli_common;

/* A command-specific option: with a value (dest, last one wins), a flag
 * (flag set to 1), or repeatable with a value (list, *count < max). */
typedef struct {
    const char *name;
    const char **dest;
    int *flag;
    const char **list;
    int *count, max;
} cli_opt;

#define CLI_CONTINUE (-1)
/* Parse argv of command cmd: its own options, then --set, --json, --help
 * and at most one design FILE; load the design.  Returns CLI_CONTINUE, or the
 * exit code to stop with (0 after --help). */
int cli_parse(int argc, char **argv, const char *cmd, const char *help,
              const cli_opt *extra, int nextra, cli_common *c);
/* As cli_parse, with a required first positional (a data file) before the
 * optional design FILE. */
int cli_parse_data(int argc, char **argv, const char *cmd, const char *help,
                   const cli_opt *extra, int nextra, cli_common *c, const char **data);
/* Start from the default design, apply FILE (if any) then the --set list. */
int cli_load_design(cli_common *c, int nfiles, char **files, int nsets,
                    const char **sets);
/* 1 if text is a number without a unit (so a "did you mean ...deg" hint fits). */
int cli_bare_number(const char *text);
/* The comma list of option --opt (somac_parse_list(): one unit for the whole
 * list, per-item units, bare numbers SI) into v[0 .. *n), at most max; bare
 * SI items flagged in si_bare (may be NULL).  An exit code; the message reads
 * "CMD: --OPT: value K: why" (cmd may be NULL). */
int cli_list(const char *cmd, const char *opt, const char *text, somac_quantity q, double *v,
             int max, int *n, int *si_bare);
/* Refuse an item of such a list taken as a bare SI number (si_bare[i]) whose
 * |v[i]| exceeds max [SI]: "CMD: --OPT 0.08: a bare number is SI (80 mm),
 * implausible for WHAT; did you mean 0.08mm?" (unit and scale: SI -> unit).
 * An exit code. */
int cli_bare_hint(const char *cmd, const char *opt, const double *v, const int *si_bare, int n,
                  double max, const char *unit, double scale, const char *what);
/* A positive relative error "10%" or "0.1" of option --opt into *v (0.1); an
 * exit code ("CMD: --OPT 'x' is not a positive relative error (e.g. EXAMPLE)"). */
int cli_relative(const char *cmd, const char *opt, const char *text, const char *example,
                 double *v);
/* 1 if text is numbers alone ("0:120:10", "1,2"), not one unit in it: a
 * range or list of bare (SI) numbers, for "did you mean ...deg?" hints. */
int cli_bare_text(const char *text);
/* Parse an angle ("130deg", "2.27 rad", bare = rad). */
int cli_angle(const char *opt, const char *text, double *v);

/* Output is built in memory and written only when complete. */
typedef struct {
    char *buf;
    size_t len;
    FILE *f;
} cli_out;
int cli_out_open(cli_out *o);
int cli_out_emit(cli_out *o); /* write to stdout and free; exit code */
int cli_emit_json(json_t *root); /* dump, write, decref; exit code */
/* JSON text s[0..n) and a newline on stdout; NULL s: out of memory.  An exit code. */
int cli_emit_text(const char *s, size_t n);
/* Write root (reference stolen; NULL: formatting failed) as NAME in o. */
void cli_write_json(outdir *o, const char *name, json_t *root);

/* --threads N (N >= 1), or 0 when text is NULL. */
int cli_threads(const char *text, int *n);
/* Progress on stderr when it is a terminal (somac_progress_fn). */
void cli_progress(int done, int total, void *label);

/* json_pack() that notes the first non-finite 'f' value with its key; a
 * later cli_emit_json() / cli_write_json() then fails naming it.  The same
 * for one number (cli_jreal) and one object member (cli_jset). */
json_t *cli_jpack(const char *fmt, ...);
json_t *cli_jreal(double v);
int cli_jset(json_t *o, const char *key, double v);
json_t *cli_jarray(const double *v, int n);
json_t *cli_jpoint(const double p[2]);
json_t *cli_jstats(const somac_stats *s);
/* The design's [source] settings (SI), for JSON output (cmd/advance.c). */
json_t *cli_source_json(const somac_design *d);
/* --gamma (required, 0..180 deg) of command cmd: an exit code (cmd/advance.c). */
int cli_gamma(const char *cmd, const char *gamma_s, double *gamma);

/* The gamma axis of command cmd: gamma_s, or (NULL) the design's range
 * 0..2 alpha_d; warns when it goes past 2 alpha_d.  An exit code. */
int cli_gamma_range(const char *cmd, const char *gamma_s, const somac_design *d,
                    somac_axis *gam);
/* Warn when a state bends a spring past alpha_d (alpha[0..n)). */
void cli_warn_alpha(const char *cmd, const somac_design *d, const double *alpha, int n,
                    const char *where);

/* The design as JSON: every real key "section.key" [SI], spring.segments,
 * spring.stiffness (when explicit), source.kind. */
json_t *cli_design_json(const somac_design *d);

/* Begin output directory dir for command cmd, which draws figures: an exit
 * code (EXIT_IO when gnuplot is missing). */
int cli_outdir_figures(const char *cmd, const char *dir, outdir *o);

/* results.c: results that several commands write.  The computations are
 * the library's (somac_sweep_run(), somac_efficiency_compare()). */
/* json_dump.c: root as json_dumps() with JSON_INDENT(indent) writes it, but
 * reals as the shortest decimal that reads back bit for bit; malloc'ed, NULL
 * when out of memory. */
char *cli_json_dumps(const json_t *root, int indent);
/* The same text written as it goes, without a tree (results.json of
 * reproduce): values in order; in an object each after cli_jw_key(). */
typedef struct {
    char *p;
    size_t len, cap;
    int bad; /* out of memory */
} cli_jbuf;
#define CLI_JW_DEPTH 32
typedef struct {
    cli_jbuf b;
    int indent, depth;
    unsigned char arr[CLI_JW_DEPTH], first[CLI_JW_DEPTH]; /* per open container */
    const char *key; /* the last member name (for the message below) */
    char err[160];   /* the first non-finite number, as cli_jpack() words it */
} cli_jw;
void cli_jw_init(cli_jw *w, int indent);
void cli_jw_key(cli_jw *w, const char *key);
void cli_jw_open(cli_jw *w, int brace); /* '{' or '[' */
void cli_jw_close(cli_jw *w);
/* A text in pieces: cli_jw_suspend() leaves the innermost container open
 * (its closing written by a later piece); cli_jw_resume() continues inside
 * an open one that has members already. */
void cli_jw_resume(cli_jw *w, int brace);
void cli_jw_suspend(cli_jw *w);
void cli_jw_real(cli_jw *w, double v); /* a non-finite v is noted in w->err */
void cli_jw_reals(cli_jw *w, const double *v, int n); /* an array */
void cli_jw_int(cli_jw *w, long long v);
void cli_jw_str(cli_jw *w, const char *s);
void cli_jw_bool(cli_jw *w, int v);
void cli_jw_null(cli_jw *w);
/* The text (malloc'ed, *len its length; len may be NULL), or NULL when out
 * of memory, unbalanced or w->err is set; w is empty afterwards. */
char *cli_jw_finish(cli_jw *w, size_t *len);
/* The member "provenance" every JSON object a command writes ends with
 * (the version and the loaded design), into an open object. */
void cli_jw_provenance(cli_jw *w);
json_t *sweep_json(const somac_sweep *sw);
/* sweep_json() and efficiency_json() written as they go (the same text) */
void sweep_jw(cli_jw *w, const somac_sweep *sw);
void efficiency_jw(cli_jw *w, int n, const somac_efficiency *e, const int *ok);
/* reproduce_json.c: results.json of reproduce (with provenance, no final
 * newline), malloc'ed with its length in *len; NULL when out of memory or
 * when a number is not finite (then err names it, else err is "").  It is
 * the concatenation of its REPRODUCE_JSON_PARTS parts, each made alone by
 * reproduce_json_part() (on any thread). */
char *reproduce_json(const somac_reproduction *r, int N, int indent, size_t *len,
                     char *err, size_t errn);
#define REPRODUCE_JSON_PARTS 4
char *reproduce_json_part(const somac_reproduction *r, int N, int indent, int part,
                          size_t *len, char *err, size_t errn);
/* The REPRODUCE_JSON_PARTS parts as one malloc'ed text, its length in *len;
 * NULL when a part is missing (NULL) or out of memory. */
char *reproduce_json_join(char *const *part, const size_t *n, size_t *len);
/* The commit hook of every output directory (outdir_set_commit_hook): when
 * the output has CSV files, provenance.json beside them names them and
 * records the somac version and the full design, so the CSV headers stay
 * plain column names for pandas, R and spreadsheets. */
int cli_csv_provenance(outdir *o);
/* The efficiency table as CSV: gamma, then mean and sd of bending and
 * propulsion for the design and the comparison (columns prefixed cmp). */
void efficiency_write_csv(FILE *f, int n, const somac_efficiency *ea, const int *oka,
                          const somac_efficiency *eb, const int *okb, const char *cmp);
json_t *efficiency_json(int n, const somac_efficiency *e, const int *ok);

int cmd_design(int argc, char **argv);
int cmd_shape(int argc, char **argv);
int cmd_advance(int argc, char **argv);
int cmd_sweep(int argc, char **argv);
int cmd_efficiency(int argc, char **argv);
int cmd_reproduce(int argc, char **argv);
int cmd_spring(int argc, char **argv);
int cmd_select(int argc, char **argv);
int cmd_validate(int argc, char **argv);
int cmd_field(int argc, char **argv);
int cmd_actuate(int argc, char **argv);
int cmd_navigate(int argc, char **argv);
int cmd_optimize(int argc, char **argv);

#endif
