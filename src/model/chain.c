/* chain.c -- magnet poses along the chain (paper eqs. 1-3, 5).
 *
 * Spring n is a constant-length arc l_s with central angle alpha_n, radius
 * r_n = l_s / alpha_n.  The centre of magnet n in the frame of magnet n+1 is
 *   r_d,n = (-r_n (1 - cos a) - (l_m/2) sin a, (l_m/2)(1 + cos a) + r_n sin a)
 * and its frame is rotated by a about +x.  Magnet t+1 is the clamped base.
 */
#define _GNU_SOURCE /* sincos() */
#include "model_impl.h"
#include "arc_math.h"

/* r_d(a) and its derivative (arc_math.h) with the sine and cosine: of one
 * angle, and of n (their sines and cosines two at a time). */
void somac__arc_eval(const somac *s, double a, somac__arc *arc)
{
    somac__arcs_eval(s, 1, &a, arc);
}

void somac__arcs_eval(const somac *s, int n, const double *alpha, somac__arc *arc)
{
    enum { B = SOMAC__SINCOS_PAD(SOMAC__NMAX) };
    double a[B], sa[B], ca[B];
    for (int i0 = 0; i0 < n; i0 += B) { /* (n <= SOMAC__NMAX in the model) */
        int m = n - i0 < B ? n - i0 : B;
        for (int i = 0; i < m; i++)
            a[i] = alpha[i0 + i];
        somac__sincos_n(m, a, sa, ca);
        for (int i = 0; i < m; i++) {
            somac__arc *q = &arc[i0 + i];
            q->a = alpha[i0 + i];
            q->sa = sa[i];
            q->ca = ca[i];
            somac__arc_math(s->h, s->ls, q->a, sa[i], ca[i], q->r, q->dr);
        }
    }
}

void somac__offset(const somac *s, double a, double r[2], double dr[2])
{
    somac__arc arc;
    somac__arc_eval(s, a, &arc);
    r[0] = arc.r[0];
    r[1] = arc.r[1];
    if (dr) {
        dr[0] = arc.dr[0];
        dr[1] = arc.dr[1];
    }
}

void somac_segment_offset(const somac *s, double a, double yz[2])
{
    somac__offset(s, a, yz, NULL);
}

/* World poses by eq. (5): phi_n = alpha_n + ... + alpha_t and
 * p_n = p_{n+1} + R(phi_{n+1}) r_d,n, with cos and sin of phi by angle
 * addition.  Since d R(phi) v / d phi is v turned by +90 deg,
 * d p_1 / d alpha_k = R(phi_{k+1}) r_d,k' + perp(p_1 - p_k). */
void somac__chain_arcs(int t, const somac__arc *arc, double *phi, double *cphi,
                       double *sphi, double (*pos)[2], double (*dp1)[2])
{
    double cb[SOMAC__NMAX], sb[SOMAC__NMAX];
    double *c = cphi ? cphi : cb, *sn = sphi ? sphi : sb;
    phi[t] = 0.0;
    c[t] = 1.0;
    sn[t] = 0.0;
    pos[t][0] = pos[t][1] = 0.0;
    /* the running pose in locals (the arrays may alias each other, so read
     * back from them it waited on each store) */
    double cp = 1.0, sp = 0.0, py = 0.0, pz = 0.0, ph = 0.0;
    for (int i = t - 1; i >= 0; i--) {
        const somac__arc *q = &arc[i];
        double r0 = q->r[0], r1 = q->r[1], qc = q->ca, qs = q->sa;
        py = py + cp * r0 - sp * r1;
        pz = pz + sp * r0 + cp * r1;
        ph = ph + q->a;
        double cn = cp * qc - sp * qs, sn_ = sp * qc + cp * qs;
        cp = cn;
        sp = sn_;
        pos[i][0] = py;
        pos[i][1] = pz;
        phi[i] = ph;
        c[i] = cp;
        sn[i] = sp;
    }
    if (!dp1)
        return;
    for (int k = 0; k < t; k++) {
        double ck = c[k + 1], sk = sn[k + 1];
        const double *d = arc[k].dr;
        dp1[k][0] = ck * d[0] - sk * d[1] - (pz - pos[k][1]);
        dp1[k][1] = sk * d[0] + ck * d[1] + (py - pos[k][0]);
    }
}

void somac__chain(const somac *s, int t, const double *alpha, double *phi,
                  double (*pos)[2], double (*dp1)[2])
{
    somac__arc arc[SOMAC__NMAX];
    somac__arcs_eval(s, t, alpha, arc);
    somac__chain_arcs(t, arc, phi, NULL, NULL, pos, dp1);
}

int somac_centreline(const somac *s, const somac_state *st, int per_spring,
                     double (*pts)[2], int max)
{
    int t = st->t, k = 0;
    if (per_spring < 1 || 2 * (t + 1) + t * (per_spring - 1) > max)
        return -1;
    for (int i = 0; i <= t; i++) {
        double zy = -sin(st->phi[i]), zz = cos(st->phi[i]);
        const double *p = st->pos[i];
        pts[k][0] = p[0] + s->h * zy; /* distal end */
        pts[k++][1] = p[1] + s->h * zz;
        pts[k][0] = p[0] - s->h * zy; /* proximal end */
        pts[k++][1] = p[1] - s->h * zz;
        if (i == t)
            break;
        /* spring i+1 in the frame of magnet i+2, from its end at magnet i+1
         * (u = 1) toward magnet i+2 (u = 0), interior points only */
        double a = st->alpha[i], c = cos(st->phi[i + 1]), sn = sin(st->phi[i + 1]);
        for (int j = per_spring - 1; j >= 1; j--) {
            double u = (double)j / per_spring, b = u * a, L = u * s->ls;
            double f1 = fabs(b) < 1e-8 ? 0.5 * b : (1.0 - cos(b)) / b;
            double f2 = fabs(b) < 1e-8 ? 1.0 : sin(b) / b;
            double y = -L * f1, z = s->h + L * f2;
            pts[k][0] = st->pos[i + 1][0] + c * y - sn * z;
            pts[k++][1] = st->pos[i + 1][1] + sn * y + c * z;
        }
    }
    return k;
}
