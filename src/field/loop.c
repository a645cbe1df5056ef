/* loop.c -- the circular filament loop (exact, complete elliptic integrals)
 * and the coil source built on it: a filament loop or a thick coil as a
 * Gauss-Legendre quadrature of loops over its winding cross-section.
 *
 * Loop of radius a, current I, at the origin with axis +z; at (rho, z):
 *   u = beta^2 = (a + rho)^2 + z^2, alpha^2 = (a - rho)^2 + z^2,
 *   m = k^2 = 4 a rho / u, kc^2 = 1 - m = alpha^2 / u, C = mu0 I / pi.
 * The textbook form (e.g. Simpson et al., NASA TM 2001)
 *   B_z   = C / (2 alpha^2 beta) [(a^2 - rho^2 - z^2) E + alpha^2 K]
 *   B_rho = C z / (2 alpha^2 beta rho) [(a^2 + rho^2 + z^2) E - alpha^2 K]
 * cancels badly near the axis and far away.  One arithmetic-geometric mean
 * (somac__agm, cel.c) gives K and sigma with K - E = K m (1/2 + m sigma),
 * and with them, without a difference of large terms (D = (K - E)/m):
 *   B_z       = C a / (alpha^2 beta) [(a - rho)(K - D) + (a + rho) kc^2 D],
 *   B_rho/rho = f = 4 mu0 I a^2 z H(m) / (u^2 beta),   H = S / kc^2,
 *   S(m) = [(2 - m) E - 2 (1 - m) K] / (pi m^2) = K [1/2 - (2 - m) sigma] / pi,
 *   A_phi/rho = 8 mu0 I a^2 K sigma / (pi u beta)   (B_rho = -dA_phi/dz).
 * dK/dm = (K - D)/(2 kc^2), dD/dm = T/(2 kc^2 m) with T = pi m S give S' and
 * S''; for m < 1e-2 (near the axis, far away), where those lose digits, the
 * power series S = sum_{n>=2} d_n m^(n-2) (d_n from the series of K and E;
 * d_2 = 3/16).  f, its derivatives in rho and z follow by the chain rule
 * from m(rho, z) and u(rho, z); the gradient and the third derivatives of
 * the potential from those (somac__axi_bg, somac__axi_t4 in source.c; checked
 * in tests/test_field.c against central differences). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "field_impl.h"

/* S(m), S'(m), S''(m) for m = k^2 < 1e-2: S = sum_{n>=2} d_n m^(n-2),
 * d_n = e_n - e_{n-1}/2 - c_n + c_{n-1}, from K = pi/2 sum c_n m^n,
 * E = pi/2 sum e_n m^n, c_n = ((2n-1)!!/(2n)!!)^2, e_n = -c_n/(2n-1).
 * Terms to n = 12: the next is below 1e-20 relative. */
static void s_series(double m, double *S, double *Sm, double *Smm)
{
    double s = 1, c_prev = 1, e_prev = 1, sum = 0, d1 = 0, d2 = 0, mp = 1, mq = 0, mr = 0;
    for (int n = 1; n <= 12; n++) {
        s *= (2.0 * n - 1) / (2.0 * n);
        double c = s * s, e = -c / (2.0 * n - 1);
        if (n >= 2) {
            double d = e - 0.5 * e_prev - c + c_prev;
            sum += d * mp;
            d1 += (n - 2) * d * mq;
            d2 += (n - 2) * (n - 3) * d * mr;
            mr = mq;
            mq = mp;
            mp *= m;
        }
        c_prev = c;
        e_prev = e;
    }
    *S = sum;
    *Sm = d1;
    *Smm = d2;
}

/* B0(z) = mu0 I a^2 / (2 s^(3/2)), s = a^2 + z^2, and its z-derivatives
 * Bn[0..7]: d^n/dz^n s^(-3/2) = n! (-1)^n s^(-3/2 - n/2) C_n^(3/2)(z / sqrt s)
 * (the generating function of the Gegenbauer polynomials). */
