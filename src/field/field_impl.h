/* field_impl.h -- private to src/field/: the source type table, the common
 * object header, the field kernels (local frames) and small helpers. */
#ifndef SOMAC_FIELD_IMPL_H
#define SOMAC_FIELD_IMPL_H

#include <math.h>
#include <stddef.h>
#include <string.h>

#include "util/util_impl.h"
#include "somac/field.h"
#include "field_jac.h"

/* One kind of source.  eval fills all of *v (B, G, dB_dtheta, dB_dtip) or
 * returns SOMAC_FIELD_EINVAL with a message; it must not write to s.
 * eval_dG (may be NULL) does the same at n points and fills dG and have
 * (field_jac.h). */
typedef struct somac__source_type {
    const char *name;
    int (*eval)(const somac_source *s, double theta, const double tip[3],
                const double p[3], somac_field_value *v, char *msg, size_t msglen);
    void (*free)(somac_source *s); /* frees what s owns besides itself; may be NULL */
    int (*eval_dG)(const somac_source *s, double theta, const double tip[3], int n,
                   const double (*p)[3], somac_field_value *v, double (*dG)[5][3][3],
                   int *have, char *msg, size_t msglen);
    /* may be NULL (no conductor or magnet: uniform): the first of the n
     * points p whose ball of radius r [m] meets the source's wires, windings
     * or magnet, 1-based, with what it meets in what (field_jac.h), or 0 */
    int (*contact)(const somac_source *s, double theta, const double tip[3], int n,
                   const double (*p)[3], double r, char *what, size_t len);
} somac__source_type;

/* The first point (1-based) whose ball meets one of parts[0..np-1]
 * (somac__source_contact_n), *part = that part (1-based), or 0. */
int somac__parts_contact(somac_source *const *parts, int np, double theta, const double tip[3],
                         int n, const double (*p)[3], double r, int *part, char *what,
                         size_t len);

/* The distance [m] from local (rho, z) to the rectangle [r0, r1] x [z0, z1]
 * of the meridional plane (0 inside). */
double somac__ring_distance(double rho, double z, double r0, double r1, double z0, double z1);

/* A kernel's "B and G, but no analytic dG at this point". */
#define SOMAC__NO_DG 1

/* The first member of every concrete source. */
struct somac_source {
    const somac__source_type *type;
    somac_tip_dependence tip;
    unsigned long long serial; /* unique over the process's sources (the
                                  evaluation memo's key, source.c) */
};

/* One-line messages: somac__msg() (util/util_impl.h), whose SOMAC_EINVAL is
 * SOMAC_FIELD_EINVAL. */

/* Allocate a zeroed source of size bytes with its type set. */
somac_source *somac__source_alloc(size_t size, const somac__source_type *type,
                                  somac_tip_dependence tip);

