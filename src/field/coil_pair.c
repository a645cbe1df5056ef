/* coil_pair.c -- the model's coil pair (MODEL.md, "Non-uniform fields"): two
 * coaxial filament loops of radius R, centres c +- (D/2) u(theta), axis
 * u(theta), equal currents scaled so that |B(c)| = strength; the pair turns
 * with theta about c (the paper's turntable).  Also the fit of a pair to a
 * measured on-axis profile. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "field_impl.h"

typedef struct {
    somac_source base;
    double R, D, c[3], I; /* radius, separation [m], centre [m], current [A] */
} pair_src;

/* On-axis field of the pair per ampere at axial distance z from c [T/A]. */
static double pair_axial(double R, double D, double z)
{
    double a = R * R + (z - 0.5 * D) * (z - 0.5 * D), b = R * R + (z + 0.5 * D) * (z + 0.5 * D);
    return 0.5 * SOMAC_MU0 * R * R * (1 / (a * sqrt(a)) + 1 / (b * sqrt(b)));
}

double somac_coil_pair_current(double R, double D, double strength)
{
    return strength / pair_axial(R, D, 0);
}

/* Both loops share the frame Q (axis u(theta), e1 = x_hat): their local
 * points differ only in z, the jets add in that frame and one rotation takes
 * the sum to the world; likewise the third derivatives (dG != NULL).  The n
 * points in blocks: first every point's two moduli, then all their AGMs at
 * once (somac__agm_n: the AGM is a chain of roots and divisions, and
 * the lanes share them), then each point's jets.  Every point's numbers are
 * those of the point alone, bit for bit; an error names the first point on a
 * wire. */
static int pair_points(const pair_src *c, const double Q[3][3], int n, const double (*p)[3],
                       somac_field_value *v, double (*dG)[5][3][3], int *have, char *msg,
                       size_t msglen)
{
    enum { CH = 16 }; /* points per block */
    double a = c->R, tol = 1e-9 * c->R;
    for (int i0 = 0; i0 < n; i0 += CH) {
        int nb = n - i0 < CH ? n - i0 : CH;
        double pl[CH][3], rho[CH], zz[CH][2], kc[2 * CH], mm[2 * CH], KK[2 * CH], SS[2 * CH];
        int planar[CH];
        for (int i = 0; i < nb; i++) {
            somac__frame_in(Q, c->c, p[i0 + i], pl[i]);
            planar[i] = pl[i][0] == 0; /* a point of the bending plane: the 2-D form */
            /* there rho = |y|: sqrt(fl(y^2)) = |y| exactly in binary round-to-nearest
             * (no root on the AGM's critical path) */
            double r = rho[i] = planar[i] ? fabs(pl[i][1])
                                          : sqrt(pl[i][0] * pl[i][0] + pl[i][1] * pl[i][1]);
            zz[i][0] = pl[i][2] + 0.5 * c->D; /* coil 1, coil 2 */
            zz[i][1] = pl[i][2] - 0.5 * c->D;
            /* the modulus as somac__loop_axi_k forms it */
            for (int l = 0; l < 2; l++) {
                double z = zz[i][l];
                if ((r - a) * (r - a) + z * z <= tol * tol)
                    return somac__msg(msg, msglen,
                                      "coil pair: the point (%g, %g, %g) m is on coil %d's wire",
                                      p[i0 + i][0], p[i0 + i][1], p[i0 + i][2], l + 1);
                double u = (a + r) * (a + r) + z * z, al2 = (a - r) * (a - r) + z * z;
                double iu = 1 / u;
                kc[2 * i + l] = sqrt(al2 * iu);
                mm[2 * i + l] = 4 * a * r * iu;
            }
        }
        somac__agm_n(2 * nb, kc, mm, KK, SS);
        /* and all their jets at once (somac__loop_axi_n), then each point's sum */
        double r2[2 * CH];
        somac__axi jet[2 * CH];
        for (int i = 0; i < nb; i++)
            r2[2 * i] = r2[2 * i + 1] = rho[i];
        somac__loop_axi_n(a, c->I, 2 * nb, r2, &zz[0][0], dG != NULL, KK, SS, jet, NULL);
        for (int i = 0; i < nb; i++) {
            double Bl[3] = {0, 0, 0}, Gl[3][3] = {{0}}, t4[4] = {0, 0, 0, 0}, L[4] = {0, 0, 0, 0};
            double (*dg)[3][3] = dG ? dG[i0 + i] : NULL;
            const somac__axi *jj = &jet[2 * i];
            for (int l = 0; l < 2; l++) {
                double q[3] = {pl[i][0], pl[i][1], zz[i][l]}, B[3], G[3][3];
                somac__axi_bg(&jj[l], q, B, G);
                for (int r = 0; r < 3; r++) {
                    Bl[r] += B[r];
                    for (int k = 0; k < 3; k++)
                        Gl[r][k] += G[r][k];
                }
                if (dg && planar[i])
                    somac__axi_local(&jj[l], q[1], L);
                else if (dg)
                    somac__axi_t4(&jj[l], q, Q, t4);
            }
            if (dg && planar[i])
                somac__t4_rotate(L, Q, t4);
            somac_field_value *w = &v[i0 + i]; /* (B, G, dB/dtheta set below) */
            memset(w->dB_dtip, 0, sizeof w->dB_dtip);
            somac__frame_out_x(Q, Bl, Gl, w->B, w->G); /* (Q: somac__frame_theta()'s) */
            somac__rigid_dtheta(w, p[i0 + i], c->c);
            if (dg)
                somac__dG_fill(w->G, t4, p[i0 + i], c->c, 0, dg);
            if (have)
                have[i0 + i] = dg != NULL;
        }
    }
    return SOMAC_FIELD_OK;
}

