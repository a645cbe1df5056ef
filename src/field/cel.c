/* cel.c -- Bulirsch's generalised complete elliptic integral
 * (R. Bulirsch, Numer. Math. 13 (1969) 305-315, algorithm "cel"), the form
 * used by Derby & Olbert (2010) for cylinders and by the loop kernel:
 *   cel(kc, p, a, b) = int_0^{pi/2} (a cos^2 t + b sin^2 t)
 *                      / ((cos^2 t + p sin^2 t) sqrt(cos^2 t + kc^2 sin^2 t)) dt.
 * K(k) = cel(kc, 1, 1, 1), E(k) = cel(kc, 1, 1, kc^2) with kc = sqrt(1 - k^2).
 * The iteration converges quadratically; stopping at |g - kc| <= 1e-9 g
 * leaves an error far below double rounding. */
#include <math.h>

#include "field_impl.h"

double somac__cel(double kc, double p, double a, double b)
{
    double k = fabs(kc), e = k, em = 1, f, g, q;
    if (p > 0) {
        p = sqrt(p);
        b /= p;
    } else {
        f = k * k;
        q = 1 - f;
        g = 1 - p;
        f -= p;
        q *= b - a * p;
        p = sqrt(f / g);
        a = (a - b) / g;
        b = -q / (g * g * p) + a * p;
    }
    for (int it = 0; it < 60; it++) {
        f = a;
        a += b / p;
        g = e / p;
        b += f * g;
        b += b;
        p += g;
        g = em;
        em += k;
        if (fabs(g - k) <= g * 1e-9)
            break;
        k = sqrt(e);
        k += k;
        e = k * em;
    }
    return M_PI_2 * (b + a * em) / (em * (em + p));
}
