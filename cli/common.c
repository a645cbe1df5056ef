/* common.c -- design loading, errors and output for the subcommands. */
#include <errno.h>
#include <ctype.h>
#include <getopt.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "write/figure.h"

#define MAX_SETS 64
#define MAX_OPTS 16
enum { OPT_SET = 1000, OPT_JSON, OPT_HELP };

const char *cli_q(const char *text)
{
    static char buf[4][SOMAC_SANITIZE_MAX];
    static int k;
    k = (k + 1) % 4;
    return somac_sanitize(text, buf[k], sizeof buf[k]);
}

int cli_exit_for(int status)
{
    switch (status) {
    case SOMAC_OK: return EXIT_OK;
    case SOMAC_EINVAL: return EXIT_INPUT;
    case SOMAC_ENOCONV: return EXIT_NOCONV;
    case SOMAC_EDESIGN: return EXIT_DESIGN;
    default: return EXIT_IO;
    }
}

static const somac_design *prov_design; /* the loaded design, for provenance */

/* 1 if design key i is a real that the provenance records: its name
 * "section.key" and value *v [SI] (the source's unused keys, 0, left out) */
static int design_real(const somac_design *d, int i, char name[80], double *v)
{
    somac_key_info k;
    if (somac_key_info_of(i, &k) || !k.real)
        return 0;
    *v = somac_key_value(d, i);
    snprintf(name, 80, "%s.%s", k.section, k.name);
    return isfinite(*v) && (*v != 0.0 || strcmp(k.section, "source"));
}

json_t *cli_design_json(const somac_design *d)
{
    json_t *o = json_object();
    char name[80];
    double v;
    for (int i = 0; i < somac_key_count(); i++)
        if (design_real(d, i, name, &v))
            json_object_set_new(o, name, json_real(v));
    json_object_set_new(o, "spring.segments", json_integer(d->segments));
    if (d->n_stiffness)
        json_object_set_new(o, "spring.stiffness", cli_jarray(d->stiffness, d->n_stiffness));
    json_object_set_new(o, "source.kind", json_integer(d->source.kind));
    return o;
}

/* cli_design_json() written as it goes (the same keys in the same order) */
static void jw_design(cli_jw *w, const somac_design *d)
{
    char name[80];
    double v;
    cli_jw_open(w, '{');
    for (int i = 0; i < somac_key_count(); i++)
        if (design_real(d, i, name, &v)) {
            cli_jw_key(w, name);
            cli_jw_real(w, v);
        }
    cli_jw_key(w, "spring.segments");
    cli_jw_int(w, d->segments);
    if (d->n_stiffness) {
        cli_jw_key(w, "spring.stiffness");
        cli_jw_reals(w, d->stiffness, d->n_stiffness);
    }
    cli_jw_key(w, "source.kind");
    cli_jw_int(w, d->source.kind);
    cli_jw_close(w);
}

void cli_jw_provenance(cli_jw *w)
{
    cli_jw_key(w, "provenance");
    cli_jw_open(w, '{');
    cli_jw_key(w, "somac_version");
    cli_jw_str(w, SOMAC_VERSION);
    if (prov_design) {
        cli_jw_key(w, "design");
        jw_design(w, prov_design);
    }
    cli_jw_close(w);
}

/* Every JSON object a command writes records the version and the design
 * (SI, keyed by design key) under "provenance". */
static json_t *with_provenance(json_t *root)
{
    if (json_is_object(root) && !json_object_get(root, "provenance")) {
        json_t *p = json_object();
        json_object_set_new(p, "somac_version", json_string(SOMAC_VERSION));
        if (prov_design)
            json_object_set_new(p, "design", cli_design_json(prov_design));
        json_object_set_new(root, "provenance", p);
    }
    return root;
}

