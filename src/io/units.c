/* units.c -- numbers with units at the edges: "40 mT" -> 0.04, "90 deg" ->
 * pi/2.  A bare number is SI.  Everything inside the library is SI. */
#include <ctype.h>
#include <errno.h>
#include <float.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io_impl.h"

typedef struct {
    const char *name; /* spelling, compared after removing blanks and '*' */
    somac_quantity q;
    double scale;     /* SI per unit */
} unit;

static const unit units[] = {
    {"m", SOMAC_Q_LENGTH, 1.0},          {"cm", SOMAC_Q_LENGTH, 1e-2},
    {"mm", SOMAC_Q_LENGTH, 1e-3},        {"um", SOMAC_Q_LENGTH, 1e-6},
    {"\xc2\xb5m", SOMAC_Q_LENGTH, 1e-6}, {"T", SOMAC_Q_FIELD, 1.0},
    {"mT", SOMAC_Q_FIELD, 1e-3},         {"uT", SOMAC_Q_FIELD, 1e-6},
    {"\xc2\xb5T", SOMAC_Q_FIELD, 1e-6},  {"G", SOMAC_Q_FIELD, 1e-4},
    {"rad", SOMAC_Q_ANGLE, 1.0},         {"mrad", SOMAC_Q_ANGLE, 1e-3},
    {"deg", SOMAC_Q_ANGLE, M_PI / 180.0}, {"\xc2\xb0", SOMAC_Q_ANGLE, M_PI / 180.0},
    {"Nm/rad", SOMAC_Q_STIFFNESS, 1.0},  {"N.m/rad", SOMAC_Q_STIFFNESS, 1.0},
    {"mNm/rad", SOMAC_Q_STIFFNESS, 1e-3}, {"uNm/rad", SOMAC_Q_STIFFNESS, 1e-6},
    {"Nmm/rad", SOMAC_Q_STIFFNESS, 1e-3}, {"kg", SOMAC_Q_MASS, 1.0},
    {"g", SOMAC_Q_MASS, 1e-3},           {"mg", SOMAC_Q_MASS, 1e-6},
    {"Pa", SOMAC_Q_MODULUS, 1.0},        {"kPa", SOMAC_Q_MODULUS, 1e3},
    {"MPa", SOMAC_Q_MODULUS, 1e6},       {"GPa", SOMAC_Q_MODULUS, 1e9},
    {"N/m", SOMAC_Q_SPRING_RATE, 1.0},   {"N/mm", SOMAC_Q_SPRING_RATE, 1e3},
    {"px", SOMAC_Q_PIXEL, 1.0},
    {"A", SOMAC_Q_CURRENT, 1.0},         {"mA", SOMAC_Q_CURRENT, 1e-3},
    {"kA", SOMAC_Q_CURRENT, 1e3},        {"m/s2", SOMAC_Q_ACCELERATION, 1.0},
    {"m/s^2", SOMAC_Q_ACCELERATION, 1.0}, {"g0", SOMAC_Q_ACCELERATION, 9.80665},
    {"kg/m3", SOMAC_Q_DENSITY, 1.0},     {"kg/m^3", SOMAC_Q_DENSITY, 1.0},
    {"g/cm3", SOMAC_Q_DENSITY, 1e3},
};

const char *somac_quantity_name(somac_quantity q)
{
    switch (q) {
    case SOMAC_Q_NUMBER: return "number";
    case SOMAC_Q_LENGTH: return "length";
    case SOMAC_Q_FIELD: return "magnetic field";
    case SOMAC_Q_ANGLE: return "angle";
    case SOMAC_Q_STIFFNESS: return "bending stiffness";
    case SOMAC_Q_MASS: return "mass";
    case SOMAC_Q_MODULUS: return "elastic modulus";
    case SOMAC_Q_SPRING_RATE: return "spring rate";
    case SOMAC_Q_PIXEL: return "pixel";
    case SOMAC_Q_CURRENT: return "current";
    case SOMAC_Q_ACCELERATION: return "acceleration";
    case SOMAC_Q_DENSITY: return "density";
    }
    return "quantity";
}

