/* spec.c -- the tolerance specification: the paper's default set and the
 * [tolerance] section of a design file ("remanence = normal 1 %").
 *
 * The default set (somac_tol_default) is the paper's prototype:
 * - k_b: Table II's relative errors e_kb = 3.94, 2.39, 2.51, 1.60, 4.44,
 *   2.85 % have an RMS of 3.11 %; each spring independently normal with that
 *   standard deviation (the signs of Table II are a draw of the same process).
 * - |B|: uniform 38..42 mT (Section VI-A: the field varied 42 -> 38 -> 42 mT
 *   over the workspace, median 40 mT), one value per run.
 * - protractor: theta is set by turning a turntable by hand against a
 *   protractor (Fig. 8).  A protractor read to its 1-deg graduations has a
 *   reading error uniform in +-0.5 deg (sd 0.29 deg); aligning the turntable
 *   mark and the coils' axis by eye adds about as much again.  We take normal
 *   sd 1 deg per state, a deliberately generous 3.5 x the reading error.
 * - measurement: the reconstructed magnet centres; the registration RMSE is
 *   0.039-0.049 mm and the stereo reprojection error 0.09 px: normal 0.05 mm
 *   per coordinate.
 * - base: the shell that clamps magnet t+1 and its base feature points;
 *   position normal 0.05 mm (the registration error again), angle normal
 *   0.5 deg (a 1.5 mm magnet seated in a shell with ~0.01 mm play per side).
 * - remanence: N52-grade NdFeB batches hold B_r within about +-1 %: normal 1 %.
 * - magnet length and diameter: the usual +-0.05 mm of small sintered
 *   magnets, uniform.
 * - spring length: the free length of a hand-cut spring, normal 0.05 mm.
 */
#include <ctype.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ini.h>

#include "mc_impl.h"

static const char *const names[SOMAC_TOL_NPARAMS] = {
    "remanence", "magnet_length", "magnet_diameter", "spring_length", "field",
    "protractor", "base_position", "base_angle", "measurement"};

/* quantity of each parameter's absolute value, whether a relative value is
 * allowed, and the largest absolute value accepted [SI] */
static const somac_quantity qty[SOMAC_TOL_NPARAMS] = {
    SOMAC_Q_FIELD, SOMAC_Q_LENGTH, SOMAC_Q_LENGTH, SOMAC_Q_LENGTH, SOMAC_Q_FIELD,
    SOMAC_Q_ANGLE, SOMAC_Q_LENGTH, SOMAC_Q_ANGLE, SOMAC_Q_LENGTH};
static const int rel_ok[SOMAC_TOL_NPARAMS] = {1, 1, 1, 1, 1, 0, 0, 0, 0};
static const double abs_max[SOMAC_TOL_NPARAMS] = {0.5, 5e-3, 5e-3, 5e-3, 1.0,
                                                   M_PI / 4, 1e-2, M_PI / 4, 1e-2};
#define REL_MAX 0.5      /* a relative tolerance of at most 50 % */
#define KB_ABS_MAX 1e-2  /* [N m/rad] */

const char *somac_tol_param_name(int p)
{
    return p >= 0 && p < SOMAC_TOL_NPARAMS ? names[p] : "?";
}

void somac_tol_zero(somac_tol_spec *sp, int segments)
{
    memset(sp, 0, sizeof *sp);
    sp->segments = segments;
}

static somac_tol tol(int dist, int rel, double v)
{
    return (somac_tol){dist, rel, v};
}

void somac_tol_default(somac_tol_spec *sp, int segments)
{
    somac_tol_zero(sp, segments);
    /* RMS of Table II's e_kb */
    static const double ekb[6] = {3.94, 2.39, 2.51, 1.60, 4.44, 2.85};
    double s2 = 0.0;
    for (int i = 0; i < 6; i++)
        s2 += ekb[i] * ekb[i];
    double rms = sqrt(s2 / 6.0) / 100.0;
    for (int n = 0; n < segments; n++)
        sp->kb[n] = tol(SOMAC_TOL_NORMAL, 1, rms);
    double deg = M_PI / 180.0;
    sp->param[SOMAC_TOL_REMANENCE] = tol(SOMAC_TOL_NORMAL, 1, 0.01);
    sp->param[SOMAC_TOL_MAGNET_LENGTH] = tol(SOMAC_TOL_UNIFORM, 0, 0.05e-3);
    sp->param[SOMAC_TOL_MAGNET_DIAMETER] = tol(SOMAC_TOL_UNIFORM, 0, 0.05e-3);
    sp->param[SOMAC_TOL_SPRING_LENGTH] = tol(SOMAC_TOL_NORMAL, 0, 0.05e-3);
    sp->param[SOMAC_TOL_FIELD] = tol(SOMAC_TOL_UNIFORM, 0, 2e-3);
    sp->param[SOMAC_TOL_PROTRACTOR] = tol(SOMAC_TOL_NORMAL, 0, 1.0 * deg);
    sp->param[SOMAC_TOL_BASE_POSITION] = tol(SOMAC_TOL_NORMAL, 0, 0.05e-3);
    sp->param[SOMAC_TOL_BASE_ANGLE] = tol(SOMAC_TOL_NORMAL, 0, 0.5 * deg);
    sp->param[SOMAC_TOL_MEASUREMENT] = tol(SOMAC_TOL_NORMAL, 0, 0.05e-3);
}