static int load_design(cli_common *c, int nfiles, char **files, int nsets,
                    const char **sets)
{
    prov_design = &c->design;
    char msg[512];
    somac_design_default(&c->design);
    if (nfiles > 1) {
        cli_error("expected at most one design file, got %d (try --help)", nfiles);
        return EXIT_USAGE;
    }
    if (nfiles == 1 && somac_design_load(&c->design, files[0], msg, sizeof msg)) {
        cli_error("%s", msg);
        return EXIT_INPUT;
    }
    for (int i = 0; i < nsets; i++)
        if (somac_design_set(&c->design, sets[i], msg, sizeof msg)) {
            cli_error("--set %s", msg);
            return EXIT_INPUT;
        }
    if (somac_design_check(&c->design, msg, sizeof msg)) {
        cli_error("%s", msg);
        return EXIT_INPUT;
    }
    return EXIT_OK;
}

int cli_angle(const char *opt, const char *text, double *v)
{
    char msg[256];
    if (somac_parse_quantity(text, SOMAC_Q_ANGLE, v, msg, sizeof msg)) {
        cli_error("--%s: %s", opt, msg);
        return EXIT_USAGE;
    }
    return EXIT_OK;
}

int cli_list(const char *cmd, const char *opt, const char *text, somac_quantity q, double *v,
             int max, int *n, int *si_bare)
{
    char msg[300];
    if (somac_parse_list(text, q, v, max, n, si_bare, msg, sizeof msg)) {
        cli_error("%s%s--%s: %s", cmd ? cmd : "", cmd ? ": " : "", opt, msg);
        return EXIT_USAGE;
    }
    return EXIT_OK;
}

int cli_bare_hint(const char *cmd, const char *opt, const double *v, const int *si_bare, int n,
                  double max, const char *unit, double scale, const char *what)
{
    for (int i = 0; i < n; i++)
        if (si_bare[i] && fabs(v[i]) > max) {
            cli_error("%s: --%s %g: a bare number is SI (%g %s), implausible for %s; did you "
                      "mean %g%s?", cmd, opt, v[i], v[i] * scale, unit, what, v[i], unit);
            return EXIT_USAGE;
        }
    return EXIT_OK;
}

int cli_relative(const char *cmd, const char *opt, const char *text, const char *example,
                 double *v)
{
    char *end;
    errno = 0;
    double r = strtod(text, &end);
    while (end != text && *end == ' ')
        end++;
    if (end != text && *end == '%' && end[1] == '\0')
        r /= 100.0;
    else if (end == text || *end != '\0')
        r = -1.0;
    if (!(r > 0.0) || !isfinite(r) || errno == ERANGE) {
        cli_error("%s: --%s '%s' is not a positive relative error (e.g. %s)", cmd, opt,
                  cli_q(text), example);
        return EXIT_USAGE;
    }
    *v = r;
    return EXIT_OK;
}

int cli_bare_text(const char *text)
{
    int digits = 0;
    for (const char *c = text; *c; c++) {
        if (isalpha((unsigned char)*c) && *c != 'e' && *c != 'E')
            return 0;
        if (!isdigit((unsigned char)*c) && !strchr("+-.eE:, \t", *c))
            return 0;
        digits += isdigit((unsigned char)*c) != 0;
    }
    return digits > 0;
}

int cli_bare_number(const char *text)
{
    char *end;
    strtod(text, &end);
    if (end == text)
        return 0;
    while (isspace((unsigned char)*end))
        end++;
    return *end == '\0';
}

int cli_out_open(cli_out *o)
{
    o->buf = NULL;
    o->len = 0;
    o->f = open_memstream(&o->buf, &o->len);
    if (!o->f) {
        cli_error("out of memory");
        return EXIT_IO;
    }
    return EXIT_OK;
}

int cli_out_emit(cli_out *o)
{
    int bad = ferror(o->f);
    if (fclose(o->f) != 0 || bad) {
        free(o->buf);
        cli_error("out of memory while formatting output");
        return EXIT_IO;
    }
    size_t w = fwrite(o->buf, 1, o->len, stdout);
    free(o->buf);
    if (w != o->len || fflush(stdout) != 0) {
        cli_error("cannot write output");
        return EXIT_IO;
    }
    return EXIT_OK;
}

