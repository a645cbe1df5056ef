/* somac/units.h -- quantities with units, at the edges only ("40 mT" -> 0.04 T).
 *
 * Everything inside the library is SI; these parse user text.  No allocation;
 * pure functions, safe from any thread.
 */
#ifndef SOMAC_UNITS_H
#define SOMAC_UNITS_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    SOMAC_Q_NUMBER = 0,  /* dimensionless */
    SOMAC_Q_LENGTH,      /* m; also cm, mm, um */
    SOMAC_Q_FIELD,       /* T; also mT, uT, G */
    SOMAC_Q_ANGLE,       /* rad; also mrad, deg */
    SOMAC_Q_STIFFNESS,   /* N m/rad; also mN m/rad, uN m/rad, N mm/rad */
    SOMAC_Q_MASS,        /* kg; also g, mg */
    SOMAC_Q_MODULUS,     /* Pa; also kPa, MPa, GPa */
    SOMAC_Q_SPRING_RATE, /* N/m; also N/mm */
    SOMAC_Q_PIXEL,       /* px (image coordinates) */
    SOMAC_Q_CURRENT,     /* A; also mA, kA */
    SOMAC_Q_ACCELERATION, /* m/s2; also m/s^2, g0 (9.80665 m/s2) */
    SOMAC_Q_DENSITY      /* kg/m3; also g/cm3 */
} somac_quantity;

const char *somac_quantity_name(somac_quantity q);
/* The SI unit a bare number of quantity q means ("T", "m", "rad", ...). */
const char *somac_quantity_si_unit(somac_quantity q);

/* Parse "40 mT", "2mm", "90 deg", "1.5708" (bare: SI) as quantity q into
 * *value [SI].  On failure returns SOMAC_EINVAL with a one-line message. */
int somac_parse_quantity(const char *text, somac_quantity q, double *value,
                         char *msg, size_t msglen);
/* Every parsed value passes one range check after scaling to SI: |value| at
 * most a plausible limit per quantity (lengths 1e6 m, angles 1e6 rad, moduli
 * 1e15 Pa, spring rates 1e12 N/m, masses 1e9 kg, plain numbers 1e15: "out of
 * range", naming value and limit) and a nonzero |value| at least the
 * smallest normal double ("too small"; an underflow is never "not finite"). */

/* Parse a comma list of quantity q ("0.1, 0.15 mm", "1.28e-5,4.77e-5") into
 * v[0 .. *count), at most max (<= SOMAC_MAX_LIST) items.  One unit for the
 * whole list: a bare item takes the unit the other items carry ("12.7, 47.7,
 * 60.9 uN m/rad" is three stiffnesses in uN m/rad; "1, 2cm, 3cm" three in
 * cm); items may carry their own units; a bare nonzero item in a list whose
 * items carry different units is an error (ambiguous).  Without any unit a
 * bare number is SI.  si_bare (may be NULL; max entries) gets 1 for each
 * item taken as a bare SI number, for "a bare number is SI" hints.
 * Messages read "value K: <why>" (K from 1), or "more than MAX values". */
#define SOMAC_MAX_LIST 256
int somac_parse_list(const char *text, somac_quantity q, double *v, int max, int *count,
                     int *si_bare, char *msg, size_t msglen);

/* Parse a range "FROM:TO:STEP" of quantity q into r = {from, to, step} [SI],
 * with the unit rule of somac_parse_list() ("90:120:10deg" and
 * "90deg:120deg:10deg" are the same range); with def_step > 0, "FROM:TO" is
 * accepted too and takes that step.  FROM must not exceed TO and STEP must be
 * positive.  The one range syntax of the CLI (sweep axes, gamma, spring
 * grids); messages: "expected FROM:TO:STEP", "FROM: <why>", "FROM (a) is
 * greater than TO (b)", "STEP must be positive", "range too long". */
int somac_range_parse(const char *text, somac_quantity q, double def_step, double r[3],
                      char *msg, size_t msglen);

/* Input echoed into a message: at most SOMAC_SANITIZE_CHARS characters, each
 * non-printable byte (and every byte >= 0x80) as \xNN, a backslash as \\,
 * and "..." when cut.  buf needs SOMAC_SANITIZE_MAX bytes; returns buf. */
#define SOMAC_SANITIZE_CHARS 40
#define SOMAC_SANITIZE_MAX (4 * SOMAC_SANITIZE_CHARS + 4)
const char *somac_sanitize(const char *text, char *buf, size_t n);

#ifdef __cplusplus
}
#endif
#endif /* SOMAC_UNITS_H */
