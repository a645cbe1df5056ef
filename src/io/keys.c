/* keys.c -- the design keys: one table of every design-file key (section,
 * name, quantity, offset in somac_design, valid range, display unit), the
 * parser of one value for a key, and the design check, which walks the same
 * table so that the file reader can name the line of the offending key. */
#include <stddef.h>
#include <stdio.h>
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

int somac__key_set(somac_design *d, int ki, const char *text, char *msg, size_t n)
{
    const somac__key *k = &somac__keys[ki];
    char *base = (char *)d + k->offset;
    double v;
    if (k->type == SOMAC__KEY_REAL) {
        if (somac_parse_quantity(text, k->q, &v, msg, n))
            return SOMAC_EINVAL;
        if (!in_range(k, v))
            return range_msg(k, v, msg, n);
        *(double *)base = v;
        return SOMAC_OK;
    }
    if (k->type == SOMAC__KEY_COUNT) {
        if (somac_parse_quantity(text, SOMAC_Q_NUMBER, &v, msg, n))
            return SOMAC_EINVAL;
        if (v != floor(v) || v < 2 || v > k->hi)
            return somac__msg(msg, n, "%g is not a whole number in 2..%d", v, (int)k->hi);
        *(int *)base = (int)v;
        return SOMAC_OK;
    }
    /* comma list of stiffnesses */
    double vals[SOMAC_MAX_SEGMENTS];
    int cnt = 0;
    const char *p = text;
    for (;;) {
        const char *comma = strchr(p, ',');
        size_t len = comma ? (size_t)(comma - p) : strlen(p);
        char item[64];
        if (len >= sizeof item)
            return somac__msg(msg, n, "list item %d is too long", cnt + 1);
        if (cnt == SOMAC_MAX_SEGMENTS)
            return somac__msg(msg, n, "more than %d values", SOMAC_MAX_SEGMENTS);
        memcpy(item, p, len);
        item[len] = '\0';
        char sub[160];
        if (somac_parse_quantity(item, k->q, &v, sub, sizeof sub))
            return somac__msg(msg, n, "value %d: %s", cnt + 1, sub);
        if (!in_range(k, v))
            return somac__msg(msg, n, "value %d: %g N m/rad must be positive (and below 1)",
                       cnt + 1, v);
        vals[cnt++] = v;
        if (!comma)
            break;
        p = comma + 1;
    }
    memcpy(d->stiffness, vals, sizeof(double) * (size_t)cnt);
    d->n_stiffness = cnt;
    return SOMAC_OK;
}

int somac__design_check(const somac_design *d, int *key, char *msg, size_t n)
{
    for (int i = 0; i < somac__nkeys; i++) {
        const somac__key *k = &somac__keys[i];
        const char *base = (const char *)d + k->offset;
        *key = i;
        char sub[200];
        if (k->type == SOMAC__KEY_REAL && !in_range(k, *(const double *)base)) {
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
