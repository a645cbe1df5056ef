/* wasm_api.c -- the thin C layer between libsomac (compiled to WebAssembly)
 * and web/somac.js.  One design and one context live here; every call
 * returns a JSON string (SI units, 17 significant digits, the keys of the
 * CLI's --json output where the CLI has the same result) that stays valid
 * until the next call.  Failures come back as
 *   {"status":"error","code":"<somac_strerror>","message":"<somac_errmsg>"}
 * so the page shows the library's own message and never a shape.
 *
 * Built only by the SOMAC_WASM configuration (web/wasm.cmake). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <emscripten/emscripten.h>

#include "somac.h"

#define API EMSCRIPTEN_KEEPALIVE

/* ---- a tiny JSON writer into one growing buffer ---- */

static char *jb;
static size_t jlen, jcap;
static int jfail;

static void jraw(const char *s, size_t n)
{
    if (jfail)
        return;
    if (jlen + n + 1 > jcap) {
        size_t cap = jcap ? jcap : 4096;
        while (jlen + n + 1 > cap)
            cap *= 2;
        char *p = realloc(jb, cap);
        if (!p) {
            jfail = 1;
            return;
        }
        jb = p;
        jcap = cap;
    }
    memcpy(jb + jlen, s, n);
    jlen += n;
    jb[jlen] = '\0';
}

static void jputs(const char *s) { jraw(s, strlen(s)); }

static void jprintf(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static void jprintf(const char *fmt, ...)
{
    char tmp[64];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(tmp, sizeof tmp, fmt, ap);
    va_end(ap);
    if (n > 0)
        jraw(tmp, (size_t)n < sizeof tmp ? (size_t)n : sizeof tmp - 1);
}

static void jbegin(void)
{
    jlen = 0;
    jfail = 0;
    jraw("", 0);
}

static const char *jend(void)
{
    return jfail ? "{\"status\":\"error\",\"code\":\"out of memory\",\"message\":\"out of memory\"}"
                 : jb;
}

/* A number as the CLI writes it (17 significant digits); null if not finite. */
static void jnum(double v)
{
    if (isfinite(v))
        jprintf("%.17g", v);
    else
        jputs("null");
}

/* The shortest of %.15g..%.17g that reads back to v (for the INI file). */
static void jshort(double v)
{
    char tmp[40];
    for (int prec = 15; prec <= 17; prec++) {
        snprintf(tmp, sizeof tmp, "%.*g", prec, v);
        if (strtod(tmp, NULL) == v)
            break;
    }
    jputs(tmp);
}

static void jstr(const char *s)
{
    jputs("\"");
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        if (*p == '"' || *p == '\\') {
            char e[2] = {'\\', (char)*p};
            jraw(e, 2);
        } else if (*p < 0x20) {
            jprintf("\\u%04x", *p);
        } else {
            jraw((const char *)p, 1);
        }
    }
    jputs("\"");
}

static void jkey(const char *k)
{
    if (jlen && jb[jlen - 1] != '{' && jb[jlen - 1] != '[')
        jputs(",");
    jstr(k);
    jputs(":");
}

static void jarr(const double *v, int n)
{
    jputs("[");
    for (int i = 0; i < n; i++) {
        if (i)
            jputs(",");
        jnum(v[i]);
    }
    jputs("]");
}

static void jpoints(const double (*p)[2], int n)
{
    jputs("[");
    for (int i = 0; i < n; i++) {
        jputs(i ? ",[" : "[");
        jnum(p[i][0]);
        jputs(",");
        jnum(p[i][1]);
        jputs("]");
    }
    jputs("]");
}

static void jstats_fields(const somac_stats *s)
{
    jkey("status");
    jstr(somac_strerror(s->status));
    jkey("method");
    jstr(somac_method_name(s->method));
    jkey("iterations");
    jprintf("%d", s->iterations);
    jkey("evaluations");
    jprintf("%d", s->evaluations);
    jkey("residual");
    jnum(s->residual);
}

static void jstats(const somac_stats *s)
{
    jputs("{");
    jstats_fields(s);
    jputs("}");
}

static const char *jerror(int status, const char *message)
{
    jbegin();
    jputs("{");
    jkey("status");
    jstr("error");
    jkey("code");
    jstr(somac_strerror(status));
    jkey("message");
    jstr(message && *message ? message : somac_strerror(status));
    jputs("}");
    return jend();
}