static void axis_derivs(double a, double I, double z, double Bn[8])
{
    double s = a * a + z * z, rs = sqrt(s), x = z / rs, C[8];
    C[0] = 1;
    C[1] = 3 * x;
    for (int n = 2; n < 8; n++)
        C[n] = (2 * x * (n + 0.5) * C[n - 1] - (n + 1) * C[n - 2]) / n;
    double k = 0.5 * SOMAC_MU0 * I * a * a / (s * rs);
    for (int n = 0; n < 8; n++) {
        Bn[n] = k * C[n];
        k *= -(n + 1) / rs;
    }
}

/* The loop's jet (somac__axi) at (rho, z); *Ar (if not NULL) = A_phi/rho.
 * Near the axis (rho < 1e-3 sqrt(a^2 + z^2)), where q = f_rho/rho and
 * r = q_rho/rho would lose digits, the expansion of B in rho about the axis
 * (Bn the z-derivatives of the on-axis field):
 *   q = B3/8 - rho^2 B5/96,  f_z = -B2/2 + rho^2 B4/16,
 *   r = -B5/48 + rho^2 B7/768,  q_z = B4/8 - rho^2 B6/96
 * (next terms ~1e-12 relative). */
void somac__loop_axi(double a, double I, double rho, double z, int third, somac__axi *j,
                     double *Ar)
{
    somac__loop_axi_k(a, I, rho, z, third, NULL, j, Ar);
}

/* (always inlined: in somac__loop_axi_k2 the two copies interleave) */
static inline __attribute__((always_inline)) void
loop_axi_k(double a, double I, double rho, double z, int third, const double Ks[2], somac__axi *j,
           double *Ar)
{
    double u = (a + rho) * (a + rho) + z * z, al2 = (a - rho) * (a - rho) + z * z;
    double iu = 1 / u, be = sqrt(u), kc2 = al2 * iu, ikc2 = u / al2;
    double m = 4 * a * rho * iu, K, sg;
    if (Ks) {
        K = Ks[0];
        sg = Ks[1];
    } else {
        somac__agm(sqrt(kc2), m, &K, &sg);
    }
    double D = K * (0.5 + m * sg), KmD = K * (0.5 - m * sg), Tq = K * (0.5 - (2 - m) * sg);
    double S, Sm, Smm = 0;
    if (m < 1e-2) {
        s_series(m, &S, &Sm, &Smm);
    } else { /* Tq = T/m; T' = 3D/2 - T/m, T'' = 3T/(4 kc^2 m) - 3D/(2m) + 2T/m^2 */
        double im = 1 / m, Tm = 1.5 * D - Tq;
        S = Tq * (1 / M_PI);
        Sm = (Tm - Tq) * im * (1 / M_PI);
        if (third) {
            double Tmm = 0.75 * Tq * ikc2 + (2 * Tq - 1.5 * D) * im;
            Smm = (Tmm + 2 * (Tq - Tm) * im) * im * (1 / M_PI);
        }
    }
    double H = S * ikc2, Hm = (Sm + H) * ikc2, ibe = 1 / be;
    double A = iu * iu * ibe, A1 = -2.5 * A * iu, K0 = 4 * SOMAC_MU0 * I * a * a;
    double ur = 2 * (a + rho), uz = 2 * z, g2 = a * a - rho * rho + z * z, iu2 = iu * iu;
    double mr = 4 * a * g2 * iu2, mz = -8 * a * rho * z * iu2;
    double P = A * H, Pr = A1 * ur * H + A * Hm * mr, Pz = A1 * uz * H + A * Hm * mz;
    j->f = K0 * z * P;
    j->fz = K0 * (P + z * Pz);
    j->bz = SOMAC_MU0 * I * (1 / M_PI) * a * ikc2 * iu * ibe
            * ((a - rho) * KmD + (a + rho) * kc2 * D); /* C a / (alpha^2 beta) [...] */
    if (Ar)
        *Ar = 8 * SOMAC_MU0 * I * (1 / M_PI) * a * a * K * sg * iu * ibe;
    j->r = j->qz = 0;
    double r2 = rho * rho;
    if (r2 < 1e-6 * (a * a + z * z)) {
        double Bn[8];
        axis_derivs(a, I, z, Bn);
        j->q = Bn[3] / 8 - r2 * Bn[5] / 96;
        j->fz = -Bn[2] / 2 + r2 * Bn[4] / 16;
        if (third) {
            j->r = -Bn[5] / 48 + r2 * Bn[7] / 768;
            j->qz = Bn[4] / 8 - r2 * Bn[6] / 96;
        }
    } else {
        double irho = 1 / rho;
        j->q = K0 * z * Pr * irho;
        if (third) {
            double Hmm = (Smm + 2 * Hm) * ikc2, A2 = 8.75 * A * iu2, iu3 = iu2 * iu;
            double mrr = -8 * a * (rho * u + 2 * (a + rho) * g2) * iu3;
            double mrz = 8 * a * z * (-a * a + 2 * a * rho + 3 * r2 - z * z) * iu3;
            double Prr = A2 * ur * ur * H + A1 * (2 * H + 2 * ur * Hm * mr)
                         + A * (Hmm * mr * mr + Hm * mrr);
            double Prz = A2 * ur * uz * H + A1 * (ur * Hm * mz + uz * Hm * mr)
                         + A * (Hmm * mr * mz + Hm * mrz);
            j->r = (K0 * z * Prr - j->q) * irho * irho;
            j->qz = K0 * (Pr + z * Prz) * irho;
        }
    }
    j->p2 = r2 * j->q;
}