const char *somac__article(const char *word)
{
    return word && strchr("aeiouAEIOU", word[0]) && word[0] ? "an" : "a";
}

static const char *si_name(somac_quantity q)
{
    static const char *si[] = {"", "m", "T", "rad", "N m/rad", "kg", "Pa", "N/m", "px", "A", "m/s2", "kg/m3"};
    return si[q];
}

const char *somac_quantity_si_unit(somac_quantity q)
{
    return (unsigned)q < 12 ? si_name(q) : "";
}

const char *somac_sanitize(const char *text, char *buf, size_t n)
{
    static const char hex[] = "0123456789abcdef";
    size_t k = 0;
    int shown = 0;
    if (!buf || !n)
        return "";
    if (!text)
        text = "";
    for (const unsigned char *c = (const unsigned char *)text; *c; c++) {
        if (shown == SOMAC_SANITIZE_CHARS || k + 8 > n) {
            if (k + 4 <= n)
                memcpy(buf + k, "...", 3), k += 3;
            break;
        }
        if (*c >= 0x20 && *c < 0x7f && *c != '\\') {
            buf[k++] = (char)*c;
        } else if (*c == '\\') {
            buf[k++] = '\\';
            buf[k++] = '\\';
        } else {
            buf[k++] = '\\';
            buf[k++] = 'x';
            buf[k++] = hex[*c >> 4];
            buf[k++] = hex[*c & 15];
        }
        shown++;
    }
    buf[k] = '\0';
    return buf;
}

/* The largest plausible magnitude of each quantity [SI]: far beyond anything
 * a catheter, its field, its springs or a camera produce, and far inside the
 * double range, so that the products the model forms stay finite.  Small
 * values pass (computed errors can be 1e-16 m) down to the smallest normal
 * double; zero and negative values pass here, the keys' own ranges decide. */
static const double limits[] = {
    [SOMAC_Q_NUMBER] = 1e15,
    [SOMAC_Q_LENGTH] = 1e6,      /* 1000 km */
    [SOMAC_Q_FIELD] = 1e6,       /* weak fields: see somac__check_field() */
    [SOMAC_Q_ANGLE] = 1e6,       /* rad */
    [SOMAC_Q_STIFFNESS] = 1e9,   /* N m/rad */
    [SOMAC_Q_MASS] = 1e9,        /* kg */
    [SOMAC_Q_MODULUS] = 1e15,    /* Pa */
    [SOMAC_Q_SPRING_RATE] = 1e12, /* N/m */
    [SOMAC_Q_PIXEL] = 1e9,
    [SOMAC_Q_CURRENT] = 1e9,     /* A */
    [SOMAC_Q_ACCELERATION] = 1e6, /* m/s2 */
    [SOMAC_Q_DENSITY] = 1e9,     /* kg/m3 */
};

int somac__check_magnitude(double v, somac_quantity q, const char *text, char *msg, size_t n)
{
    char t[SOMAC_SANITIZE_MAX];
    double a = fabs(v);
    somac_sanitize(text, t, sizeof t);
    if (!(a <= limits[q])) {
        return somac__msg(msg, n, "'%s' is out of range (%s: |value| <= %g%s%s)", t,
                          somac_quantity_name(q), limits[q], *si_name(q) ? " " : "",
                          si_name(q));
    }
    if (a != 0.0 && a < DBL_MIN) {
        return somac__msg(msg, n, "'%s' is too small (%s: a nonzero |value| >= %g%s%s)", t,
                          somac_quantity_name(q), DBL_MIN, *si_name(q) ? " " : "", si_name(q));
    }
    return SOMAC_OK;
}