/* ---- the design and its context ---- */

static somac_design g_design;
static somac *g_ctx;
static int g_ready;

static int rebuild(void)
{
    somac_free(g_ctx);
    g_ctx = somac_create(&g_design);
    return g_ctx ? somac_status_of(g_ctx) : SOMAC_ENOMEM;
}

static void ensure(void)
{
    if (!g_ready) {
        somac_design_default(&g_design);
        rebuild();
        g_ready = 1;
    }
}

static const char *ok(void)
{
    jbegin();
    jputs("{\"status\":\"ok\"}");
    return jend();
}

/* Take d as the design if it passes the library's check. */
static const char *adopt(const somac_design *d)
{
    char msg[256];
    if (somac_design_check(d, msg, sizeof msg))
        return jerror(SOMAC_EINVAL, msg);
    g_design = *d;
    int rc = rebuild();
    if (rc)
        return jerror(rc, g_ctx ? somac_errmsg(g_ctx) : "out of memory");
    return ok();
}

API const char *sw_version(void)
{
    jbegin();
    jstr(SOMAC_VERSION);
    return jend();
}

/* Every design key: section, name, kind, display unit and scale (SI ->
 * unit), valid range [SI], and the current value [SI] (the list for
 * spring.stiffness, empty when the recursive design is used). */
API const char *sw_keys(void)
{
    ensure();
    jbegin();
    jputs("[");
    for (int k = 0; k < somac_key_count(); k++) {
        somac_key_info K;
        if (somac_key_info_of(k, &K))
            break;
        const char *kind = K.real ? "real" : K.quantity == SOMAC_Q_NUMBER ? "count" : "list";
        jputs(k ? ",{" : "{");
        jkey("section");
        jstr(K.section);
        jkey("name");
        jstr(K.name);
        jkey("kind");
        jstr(kind);
        jkey("quantity");
        jstr(somac_quantity_name(K.quantity));
        jkey("unit");
        jstr(K.unit);
        jkey("scale");
        jnum(K.scale);
        jkey("lo");
        jnum(K.lo);
        jkey("hi");
        jnum(K.hi);
        jkey("hi_open");
        jputs(K.hi_open ? "true" : "false");
        jkey("value");
        if (K.real)
            jnum(somac_key_value(&g_design, k));
        else if (K.quantity == SOMAC_Q_NUMBER)
            jprintf("%d", g_design.segments);
        else
            jarr(g_design.stiffness, g_design.n_stiffness);
        jputs("}");
    }
    jputs("]");
    return jend();
}

/* Apply "section.key=value" (a value with its unit) to the design. */
API const char *sw_set(const char *assignment)
{
    ensure();
    somac_design d = g_design;
    char msg[256];
    /* an empty stiffness list means: back to the recursive design */
    if (!strcmp(assignment, "spring.stiffness=")) {
        d.n_stiffness = 0;
        return adopt(&d);
    }
    if (somac_design_set(&d, assignment, msg, sizeof msg))
        return jerror(SOMAC_EINVAL, msg);
    /* a new N drops an explicit list of another length (the recursive
     * design follows), as an edit of N in the page means */
    if (!strncmp(assignment, "spring.segments=", 16) && d.n_stiffness
        && d.n_stiffness != d.segments)
        d.n_stiffness = 0;
    return adopt(&d);
}

API const char *sw_reset(void)
{
    somac_design d;
    ensure();
    somac_design_default(&d);
    return adopt(&d);
}

/* Load an INI design file's text, as `somac design FILE` does: the paper's
 * defaults, then the file.  name (only its last component is used) appears
 * in the messages ("name:line: section.key: problem"). */
API const char *sw_load(const char *name, const char *text)
{
    ensure();
    const char *base = strrchr(name, '/');
    base = base ? base + 1 : name;
    if (!*base || !strcmp(base, ".") || !strcmp(base, ".."))
        base = "design.ini";
    mkdir("/ini", 0700);
    if (chdir("/ini"))
        return jerror(SOMAC_ENOMEM, "cannot use the in-memory file system");
    FILE *f = fopen(base, "wb");
    size_t n = strlen(text);
    if (!f || fwrite(text, 1, n, f) != n || fclose(f))
        return jerror(SOMAC_ENOMEM, "cannot write the in-memory file");
    somac_design d;
    somac_design_default(&d);
    char msg[512];
    int rc = somac_design_load(&d, base, msg, sizeof msg);
    unlink(base);
    if (rc)
        return jerror(rc, msg);
    return adopt(&d);
}