void somac__loop_axi_k(double a, double I, double rho, double z, int third, const double Ks[2],
                       somac__axi *j, double *Ar)
{
    loop_axi_k(a, I, rho, z, third, Ks, j, Ar);
}

/* Two loops of radius a at the same rho, axial offsets z[0], z[1] (the coil
 * pair): one function, so the two independent kernels can be interleaved. */
void somac__loop_axi_k2(double a, double I, double rho, const double z[2], int third,
                        const double Ks[2][2], somac__axi j[2])
{
    loop_axi_k(a, I, rho, z[0], third, Ks[0], &j[0], NULL);
    loop_axi_k(a, I, rho, z[1], third, Ks[1], &j[1], NULL);
}

/* n loops of radius a and current I at (rho[l], z[l]) with K and sigma
 * (K[l], sg[l]) given: jets j[l], Ar[l] (if Ar != NULL).  With AVX2 four lanes
 * per instruction (the jet is a chain of divisions and products): every
 * lane does loop_axi_k()'s operations in its order, so the numbers are its,
 * bit for bit; a lane near the axis or with m < 1e-2 (loop_axi_k()'s other
 * branches) is redone by loop_axi_k() itself. */
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
__attribute__((target("avx2"))) static void loop_axi_avx2(double a, double I, int n,
                                                         const double *rho, const double *z,
                                                         int third, const double *K,
                                                         const double *sg, somac__axi *j,
                                                         double *Ar)
{
#define V(x) _mm256_set1_pd(x)
#define ADD _mm256_add_pd
#define SUB _mm256_sub_pd
#define MUL _mm256_mul_pd
#define DIV _mm256_div_pd
    const __m256d va = V(a), one = V(1.0), half = V(0.5), ipi = V(1 / M_PI), two = V(2.0);
    const __m256d a4 = V(4 * a), K0 = V(4 * SOMAC_MU0 * I * a * a), am8 = V(-8 * a), a8 = V(8 * a);
    const __m256d c1 = V(SOMAC_MU0 * I * (1 / M_PI) * a);
    const __m256d c2 = V(8 * SOMAC_MU0 * I * (1 / M_PI) * a * a);
    const __m256d aa = V(a * a), maa = V(-a * a), a2 = V(2 * a);
    for (int l0 = 0; l0 < n; l0 += 4) {
        double rb[4], zb[4], kb[4], sb[4];
        for (int l = 0; l < 4; l++) {
            int i = l0 + l < n ? l0 + l : n - 1;
            rb[l] = rho[i];
            zb[l] = z[i];
            kb[l] = K[i];
            sb[l] = sg[i];
        }
        __m256d r = _mm256_loadu_pd(rb), vz = _mm256_loadu_pd(zb);
        __m256d vK = _mm256_loadu_pd(kb), vs = _mm256_loadu_pd(sb);
        __m256d apr = ADD(va, r), amr = SUB(va, r), zz = MUL(vz, vz);
        __m256d u = ADD(MUL(apr, apr), zz), al2 = ADD(MUL(amr, amr), zz);
        __m256d iu = DIV(one, u), be = _mm256_sqrt_pd(u), kc2 = MUL(al2, iu), ikc2 = DIV(u, al2);
        __m256d m = MUL(MUL(a4, r), iu);
        __m256d msg = MUL(m, vs);
        __m256d D = MUL(vK, ADD(half, msg)), KmD = MUL(vK, SUB(half, msg));
        __m256d Tq = MUL(vK, SUB(half, MUL(SUB(two, m), vs)));
        __m256d im = DIV(one, m), Tm = SUB(MUL(V(1.5), D), Tq);
        __m256d S = MUL(Tq, ipi), Sm = MUL(MUL(SUB(Tm, Tq), im), ipi), Smm = V(0.0);
        if (third) {
            __m256d Tmm = ADD(MUL(MUL(V(0.75), Tq), ikc2), MUL(SUB(MUL(two, Tq), MUL(V(1.5), D)), im));
            Smm = MUL(MUL(ADD(Tmm, MUL(MUL(two, SUB(Tq, Tm)), im)), im), ipi);
        }
        __m256d H = MUL(S, ikc2), Hm = MUL(ADD(Sm, H), ikc2), ibe = DIV(one, be);
        __m256d A = MUL(MUL(iu, iu), ibe), A1 = MUL(MUL(V(-2.5), A), iu);
        __m256d ur = MUL(two, apr), uz = MUL(two, vz);
        __m256d g2 = ADD(SUB(aa, MUL(r, r)), zz), iu2 = MUL(iu, iu);
        __m256d mr = MUL(MUL(a4, g2), iu2), mz = MUL(MUL(MUL(am8, r), vz), iu2);
        __m256d P = MUL(A, H);
        __m256d Pr = ADD(MUL(MUL(A1, ur), H), MUL(MUL(A, Hm), mr));
        __m256d Pz = ADD(MUL(MUL(A1, uz), H), MUL(MUL(A, Hm), mz));
        __m256d K0z = MUL(K0, vz);
        __m256d f = MUL(K0z, P), fz = MUL(K0, ADD(P, MUL(vz, Pz)));
        __m256d bz = MUL(MUL(MUL(MUL(c1, ikc2), iu), ibe),
                         ADD(MUL(amr, KmD), MUL(MUL(apr, kc2), D)));
        __m256d arv = MUL(MUL(MUL(MUL(c2, vK), vs), iu), ibe);
        __m256d r2 = MUL(r, r), irho = DIV(one, r);
        __m256d q = MUL(MUL(K0z, Pr), irho), rr = V(0.0), qz = V(0.0);
        if (third) {
            __m256d Hmm = MUL(ADD(Smm, MUL(two, Hm)), ikc2), A2 = MUL(MUL(V(8.75), A), iu2);
            __m256d iu3 = MUL(iu2, iu);
            __m256d mrr = MUL(MUL(am8, ADD(MUL(r, u), MUL(MUL(two, apr), g2))), iu3);
            __m256d mrz = MUL(MUL(MUL(a8, vz),
                                  SUB(ADD(ADD(maa, MUL(a2, r)), MUL(V(3.0), r2)), zz)),
                              iu3);
            __m256d Prr = ADD(ADD(MUL(MUL(MUL(A2, ur), ur), H),
                                  MUL(A1, ADD(MUL(two, H), MUL(MUL(MUL(two, ur), Hm), mr)))),
                              MUL(A, ADD(MUL(MUL(Hmm, mr), mr), MUL(Hm, mrr))));
            __m256d Prz = ADD(ADD(MUL(MUL(MUL(A2, ur), uz), H),
                                  MUL(A1, ADD(MUL(MUL(ur, Hm), mz), MUL(MUL(uz, Hm), mr)))),
                              MUL(A, ADD(MUL(MUL(Hmm, mr), mz), MUL(Hm, mrz))));
            rr = MUL(MUL(SUB(MUL(K0z, Prr), q), irho), irho);
            qz = MUL(MUL(K0, ADD(Pr, MUL(vz, Prz))), irho);
        }
        __m256d p2 = MUL(r2, q);
        double of[4], obz[4], ofz[4], oq[4], op2[4], orr[4], oqz[4], oar[4], om[4], or2[4];
        _mm256_storeu_pd(of, f);
        _mm256_storeu_pd(obz, bz);
        _mm256_storeu_pd(ofz, fz);
        _mm256_storeu_pd(oq, q);
        _mm256_storeu_pd(op2, p2);
        _mm256_storeu_pd(orr, rr);
        _mm256_storeu_pd(oqz, qz);
        _mm256_storeu_pd(oar, arv);
        _mm256_storeu_pd(om, m);
        _mm256_storeu_pd(or2, r2);
        for (int l = 0; l < 4 && l0 + l < n; l++) {
            int i = l0 + l;
            if (om[l] < 1e-2 || or2[l] < 1e-6 * (a * a + z[i] * z[i])) { /* the other branches */
                double Ks[2] = {K[i], sg[i]};
                loop_axi_k(a, I, rho[i], z[i], third, Ks, &j[i], Ar ? &Ar[i] : NULL);
                continue;
            }
            j[i].f = of[l];
            j[i].bz = obz[l];
            j[i].fz = ofz[l];
            j[i].q = oq[l];
            j[i].p2 = op2[l];
            j[i].r = orr[l];
            j[i].qz = oqz[l];
            if (Ar)
                Ar[i] = oar[l];
        }
    }
#undef V
#undef ADD
#undef SUB
#undef MUL
#undef DIV
}
#define SOMAC__LOOP_SIMD 1
#endif

