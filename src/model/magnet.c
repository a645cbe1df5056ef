/* magnet.c -- point-dipole field, force and torque (paper eqs. 4-7).
 *
 * The 3-D functions serve tests and callers; the planar neighbour interaction
 * somac__interaction() is what the equilibrium uses, written in closed form
 * with its derivative so that the Jacobian is analytic.
 */
#include "model_impl.h"

/* B of dipole m at displacement r: mu0/(4 pi r^3) (3 rhat rhat^T - I) m (eq. 4). */
void somac__dipole_field(const double m[3], const double r[3], double B[3])
{
    double r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
    double rn = sqrt(r2);
    double mr = (m[0] * r[0] + m[1] * r[1] + m[2] * r[2]) / rn;
    double k = 1e-7 / (r2 * rn); /* mu0 / (4 pi r^3) */
    for (int i = 0; i < 3; i++)
        B[i] = k * (3.0 * mr * r[i] / rn - m[i]);
}

/* Force on dipole m2 at displacement r from dipole m1: (m2 . grad) B1 (eq. 6),
 * in the closed form 3 mu0/(4 pi r^4) [(m1.u) m2 + (m2.u) m1 + (m1.m2) u
 * - 5 (m1.u)(m2.u) u]. */
void somac__dipole_force(const double m1[3], const double m2[3],
                         const double r[3], double F[3])
{
    double r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
    double rn = sqrt(r2);
    double u[3] = {r[0] / rn, r[1] / rn, r[2] / rn};
    double m1u = m1[0] * u[0] + m1[1] * u[1] + m1[2] * u[2];
    double m2u = m2[0] * u[0] + m2[1] * u[1] + m2[2] * u[2];
    double m12 = m1[0] * m2[0] + m1[1] * m2[1] + m1[2] * m2[2];
    double k = 3e-7 / (r2 * r2);
    for (int i = 0; i < 3; i++)
        F[i] = k * (m1u * m2[i] + m2u * m1[i] + m12 * u[i] - 5.0 * m1u * m2u * u[i]);
}

/* Neighbour interaction on magnet n at bending angle a, in the frame of magnet
 * n+1 (whose moment is |m| z).  With r = r_d,n(a) (eq. 1), n2 = z_n =
 * (-sin a, cos a), P = n2.r, Q = n2 x r, rho = |r| and K = mu0 |m|^2 / (4 pi):
 *   t_in = m_n x B_{n+1}            = K [3 r_z Q / rho^5 + sin a / rho^3]
 *   t_eq = (l_m/2) z_n x f_in,n     = 3 K h [(P n2_y + n2_z Q) / rho^5
 *                                             - 5 r_z P Q / rho^7]
 * (eq. 7 with s_2n - r_d,n = -(l_m/2) z_n).  dg = d(t_in + t_eq)/da. */
void somac__interaction_arc(const somac *s, const somac__arc *arc, double *t_in,
                            double *t_eq, double *dg)
{
    const double *r = arc->r, *dr = arc->dr;
    double sa = arc->sa, ca = arc->ca;
    double ny = -sa, nz = ca, dny = -ca, dnz = -sa;
    double ry = r[0], rz = r[1];
    double P = ny * ry + nz * rz;
    double Q = ny * rz - nz * ry;
    double dP = dny * ry + ny * dr[0] + dnz * rz + nz * dr[1];
    double dQ = dny * rz + ny * dr[1] - dnz * ry - nz * dr[0];
    double i2 = 1.0 / (ry * ry + rz * rz);  /* 1/rho^2 */
    double D = ry * dr[0] + rz * dr[1];      /* rho rho' */
    double i3 = i2 * sqrt(i2), i5 = i3 * i2, i7 = i5 * i2, i9 = i7 * i2;
    double K = s->kdip, h = s->h;

    double tin = K * (3.0 * rz * Q * i5 + sa * i3);
    double A = P * ny + nz * Q;
    double C = rz * P * Q;
    double teq = 3.0 * K * h * (A * i5 - 5.0 * C * i7);
    if (t_in)
        *t_in = tin;
    if (t_eq)
        *t_eq = teq;
    if (dg) {
        double dtin = K * (3.0 * (dr[1] * Q + rz * dQ) * i5 - 15.0 * rz * Q * D * i7
                           + ca * i3 - 3.0 * sa * D * i5);
        double dA = dP * ny + P * dny + dnz * Q + nz * dQ;
        double dC = dr[1] * P * Q + rz * dP * Q + rz * P * dQ;
        double dteq = 3.0 * K * h * (dA * i5 - 5.0 * A * D * i7
                                     - 5.0 * dC * i7 + 35.0 * C * D * i9);
        *dg = dtin + dteq;
    }
}

void somac__interaction(const somac *s, double a, double *t_in, double *t_eq,
                        double *dg)
{
    somac__arc arc;
    somac__arc_eval(s, a, &arc);
    somac__interaction_arc(s, &arc, t_in, t_eq, dg);
}

void somac_interaction(const somac *s, double a, double *t_in, double *t_eq)
{
    somac__interaction(s, a, t_in, t_eq, NULL);
}
