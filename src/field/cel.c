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

/* ------------------------------------------------------------------------ */
/* Many lanes at once: somac__agm_n(), somac__cel_agm_n() (field_impl.h).
 * Every lane does exactly the operations of the one-lane function, in the
 * same order, and stops at its own test (a stopped lane is held by a blend,
 * the others go on): the results are bit for bit those of one call per lane.
 * With AVX2 four lanes share each division and root (the iterations are a
 * chain of them, so one lane at a time waits on their latency); else the
 * one-lane functions (the AGM two lanes at a time, somac__agm2). */
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define SOMAC__AGM_SIMD 1
#endif

#ifdef SOMAC__AGM_SIMD
/* Up to V vectors of four lanes in one loop over the iterations: the
 * vectors' chains are independent, so their latencies overlap too. */
enum { V = 4 };

/* Lanes [l0, l0 + 4 V) of x into vectors, a short block padded with copies of
 * its last lane. */
__attribute__((target("avx2"))) static inline int load_lanes(int n, int l0, const double *x,
                                                            __m256d *v)
{
    int nv = 0;
    for (int q = 0; q < V && l0 + 4 * q < n; q++, nv++) {
        double b[4];
        for (int l = 0; l < 4; l++) {
            int i = l0 + 4 * q + l;
            b[l] = x[i < n ? i : n - 1];
        }
        v[q] = _mm256_loadu_pd(b);
    }
    return nv;
}

__attribute__((target("avx2"))) static void agm_avx2(int n, const double *kc, const double *m,
                                                    double *K, double *sigma)
{
    const __m256d half = _mm256_set1_pd(0.5), one = _mm256_set1_pd(1.0);
    const __m256d four = _mm256_set1_pd(4.0), tol = _mm256_set1_pd(1e-9);
    for (int l0 = 0; l0 < n; l0 += 4 * V) {
        __m256d vk[V], vm[V], a[V], b[V], g[V], sum[V], live[V];
        int nv = load_lanes(n, l0, kc, vk);
        load_lanes(n, l0, m, vm);
        for (int q = 0; q < nv; q++) {
            __m256d opk = _mm256_add_pd(one, vk[q]);
            a[q] = _mm256_mul_pd(half, opk);
            b[q] = _mm256_sqrt_pd(vk[q]);
            g[q] = _mm256_div_pd(half, opk);
            sum[q] = _mm256_mul_pd(g[q], g[q]);
            live[q] = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
        }
        __m256d w = one;
        for (int it = 0; it < 40; it++) {
            w = _mm256_add_pd(w, w);
            int any = 0;
            for (int q = 0; q < nv; q++) {
                __m256d an = _mm256_mul_pd(half, _mm256_add_pd(a[q], b[q]));
                __m256d gn = _mm256_div_pd(_mm256_mul_pd(_mm256_mul_pd(g[q], g[q]), vm[q]),
                                           _mm256_mul_pd(four, an));
                __m256d sn = _mm256_add_pd(sum[q], _mm256_mul_pd(_mm256_mul_pd(w, gn), gn));
                __m256d stop = _mm256_cmp_pd(_mm256_mul_pd(gn, vm[q]), _mm256_mul_pd(tol, an),
                                             _CMP_LE_OQ);
                g[q] = _mm256_blendv_pd(g[q], gn, live[q]);
                sum[q] = _mm256_blendv_pd(sum[q], sn, live[q]);
                __m256d go = _mm256_andnot_pd(stop, live[q]); /* live after this step */
                __m256d bn = _mm256_sqrt_pd(_mm256_mul_pd(a[q], b[q]));
                b[q] = _mm256_blendv_pd(b[q], bn, go);
                a[q] = _mm256_blendv_pd(a[q], an, live[q]);
                live[q] = go;
                any |= _mm256_movemask_pd(go);
            }
            if (!any)
                break;
        }
        for (int q = 0; q < nv; q++) {
            double ab[4], sb[4];
            _mm256_storeu_pd(ab, a[q]);
            _mm256_storeu_pd(sb, sum[q]);
            for (int l = 0; l < 4 && l0 + 4 * q + l < n; l++) {
                K[l0 + 4 * q + l] = M_PI_2 / ab[l];
                sigma[l0 + 4 * q + l] = sb[l];
            }
        }
    }
}