void somac__loop_axi_n(double a, double I, int n, const double *rho, const double *z, int third,
                       const double *K, const double *sg, somac__axi *j, double *Ar)
{
#ifdef SOMAC__LOOP_SIMD
    if (n > 1 && __builtin_cpu_supports("avx2")) {
        loop_axi_avx2(a, I, n, rho, z, third, K, sg, j, Ar);
        return;
    }
#endif
    for (int l = 0; l < n; l++) {
        double Ks[2] = {K[l], sg[l]};
        loop_axi_k(a, I, rho[l], z[l], third, Ks, &j[l], Ar ? &Ar[l] : NULL);
    }
}

void somac__loop_local_bg(double a, double I, const double pl[3], double B[3],
                          double G[3][3])
{
    somac__axi j;
    somac__loop_axi(a, I, sqrt(pl[0] * pl[0] + pl[1] * pl[1]), pl[2], 0, &j, NULL);
    somac__axi_bg(&j, pl, B, G);
}

/* ------------------------------------------------------------------------ */
/* Coil source                                                               */

#define MAX_NODES 16

typedef struct {
    somac_source base;
    somac_coil c;
    double Q[3][3];     /* local frame, third column = axis */
    int n;              /* quadrature loops */
    double *r, *dz, *I; /* per loop: radius [m], axial offset [m], amp-turns [A] */
} coil_src;