static int pair_eval(const somac_source *s, double theta, const double tip[3],
                     const double p[3], somac_field_value *v, char *msg, size_t msglen)
{
    (void)tip;
    double Q[3][3], u[3];
    somac__frame_theta(theta, 1, Q, u);
    return pair_points((const pair_src *)s, Q, 1, (const double(*)[3])p, v, NULL, NULL, msg,
                       msglen);
}

static int pair_eval_dG(const somac_source *s, double theta, const double tip[3], int n,
                        const double (*p)[3], somac_field_value *v, double (*dG)[5][3][3],
                        int *have, char *msg, size_t msglen)
{
    (void)tip;
    double Q[3][3], u[3];
    somac__frame_theta(theta, 1, Q, u);
    return pair_points((const pair_src *)s, Q, n, p, v, dG, have, msg, msglen);
}

/* Coil 1 at c - (D/2) u, coil 2 at c + (D/2) u. */
static int pair_contact(const somac_source *s, double theta, const double tip[3], int n,
                        const double (*p)[3], double r, char *what, size_t len)
{
    (void)tip;
    const pair_src *c = (const pair_src *)s;
    double Q[3][3], u[3], pl[3];
    /* every wire point lies |c - w| = sqrt(R^2 + D^2/4) from the centre */
    double rw = sqrt(c->R * c->R + 0.25 * c->D * c->D), lo = fmax(rw - r, 0), hi = rw + r;
    int framed = 0;
    for (int i = 0; i < n; i++) {
        double d[3] = {p[i][0] - c->c[0], p[i][1] - c->c[1], p[i][2] - c->c[2]};
        double d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        if (d2 <= lo * lo || d2 >= hi * hi)
            continue;
        if (!framed++)
            somac__frame_theta(theta, 1, Q, u);
        somac__frame_in(Q, c->c, p[i], pl);
        double rho = sqrt(pl[0] * pl[0] + pl[1] * pl[1]);
        for (int k = 0; k < 2; k++) {
            double z = pl[2] + (k ? -0.5 : 0.5) * c->D;
            if ((rho - c->R) * (rho - c->R) + z * z < r * r) {
                snprintf(what, len, "against coil %d's wire", k + 1);
                return i + 1;
            }
        }
    }
    return 0;
}

static const somac__source_type pair_type = {"coil pair", pair_eval, NULL, pair_eval_dG,
                                             pair_contact};

int somac_source_coil_pair(double R, double D, const double centre[3], double strength,
                           somac_source **out, char *msg, size_t msglen)
{
    *out = NULL;
    if (!(R > 0) || !isfinite(R))
        return somac__msg(msg, msglen, "coil pair: radius must be positive (got %g m)", R);
    if (!(D > 0) || !isfinite(D))
        return somac__msg(msg, msglen, "coil pair: separation must be positive (got %g m)", D);
    if (!centre || !somac__finite3(centre))
        return somac__msg(msg, msglen, "coil pair: centre is missing or not finite");
    if (centre[0] != 0)
        return somac__msg(msg, msglen, "coil pair: centre must lie in the bending plane (x = 0, got %g m)",
                          centre[0]);
    if (!(strength >= 0) || !isfinite(strength))
        return somac__msg(msg, msglen, "coil pair: strength must be >= 0 (got %g T)", strength);
    pair_src *c = (pair_src *)somac__source_alloc(sizeof *c, &pair_type, SOMAC_TIP_NONE);
    if (!c)
        return SOMAC_FIELD_ENOMEM;
    c->R = R;
    c->D = D;
    memcpy(c->c, centre, sizeof c->c);
    c->I = somac_coil_pair_current(R, D, strength);
    *out = &c->base;
    return SOMAC_FIELD_OK;
}