static void jline(const char *key, double v, const char *unit)
{
    jputs(key);
    jputs(" = ");
    jshort(v);
    jputs(" ");
    jputs(unit);
    jputs("\n");
}

/* The design as an INI file (SI values with their units, the fewest
 * digits that read back to the same doubles). */
API const char *sw_ini(void)
{
    ensure();
    const somac_design *d = &g_design;
    jbegin();
    jputs("; somac design file (written by the explorer); values in SI units\n");
    jputs("[magnet]\n");
    jline("remanence", d->remanence, "T");
    jline("diameter", d->magnet_diameter, "m");
    jline("length", d->magnet_length, "m");
    jputs("\n[spring]\n");
    jline("bend_radius", d->bend_radius, "m");
    jline("design_angle", d->design_angle, "rad");
    jprintf("segments = %d\n", d->segments);
    if (d->n_stiffness) {
        jputs("stiffness = ");
        for (int i = 0; i < d->n_stiffness; i++)
            {
            jputs(i ? ", " : "");
            jshort(d->stiffness[i]);
        }
        jputs(" N m/rad\n");
    }
    jputs("\n[field]\n");
    jline("strength", d->field, "T");
    jline("beta", d->beta, "rad");
    jputs("\n[lumen]\n");
    jline("distance", d->lumen_distance, "m");
    return jend();
}

/* Derived quantities: l_s, |m|, total length [SI]. */
API const char *sw_derived(void)
{
    ensure();
    jbegin();
    jputs("{");
    jkey("spring_length");
    jnum(somac_design_spring_length(&g_design));
    jkey("dipole_moment");
    jnum(somac_design_dipole_moment(&g_design));
    jkey("total_length");
    jnum(somac_design_total_length(&g_design));
    jkey("segments");
    jprintf("%d", g_design.segments);
    jkey("magnet_length");
    jnum(g_design.magnet_length);
    jkey("magnet_diameter");
    jnum(g_design.magnet_diameter);
    jputs("}");
    return jend();
}

static const char *context_error(void)
{
    return jerror(g_ctx ? somac_status_of(g_ctx) : SOMAC_ENOMEM,
                  g_ctx ? somac_errmsg(g_ctx) : "out of memory");
}

static void jcontact(const somac_state *st)
{
    if (st->contact[0])
        jprintf("[%d,%d]", st->contact[0], st->contact[1]);
    else
        jputs("false");
}

static void jcenterline(const somac_state *st, int per_spring)
{
    static double pts[2 * (SOMAC_MAX_SEGMENTS + 1) + SOMAC_MAX_SEGMENTS * 64][2];
    int n = somac_centreline(g_ctx, st, per_spring, pts, (int)(sizeof pts / sizeof pts[0]));
    if (n < 0)
        jputs("[]");
    else
        jpoints((const double (*)[2])pts, n);
}

/* Table I: the recursive stiffness design (keys of `somac design --json`). */
API const char *sw_design(void)
{
    ensure();
    if (!g_ctx || somac_status_of(g_ctx))
        return context_error();
    static somac_stiffness_design r;
    if (somac_stiffness_design_of(g_ctx, &r))
        return context_error();
    jbegin();
    jputs("{");
    jkey("status");
    jstr("ok");
    jkey("segments");
    jprintf("%d", r.segments);
    jkey("kb");
    jarr(r.kb, r.segments);
    jkey("theta");
    jputs("[");
    for (int n = 2; n <= r.segments; n++) {
        if (n > 2)
            jputs(",");
        jnum(r.step[n - 2].theta);
    }
    jputs("]");
    jkey("alpha");
    jputs("[");
    for (int n = 2; n <= r.segments; n++) {
        if (n > 2)
            jputs(",");
        jarr(r.step[n - 2].alpha, n);
    }
    jputs("]");
    jkey("target");
    jarr(r.target, 2);
    jkey("steps");
    jputs("[");
    for (int n = 2; n <= r.segments; n++) {
        jputs(n > 2 ? ",{" : "{");
        jkey("n");
        jprintf("%d", n);
        jkey("solver");
        jstats(&r.step[n - 2].stats);
        jputs("}");
    }
    jputs("]}");
    return jend();
}