static int coil_eval_any(const somac_source *s, double theta, const double tip[3],
                         const double p[3], somac_field_value *v, double dG[5][3][3],
                         char *msg, size_t msglen)
{
    (void)theta;
    (void)tip;
    const coil_src *c = (const coil_src *)s;
    double pl[3];
    somac__frame_in(c->Q, c->c.centre, p, pl);
    double rho = sqrt(pl[0] * pl[0] + pl[1] * pl[1]);
    double dr = fmax(fmax(c->c.r_inner - rho, rho - c->c.r_outer), 0);
    double dz = fmax(fabs(pl[2]) - 0.5 * c->c.length, 0);
    if (hypot(dr, dz) <= 1e-9 * c->c.r_outer)
        return somac__msg(msg, msglen, "%s: the point (%g, %g, %g) m is %s",
                          s->type->name, p[0], p[1], p[2],
                          c->n == 1 ? "on the loop's wire" : "inside the coil's winding");
    double Bl[3] = {0, 0, 0}, Gl[3][3] = {{0}}, t4[4] = {0, 0, 0, 0};
    for (int k = 0; k < c->n; k++) {
        double q[3] = {pl[0], pl[1], pl[2] - c->dz[k]}, b[3], g[3][3];
        somac__axi j;
        somac__loop_axi(c->r[k], c->I[k], rho, q[2], dG != NULL, &j, NULL);
        somac__axi_bg(&j, q, b, g);
        if (dG)
            somac__axi_t4(&j, q, c->Q, t4);
        for (int i = 0; i < 3; i++) {
            Bl[i] += b[i];
            for (int l = 0; l < 3; l++)
                Gl[i][l] += g[i][l];
        }
    }
    memset(v, 0, sizeof *v);
    somac__frame_out(c->Q, Bl, Gl, v->B, v->G);
    if (dG)
        somac__dG_fill(v->G, t4, p, NULL, 0, dG);
    return SOMAC_FIELD_OK;
}