int somac_parse_quantity(const char *text, somac_quantity q, double *value,
                         char *msg, size_t n)
{
    char *end, t[SOMAC_SANITIZE_MAX], ut[SOMAC_SANITIZE_MAX];
    while (isspace((unsigned char)*text))
        text++;
    somac_sanitize(text, t, sizeof t);
    if (!*text)
        return somac__msg(msg, n, "empty value");
    errno = 0;
    double v = strtod(text, &end);
    if (end == text)
        return somac__msg(msg, n, "'%s' is not a number", t);
    if (isnan(v) || (isinf(v) && errno != ERANGE))
        return somac__msg(msg, n, "'%s' is not a finite number", t);
    /* the unit: blanks and '*' removed ("N m/rad" == "N*m/rad" == "Nm/rad") */
    char u[32];
    size_t k = 0;
    for (const char *c = end; *c; c++) {
        if (isspace((unsigned char)*c) || *c == '*')
            continue;
        if (k + 1 >= sizeof u)
            return somac__msg(msg, n, "unknown unit in '%s'", t);
        u[k++] = *c;
    }
    u[k] = '\0';
    /* "9e300-5", "1.2.3": a second number glued to the first is no unit */
    if (k && (isdigit((unsigned char)u[0]) || strchr("+-.", u[0])))
        return somac__msg(msg, n, "'%s' is not a number", t);
    somac_sanitize(u, ut, sizeof ut);
    double scale = 1.0;
    if (k) {
        size_t i;
        for (i = 0; i < sizeof units / sizeof units[0]; i++)
            if (!strcmp(units[i].name, u))
                break;
        if (i == sizeof units / sizeof units[0])
            return somac__msg(msg, n, "unknown unit '%s' in '%s'", ut, t);
        if (units[i].q != q) {
            if (q == SOMAC_Q_NUMBER)
                return somac__msg(msg, n, "'%s' has a unit; expected a plain number", t);
            return somac__msg(msg, n, "unit '%s' is %s %s unit; expected %s %s (SI: %s)", ut,
                              somac__article(somac_quantity_name(units[i].q)),
                              somac_quantity_name(units[i].q), somac__article(somac_quantity_name(q)),
                              somac_quantity_name(q), si_name(q));
        }
        scale = units[i].scale;
    }
    /* one range check on the SI value: strtod's overflow (inf) and
     * underflow (0 or subnormal) and the scaling's both land here */
    if (errno == ERANGE && isinf(v)) {
        return somac__msg(msg, n, "'%s' is not a finite number: it overflows the number range "
                          "(%s: |value| <= %g%s%s)", t, somac_quantity_name(q), limits[q],
                          *si_name(q) ? " " : "", si_name(q));
    }
    if (errno == ERANGE && fabs(v) <= DBL_MIN) {
        return somac__msg(msg, n, "'%s' is too small: it underflows the number range "
                          "(a nonzero number must be at least %g)", t, DBL_MIN);
    }
    if (somac__check_magnitude(v * scale, q, text, msg, n))
        return SOMAC_EINVAL;
    *value = v * scale;
    return SOMAC_OK;
}

/* The unit after the number in item, blanks and '*' removed, into u ("" when
 * bare); 0 when item does not start with a number. */
static int item_unit(const char *item, char *u, size_t n)
{
    char *end;
    size_t k = 0;
    strtod(item, &end);
    u[0] = '\0';
    if (end == item)
        return 0;
    for (const char *c = end; *c && k + 1 < n; c++)
        if (!isspace((unsigned char)*c) && *c != '*')
            u[k++] = *c;
    u[k] = '\0';
    return 1;
}

