/* chain.c -- magnet poses along the chain (paper eqs. 1-3, 5).
 *
 * Spring n is a constant-length arc l_s with central angle alpha_n, radius
 * r_n = l_s / alpha_n.  The centre of magnet n in the frame of magnet n+1 is
 *   r_d,n = (-r_n (1 - cos a) - (l_m/2) sin a, (l_m/2)(1 + cos a) + r_n sin a)
 * and its frame is rotated by a about +x.  Magnet t+1 is the clamped base.
 */
#include "somac_internal.h"

/* (1 - cos a)/a, sin(a)/a and their derivatives, with series near a = 0
 * where the closed forms divide by zero or cancel. */
static void arc_terms(double a, double *f1, double *df1, double *f2, double *df2)
{
    if (fabs(a) < 1e-2) {
        double a2 = a * a;
        *f1 = a * (0.5 - a2 / 24.0 * (1.0 - a2 / 30.0 * (1.0 - a2 / 56.0)));
        *df1 = 0.5 - a2 / 8.0 + a2 * a2 / 144.0 - a2 * a2 * a2 / 5760.0;
        *f2 = 1.0 - a2 / 6.0 * (1.0 - a2 / 20.0 * (1.0 - a2 / 42.0));
        *df2 = a * (-1.0 / 3.0 + a2 / 30.0 - a2 * a2 / 840.0);
    } else {
        double sa = sin(a), ca = cos(a), sh = sin(0.5 * a);
        *f1 = 2.0 * sh * sh / a;
        *f2 = sa / a;
        *df1 = (sa - *f1) / a;
        *df2 = (ca - *f2) / a;
    }
}

void somac__offset(const somac *s, double a, double r[2], double dr[2])
{
    double f1, df1, f2, df2;
    arc_terms(a, &f1, &df1, &f2, &df2);
    double sa = sin(a), ca = cos(a), h = s->h, ls = s->ls;
    r[0] = -ls * f1 - h * sa;              /* eq. (1), y */
    r[1] = h * (1.0 + ca) + ls * f2;       /* eq. (1), z */
    if (dr) {
        dr[0] = -ls * df1 - h * ca;
        dr[1] = -h * sa + ls * df2;
    }
}

void somac_segment_offset(const somac *s, double a, double yz[2])
{
    somac__offset(s, a, yz, NULL);
}

/* World poses by eq. (5): phi_n = alpha_n + ... + alpha_t and
 * p_n = p_{n+1} + R(phi_{n+1}) r_d,n.  Since d R(phi) v / d phi is v turned by
 * +90 deg, d p_1 / d alpha_k = R(phi_{k+1}) r_d,k' + perp(p_1 - p_k). */
void somac__chain(const somac *s, int t, const double *alpha, double *phi,
                  double (*pos)[2], double (*dp1)[2])
{
    double r[SOMAC__NMAX][2], dr[SOMAC__NMAX][2];
    phi[t] = 0.0;
    pos[t][0] = pos[t][1] = 0.0;
    for (int i = t - 1; i >= 0; i--) {
        double w[2];
        somac__offset(s, alpha[i], r[i], dr[i]);
        somac__rot(phi[i + 1], r[i], w);
        phi[i] = phi[i + 1] + alpha[i];
        pos[i][0] = pos[i + 1][0] + w[0];
        pos[i][1] = pos[i + 1][1] + w[1];
    }
    if (!dp1)
        return;
    for (int k = 0; k < t; k++) {
        double w[2];
        somac__rot(phi[k + 1], dr[k], w);
        dp1[k][0] = w[0] - (pos[0][1] - pos[k][1]);
        dp1[k][1] = w[1] + (pos[0][0] - pos[k][0]);
    }
}
