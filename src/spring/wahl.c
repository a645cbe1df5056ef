/* wahl.c -- helical springs (paper Section V): bending and compression
 * stiffness by Wahl's formulas, a spring maker's checks and the measured-k_c
 * workflow.  Catalogues are catalogue.c; selection for a design is select.c. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "spring_impl.h"

void somac_spring_default(somac_spring *sp)
{
    memset(sp, 0, sizeof *sp);
    sp->E = 200e9;
    sp->nu = 0.3;
}

/* the message for a value that must be positive and finite */
static int not_positive(char *msg, size_t n, const char *what, double v, const char *unit,
                        double scale)
{
    return somac__msg(msg, n, "%s = %g%s%s must be positive and finite", what, v * scale,
                      *unit ? " " : "", unit);
}

int somac_spring_eval(const somac_spring *sp, const somac_design *d,
                      somac_spring_props *out, char *msg, size_t n)
{
    memset(out, 0, sizeof *out);
    if (!isfinite(sp->wire) || !(sp->wire > 0))
        return not_positive(msg, n, "wire diameter", sp->wire, "mm", 1e3);
    if (!isfinite(sp->outer) || !(sp->outer > 0))
        return not_positive(msg, n, "outer diameter", sp->outer, "mm", 1e3);
    if (!isfinite(sp->coils) || !(sp->coils > 0))
        return not_positive(msg, n, "active coils", sp->coils, "", 1);
    if (!isfinite(sp->E) || !(sp->E > 0))
        return not_positive(msg, n, "elastic modulus E", sp->E, "GPa", 1e-9);
    if (!isfinite(sp->nu) || !(sp->nu > -1.0) || !(sp->nu < 0.5)) {
        return somac__msg(msg, n, "Poisson's ratio %g is outside (-1, 0.5)", sp->nu);
    }
    if (sp->wire >= 0.5 * sp->outer) {
        return somac__msg(msg, n, "wire diameter %g mm is too thick for an outer diameter of %g mm "
                          "(the mean coil diameter D = outer - wire must exceed the wire)",
                          sp->wire * 1e3, sp->outer * 1e3);
    }
    /* a spring maker's sizes: far outside them Wahl's formulas over- or
     * underflow (wire 1e-300 mm gives k_b = 0) */
    if (sp->wire < 1e-6 || sp->outer > 1.0 || sp->coils > 1e6 || sp->E > 1e13) {
        return somac__msg(msg, n, "wire %g mm, outer diameter %g mm, %g coils, E = %g GPa: outside "
                          "the sizes of a spring (wire >= 1 um, outer <= 1 m, coils <= 1e6, "
                          "E <= 1e4 GPa)", sp->wire * 1e3, sp->outer * 1e3, sp->coils, sp->E * 1e-9);
    }
    double dw = sp->wire, D = sp->outer - dw, c = sp->coils, E = sp->E;
    double G = E / (2.0 + 2.0 * sp->nu), d4 = dw * dw * dw * dw;
    out->D = D;
    out->G = G;
    out->kb = E * d4 / (32.0 * c * D) / (1.0 + E / (2.0 * G)); /* eq. (16) */
    out->kc = G * d4 / (8.0 * c * D * D * D);
    out->index = D / dw;
    out->solid = c * dw;
    out->index_ok = out->index >= 4.0 && out->index <= 16.0;
    out->fits = out->solid_ok = 1;
    if (d) {
        out->fits = sp->outer <= d->magnet_diameter * (1 + 1e-12);
        out->solid_ok = out->solid < somac_design_spring_length(d);
    }
    return SOMAC_OK;
}

double somac_spring_ekb(double kb_star, double kb)
{
    return fabs(kb_star - kb) / kb;
}

double somac_spring_kb_from_kc(double kc, double D, double E, double nu)
{
    double G = E / (2.0 + 2.0 * nu);
    return E * D * D / (2.0 * (2.0 * G + E)) * kc; /* eq. (16), right */
}

double somac_spring_kc_from_kb(double kb, double D, double E, double nu)
{
    double G = E / (2.0 + 2.0 * nu);
    return kb * 2.0 * (2.0 * G + E) / (E * D * D);
}

int somac_spring_measure(double mass, double g, const double *dl, int n, double *kc,
                         double *kc_sd, char *msg, size_t len)
{
    if (!isfinite(mass) || !(mass > 0) || !isfinite(g) || !(g > 0)) {
        return somac__msg(msg, len, "mass and gravity must be positive");
    }
    if (n < 1) {
        return somac__msg(msg, len, "no length changes given");
    }
    for (int i = 0; i < n; i++)
        if (!isfinite(dl[i]) || !(dl[i] > 0))
            return somac__msg(msg, len, "length change %d (%g mm) must be positive", i + 1,
                              dl[i] * 1e3);
    double *f = malloc(sizeof *f * (size_t)n); /* the trials' m g / dl_i */
    if (!f) {
        somac__msg(msg, len, "out of memory");
        return SOMAC_ENOMEM;
    }
    for (int i = 0; i < n; i++)
        f[i] = mass * g / dl[i];
    double mean, m, sd, unused;
    somac__mean_sd(dl, n, &mean, &unused);
    somac__mean_sd(f, n, &m, &sd);
    free(f);
    double k = mass * g / mean;
    if (!(k <= 1e12) || !isfinite(sd)) { /* the parser's limit on a spring rate */
        return somac__msg(msg, len, "k_c = m g / mean(dl) = %g N/m is out of range (at most 1e12 N/m): "
                          "check the mass (%g kg) and the length changes (mean %g mm)", k, mass,
                          mean * 1e3);
    }
    *kc = k;
    *kc_sd = sd;
    return SOMAC_OK;
}
