/* arc_math.h -- private to src/model/: the arithmetic of one spring's offset
 * (eq. 1) and of the neighbour interaction (eqs. 4-7) from the sine and
 * cosine of its angle, as inline functions.  chain.c and magnet.c build their
 * functions on them, and equilibrium.c runs them in its own loops (the
 * interaction side by side over the springs), so that every path evaluates
 * the same expressions in the same order and rounds alike. */
#ifndef SOMAC_ARC_MATH_H
#define SOMAC_ARC_MATH_H

#include <math.h>

/* sin and cos of a[0..n-1] into s, c: every spring's trigonometry and the
 * field angle's go through here (somac__arc_eval(), somac__arcs_eval() and
 * the evaluations of equilibrium.c), so that every path rounds alike.  On
 * x86-64 with glibc these are libmvec's vector functions, within 4 ulp of sin
 * and cos (a lane's value does not depend on the others): four angles per
 * call on a CPU with AVX2 (_ZGVdN4v_sin, _ZGVdN4v_cos), else two
 * (_ZGVbN2v_*, the SSE2 vector ABI), instead of one sincos() each; the choice
 * is the CPU's, the same for every caller.  Elsewhere (or with
 * SOMAC_NO_MVEC) sin() and cos().  a, s and c hold SOMAC__SINCOS_PAD(n)
 * doubles: a[n..] is overwritten with a[n-1] (whole vectors, no tail). */
#define SOMAC__SINCOS_PAD(n) (((n) + 3) & ~3)
#if defined(__x86_64__) && defined(__GLIBC__) && defined(__GNUC__) && !defined(SOMAC_NO_MVEC)
#include <immintrin.h>
__m128d _ZGVbN2v_sin(__m128d x);
__m128d _ZGVbN2v_cos(__m128d x);
__attribute__((target("avx2"))) __m256d _ZGVdN4v_sin(__m256d x);
__attribute__((target("avx2"))) __m256d _ZGVdN4v_cos(__m256d x);

__attribute__((target("avx2"), noinline)) static void somac__sincos_avx2(int n,
                                                                         const double *a,
                                                                         double *s, double *c)
{
    for (int i = 0; i < n; i += 4) {
        __m256d x = _mm256_loadu_pd(a + i);
        _mm256_storeu_pd(s + i, _ZGVdN4v_sin(x));
        _mm256_storeu_pd(c + i, _ZGVdN4v_cos(x));
    }
}

static inline void somac__sincos_n(int n, double *a, double *s, double *c)
{
    for (int i = n; i < SOMAC__SINCOS_PAD(n); i++)
        a[i] = a[n - 1];
    if (__builtin_cpu_supports("avx2")) {
        somac__sincos_avx2(n, a, s, c);
        return;
    }
    for (int i = 0; i < n; i += 2) {
        __m128d x = _mm_loadu_pd(a + i);
        _mm_storeu_pd(s + i, _ZGVbN2v_sin(x));
        _mm_storeu_pd(c + i, _ZGVbN2v_cos(x));
    }
}
#else
static inline void somac__sincos_n(int n, double *a, double *s, double *c)
{
    for (int i = 0; i < n; i++) {
        s[i] = sin(a[i]);
        c[i] = cos(a[i]);
    }
}
#endif

/* r_d(a) of eq. (1) and its derivative from a, sin a, cos a; h = l_m / 2 and
 * ls = l_s [m].  With f1 = (1 - cos a)/a and f2 = sin(a)/a, r_n (1 - cos a) =
 * l_s f1 and r_n sin a = l_s f2; near a = 0 the closed forms divide by zero
 * or cancel, so a series is used there. */