/* The first non-finite number met while building JSON (JSON has no inf or
 * NaN), reported instead of a misleading "out of memory". */
static char jerr[160];

static void jerr_note(const char *key, double v)
{
    if (!jerr[0])
        snprintf(jerr, sizeof jerr, "%s%s%g is not a finite number", key ? key : "",
                 key ? " = " : "a value ", v);
}

/* Report and clear a recorded non-finite number; 1 if there was one. */
static int jerr_report(const char *what)
{
    if (!jerr[0])
        return 0;
    cli_error("cannot write %s: %s", what, jerr);
    jerr[0] = '\0';
    return 1;
}

json_t *cli_jpack(const char *fmt, ...)
{
    /* walk the format with a copy of the arguments: s, i, b, f, o, O, I, n */
    va_list ap, scan;
    va_start(ap, fmt);
    va_copy(scan, ap);
    const char *key = NULL;
    for (const char *c = fmt; *c; c++) {
        int stop = 0;
        switch (*c) {
        case 's': key = va_arg(scan, const char *); break;
        case 'i': case 'b': (void)va_arg(scan, int); break;
        case 'I': (void)va_arg(scan, json_int_t); break;
        case 'o': case 'O': (void)va_arg(scan, json_t *); break;
        case 'f': {
            double v = va_arg(scan, double);
            if (!isfinite(v))
                jerr_note(key, v);
            break;
        }
        case '{': case '}': case '[': case ']': case ':': case ',': case ' ': case 'n': break;
        default: stop = 1; /* a format this scan does not know: leave it to jansson */
        }
        if (stop)
            break;
    }
    va_end(scan);
    json_error_t e;
    json_t *j = json_vpack_ex(&e, 0, fmt, ap);
    va_end(ap);
    if (!j && !jerr[0])
        snprintf(jerr, sizeof jerr, "%s", e.text);
    return j;
}

json_t *cli_jreal(double v)
{
    if (!isfinite(v)) {
        jerr_note(NULL, v);
        return NULL;
    }
    return json_real(v);
}

int cli_jset(json_t *o, const char *key, double v)
{
    if (!isfinite(v)) {
        jerr_note(key, v);
        return -1;
    }
    return json_object_set_new(o, key, json_real(v));
}

int cli_emit_json(json_t *root)
{
    if (jerr_report("JSON")) {
        json_decref(root);
        return EXIT_IO;
    }
    if (!root) {
        cli_error("out of memory");
        return EXIT_IO;
    }
    char *s = cli_json_dumps(with_provenance(root), 2);
    json_decref(root);
    int rc = cli_emit_text(s, s ? strlen(s) : 0);
    free(s);
    return rc;
}

int cli_emit_text(const char *s, size_t n)
{
    if (!s) {
        cli_error("out of memory while formatting JSON");
        return EXIT_IO;
    }
    int ok = fwrite(s, 1, n, stdout) == n && fputc('\n', stdout) != EOF
             && fflush(stdout) == 0;
    if (!ok) {
        cli_error("cannot write output");
        return EXIT_IO;
    }
    return EXIT_OK;
}

int cli_threads(const char *text, int *n)
{
    *n = 0;
    if (!text)
        return EXIT_OK;
    char *end;
    long v = strtol(text, &end, 10);
    if (*end || end == text || v < 1 || v > 1024) {
        cli_error("--threads '%s' is not a thread count in 1..1024", cli_q(text));
        return EXIT_USAGE;
    }
    *n = (int)v;
    return EXIT_OK;
}