/* ---- the [tolerance] section ---- */

typedef struct {
    char *cur;
    const char *path;
    int line, failed, found, in_tol;
    int seen[SOMAC_TOL_NPARAMS + 1]; /* line of each key; the last is stiffness */
    somac_tol_spec sp;
    char *msg;
    size_t n;
} tloader;

static void tfail(tloader *L, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void tfail(tloader *L, const char *fmt, ...)
{
    if (L->failed)
        return;
    L->failed = 1;
    char sub[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(sub, sizeof sub, fmt, ap);
    va_end(ap);
    somac__msg(L->msg, L->n, "%s:%d: %s", L->path, L->line, sub);
}

static char *treader(char *str, int num, void *stream)
{
    tloader *L = stream;
    int too_long;
    char *line;
    if (L->failed || !(line = somac__ini_line(&L->cur, &L->line, str, num, &too_long))) {
        if (!L->failed && too_long)
            tfail(L, "line is longer than %d characters", num - 2);
        return NULL;
    }
    if (*line == '[') {
        const char *e = strchr(line, ']');
        L->in_tol = e && (size_t)(e - line) == 10 && !strncmp(line + 1, "tolerance", 9);
        if (L->in_tol) {
            if (L->found) {
                tfail(L, "second [tolerance] section (first on line %d)", L->found);
                return NULL;
            }
            L->found = L->line;
        }
    }
    return str;
}

/* One value: "3 %" (relative, if allowed) or a quantity q. */
static int parse_one(const char *text, somac_quantity q, int allow_rel, double amax,
                     somac_tol *t, char *sub, size_t n)
{
    char buf[200], e[SOMAC_SANITIZE_MAX];
    while (isspace((unsigned char)*text))
        text++;
    size_t len = strlen(text);
    while (len && isspace((unsigned char)text[len - 1]))
        len--;
    if (len >= sizeof buf) {
        snprintf(sub, n, "value too long");
        return -1;
    }
    memcpy(buf, text, len);
    buf[len] = '\0';
    double v;
    if (len && buf[len - 1] == '%') {
        if (!allow_rel) {
            snprintf(sub, n, "a relative (%%) tolerance is not allowed here; give %s %s",
                     somac__article(somac_quantity_name(q)), somac_quantity_name(q));
            return -1;
        }
        buf[len - 1] = '\0';
        if (somac_parse_quantity(buf, SOMAC_Q_NUMBER, &v, e, sizeof e)) {
            snprintf(sub, n, "%s", e);
            return -1;
        }
        v /= 100.0;
        if (!(v >= 0.0 && v <= REL_MAX)) {
            snprintf(sub, n, "%g %% is outside [0, %g] %%", v * 100.0, REL_MAX * 100.0);
            return -1;
        }
        t->relative = 1;
    } else {
        char pm[200];
        if (somac_parse_quantity(buf, q, &v, pm, sizeof pm)) {
            snprintf(sub, n, "%s", pm);
            return -1;
        }
        if (!(v >= 0.0 && v <= amax)) {
            snprintf(sub, n, "'%s' is outside [0, %g] (SI)", somac_sanitize(buf, e, sizeof e),
                     amax);
            return -1;
        }
        t->relative = 0;
    }
    t->value = v;
    return 0;
}

/* "normal VALUE[, VALUE...]": the distribution, then count values into t[]
 * (count 1, or segments for stiffness: one value is copied to every spring). */
static int parse_value(const char *value, int key, int segments, somac_tol *out,
                       char *sub, size_t n)
{
    char e[SOMAC_SANITIZE_MAX];
    while (isspace((unsigned char)*value))
        value++;
    const char *w = value;
    while (*w && !isspace((unsigned char)*w))
        w++;
    size_t wl = (size_t)(w - value);
    int dist;
    if (wl == 6 && !strncmp(value, "normal", 6))
        dist = SOMAC_TOL_NORMAL;
    else if (wl == 7 && !strncmp(value, "uniform", 7))
        dist = SOMAC_TOL_UNIFORM;
    else if (wl == 4 && !strncmp(value, "none", 4) && !*w) {
        for (int i = 0; i < (key == SOMAC_TOL_NPARAMS ? segments : 1); i++)
            out[i] = (somac_tol){0, 0, 0.0};
        return 0;
    } else {
        snprintf(sub, n, "'%s': expected 'normal VALUE', 'uniform VALUE' or 'none'",
                 somac_sanitize(value, e, sizeof e));
        return -1;
    }
    int stiff = key == SOMAC_TOL_NPARAMS;
    somac_quantity q = stiff ? SOMAC_Q_STIFFNESS : qty[key];
    int allow = stiff ? 1 : rel_ok[key];
    double amax = stiff ? KB_ABS_MAX : abs_max[key];
    int count = 0;
    const char *p = w;
    for (;;) {
        const char *c = strchr(p, ',');
        size_t l = c ? (size_t)(c - p) : strlen(p);
        char one[200];
        if (l >= sizeof one) {
            snprintf(sub, n, "value too long");
            return -1;
        }
        memcpy(one, p, l);
        one[l] = '\0';
        if (count >= (stiff ? segments : 1)) {
            if (stiff)
                snprintf(sub, n, "more than N = %d values", segments);
            else
                snprintf(sub, n, "one value expected");
            return -1;
        }
        somac_tol t = {dist, 0, 0.0};
        if (parse_one(one, q, allow, amax, &t, sub, n))
            return -1;
        out[count++] = t;
        if (!c)
            break;
        p = c + 1;
    }
    if (stiff && count == 1)
        for (int i = 1; i < segments; i++)
            out[i] = out[0];
    else if (stiff && count != segments) {
        snprintf(sub, n, "%d values given; give one or N = %d", count, segments);
        return -1;
    }
    return 0;
}

static int thandler(void *user, const char *section, const char *name, const char *value)
{
    tloader *L = user;
    if (L->failed)
        return 0;
    if (strcmp(section, "tolerance"))
        return 1; /* the design reader checks the other sections */
    char sub[256], t[SOMAC_SANITIZE_MAX];
    int key = -1;
    if (!strcmp(name, "stiffness"))
        key = SOMAC_TOL_NPARAMS;
    for (int k = 0; k < SOMAC_TOL_NPARAMS && key < 0; k++)
        if (!strcmp(name, names[k]))
            key = k;
    if (key < 0) {
        tfail(L, "tolerance.%s: unknown key (keys: stiffness, remanence, magnet_length, "
                 "magnet_diameter, spring_length, field, protractor, base_position, "
                 "base_angle, measurement)",
              somac_sanitize(name, t, sizeof t));
        return 0;
    }
    if (L->seen[key]) {
        tfail(L, "tolerance.%s: duplicate key (first set on line %d)", name, L->seen[key]);
        return 0;
    }
    L->seen[key] = L->line;
    somac_tol *dst = key == SOMAC_TOL_NPARAMS ? L->sp.kb : &L->sp.param[key];
    if (parse_value(value, key, L->sp.segments, dst, sub, sizeof sub)) {
        tfail(L, "tolerance.%s: %s", name, sub);
        return 0;
    }
    return 1;
}

int somac_tol_load(somac_tol_spec *sp, int segments, const char *path, int *found,
                   char *msg, size_t n)
{
    tloader L = {.path = path, .msg = msg, .n = n};
    somac_tol_zero(&L.sp, segments);
    char *text;
    size_t size;
    *found = 0;
    int rc = somac__text_read(path, "design file", SOMAC_INI_MAX_BYTES, &text, &size, msg, n);
    if (rc)
        return rc;
    L.cur = text;
    rc = ini_parse_stream(treader, &L, thandler, &L);
    free(text);
    if (rc > 0 && !L.failed) {
        L.line = rc;
        tfail(&L, "syntax error (expected 'key = value' or '[section]')");
    }
    if (L.failed)
        return SOMAC_EINVAL;
    if (L.found) {
        *sp = L.sp;
        *found = 1;
    }
    return SOMAC_OK;
}