static int coil_eval(const somac_source *s, double theta, const double tip[3],
                     const double p[3], somac_field_value *v, char *msg, size_t msglen)
{
    return coil_eval_any(s, theta, tip, p, v, NULL, msg, msglen);
}

static int coil_eval_dG(const somac_source *s, double theta, const double tip[3], int n,
                        const double (*p)[3], somac_field_value *v, double (*dG)[5][3][3],
                        int *have, char *msg, size_t msglen)
{
    for (int i = 0; i < n; i++) {
        int rc = coil_eval_any(s, theta, tip, p[i], &v[i], dG ? dG[i] : NULL, msg, msglen);
        if (rc)
            return rc;
        if (have)
            have[i] = dG != NULL;
    }
    return SOMAC_FIELD_OK;
}

static void coil_free(somac_source *s)
{
    free(((coil_src *)s)->r);
}

static int coil_contact(const somac_source *s, double theta, const double tip[3], int n,
                        const double (*p)[3], double r, char *what, size_t len)
{
    (void)theta;
    (void)tip;
    const coil_src *c = (const coil_src *)s;
    double pl[3], h = 0.5 * c->c.length;
    for (int i = 0; i < n; i++) {
        somac__frame_in(c->Q, c->c.centre, p[i], pl);
        double d = somac__ring_distance(sqrt(pl[0] * pl[0] + pl[1] * pl[1]), pl[2],
                                        c->c.r_inner, c->c.r_outer, -h, h);
        if (d < r) {
            snprintf(what, len, "%s",
                     c->n == 1 ? "against the coil's wire" : "inside the coil's winding");
            return i + 1;
        }
    }
    return 0;
}