/* The stiffnesses analyses use (explicit list or the recursive design). */
API const char *sw_stiffness(void)
{
    ensure();
    double kb[SOMAC_MAX_SEGMENTS];
    if (!g_ctx || somac_status_of(g_ctx) || somac_kb(g_ctx, kb))
        return context_error();
    jbegin();
    jputs("{\"status\":\"ok\",\"kb\":");
    jarr(kb, g_design.segments);
    jputs(",\"explicit\":");
    jputs(g_design.n_stiffness ? "true" : "false");
    jputs("}");
    return jend();
}

/* Forward shape for field direction theta [rad] with t free segments (keys
 * of `somac shape --json`, plus the centreline). */
API const char *sw_shape(double theta, int t, int per_spring)
{
    ensure();
    if (!g_ctx || somac_status_of(g_ctx))
        return context_error();
    static somac_state st;
    if (somac_shape_state(g_ctx, theta, t, &st))
        return context_error();
    jbegin();
    jputs("{");
    jkey("status");
    jstr("ok");
    jkey("theta");
    jnum(st.theta);
    jkey("free");
    jprintf("%d", t);
    jkey("alpha");
    jarr(st.alpha, t);
    jkey("magnets");
    jpoints((const double (*)[2])st.pos, t + 1);
    jkey("phi");
    jarr(st.phi, t + 1);
    jkey("torque");
    jarr(st.torque, t);
    jkey("snaps");
    jprintf("%d", st.snaps);
    jkey("solver");
    jstats(&st.stats);
    jkey("contact");
    jcontact(&st);
    jkey("centerline");
    jcenterline(&st, per_spring);
    jputs("}");
    return jend();
}

/* Advancement toward gamma [rad] (keys of `somac advance --json`, plus the
 * centreline of every state). */
API const char *sw_advance(double gamma, int per_spring)
{
    ensure();
    if (!g_ctx || somac_status_of(g_ctx))
        return context_error();
    static somac_advance a;
    if (somac_advance_gamma(g_ctx, gamma, &a))
        return context_error();
    jbegin();
    jputs("{");
    jkey("status");
    jstr("ok");
    jkey("gamma");
    jnum(a.gamma);
    jkey("theta");
    jputs("[");
    for (int t = 2; t <= a.segments; t++) {
        if (t > 2)
            jputs(",");
        jnum(a.state[t - 2].theta);
    }
    jputs("]");
    jkey("alpha");
    jputs("[");
    for (int t = 2; t <= a.segments; t++) {
        if (t > 2)
            jputs(",");
        jarr(a.state[t - 2].alpha, t);
    }
    jputs("]");
    jkey("magnets");
    jputs("[");
    for (int t = 2; t <= a.segments; t++) {
        if (t > 2)
            jputs(",");
        jpoints((const double (*)[2])a.state[t - 2].pos, t + 1);
    }
    jputs("]");
    jkey("phi");
    jputs("[");
    for (int t = 2; t <= a.segments; t++) {
        if (t > 2)
            jputs(",");
        jarr(a.state[t - 2].phi, t + 1);
    }
    jputs("]");
    jkey("pivot");
    jpoints((const double (*)[2])a.pivot, a.segments - 1);
    jkey("sigma");
    jnum(a.sigma);
    jkey("dmax");
    jnum(a.dmax);
    jkey("target");
    jarr(a.target, 2);
    jkey("solver");
    jputs("[");
    for (int t = 2; t <= a.segments; t++) {
        const somac_state *st = &a.state[t - 2];
        if (t > 2)
            jputs(",");
        jputs("{");
        jstats_fields(&st->stats);
        jkey("contact");
        jcontact(st);
        jputs("}");
    }
    jputs("]");
    jkey("centerline");
    jputs("[");
    for (int t = 2; t <= a.segments; t++) {
        if (t > 2)
            jputs(",");
        jcenterline(&a.state[t - 2], per_spring);
    }
    jputs("]}");
    return jend();
}

