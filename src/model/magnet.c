/* magnet.c -- point-dipole field, force and torque (paper eqs. 4-7).
 *
 * The 3-D functions serve tests and callers; the planar neighbour interaction
 * somac__interaction() is what the equilibrium uses, written in closed form
 * with its derivative so that the Jacobian is analytic.
 */
#include "model_impl.h"
#include "arc_math.h"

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

/* Neighbour interaction torques of spring n (arc_math.h) from its arc. */
void somac__interaction_arc(const somac *s, const somac__arc *arc, double *t_in,
                            double *t_eq, double *dg)
{
    double tin, teq;
    somac__interaction_math(s->kdip, s->h, arc->sa, arc->ca, arc->r[0], arc->r[1],
                            arc->dr[0], arc->dr[1], &tin, &teq, dg != NULL, dg);
    if (t_in)
        *t_in = tin;
    if (t_eq)
        *t_eq = teq;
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