static inline int somac__finite3(const double v[3])
{
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

/* Orthonormal frame whose third column is the unit vector along axis;
 * returns 0 if axis is zero or not finite. */
int somac__frame(const double axis[3], double Q[3][3]);

/* Rotate a local (B_l, G_l) by Q: B = Q B_l, G = Q G_l Q^T.  (These small
 * kernels are inline: the sources call them per point.) */
/* somac__frame_out() where e1 = x_hat (an axis in the bending plane, as
 * somac__frame_theta() gives): a turn of the y-z block. */
static inline void somac__frame_out_x(const double Q[3][3], const double Bl[3],
                                      const double Gl[3][3], double B[3], double G[3][3])
{
    double c = Q[1][1], s = Q[2][1], c2 = Q[1][2], s2 = Q[2][2];
    double ty1 = c * Gl[1][1] + c2 * Gl[2][1], ty2 = c * Gl[1][2] + c2 * Gl[2][2];
    double tz1 = s * Gl[1][1] + s2 * Gl[2][1], tz2 = s * Gl[1][2] + s2 * Gl[2][2];
    B[0] = Bl[0];
    B[1] = c * Bl[1] + c2 * Bl[2];
    B[2] = s * Bl[1] + s2 * Bl[2];
    G[0][0] = Gl[0][0];
    G[0][1] = c * Gl[0][1] + c2 * Gl[0][2];
    G[0][2] = s * Gl[0][1] + s2 * Gl[0][2];
    G[1][0] = c * Gl[1][0] + c2 * Gl[2][0];
    G[2][0] = s * Gl[1][0] + s2 * Gl[2][0];
    G[1][1] = ty1 * c + ty2 * c2;
    G[1][2] = ty1 * s + ty2 * s2;
    G[2][1] = tz1 * c + tz2 * c2;
    G[2][2] = tz1 * s + tz2 * s2;
}

static inline void somac__frame_out(const double Q[3][3], const double Bl[3],
                                    const double Gl[3][3], double B[3], double G[3][3])
{
    if (Q[0][0] == 1 && Q[0][1] == 0 && Q[0][2] == 0 && Q[1][0] == 0 && Q[2][0] == 0) {
        somac__frame_out_x(Q, Bl, Gl, B, G);
        return;
    }
    double T[3][3];
    for (int i = 0; i < 3; i++) {
        B[i] = Q[i][0] * Bl[0] + Q[i][1] * Bl[1] + Q[i][2] * Bl[2];
        for (int j = 0; j < 3; j++)
            T[i][j] = Q[i][0] * Gl[0][j] + Q[i][1] * Gl[1][j] + Q[i][2] * Gl[2][j];
    }
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            G[i][j] = T[i][0] * Q[j][0] + T[i][1] * Q[j][1] + T[i][2] * Q[j][2];
}
/* p_l = Q^T (p - c). */
static inline void somac__frame_in(const double Q[3][3], const double c[3], const double p[3],
                                   double pl[3])
{
    double d[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
    for (int j = 0; j < 3; j++)
        pl[j] = Q[0][j] * d[0] + Q[1][j] * d[1] + Q[2][j] * d[2];
}

/* Add v_add to v (all four fields). */
void somac__value_add(somac_field_value *v, const somac_field_value *v_add);

/* dB/dtheta of a source turned rigidly by theta about an axis along +x
 * through c: x_hat x B - G (x_hat x (p - c)). */
static inline void somac__rigid_dtheta(somac_field_value *v, const double p[3],
                                       const double c[3])
{
    double r[3] = {0, -(p[2] - c[2]), p[1] - c[1]}; /* x_hat x (p - c) */
    double xb[3] = {0, -v->B[2], v->B[1]};           /* x_hat x B */
    for (int i = 0; i < 3; i++)
        v->dB_dtheta[i] = xb[i] - (v->G[i][1] * r[1] + v->G[i][2] * r[2]);
}

/* u(theta) = (0, -sin theta, cos theta). */
void somac__u(double theta, double u[3]);
/* The frame somac__frame() gives for the axis sign u(theta) (sign = +-1),
 * from one sincos: e1 = x_hat, e3 = sign u, e2 = e3 x e1; u gets u(theta). */
void somac__frame_theta(double theta, double sign, double Q[3][3], double u[3]);

/* Bulirsch's generalised complete elliptic integral
 * cel(kc, p, a, b) = int_0^{pi/2} (a cos^2 + b sin^2) /
 *                    ((cos^2 + p sin^2) sqrt(cos^2 + kc^2 sin^2)) dphi,
 * kc != 0 (cel.c). */
double somac__cel(double kc, double p, double a, double b);

/* An axisymmetric field (axis z) near a point of local cylindrical (rho, z):
 * with f = B_rho/rho, curl B = 0 and div B = 0 give
 *   G_ab = f delta_ab + x_a x_b q (a, b in x, y), G_az = x_a f_z,
 *   G_zz = -(2 f + rho^2 q),
 * and the third derivatives of the potential, T_abc = dG_ab/dx_c, as the
 * symmetric form (u_t the part of u across the axis, X = (x, y))
 *   T(u,v,w) = q [(X.u)(v.w)_t + (X.v)(u.w)_t + (X.w)(u.v)_t] + r (X.u)(X.v)(X.w)
 *            + f_z [u_z (v.w)_t + ...] + q_z [u_z (X.v)(X.w) + ...]
 *            - (4 q + rho^2 r) [u_z v_z (X.w) + ...] - (2 f_z + rho^2 q_z) u_z v_z w_z
 * (f_zz = -(4 q + rho^2 r) by Laplace's equation). */
typedef struct somac__axi {
    double f;  /* B_rho / rho [T/m] */
    double bz; /* B_z [T] */
    double fz; /* df/dz [T/m^2] */
    double q;  /* (df/drho) / rho [T/m^3] */
    double p2; /* rho^2 q [T/m] */
    double r;  /* (dq/drho) / rho [T/m^5] (third derivatives only) */
    double qz; /* dq/dz [T/m^4] (third derivatives only) */
} somac__axi;

/* Local B, G of a jet at pl. */
static inline void somac__axi_bg(const somac__axi *j, const double pl[3], double B[3],
                                 double G[3][3])
{
    double x = pl[0], y = pl[1];
    B[0] = j->f * x;
    B[1] = j->f * y;
    B[2] = j->bz;
    G[0][0] = j->f + x * x * j->q;
    G[1][1] = j->f + y * y * j->q;
    G[0][1] = G[1][0] = x * y * j->q;
    G[0][2] = G[2][0] = x * j->fz;
    G[1][2] = G[2][1] = y * j->fz;
    G[2][2] = -(2 * j->f + j->p2);
}
/* The in-plane third derivatives in the world frame, t4 = (T_yyy, T_yyz,
 * T_yzz, T_zzz), of a jet at local pl, local frame Q (world = Q local);
 * added to t4. */
void somac__axi_t4(const somac__axi *j, const double pl[3], const double Q[3][3],
                   double t4[4]);
/* The same where the point and world y, z lie in the local y-z plane
 * (pl[0] = 0, Q[1][0] = Q[2][0] = 0: an axis in the bending plane): the jet's
 * local components L = (T_yyy, T_yyz, T_yzz, T_zzz) at local y are added to
 * L (somac__axi_local), and somac__t4_rotate() turns a sum of them into t4. */
static inline void somac__axi_local(const somac__axi *j, double y, double L[4])
{
    double r2 = y * y;
    L[0] += y * (3 * j->q + r2 * j->r);
    L[1] += j->fz + r2 * j->qz;
    L[2] -= y * (4 * j->q + r2 * j->r);
    L[3] -= 2 * j->fz + r2 * j->qz;
}
static inline void somac__t4_rotate(const double L[4], const double Q[3][3], double t4[4])
{
    double y1 = Q[1][1], y2 = Q[1][2], z1 = Q[2][1], z2 = Q[2][2];
    double e[4][3][2] = {{{y1, y2}, {y1, y2}, {y1, y2}}, {{y1, y2}, {y1, y2}, {z1, z2}},
                         {{y1, y2}, {z1, z2}, {z1, z2}}, {{z1, z2}, {z1, z2}, {z1, z2}}};
    for (int k = 0; k < 4; k++) {
        const double *u = e[k][0], *v = e[k][1], *w = e[k][2];
        t4[k] += L[0] * u[0] * v[0] * w[0]
                 + L[1] * (u[0] * v[0] * w[1] + u[0] * v[1] * w[0] + u[1] * v[0] * w[0])
                 + L[2] * (u[0] * v[1] * w[1] + u[1] * v[0] * w[1] + u[1] * v[1] * w[0])
                 + L[3] * u[1] * v[1] * w[1];
    }
}
/* The same for a point dipole of local moment m at local offset r. */
void somac__dipole_t4(const double m[3], const double r[3], const double Q[3][3],
                      double t4[4]);
/* dG (field/field_jac.h) from G and t4 at p: d/dp from t4; d/dtheta of a
 * source turned rigidly by theta about x through c (if c != NULL); d/dtip
 * = -d/dp if translates. */
static inline void somac__dG_fill(const double G[3][3], const double t4[4], const double p[3],
                                  const double *c, int translates, double dG[5][3][3])
{
    /* the x row and column (and the parts not filled) 0: only those */
    for (int k = 0; k < 5; k++) {
        dG[k][0][0] = dG[k][0][1] = dG[k][0][2] = dG[k][1][0] = dG[k][2][0] = 0;
        if ((k == 2 && !c) || (k > 2 && !translates))
            dG[k][1][1] = dG[k][1][2] = dG[k][2][1] = dG[k][2][2] = 0;
    }
    dG[0][1][1] = t4[0];
    dG[0][1][2] = dG[0][2][1] = dG[1][1][1] = t4[1];
    dG[0][2][2] = dG[1][1][2] = dG[1][2][1] = t4[2];
    dG[1][2][2] = t4[3];
    if (c) {
        double ry = -(p[2] - c[2]), rz = p[1] - c[1], d = G[1][1] - G[2][2];
        for (int a = 1; a < 3; a++)
            for (int b = 1; b < 3; b++)
                dG[2][a][b] = -(dG[0][a][b] * ry + dG[1][a][b] * rz);
        dG[2][1][1] -= 2 * G[1][2];
        dG[2][1][2] += d;
        dG[2][2][1] += d;
        dG[2][2][2] += 2 * G[1][2];
    }
    if (translates)
        for (int a = 1; a < 3; a++)
            for (int b = 1; b < 3; b++) {
                dG[3][a][b] = -dG[0][a][b];
                dG[4][a][b] = -dG[1][a][b];
            }
}

/* K(m) and sigma (K - E = K m (1/2 + m sigma)) by the AGM, kc = sqrt(1 - m)
 * (cel.c). */
void somac__agm(double kc, double m, double *K, double *sigma);
/* Two of them at once (their latencies overlap), bit for bit the same. */
void somac__agm2(const double kc[2], const double m[2], double K[2], double sigma[2]);
/* cel(kc, p, 1, b), p > 0, with K and sigma of the same kc in one pass. */
double somac__cel_agm(double kc, double m, double p, double b, double *K, double *sigma);
/* n lanes of somac__agm() and of somac__cel_agm() at once (vectorised; bit
 * for bit the one-lane results). */
void somac__agm_n(int n, const double *kc, const double *m, double *K, double *sigma);
void somac__cel_agm_n(int n, const double *kc, const double *m, const double *p,
                      const double *b, double *cel, double *K, double *sigma);

/* The jet of a one-turn filament loop of radius a [m] carrying I [A],
 * centred at the origin with axis +z, at (rho, z) (loop.c); with third, r
 * and q_z too; *Ar (if not NULL) = A_phi/rho [T].  The caller keeps the
 * point off the wire. */
void somac__loop_axi(double a, double I, double rho, double z, int third, somac__axi *j,
                     double *Ar);
/* The same with K and sigma (somac__agm) of its modulus given in Ks[2]. */
void somac__loop_axi_k(double a, double I, double rho, double z, int third, const double Ks[2],
                       somac__axi *j, double *Ar);
/* n loops of radius a at (rho[l], z[l]), K and sigma in K[l], sg[l]: the
 * jets j[l] and, if Ar != NULL, Ar[l] (vectorised; bit for bit n calls of
 * somac__loop_axi_k). */
void somac__loop_axi_n(double a, double I, int n, const double *rho, const double *z, int third,
                       const double *K, const double *sg, somac__axi *j, double *Ar);
/* Two loops of radius a at (rho, z[0]) and (rho, z[1]), K and sigma in Ks. */
void somac__loop_axi_k2(double a, double I, double rho, const double z[2], int third,
                        const double Ks[2][2], somac__axi j[2]);
/* Its field B [T] and gradient G [T/m] at pl. */
void somac__loop_local_bg(double a, double I, const double pl[3], double B[3],
                          double G[3][3]);

/* Field B [T] and gradient G [T/m] (analytic) of a cylinder of radius a,
 * half length b [m], polarisation J [T] along +z centred at the origin, at
 * pl outside it (cylinder.c). */
void somac__cylinder_local(double J, double a, double b, const double pl[3], double B[3],
                           double G[3][3]);
/* Its jet at pl; with third, r and q_z too where they are well conditioned
 * (rho^2 >= 1e-2 (a^2 + (|z| + b)^2)): returns 1 if they are set, else 0. */
int somac__cylinder_axi(double J, double a, double b, const double pl[3], int third,
                        somac__axi *j);

/* Point dipole m [A m^2] at the origin: B and G at r != 0 (analytic). */
void somac__dipole_bg(const double m[3], const double r[3], double B[3], double G[3][3]);

/* Gauss-Legendre nodes x[] and weights w[] on [-1, 1], n <= 16. */
void somac__gauss_legendre(int n, double *x, double *w);

#endif