/* Sum of squared residuals of the profile at separation D with the optimal
 * current (B is linear in it); the current in *I. */
static double fit_cost(double R, double D, const double *z, const double *b, int n, double *I)
{
    double ff = 0, fb = 0, bb = 0;
    for (int i = 0; i < n; i++) {
        double f = pair_axial(R, D, z[i]);
        ff += f * f;
        fb += f * b[i];
        bb += b[i] * b[i];
    }
    *I = fb / ff;
    return fmax(bb - fb * fb / ff, 0);
}

/* Golden-section minimum of the fit cost over [lo, hi]. */
static double fit_refine(double R, double lo, double hi, const double *z, const double *b, int n)
{
    const double gr = 0.5 * (sqrt(5.0) - 1);
    double I, x1 = hi - gr * (hi - lo), x2 = lo + gr * (hi - lo);
    double f1 = fit_cost(R, x1, z, b, n, &I), f2 = fit_cost(R, x2, z, b, n, &I);
    for (int it = 0; it < 200 && hi - lo > 1e-13 * hi; it++) {
        if (f1 < f2) {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - gr * (hi - lo);
            f1 = fit_cost(R, x1, z, b, n, &I);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + gr * (hi - lo);
            f2 = fit_cost(R, x2, z, b, n, &I);
        }
    }
    return 0.5 * (lo + hi);
}

/* A symmetric profile can be fitted exactly by a near and a far pair (the
 * ratio B(z)/B(0) first grows with the separation, then falls again): every
 * local minimum of the scan is refined, and among those as good as the best
 * (cost within 1e-12 of sum b^2) the one with the smallest current wins. */
int somac_coil_pair_fit(double R, const double *z, const double *b, int n,
                        double *separation, double *current, double *rms,
                        char *msg, size_t msglen)
{
    if (!(R > 0) || !isfinite(R))
        return somac__msg(msg, msglen, "coil pair fit: radius must be positive (got %g m)", R);
    if (!z || !b || n < 2)
        return somac__msg(msg, msglen, "coil pair fit: needs at least 2 profile points (got %d)", n);
    double bb = 0;
    for (int i = 0; i < n; i++) {
        if (!isfinite(z[i]) || !isfinite(b[i]))
            return somac__msg(msg, msglen, "coil pair fit: profile point %d is not finite", i + 1);
        bb += b[i] * b[i];
    }
    if (!(bb > 0))
        return somac__msg(msg, msglen, "coil pair fit: the profile is zero");
    enum { NS = 400, NMIN = 8 };
    double Dmax = 20 * R, cost[NS + 2], I;
    cost[0] = cost[NS + 1] = INFINITY;
    for (int i = 1; i <= NS; i++)
        cost[i] = fit_cost(R, Dmax * i / NS, z, b, n, &I);
    double cD[NMIN], cc[NMIN], cI[NMIN];
    int nm = 0;
    for (int i = 1; i <= NS && nm < NMIN; i++) {
        if (cost[i] > cost[i - 1] || cost[i] > cost[i + 1])
            continue;
        double D = fit_refine(R, Dmax * (i - 1) / NS, Dmax * (i < NS ? i + 1 : NS) / NS, z, b, n);
        if (!(D > 0))
            continue;
        cD[nm] = D;
        cc[nm] = fit_cost(R, D, z, b, n, &cI[nm]);
        nm++;
    }
    if (!nm)
        return somac__msg(msg, msglen, "coil pair fit: no separation in (0, %g m] fits", Dmax);
    double best = INFINITY;
    for (int k = 0; k < nm; k++)
        best = fmin(best, cc[k]);
    int pick = -1;
    for (int k = 0; k < nm; k++)
        if (cc[k] <= best + 1e-12 * bb && (pick < 0 || fabs(cI[k]) < fabs(cI[pick])))
            pick = k;
    *separation = cD[pick];
    *current = cI[pick];
    if (rms)
        *rms = sqrt(cc[pick] / n);
    return SOMAC_FIELD_OK;
}