void cli_progress(int done, int total, void *label)
{
    static int tty = -1;
    if (tty < 0)
        tty = isatty(2);
    if (!tty)
        return;
    static int last = -1;
    int w = 40, k = (int)((double)done / total * w), pct = (int)(100.0 * done / total);
    if (pct == last && done != total)
        return; /* redraw only when the percentage moves */
    last = done == total ? -1 : pct;
    fprintf(stderr, "\rsomac: %-10s [%.*s%*s] %d/%d", (const char *)label, k,
            "########################################", w - k, "", done, total);
    if (done == total)
        fputs("\r\033[K", stderr);
}

void cli_write_json(outdir *o, const char *name, json_t *root)
{
    char *js = root && !jerr[0] ? cli_json_dumps(with_provenance(root), 1)
                                : NULL;
    json_decref(root);
    FILE *f;
    if (jerr[0]) {
        outdir_error(o, "cannot write %s: %s", name, jerr);
        jerr[0] = '\0';
    } else if (!js)
        outdir_error(o, "cannot format %s", name);
    else if ((f = outdir_open(o, name))) {
        fprintf(f, "%s\n", js);
        outdir_close(o, f, name);
    }
    free(js);
}

json_t *cli_jarray(const double *v, int n)
{
    json_t *a = json_array();
    for (int i = 0; i < n; i++)
        json_array_append_new(a, cli_jreal(v[i]));
    return a;
}

json_t *cli_jpoint(const double p[2])
{
    return cli_jarray(p, 2);
}

json_t *cli_jstats(const somac_stats *s)
{
    return cli_jpack("{s:s, s:s, s:i, s:i, s:f}", "status", somac_strerror(s->status),
                     "method", somac_method_name(s->method), "iterations", s->iterations,
                     "evaluations", s->evaluations, "residual", s->residual);
}

static int parse(int argc, char **argv, const char *cmd, const char *help,
                 const cli_opt *extra, int nextra, cli_common *c, const char **data);

int cli_parse(int argc, char **argv, const char *cmd, const char *help,
              const cli_opt *extra, int nextra, cli_common *c)
{
    return parse(argc, argv, cmd, help, extra, nextra, c, NULL);
}

int cli_parse_data(int argc, char **argv, const char *cmd, const char *help,
                   const cli_opt *extra, int nextra, cli_common *c, const char **data)
{
    return parse(argc, argv, cmd, help, extra, nextra, c, data);
}