int somac__list_parse(const char *text, somac_quantity q, char sep,
                      const char *const *labels, double *v, int max, int *count,
                      int *si_bare, char *msg, size_t n)
{
    enum { ITEM = 64 };
    char item[SOMAC_MAX_LIST][ITEM], lab[32];
    int cnt = 0;
    if (max > SOMAC_MAX_LIST)
        max = SOMAC_MAX_LIST;
    for (const char *p = text;;) {
        const char *end = strchr(p, sep);
        size_t len = end ? (size_t)(end - p) : strlen(p);
        if (cnt == max)
            return max == 1 ? somac__msg(msg, n, "expected one value, not a list")
                            : somac__msg(msg, n, "more than %d values", max);
        while (len && isspace((unsigned char)*p))
            p++, len--;
        while (len && isspace((unsigned char)p[len - 1]))
            len--;
        if (len >= ITEM) {
            if (labels)
                return somac__msg(msg, n, "%s is too long", labels[cnt]);
            return somac__msg(msg, n, "value %d is too long", cnt + 1);
        }
        memcpy(item[cnt], p, len);
        item[cnt++][len] = '\0';
        if (!end)
            break;
        p = end + 1;
    }
    /* one unit for the whole list: the unit the items that carry one agree on */
    char lu[ITEM] = "", other[ITEM] = "", u[ITEM];
    for (int i = 0; i < cnt; i++)
        if (item_unit(item[i], u, sizeof u) && u[0]) {
            if (!lu[0])
                strcpy(lu, u);
            else if (strcmp(lu, u) && !other[0])
                strcpy(other, u);
        }
    for (int i = 0; i < cnt; i++) {
        char sub[200], withunit[2 * ITEM + 2], t[SOMAC_SANITIZE_MAX];
        const char *it = item[i];
        int bare = item_unit(item[i], u, sizeof u) && !u[0];
        if (labels)
            snprintf(lab, sizeof lab, "%s", labels[i]);
        else
            snprintf(lab, sizeof lab, "value %d", i + 1);
        if (bare && other[0] && strtod(item[i], NULL) != 0.0) {
            char t1[SOMAC_SANITIZE_MAX], t2[SOMAC_SANITIZE_MAX];
            return somac__msg(msg, n, "%s: '%s' has no unit and the others mix '%s' and '%s': "
                              "give it one", lab, somac_sanitize(item[i], t, sizeof t),
                              somac_sanitize(lu, t1, sizeof t1),
                              somac_sanitize(other, t2, sizeof t2));
        }
        if (bare && lu[0] && !other[0]) {
            snprintf(withunit, sizeof withunit, "%.63s %.63s", item[i], lu);
            it = withunit;
        }
        if (somac_parse_quantity(it, q, &v[i], sub, sizeof sub))
            return somac__msg(msg, n, "%s: %s", lab, sub);
        if (si_bare)
            si_bare[i] = bare && !lu[0];
    }
    *count = cnt;
    return SOMAC_OK;
}

int somac_parse_list(const char *text, somac_quantity q, double *v, int max, int *count,
                     int *si_bare, char *msg, size_t n)
{
    return somac__list_parse(text, q, ',', NULL, v, max, count, si_bare, msg, n);
}

int somac_range_parse(const char *text, somac_quantity q, double def_step, double r[3],
                      char *msg, size_t n)
{
    const char *form = def_step > 0 ? "FROM:TO[:STEP]" : "FROM:TO:STEP";
    if (strlen(text) >= 128)
        return somac__msg(msg, n, "range too long");
    int colons = 0;
    for (const char *c = text; *c; c++)
        colons += *c == ':';
    if (colons < 1 || colons > 2 || (colons == 1 && !(def_step > 0)))
        return somac__msg(msg, n, "expected %s", form);
    static const char *const label[3] = {"FROM", "TO", "STEP"};
    double v[3] = {0, 0, def_step};
    int cnt;
    if (somac__list_parse(text, q, ':', label, v, 3, &cnt, NULL, msg, n))
        return SOMAC_EINVAL;
    if (v[0] > v[1]) {
        char t0[SOMAC_SANITIZE_MAX], t1[SOMAC_SANITIZE_MAX], part[2][64];
        const char *c1 = strchr(text, ':'), *c2 = strchr(c1 + 1, ':');
        snprintf(part[0], sizeof part[0], "%.*s", (int)(c1 - text), text);
        snprintf(part[1], sizeof part[1], "%.*s", (int)(c2 ? c2 - c1 - 1 : (long)strlen(c1 + 1)),
                 c1 + 1);
        return somac__msg(msg, n, "FROM (%s) is greater than TO (%s)",
                          somac_sanitize(part[0], t0, sizeof t0),
                          somac_sanitize(part[1], t1, sizeof t1));
    }
    if (!(v[2] > 0.0))
        return somac__msg(msg, n, "STEP must be positive");
    memcpy(r, v, sizeof v);
    return SOMAC_OK;
}
