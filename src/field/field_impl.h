/* field_impl.h -- private to src/field/: the source type table, the common
 * object header, the field kernels (local frames) and small helpers. */
#ifndef SOMAC_FIELD_IMPL_H
#define SOMAC_FIELD_IMPL_H

#include <stddef.h>

#include "util/util_impl.h"
#include "somac/field.h"

/* One kind of source.  eval fills all of *v (B, G, dB_dtheta, dB_dtip) or
 * returns SOMAC_FIELD_EINVAL with a message; it must not write to s. */
typedef struct somac__source_type {
    const char *name;
    int (*eval)(const somac_source *s, double theta, const double tip[3],
                const double p[3], somac_field_value *v, char *msg, size_t msglen);
    void (*free)(somac_source *s); /* frees what s owns besides itself; may be NULL */
} somac__source_type;

/* The first member of every concrete source. */
struct somac_source {
    const somac__source_type *type;
    somac_tip_dependence tip;
};

/* One-line messages: somac__msg() (util/util_impl.h), whose SOMAC_EINVAL is
 * SOMAC_FIELD_EINVAL. */

/* Allocate a zeroed source of size bytes with its type set. */
somac_source *somac__source_alloc(size_t size, const somac__source_type *type,
                                  somac_tip_dependence tip);

int somac__finite3(const double v[3]);

/* Orthonormal frame whose third column is the unit vector along axis;
 * returns 0 if axis is zero or not finite. */
int somac__frame(const double axis[3], double Q[3][3]);

/* Rotate a local (B_l, G_l) by Q: B = Q B_l, G = Q G_l Q^T. */
void somac__frame_out(const double Q[3][3], const double Bl[3], const double Gl[3][3],
                      double B[3], double G[3][3]);
/* p_l = Q^T (p - c). */
void somac__frame_in(const double Q[3][3], const double c[3], const double p[3],
                     double pl[3]);

/* Add v_add to v (all four fields). */
void somac__value_add(somac_field_value *v, const somac_field_value *v_add);

/* dB/dtheta of a source turned rigidly by theta about an axis along +x
 * through c: x_hat x B - G (x_hat x (p - c)). */
void somac__rigid_dtheta(somac_field_value *v, const double p[3], const double c[3]);

/* u(theta) = (0, -sin theta, cos theta). */
void somac__u(double theta, double u[3]);

/* Bulirsch's generalised complete elliptic integral
 * cel(kc, p, a, b) = int_0^{pi/2} (a cos^2 + b sin^2) /
 *                    ((cos^2 + p sin^2) sqrt(cos^2 + kc^2 sin^2)) dphi,
 * kc != 0 (cel.c). */
double somac__cel(double kc, double p, double a, double b);

/* Field B [T] and gradient G [T/m] (analytic) of a one-turn filament loop
 * of radius a [m] carrying I [A], centred at the origin with axis +z, at pl
 * (loop.c).  The caller keeps pl off the wire. */
void somac__loop_local_bg(double a, double I, const double pl[3], double B[3],
                          double G[3][3]);
/* Per ampere, for the same loop at cylindrical (rho, z): out[0] = B_rho/rho
 * [T/(A m)], out[1] = B_z [T/A], out[2] = A_phi/rho [T/A] (the vector
 * potential; B_rho = -dA_phi/dz).  All finite on the axis. */
void somac__loop_rz(double a, double rho, double z, double out[3]);
/* Distance [m] from pl to that loop's wire. */
double somac__loop_wire_distance(double a, const double pl[3]);

/* Field B [T] and gradient G [T/m] (analytic) of a cylinder of radius a,
 * half length b [m], polarisation J [T] along +z centred at the origin, at
 * pl outside it (cylinder.c). */
void somac__cylinder_local(double J, double a, double b, const double pl[3], double B[3],
                           double G[3][3]);

/* Point dipole m [A m^2] at the origin: B and G at r != 0 (analytic). */
void somac__dipole_bg(const double m[3], const double r[3], double B[3], double G[3][3]);

/* Gauss-Legendre nodes x[] and weights w[] on [-1, 1], n <= 16. */
void somac__gauss_legendre(int n, double *x, double *w);

#endif