__attribute__((target("avx2"))) static void cel_agm_avx2(int n, const double *kc,
                                                        const double *m, const double *p,
                                                        const double *bb, double *cel,
                                                        double *K, double *sigma)
{
    const __m256d half = _mm256_set1_pd(0.5), one = _mm256_set1_pd(1.0);
    const __m256d four = _mm256_set1_pd(4.0), tol = _mm256_set1_pd(1e-9);
    const __m256d sgn = _mm256_set1_pd(-0.0);
    for (int l0 = 0; l0 < n; l0 += 4 * V) {
        __m256d vm[V], vp[V], a[V], b[V], k[V], e[V], em[V], scale[V], gn[V], sum[V], live[V];
        int nv = load_lanes(n, l0, kc, k);
        load_lanes(n, l0, m, vm);
        load_lanes(n, l0, p, vp);
        load_lanes(n, l0, bb, b);
        for (int q = 0; q < nv; q++) {
            /* somac__cel_agm(): p = sqrt(p), b = bb / p; cel_iter() from a = 1 */
            vp[q] = _mm256_sqrt_pd(vp[q]);
            b[q] = _mm256_div_pd(b[q], vp[q]);
            a[q] = one;
            k[q] = _mm256_andnot_pd(sgn, k[q]);
            e[q] = k[q];
            em[q] = scale[q] = one;
            gn[q] = _mm256_div_pd(half, _mm256_add_pd(one, k[q]));
            sum[q] = _mm256_mul_pd(gn[q], gn[q]);
            live[q] = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
        }
        __m256d w = one;
        for (int it = 0; it < 60; it++) {
            if (it > 0)
                w = _mm256_add_pd(w, w);
            int any = 0;
            for (int q = 0; q < nv; q++) {
                __m256d f = a[q];
                __m256d an = _mm256_add_pd(a[q], _mm256_div_pd(b[q], vp[q]));
                __m256d g = _mm256_div_pd(e[q], vp[q]);
                __m256d bn = _mm256_add_pd(b[q], _mm256_mul_pd(f, g));
                bn = _mm256_add_pd(bn, bn);
                __m256d pn = _mm256_add_pd(vp[q], g);
                g = em[q];
                __m256d emn = _mm256_add_pd(em[q], k[q]);
                __m256d scn = _mm256_add_pd(scale[q], scale[q]);
                __m256d gnn = gn[q], snn = sum[q];
                if (it > 0) {
                    gnn = _mm256_div_pd(
                        _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(gn[q], gn[q]), vm[q]), scn),
                        _mm256_mul_pd(four, emn));
                    snn = _mm256_add_pd(sum[q], _mm256_mul_pd(_mm256_mul_pd(w, gnn), gnn));
                }
                __m256d lv = live[q];
                a[q] = _mm256_blendv_pd(a[q], an, lv);
                b[q] = _mm256_blendv_pd(b[q], bn, lv);
                vp[q] = _mm256_blendv_pd(vp[q], pn, lv);
                em[q] = _mm256_blendv_pd(em[q], emn, lv);
                scale[q] = _mm256_blendv_pd(scale[q], scn, lv);
                gn[q] = _mm256_blendv_pd(gn[q], gnn, lv);
                sum[q] = _mm256_blendv_pd(sum[q], snn, lv);
                __m256d stop = _mm256_cmp_pd(_mm256_andnot_pd(sgn, _mm256_sub_pd(g, k[q])),
                                             _mm256_mul_pd(g, tol), _CMP_LE_OQ);
                lv = live[q] = _mm256_andnot_pd(stop, lv);
                __m256d kn = _mm256_sqrt_pd(e[q]);
                kn = _mm256_add_pd(kn, kn);
                k[q] = _mm256_blendv_pd(k[q], kn, lv);
                e[q] = _mm256_blendv_pd(e[q], _mm256_mul_pd(kn, em[q]), lv);
                any |= _mm256_movemask_pd(lv);
            }
            if (!any)
                break;
        }
        for (int q = 0; q < nv; q++) {
            double ab[4], bbk[4], pbk[4], eb[4], sc[4], sb[4];
            _mm256_storeu_pd(ab, a[q]);
            _mm256_storeu_pd(bbk, b[q]);
            _mm256_storeu_pd(pbk, vp[q]);
            _mm256_storeu_pd(eb, em[q]);
            _mm256_storeu_pd(sc, scale[q]);
            _mm256_storeu_pd(sb, sum[q]);
            for (int l = 0; l < 4 && l0 + 4 * q + l < n; l++) {
                int i = l0 + 4 * q + l;
                K[i] = M_PI_2 * sc[l] / eb[l];
                sigma[i] = sb[l];
                cel[i] = M_PI_2 * (bbk[l] + ab[l] * eb[l]) / (eb[l] * (eb[l] + pbk[l]));
            }
        }
    }
}
#endif

void somac__agm_n(int n, const double *kc, const double *m, double *K, double *sigma)
{
#ifdef SOMAC__AGM_SIMD
    if (n > 1 && __builtin_cpu_supports("avx2")) {
        agm_avx2(n, kc, m, K, sigma);
        return;
    }
#endif
    for (int l = 0; l + 1 < n; l += 2)
        somac__agm2(kc + l, m + l, K + l, sigma + l);
    if (n % 2)
        somac__agm(kc[n - 1], m[n - 1], &K[n - 1], &sigma[n - 1]);
}

void somac__cel_agm_n(int n, const double *kc, const double *m, const double *p,
                      const double *b, double *cel, double *K, double *sigma)
{
#ifdef SOMAC__AGM_SIMD
    if (n > 1 && __builtin_cpu_supports("avx2")) {
        cel_agm_avx2(n, kc, m, p, b, cel, K, sigma);
        return;
    }
#endif
    for (int l = 0; l < n; l++)
        cel[l] = somac__cel_agm(kc[l], m[l], p[l], b[l], &K[l], &sigma[l]);
}
