/* units.c -- numbers with units at the edges: "40 mT" -> 0.04, "90 deg" ->
 * pi/2.  A bare number is SI.  Everything inside the library is SI. */
#include <ctype.h>
#include <errno.h>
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
    }
    return "quantity";
}

static const char *si_name(somac_quantity q)
{
    static const char *si[] = {"", "m", "T", "rad", "N m/rad", "kg", "Pa", "N/m", "px"};
    return si[q];
}

static int fail(char *msg, size_t n, const char *fmt, const char *a, const char *b)
{
    if (msg && n)
        snprintf(msg, n, fmt, a, b);
    return SOMAC_EINVAL;
}

int somac_parse_quantity(const char *text, somac_quantity q, double *value,
                         char *msg, size_t n)
{
    char *end;
    while (isspace((unsigned char)*text))
        text++;
    if (!*text)
        return fail(msg, n, "empty value%s%s", "", "");
    errno = 0;
    double v = strtod(text, &end);
    if (end == text)
        return fail(msg, n, "'%s' is not a number%s", text, "");
    if (!isfinite(v) || errno == ERANGE)
        return fail(msg, n, "'%s' is not a finite number%s", text, "");
    /* the unit: blanks and '*' removed ("N m/rad" == "N*m/rad" == "Nm/rad") */
    char u[32];
    size_t k = 0;
    for (const char *c = end; *c; c++) {
        if (isspace((unsigned char)*c) || *c == '*')
            continue;
        if (k + 1 >= sizeof u)
            return fail(msg, n, "unknown unit in '%s'%s", text, "");
        u[k++] = *c;
    }
    u[k] = '\0';
    if (k == 0) {
        *value = v;
        return SOMAC_OK;
    }
    for (size_t i = 0; i < sizeof units / sizeof units[0]; i++) {
        if (strcmp(units[i].name, u) != 0)
            continue;
        if (units[i].q != q) {
            char m2[160];
            if (q == SOMAC_Q_NUMBER)
                snprintf(m2, sizeof m2, "'%s' has a unit; expected a plain number", text);
            else
                snprintf(m2, sizeof m2, "unit '%s' is a %s unit; expected a %s (SI: %s)",
                         u, somac_quantity_name(units[i].q), somac_quantity_name(q),
                         si_name(q));
            return fail(msg, n, "%s%s", m2, "");
        }
        *value = v * units[i].scale;
        return SOMAC_OK;
    }
    return fail(msg, n, "unknown unit '%s' in '%s'", u, text);
}