static int parse(int argc, char **argv, const char *cmd, const char *help,
                 const cli_opt *extra, int nextra, cli_common *c, const char **data)
{
    for (int i = 1; i < argc && strcmp(argv[i], "--"); i++)
        if (!strcmp(argv[i], "--json"))
            cli_json_errors(1); /* errors from here on also as JSON on stdout */
    struct option opts[MAX_OPTS + 4];
    const char *sets[MAX_SETS];
    int nsets = 0, n = 0;
    if (nextra > MAX_OPTS) {
        cli_error("%s: internal error: too many options", cmd);
        return EXIT_IO;
    }
    for (int i = 0; i < nextra; i++)
        opts[n++] = (struct option){extra[i].name,
                                    extra[i].flag ? no_argument : required_argument, NULL, i};
    opts[n++] = (struct option){"set", required_argument, NULL, OPT_SET};
    opts[n++] = (struct option){"json", no_argument, NULL, OPT_JSON};
    opts[n++] = (struct option){"help", no_argument, NULL, OPT_HELP};
    opts[n] = (struct option){NULL, 0, NULL, 0};
    c->json = 0;
    opterr = 0;
    optind = 1;
    int o;
    while ((o = getopt_long(argc, argv, ":", opts, NULL)) != -1) {
        if (o >= 0 && o < nextra) {
            const cli_opt *e = &extra[o];
            if (e->flag) {
                *e->flag = 1;
            } else if (e->list) {
                if (*e->count == e->max) {
                    cli_error("%s: --%s may be given at most %d times", cmd, e->name, e->max);
                    return EXIT_USAGE;
                }
                e->list[(*e->count)++] = optarg;
            } else {
                *e->dest = optarg;
            }
        } else if (o == OPT_SET) {
            if (nsets == MAX_SETS) {
                cli_error("%s: too many --set options (at most %d)", cmd, MAX_SETS);
                return EXIT_USAGE;
            }
            if (!strchr(optarg, '=')) {
                /* "--set field.strength 35mT": explain the one form */
                const char *next = optind < argc ? argv[optind] : NULL;
                if (next && next[0] != '-' && strchr(optarg, '.')) {
                    cli_error("--set %s %s: write --set %s=%s (SECTION.KEY=VALUE, one "
                              "argument)", cli_q(optarg), cli_q(next), cli_q(optarg), cli_q(next));
                    return EXIT_INPUT;
                }
            }
            sets[nsets++] = optarg;
        } else if (o == OPT_JSON) {
            c->json = 1;
        } else if (o == OPT_HELP) {
            fputs(help, stdout);
            return fflush(stdout) == 0 ? EXIT_OK : EXIT_IO;
        } else if (o == ':') {
            cli_error("%s: option '%s' needs a value (try 'somac %s --help')", cmd,
                      cli_q(argv[optind - 1]), cmd);
            return EXIT_USAGE;
        } else {
            cli_error("%s: unknown option '%s' (try 'somac %s --help')", cmd,
                      cli_q(argv[optind - 1]), cmd);
            return EXIT_USAGE;
        }
    }
    if (data) {
        if (optind >= argc) {
            cli_error("%s: a data file is required (try 'somac %s --help')", cmd, cmd);
            return EXIT_USAGE;
        }
        *data = argv[optind++];
    }
    int rc = load_design(c, argc - optind, argv + optind, nsets, sets);
    return rc == EXIT_OK ? CLI_CONTINUE : rc;
}

int cli_gamma_range(const char *cmd, const char *gamma_s, const somac_design *d,
                    somac_axis *gam)
{
    char msg[300];
    double gmax = somac_design_gamma_max(d);
    if (!gamma_s) {
        somac_gamma_axis_default(d, gam);
        return EXIT_OK;
    }
    if (somac_gamma_axis_parse(gamma_s, gam, msg, sizeof msg)) {
        const char *why = strncmp(msg, "gamma: ", 7) ? msg : msg + 7;
        if (cli_bare_text(gamma_s) && strstr(why, "must lie within"))
            cli_error("%s: --gamma: %s: a bare number is SI (rad); did you mean %sdeg?", cmd, why,
                      cli_q(gamma_s));
        else
            cli_error("%s: --gamma: %s", cmd, why);
        return EXIT_USAGE;
    }
    if (gam->to > gmax * (1.0 + 1e-9))
        cli_warn("%s: gamma up to %.4g deg is past this design's range 0..%.4g deg "
                 "(2 alpha_d): the tip springs bend past alpha_d there and cases may not converge",
                 cmd, gam->to * RAD2DEG, gmax * RAD2DEG);
    return EXIT_OK;
}

void cli_warn_alpha(const char *cmd, const somac_design *d, const double *alpha, int n,
                    const char *where)
{
    for (int i = 0; i < n; i++)
        if (fabs(alpha[i]) > d->design_angle * (1.0 + 1e-6) + 1e-9) {
            cli_warn("%s: %s bends spring %d to %.2f deg, past alpha_d = %.4g deg "
                     "(the design's largest bending angle)",
                     cmd, where, i + 1, alpha[i] * RAD2DEG, d->design_angle * RAD2DEG);
            return;
        }
}

int cli_outdir_figures(const char *cmd, const char *dir, outdir *o)
{
    if (!fig_available()) {
        cli_error("%s: gnuplot not found on PATH (install gnuplot-nox); --out draws the "
                  "figure with it", cmd);
        return EXIT_IO;
    }
    return outdir_begin(o, dir);
}