/* Fig. 5: sigma_gamma and d_gamma,max for gamma = 0, step, ..., 180 deg
 * (step in rad).  A gamma that fails keeps its message and null numbers. */
API const char *sw_fig5(double step)
{
    ensure();
    if (!g_ctx || somac_status_of(g_ctx))
        return context_error();
    if (!(step > 1e-4) || !(step <= M_PI))
        return jerror(SOMAC_EINVAL, "the gamma step must lie in (0.0001, pi] rad");
    int n = (int)floor(M_PI / step + 1e-9) + 1;
    static somac_advance a;
    jbegin();
    jputs("{\"status\":\"ok\",\"gamma\":[");
    for (int i = 0; i < n; i++)
        jprintf("%s%.17g", i ? "," : "", fmin(i * step, M_PI));
    jputs("],\"cases\":[");
    for (int i = 0; i < n; i++) {
        int rc = somac_advance_gamma(g_ctx, fmin(i * step, M_PI), &a);
        jputs(i ? ",{" : "{");
        jkey("status");
        jstr(rc ? somac_strerror(rc) : "ok");
        if (rc) {
            jkey("message");
            jstr(somac_errmsg(g_ctx));
        }
        jkey("sigma");
        jnum(rc ? NAN : a.sigma);
        jkey("dmax");
        jnum(rc ? NAN : a.dmax);
        jputs("}");
    }
    jputs("]}");
    return jend();
}

/* Field of a source over a grid in the bending plane, for drawing: kind 0
 * uniform (strength |B|), 1 the coil pair of the model (radius, separation
 * [m], centred at (y, z) = (c1, c2)), 2 an EPM (a cylinder magnet of
 * remanence a1 [T], diameter a2, length a3 [m], at height a4 [m] above the
 * aim point (c1, c2); a4 <= 0: the height where |B| below it is the
 * design's |B|).  Gives B (y, z) [T] at ny x nz points of the rectangle
 * [y0, y1] x [z0, z1] [m]. */
API const char *sw_field(int kind, double theta, double a1, double a2, double a3,
                         double a4, double c1, double c2, double y0, double y1, double z0,
                         double z1, int ny, int nz)
{
    ensure();
    char msg[256] = "";
    somac_source *src = NULL;
    double centre[3] = {0.0, c1, c2};
    int rc;
    if (ny < 2 || nz < 2 || ny > 200 || nz > 200)
        return jerror(SOMAC_EINVAL, "the grid needs 2..200 points each way");
    if (kind == 0) {
        rc = somac_source_uniform(g_design.field, &src, msg, sizeof msg);
    } else if (kind == 1) {
        rc = somac_source_coil_pair(a1, a2, centre, g_design.field, &src, msg, sizeof msg);
    } else if (kind == 2) {
        somac_magnet m = {a1, a2, a3, SOMAC_MAGNET_CYLINDER};
        double h = a4;
        rc = h > 0 ? SOMAC_OK : somac_epm_height(&m, g_design.field, &h, msg, sizeof msg);
        if (!rc)
            rc = somac_source_epm(&m, h, centre, &src, msg, sizeof msg);
    } else {
        return jerror(SOMAC_EINVAL, "unknown source kind");
    }
    if (rc)
        return jerror(rc, msg);
    jbegin();
    jputs("{\"status\":\"ok\",\"source\":");
    jstr(somac_source_name(src));
    jputs(",\"ny\":");
    jprintf("%d", ny);
    jputs(",\"nz\":");
    jprintf("%d", nz);
    jputs(",\"B\":[");
    for (int j = 0; j < nz; j++)
        for (int i = 0; i < ny; i++) {
            double p[3] = {0.0, y0 + (y1 - y0) * i / (ny - 1), z0 + (z1 - z0) * j / (nz - 1)};
            double B[3];
            if (i || j)
                jputs(",");
            if (somac_source_eval(src, theta, NULL, p, B, NULL, NULL)) {
                jputs("null");
                continue;
            }
            jputs("[");
            jnum(B[1]);
            jputs(",");
            jnum(B[2]);
            jputs("]");
        }
    jputs("]}");
    somac_source_free(src);
    return jend();
}