static const somac__source_type coil_type = {"coil", coil_eval, coil_free, coil_eval_dG,
                                             coil_contact};

void somac_coil_loop(somac_coil *c, const double centre[3], const double axis[3],
                     double radius, double current)
{
    memset(c, 0, sizeof *c);
    memcpy(c->centre, centre, sizeof c->centre);
    memcpy(c->axis, axis, sizeof c->axis);
    c->r_inner = c->r_outer = radius;
    c->turns = 1;
    c->current = current;
}

/* Check c; on success its frame in Q. */
static int coil_check(const somac_coil *c, double Q[3][3], char *msg, size_t msglen)
{
    if (!c)
        return somac__msg(msg, msglen, "coil: missing");
    if (!somac__finite3(c->centre))
        return somac__msg(msg, msglen, "coil: centre is not finite");
    if (!somac__frame(c->axis, Q))
        return somac__msg(msg, msglen, "coil: axis must be a finite non-zero vector");
    if (!(c->r_inner > 0) || !isfinite(c->r_inner))
        return somac__msg(msg, msglen, "coil: radius must be positive (got %g m)", c->r_inner);
    if (!(c->r_outer >= c->r_inner) || !isfinite(c->r_outer))
        return somac__msg(msg, msglen, "coil: outer radius %g m is below the inner radius %g m",
                          c->r_outer, c->r_inner);
    if (!(c->length >= 0) || !isfinite(c->length))
        return somac__msg(msg, msglen, "coil: length must be >= 0 (got %g m)", c->length);
    if (!(c->turns > 0) || !isfinite(c->turns))
        return somac__msg(msg, msglen, "coil: turns must be positive (got %g)", c->turns);
    if (!isfinite(c->current))
        return somac__msg(msg, msglen, "coil: current is not finite");
    if (c->n_radial < 0 || c->n_radial > MAX_NODES || c->n_axial < 0 || c->n_axial > MAX_NODES)
        return somac__msg(msg, msglen, "coil: quadrature nodes must be 0..%d", MAX_NODES);
    return SOMAC_FIELD_OK;
}

int somac_source_coil(const somac_coil *spec, somac_source **out, char *msg, size_t msglen)
{
    double Q[3][3];
    *out = NULL;
    int rc = coil_check(spec, Q, msg, msglen);
    if (rc)
        return rc;
    int nr = spec->r_outer > spec->r_inner ? (spec->n_radial ? spec->n_radial : 6) : 1;
    int nz = spec->length > 0 ? (spec->n_axial ? spec->n_axial : 6) : 1;
    coil_src *c = (coil_src *)somac__source_alloc(sizeof *c, &coil_type, SOMAC_TIP_NONE);
    double *buf = malloc(3 * sizeof(double) * (size_t)(nr * nz));
    if (!c || !buf) {
        free(c);
        free(buf);
        return SOMAC_FIELD_ENOMEM;
    }
    c->c = *spec;
    memcpy(c->Q, Q, sizeof Q);
    c->n = nr * nz;
    c->r = buf;
    c->dz = buf + c->n;
    c->I = buf + 2 * c->n;
    double xr[MAX_NODES], wr[MAX_NODES], xz[MAX_NODES], wz[MAX_NODES];
    somac__gauss_legendre(nr, xr, wr);
    somac__gauss_legendre(nz, xz, wz);
    double rm = 0.5 * (spec->r_inner + spec->r_outer), rh = 0.5 * (spec->r_outer - spec->r_inner);
    double NI = spec->turns * spec->current;
    for (int i = 0; i < nr; i++)
        for (int j = 0; j < nz; j++) {
            int k = i * nz + j;
            c->r[k] = rm + rh * xr[i];
            c->dz[k] = 0.5 * spec->length * xz[j];
            c->I[k] = NI * 0.25 * wr[i] * wz[j]; /* weights sum to 2 per axis */
        }
    *out = &c->base;
    return SOMAC_FIELD_OK;
}
