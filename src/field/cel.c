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

/* Bulirsch's iteration from the prepared (p, a, b); with K != NULL also K
 * and sigma of somac__agm(kc, m) (below): Bulirsch's em and k are 2^n a_n and
 * 2^n b_n of the AGM of 1 and kc, so the roots are shared. */
static double cel_iter(double kc, double p, double a, double b, double m, double *K,
                       double *sigma)
{
    double k = fabs(kc), e = k, em = 1, f, g, scale = 1;
    double gn = 0.5 / (1 + k), sum = gn * gn, w = 1; /* g_n = c_n / m */
    for (int it = 0; it < 60; it++) {
        f = a;
        a += b / p;
        g = e / p;
        b += f * g;
        b += b;
        p += g;
        g = em;
        em += k;
        if (K) {
            scale += scale; /* em = scale a_n */
            if (it > 0) {   /* c_n = c_{n-1}^2 / (4 a_n) from n = 2 */
                gn = gn * gn * m * scale / (4 * em);
                w += w;
                sum += w * gn * gn;
            }
        }
        if (fabs(g - k) <= g * 1e-9)
            break;
        k = sqrt(e);
        k += k;
        e = k * em;
    }
    if (K) {
        *K = M_PI_2 * scale / em;
        *sigma = sum;
    }
    return M_PI_2 * (b + a * em) / (em * (em + p));
}

double somac__cel(double kc, double p, double a, double b)
{
    if (p > 0) {
        p = sqrt(p);
        b /= p;
    } else {
        double k = fabs(kc), f = k * k, q = 1 - f, g = 1 - p;
        f -= p;
        q *= b - a * p;
        p = sqrt(f / g);
        a = (a - b) / g;
        b = -q / (g * g * p) + a * p;
    }
    return cel_iter(kc, p, a, b, 0, NULL, NULL);
}

/* K(m) and sigma = sum_{n>=1} 2^(n-1) c_n^2 / m^2 by the arithmetic-geometric
 * mean (Abramowitz & Stegun 17.6): a_0 = 1, b_0 = kc, c_0^2 = m, and
 * K = pi / (2 a_N), K - E = K sum_{n>=0} 2^(n-1) c_n^2 = K m (1/2 + m sigma).
 * c_1 = (1 - kc)/2 = m / (2 (1 + kc)) and c_{n+1} = c_n^2 / (4 a_{n+1}) are
 * formed without a difference, so (K - E)/m, E - kc^2 K and the loop's
 * combinations keep full precision for every m in [0, 1).  Once
 * c_{n+1} = (a_n - b_n)/2 <= 1e-9 a_n, a_{n+1} is the mean to (c/a)^2: no
 * further root (quadratic convergence: 2 roots at m = 1e-2, 4 at 0.99). */
void somac__agm(double kc, double m, double *K, double *sigma)
{
    double a = 0.5 * (1 + kc), b = sqrt(kc), g = 0.5 / (1 + kc); /* g_n = c_n / m */
    double sum = g * g, w = 1;
    for (int it = 0; it < 40; it++) {
        double an = 0.5 * (a + b);
        g = g * g * m / (4 * an);
        w += w;
        sum += w * g * g;
        if (g * m <= 1e-9 * an) {
            a = an;
            break;
        }
        b = sqrt(a * b);
        a = an;
    }
    *K = M_PI_2 / a;
    *sigma = sum;
}

/* Two AGMs (somac__agm) in one loop: the two roots of a step are
 * independent, so their latencies overlap (the coil pair's two loops).
 * Each lane stops at its own test and does exactly somac__agm's operations:
 * the results are bit for bit those of two calls. */
void somac__agm2(const double kc[2], const double m[2], double K[2], double sigma[2])
{
    double a[2], b[2], g[2], sum[2], w = 1;
    int live[2] = {1, 1};
    for (int l = 0; l < 2; l++) {
        a[l] = 0.5 * (1 + kc[l]);
        b[l] = sqrt(kc[l]);
        g[l] = 0.5 / (1 + kc[l]);
        sum[l] = g[l] * g[l];
    }
    for (int it = 0; it < 40 && (live[0] | live[1]); it++) {
        w += w;
        for (int l = 0; l < 2; l++) {
            if (!live[l])
                continue;
            double an = 0.5 * (a[l] + b[l]);
            g[l] = g[l] * g[l] * m[l] / (4 * an);
            sum[l] += w * g[l] * g[l];
            if (g[l] * m[l] <= 1e-9 * an)
                live[l] = 0;
            else
                b[l] = sqrt(a[l] * b[l]);
            a[l] = an;
        }
    }
    for (int l = 0; l < 2; l++) {
        K[l] = M_PI_2 / a[l];
        sigma[l] = sum[l];
    }
}

/* cel(kc, p, 1, bb) for p > 0 with K and sigma of the same kc (cel_iter). */
double somac__cel_agm(double kc, double m, double p, double bb, double *K, double *sigma)
{
    p = sqrt(p);
    return cel_iter(kc, p, 1, bb / p, m, K, sigma);
}
