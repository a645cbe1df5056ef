/* keys.c -- the design keys: one table of every design-file key (section,
 * name, quantity, offset in somac_design, valid range, display unit), the
 * parser of one value for a key, and the design check, which walks the same
 * table so that the file reader can name the line of the offending key. */
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io_impl.h"

#define DOFF(f) offsetof(somac_design, f)
const somac__key somac__keys[] = {
    {"magnet", "remanence", SOMAC__KEY_REAL, SOMAC_Q_FIELD, DOFF(remanence), 0.0, 2.5, 0, "T", 1.0},
    {"magnet", "diameter", SOMAC__KEY_REAL, SOMAC_Q_LENGTH, DOFF(magnet_diameter), 0.0, 0.1, 0, "mm", 1e3},
    {"magnet", "length", SOMAC__KEY_REAL, SOMAC_Q_LENGTH, DOFF(magnet_length), 0.0, 0.1, 0, "mm", 1e3},
    {"spring", "bend_radius", SOMAC__KEY_REAL, SOMAC_Q_LENGTH, DOFF(bend_radius), 0.0, 0.1, 0, "mm", 1e3},
    {"spring", "design_angle", SOMAC__KEY_REAL, SOMAC_Q_ANGLE, DOFF(design_angle), 0.0, M_PI / 2, 0, "deg", 180.0 / M_PI},
    {"spring", "segments", SOMAC__KEY_COUNT, SOMAC_Q_NUMBER, DOFF(segments), 1.0, SOMAC_MAX_SEGMENTS, 0, "", 1.0},
    {"spring", "stiffness", SOMAC__KEY_LIST, SOMAC_Q_STIFFNESS, DOFF(stiffness), 0.0, 1.0, 0, "N m/rad", 1.0},
    {"field", "strength", SOMAC__KEY_REAL, SOMAC_Q_FIELD, DOFF(field), 0.0, 2.0, 0, "mT", 1e3},
    {"field", "beta", SOMAC__KEY_REAL, SOMAC_Q_ANGLE, DOFF(beta), 0.0, M_PI / 2, 1, "deg", 180.0 / M_PI},
    {"lumen", "distance", SOMAC__KEY_REAL, SOMAC_Q_LENGTH, DOFF(lumen_distance), 0.0, 10.0, 0, "mm", 1e3},
    /* gravity on the magnets (MODEL.md, "Non-uniform fields"); 0: none */
    {"magnet", "density", SOMAC__KEY_OPTREAL, SOMAC_Q_DENSITY, DOFF(magnet_density), 0.0, 1e5, 0, "kg/m3", 1.0},
    {"gravity", "g", SOMAC__KEY_OPTREAL, SOMAC_Q_ACCELERATION, DOFF(gravity), 0.0, 1e3, 0, "m/s2", 1.0},
    {"gravity", "direction", SOMAC__KEY_OPTREAL, SOMAC_Q_ANGLE, DOFF(gravity_direction), -2 * M_PI, 2 * M_PI, 0, "deg", 180.0 / M_PI},
    /* the field source (MODEL.md, "Non-uniform fields") */
    {"source", "type", SOMAC__KEY_CHOICE, SOMAC_Q_NUMBER, DOFF(source.kind), 0, 0, 0, "uniform|coils|magnet|system", 1.0},
    {"source", "radius", SOMAC__KEY_OPTREAL, SOMAC_Q_LENGTH, DOFF(source.radius), 0.0, 10.0, 0, "mm", 1e3},
    {"source", "separation", SOMAC__KEY_OPTREAL, SOMAC_Q_LENGTH, DOFF(source.separation), 0.0, 10.0, 0, "mm", 1e3},
    {"source", "centre", SOMAC__KEY_PAIR, SOMAC_Q_LENGTH, DOFF(source.centre), -10.0, 10.0, 0, "mm", 1e3},
    {"source", "remanence", SOMAC__KEY_OPTREAL, SOMAC_Q_FIELD, DOFF(source.remanence), 0.0, 2.5, 0, "T", 1.0},
    {"source", "diameter", SOMAC__KEY_OPTREAL, SOMAC_Q_LENGTH, DOFF(source.diameter), 0.0, 10.0, 0, "mm", 1e3},
    {"source", "length", SOMAC__KEY_OPTREAL, SOMAC_Q_LENGTH, DOFF(source.length), 0.0, 10.0, 0, "mm", 1e3},
    {"source", "height", SOMAC__KEY_OPTREAL, SOMAC_Q_LENGTH, DOFF(source.height), 0.0, 10.0, 0, "mm", 1e3},
    {"source", "aim", SOMAC__KEY_AIM, SOMAC_Q_LENGTH, DOFF(source.aim_tip), -10.0, 10.0, 0, "mm", 1e3},
    {"source", "model", SOMAC__KEY_CHOICE, SOMAC_Q_NUMBER, DOFF(source.dipole), 0, 0, 0, "cylinder|dipole", 1.0},
    {"source", "gradient_weight", SOMAC__KEY_OPTREAL, SOMAC_Q_LENGTH, DOFF(source.gradient_weight), 0.0, 10.0, 0, "mm", 1e3},
#define COIL_KEYS(k)                                                                               \
    {"coil" #k, "centre", SOMAC__KEY_TRIPLE, SOMAC_Q_LENGTH, DOFF(source.coil[k - 1].centre), -10.0, 10.0, 0, "mm", 1e3}, \
    {"coil" #k, "axis", SOMAC__KEY_TRIPLE, SOMAC_Q_NUMBER, DOFF(source.coil[k - 1].axis), -1e6, 1e6, 0, "", 1.0}, \
    {"coil" #k, "radius", SOMAC__KEY_OPTREAL, SOMAC_Q_LENGTH, DOFF(source.coil[k - 1].radius), 0.0, 10.0, 0, "mm", 1e3}, \
    {"coil" #k, "turns", SOMAC__KEY_OPTREAL, SOMAC_Q_NUMBER, DOFF(source.coil[k - 1].turns), 0.0, 1e7, 0, "", 1.0}, \
    {"coil" #k, "current", SOMAC__KEY_OPTREAL, SOMAC_Q_CURRENT, DOFF(source.coil[k - 1].current), 0.0, 1e7, 0, "A", 1.0}
    COIL_KEYS(1), COIL_KEYS(2), COIL_KEYS(3), COIL_KEYS(4),
    COIL_KEYS(5), COIL_KEYS(6), COIL_KEYS(7), COIL_KEYS(8),
#undef COIL_KEYS
};
const int somac__nkeys = (int)(sizeof somac__keys / sizeof somac__keys[0]);

int somac__key_find(const char *section, const char *name)
{
    for (int k = 0; k < somac__nkeys; k++)
        if (!strcmp(somac__keys[k].section, section) && !strcmp(somac__keys[k].name, name))
            return k;
    return -1;
}

int somac__key_lookup(const char *text, size_t len)
{
    const char *dot = memchr(text, '.', len);
    if (!dot)
        return -1;
    size_t sl = (size_t)(dot - text), nl = len - sl - 1;
    for (int k = 0; k < somac__nkeys; k++)
        if (strlen(somac__keys[k].section) == sl && !memcmp(somac__keys[k].section, text, sl)
            && strlen(somac__keys[k].name) == nl && !memcmp(somac__keys[k].name, dot + 1, nl))
            return k;
    return -1;
}

int somac_key_count(void)
{
    return somac__nkeys;
}

int somac_key_info_of(int i, somac_key_info *out)
{
    if (i < 0 || i >= somac__nkeys)
        return SOMAC_EINVAL;
    const somac__key *k = &somac__keys[i];
    *out = (somac_key_info){.section = k->section, .name = k->name, .quantity = k->q,
                            .unit = k->unit, .scale = k->scale, .lo = k->lo, .hi = k->hi,
                            .hi_open = k->hi_open, .real = k->type == SOMAC__KEY_REAL};
    return SOMAC_OK;
}

int somac_key_index(const char *name)
{
    return somac__key_lookup(name, strlen(name));
}

double somac_key_value(const somac_design *d, int i)
{
    if (i < 0 || i >= somac__nkeys || somac__keys[i].type != SOMAC__KEY_REAL)
        return NAN;
    return *(const double *)((const char *)d + somac__keys[i].offset);
}

static int in_range(const somac__key *k, double v)
{
    return isfinite(v) && v > k->lo && (k->hi_open ? v < k->hi : v <= k->hi);
}

static int range_msg(const somac__key *k, double v, char *msg, size_t n)
{
    return somac__msg(msg, n, "%g %s is outside (%g, %g%s %s", v * k->scale, k->unit,
               k->lo * k->scale, k->hi * k->scale, k->hi_open ? ")" : "]", k->unit);
}

/* 1 if text is a number without a unit */
static int bare_number(const char *text)
{
    char *end;
    strtod(text, &end);
    if (end == text)
        return 0;
    while (*end == ' ' || *end == '\t')
        end++;
    return *end == '\0';
}

int somac__key_set(somac_design *d, int ki, const char *text, char *msg, size_t n)
{
    const somac__key *k = &somac__keys[ki];
    char *base = (char *)d + k->offset;
    double v;
    if (k->type == SOMAC__KEY_REAL || k->type == SOMAC__KEY_OPTREAL) {
        if (somac_parse_quantity(text, k->q, &v, msg, n))
            return SOMAC_EINVAL;
        if (!in_range(k, v) && k->scale != 1.0 && bare_number(text)) {
            /* "35" for field.strength: a bare number is SI (35 T) */
            char t[SOMAC_SANITIZE_MAX], r[160];
            somac_sanitize(text, t, sizeof t);
            range_msg(k, v, r, sizeof r);
            while (strlen(t) && t[strlen(t) - 1] == ' ')
                t[strlen(t) - 1] = '\0';
            return somac__msg(msg, n, "%s: a bare number is SI (%s %s); did you mean %s%s?", r, t,
                              somac_quantity_si_unit(k->q), t, k->unit);
        }
        if (!in_range(k, v))
            return range_msg(k, v, msg, n);
        *(double *)base = v;
        return SOMAC_OK;
    }
    if (k->type == SOMAC__KEY_COUNT) {
        if (somac_parse_quantity(text, SOMAC_Q_NUMBER, &v, msg, n))
            return SOMAC_EINVAL;
        if (v != floor(v))
            return somac__msg(msg, n, "%g is not a whole number (2..%d)", v, (int)k->hi);
        if (v < 2 || v > k->hi)
            return somac__msg(msg, n, "%g is outside 2..%d", v, (int)k->hi);
        *(int *)base = (int)v;
        return SOMAC_OK;
    }
    if (k->type == SOMAC__KEY_CHOICE) {
        /* the words of k->unit, "a|b|c" */
        int idx = 0;
        for (const char *w = k->unit; *w; idx++) {
            const char *bar = strchr(w, '|');
            size_t len = bar ? (size_t)(bar - w) : strlen(w);
            if (strlen(text) == len && !strncmp(text, w, len)) {
                *(int *)base = idx;
                return SOMAC_OK;
            }
            if (!bar)
                break;
            w = bar + 1;
        }
        char t[SOMAC_SANITIZE_MAX];
        return somac__msg(msg, n, "'%s' is not one of %s", somac_sanitize(text, t, sizeof t), k->unit);
    }
    if (k->type == SOMAC__KEY_PAIR || k->type == SOMAC__KEY_AIM || k->type == SOMAC__KEY_TRIPLE) {
        if (k->type == SOMAC__KEY_AIM && !strcmp(text, "tip")) {
            *(int *)base = 1;
            return SOMAC_OK;
        }
        double xyz[3];
        int cnt = 0;
        const char *want = k->type == SOMAC__KEY_AIM ? "'tip' or 'Y, Z' (lengths)"
                           : k->type == SOMAC__KEY_TRIPLE ? "'X, Y, Z'" : "'Y, Z' (lengths)";
        char sub[200];
        if (somac__list_parse(text, k->q, ',', NULL, xyz, 3, &cnt, NULL, sub, sizeof sub))
            return strstr(sub, "more than") == sub ? somac__msg(msg, n, "expected %s", want)
                                                   : somac__msg(msg, n, "%s", sub);
        for (int i = 0; i < cnt; i++)
            if (!(fabs(xyz[i]) <= k->hi))
                return somac__msg(msg, n, "value %d: %g %s is outside -%g..%g %s", i + 1,
                           xyz[i] * k->scale, k->unit, k->hi * k->scale, k->hi * k->scale,
                           k->unit);
        if (k->type == SOMAC__KEY_TRIPLE) {
            if (cnt != 3)
                return somac__msg(msg, n, "expected 'X, Y, Z'");
            memcpy(base, xyz, sizeof xyz);
            return SOMAC_OK;
        }
        if (cnt == 3 && xyz[0] != 0.0)
            return somac__msg(msg, n, "the point lies %g mm off the bending plane: x must be 0 "
                       "(give 'Y, Z')", xyz[0] * 1e3);
        if (cnt < 2)
            return somac__msg(msg, n, "expected %s", want);
        double *out = k->type == SOMAC__KEY_AIM
                          ? (double *)((char *)d + offsetof(somac_design, source.aim))
                          : (double *)base;
        out[0] = xyz[cnt - 2];
        out[1] = xyz[cnt - 1];
        if (k->type == SOMAC__KEY_AIM)
            *(int *)base = 0;
        return SOMAC_OK;
    }
    /* comma list of stiffnesses, one unit for the list ("12.7, 47.7, 60.9
     * uN m/rad"; somac_parse_list()) */
    double vals[SOMAC_MAX_SEGMENTS];
    int cnt, si_bare[SOMAC_MAX_SEGMENTS];
    if (somac_parse_list(text, k->q, vals, SOMAC_MAX_SEGMENTS, &cnt, si_bare, msg, n))
        return SOMAC_EINVAL;
    for (int i = 0; i < cnt; i++)
        if (!in_range(k, vals[i]))
            return somac__msg(msg, n, "value %d: %g N m/rad is outside (0, 1) N m/rad%s", i + 1,
                              vals[i], si_bare[i] ? " (a bare number is SI; give a unit, "
                              "e.g. '12.7 uN m/rad' or '12.7e-6')" : "");
    memcpy(d->stiffness, vals, sizeof(double) * (size_t)cnt);
    d->n_stiffness = cnt;
    return SOMAC_OK;
}

/* Levenshtein distance of a and b (short strings) */
static int edit_distance(const char *a, const char *b)
{
    size_t la = strlen(a), lb = strlen(b);
    int row[80];
    if (lb >= sizeof row / sizeof row[0])
        return 99;
    for (size_t j = 0; j <= lb; j++)
        row[j] = (int)j;
    for (size_t i = 1; i <= la; i++) {
        int diag = row[0];
        row[0] = (int)i;
        for (size_t j = 1; j <= lb; j++) {
            int up = row[j];
            int c = diag + (a[i - 1] != b[j - 1]);
            if (row[j] + 1 < c)
                c = row[j] + 1;
            if (row[j - 1] + 1 < c)
                c = row[j - 1] + 1;
            row[j] = c;
            diag = up;
        }
    }
    return row[lb];
}

int somac__key_nearest(const char *full)
{
    int best = -1, bd = 4; /* at most 3 edits */
    for (int i = 0; i < somac__nkeys; i++) {
        char name[80];
        snprintf(name, sizeof name, "%s.%s", somac__keys[i].section, somac__keys[i].name);
        int dd = edit_distance(full, name);
        if (dd < bd) {
            bd = dd;
            best = i;
        }
    }
    return best;
}

int somac__key_unknown(const char *full, char *msg, size_t n)
{
    char t[SOMAC_SANITIZE_MAX];
    int near = somac__key_nearest(full);
    somac_sanitize(full, t, sizeof t);
    if (near >= 0)
        return somac__msg(msg, n, "%s: unknown key (did you mean %s.%s?)", t,
                          somac__keys[near].section, somac__keys[near].name);
    return somac__msg(msg, n, "%s: unknown key", t);
}

int somac__design_check(const somac_design *d, int *key, char *msg, size_t n)
{
    for (int i = 0; i < somac__nkeys; i++) {
        const somac__key *k = &somac__keys[i];
        const char *base = (const char *)d + k->offset;
        *key = i;
        char sub[200];
        int unset = k->type == SOMAC__KEY_OPTREAL && *(const double *)base == 0.0;
        if ((k->type == SOMAC__KEY_REAL || k->type == SOMAC__KEY_OPTREAL) && !unset
            && !in_range(k, *(const double *)base)) {
            range_msg(k, *(const double *)base, sub, sizeof sub);
            return somac__msg(msg, n, "%s.%s = %s", k->section, k->name, sub);
        }
        if (k->type == SOMAC__KEY_COUNT
            && (*(const int *)base < 2 || *(const int *)base > (int)k->hi))
            return somac__msg(msg, n, "%s.%s = %d is outside 2..%d", k->section, k->name,
                       *(const int *)base, (int)k->hi);
    }
    *key = somac__key_find("spring", "stiffness");
    if (d->n_stiffness != 0 && d->n_stiffness != d->segments)
        return somac__msg(msg, n, "spring.stiffness has %d values but spring.segments = %d",
                   d->n_stiffness, d->segments);
    for (int i = 0; i < d->n_stiffness; i++)
        if (!isfinite(d->stiffness[i]) || !(d->stiffness[i] > 0.0))
            return somac__msg(msg, n, "spring.stiffness value %d (%g N m/rad) must be positive",
                       i + 1, d->stiffness[i]);
    if ((*key = somac__source_spec_check(&d->source, msg, n)) != -1)
        return SOMAC_EINVAL;
    *key = somac__key_find("spring", "bend_radius");
    if (d->bend_radius <= 0.5 * d->magnet_diameter)
        return somac__msg(msg, n,
                   "spring.bend_radius = %g mm must exceed half the magnet diameter "
                   "(%g mm), or the spring folds inside the magnets",
                   d->bend_radius * 1e3, 0.5e3 * d->magnet_diameter);
    *key = -1;
    return SOMAC_OK;
}

int somac_design_check(const somac_design *d, char *msg, size_t n)
{
    int key;
    return somac__design_check(d, &key, msg, n);
}

/* The source spec as a whole: the keys its kind needs, and a magnet that
 * stays above the plane.  Returns -1, or the index of the key to blame
 * (message in msg). */
int somac__source_spec_check(const somac_source_spec *sp, char *msg, size_t n)
{
    if (sp->kind < SOMAC_SOURCE_UNIFORM || sp->kind > SOMAC_SOURCE_SYSTEM) {
        somac__msg(msg, n, "source.type = %d is not a source kind", sp->kind);
        return somac__key_find("source", "type");
    }
    const char *name[4] = {NULL};
    double val[4] = {0};
    if (sp->kind == SOMAC_SOURCE_COILS) {
        name[0] = "radius", val[0] = sp->radius;
        name[1] = "separation", val[1] = sp->separation;
    } else if (sp->kind == SOMAC_SOURCE_MAGNET) {
        name[0] = "remanence", val[0] = sp->remanence;
        name[1] = "diameter", val[1] = sp->diameter;
        name[2] = "length", val[2] = sp->length;
        name[3] = "height", val[3] = sp->height;
    }
    if (sp->kind == SOMAC_SOURCE_SYSTEM) {
        int nc = 0;
        while (nc < SOMAC_SPEC_MAX_COILS && sp->coil[nc].radius > 0.0)
            nc++;
        for (int k = nc; k < SOMAC_SPEC_MAX_COILS; k++)
            if (sp->coil[k].radius > 0.0) {
                somac__msg(msg, n, "[coil%d] is set but [coil%d] is not: number the coils 1, 2, ..",
                    k + 1, nc + 1);
                return somac__key_find("source", "type");
            }
        if (nc == 0) {
            somac__msg(msg, n, "source.type = system needs at least [coil1] (radius, current)");
            return somac__key_find("source", "type");
        }
        for (int k = 0; k < nc; k++) {
            char sec[8];
            snprintf(sec, sizeof sec, "coil%d", k + 1);
            const somac_coil_spec *c = &sp->coil[k];
            if (!(c->current > 0.0)) {
                somac__msg(msg, n, "%s.current (the bound) must be set (> 0)", sec);
                return somac__key_find(sec, "radius");
            }
            if (!(c->axis[0] * c->axis[0] + c->axis[1] * c->axis[1] + c->axis[2] * c->axis[2] > 0.0)) {
                somac__msg(msg, n, "%s.axis must be set (not zero)", sec);
                return somac__key_find(sec, "radius");
            }
        }
    }
    for (int i = 0; i < 4 && name[i]; i++)
        if (!(val[i] > 0.0) || !isfinite(val[i])) {
            somac__msg(msg, n, "source.%s must be set (> 0) for source.type = %s", name[i],
                sp->kind == SOMAC_SOURCE_COILS ? "coils" : "magnet");
            return somac__key_find("source", "type");
        }
    if (sp->kind == SOMAC_SOURCE_MAGNET && sp->height <= 0.5 * sp->diameter) {
        somac__msg(msg, n, "source.height = %g mm must exceed the magnet's radius (%g mm): the "
            "magnet would cut the bending plane", sp->height * 1e3, 0.5e3 * sp->diameter);
        return somac__key_find("source", "height");
    }
    return -1;
}