static inline void somac__arc_math(double h, double ls, double a, double sa, double ca,
                                   double r[2], double dr[2])
{
    double f1, df1, f2, df2;
    if (fabs(a) < 1e-2) {
        double a2 = a * a;
        f1 = a * (0.5 - a2 / 24.0 * (1.0 - a2 / 30.0 * (1.0 - a2 / 56.0)));
        df1 = 0.5 - a2 / 8.0 + a2 * a2 / 144.0 - a2 * a2 * a2 / 5760.0;
        f2 = 1.0 - a2 / 6.0 * (1.0 - a2 / 20.0 * (1.0 - a2 / 42.0));
        df2 = a * (-1.0 / 3.0 + a2 / 30.0 - a2 * a2 / 840.0);
    } else {
        /* 1 - cos a = sin^2 a / (1 + cos a) has no cancellation for cos a > 0;
         * the four quotients by a as products with one reciprocal (within an
         * ulp of the quotients, and off the critical path: the divisions by
         * a were a chain of three; solve/batch.c's arcs are the same) */
        double omc = ca > 0.0 ? sa * sa / (1.0 + ca) : 1.0 - ca, ia = 1.0 / a;
        f1 = omc * ia;
        f2 = sa * ia;
        df1 = (sa - f1) * ia;
        df2 = (ca - f2) * ia;
    }
    r[0] = -ls * f1 - h * sa;        /* eq. (1), y */
    r[1] = h * (1.0 + ca) + ls * f2; /* eq. (1), z */
    dr[0] = -ls * df1 - h * ca;
    dr[1] = -h * sa + ls * df2;
}

/* Neighbour interaction on magnet n at bending angle a, in the frame of magnet
 * n+1 (whose moment is |m| z).  With r = r_d,n(a) = (ry, rz) (eq. 1), its
 * derivative (dry, drz), n2 = z_n = (-sin a, cos a), P = n2.r, Q = n2 x r,
 * rho = |r| and K = mu0 |m|^2 / (4 pi):
 *   t_in = m_n x B_{n+1}            = K [3 r_z Q / rho^5 + sin a / rho^3]
 *   t_eq = (l_m/2) z_n x f_in,n     = 3 K h [(P n2_y + n2_z Q) / rho^5
 *                                             - 5 r_z P Q / rho^7]
 * (eq. 7 with s_2n - r_d,n = -(l_m/2) z_n).  *dg = d(t_in + t_eq)/da if
 * want_dg. */
static inline void somac__interaction_math(double K, double h, double sa, double ca,
                                           double ry, double rz, double dry, double drz,
                                           double *t_in, double *t_eq, int want_dg,
                                           double *dg)
{
    double ny = -sa, nz = ca, dny = -ca, dnz = -sa;
    double P = ny * ry + nz * rz;
    double Q = ny * rz - nz * ry;
    double dP = dny * ry + ny * dry + dnz * rz + nz * drz;
    double dQ = dny * rz + ny * drz - dnz * ry - nz * dry;
    double i2 = 1.0 / (ry * ry + rz * rz); /* 1/rho^2 */
    double D = ry * dry + rz * drz;        /* rho rho' */
    double i3 = i2 * sqrt(i2), i5 = i3 * i2, i7 = i5 * i2, i9 = i7 * i2;

    double tin = K * (3.0 * rz * Q * i5 + sa * i3);
    double A = P * ny + nz * Q;
    double C = rz * P * Q;
    double teq = 3.0 * K * h * (A * i5 - 5.0 * C * i7);
    *t_in = tin;
    *t_eq = teq;
    if (want_dg) {
        double dtin = K * (3.0 * (drz * Q + rz * dQ) * i5 - 15.0 * rz * Q * D * i7
                           + ca * i3 - 3.0 * sa * D * i5);
        double dA = dP * ny + P * dny + dnz * Q + nz * dQ;
        double dC = drz * P * Q + rz * dP * Q + rz * P * dQ;
        double dteq = 3.0 * K * h * (dA * i5 - 5.0 * A * D * i7
                                     - 5.0 * dC * i7 + 35.0 * C * D * i9);
        *dg = dtin + dteq;
    }
}

#endif
