/* source.c -- what every source shares: evaluation through the type table,
 * name, tip dependence, free; messages, frames, Gauss-Legendre nodes. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "field_impl.h"

_Static_assert((int)SOMAC_FIELD_EINVAL == (int)SOMAC_EINVAL, "somac__msg() returns SOMAC_EINVAL");

somac_source *somac__source_alloc(size_t size, const somac__source_type *type,
                                  somac_tip_dependence tip)
{
    somac_source *s = calloc(1, size);
    if (s) {
        s->type = type;
        s->tip = tip;
    }
    return s;
}

int somac__finite3(const double v[3])
{
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

int somac_source_eval_full(const somac_source *s, double theta, const double tip[3],
                           const double p[3], somac_field_value *v, char *msg,
                           size_t msglen)
{
    if (!s || !p || !v)
        return somac__msg(msg, msglen, "field evaluation: missing source, point or output");
    if (!isfinite(theta))
        return somac__msg(msg, msglen, "%s: theta is not finite", s->type->name);
    if (!somac__finite3(p))
        return somac__msg(msg, msglen, "%s: the point is not finite", s->type->name);
    if (s->tip != SOMAC_TIP_NONE && (!tip || !somac__finite3(tip)))
        return somac__msg(msg, msglen, "%s: follows the tip, but the tip is %s",
                          s->type->name, tip ? "not finite" : "missing");
    return s->type->eval(s, theta, tip, p, v, msg, msglen);
}

int somac_source_eval(const somac_source *s, double theta, const double tip[3],
                      const double p[3], double B[3], double G[3][3], double dB_dtheta[3])
{
    somac_field_value v;
    int rc = somac_source_eval_full(s, theta, tip, p, &v, NULL, 0);
    if (rc)
        return rc;
    memcpy(B, v.B, sizeof v.B);
    if (G)
        memcpy(G, v.G, sizeof v.G);
    if (dB_dtheta)
        memcpy(dB_dtheta, v.dB_dtheta, sizeof v.dB_dtheta);
    return SOMAC_FIELD_OK;
}

const char *somac_source_name(const somac_source *s)
{
    return s ? s->type->name : "none";
}

somac_tip_dependence somac_source_tip_dependence(const somac_source *s)
{
    return s ? s->tip : SOMAC_TIP_NONE;
}

void somac_source_free(somac_source *s)
{
    if (!s)
        return;
    if (s->type->free)
        s->type->free(s);
    free(s);
}

void somac__u(double theta, double u[3])
{
    u[0] = 0;
    u[1] = -sin(theta);
    u[2] = cos(theta);
}

int somac__frame(const double axis[3], double Q[3][3])
{
    double n = sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
    if (!(n > 0) || !isfinite(n))
        return 0;
    double e3[3] = {axis[0] / n, axis[1] / n, axis[2] / n};
    /* e1: the unit vector least aligned with e3, orthogonalised */
    int k = 0;
    for (int i = 1; i < 3; i++)
        if (fabs(e3[i]) < fabs(e3[k]))
            k = i;
    double t[3] = {0, 0, 0};
    t[k] = 1;
    double d = t[0] * e3[0] + t[1] * e3[1] + t[2] * e3[2];
    double e1[3] = {t[0] - d * e3[0], t[1] - d * e3[1], t[2] - d * e3[2]};
    double m = sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
    for (int i = 0; i < 3; i++)
        e1[i] /= m;
    double e2[3] = {e3[1] * e1[2] - e3[2] * e1[1], e3[2] * e1[0] - e3[0] * e1[2],
                    e3[0] * e1[1] - e3[1] * e1[0]};
    for (int i = 0; i < 3; i++) {
        Q[i][0] = e1[i];
        Q[i][1] = e2[i];
        Q[i][2] = e3[i];
    }
    return 1;
}

void somac__frame_in(const double Q[3][3], const double c[3], const double p[3],
                     double pl[3])
{
    double d[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
    for (int j = 0; j < 3; j++)
        pl[j] = Q[0][j] * d[0] + Q[1][j] * d[1] + Q[2][j] * d[2];
}

void somac__frame_out(const double Q[3][3], const double Bl[3], const double Gl[3][3],
                      double B[3], double G[3][3])
{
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

void somac__value_add(somac_field_value *v, const somac_field_value *w)
{
    for (int i = 0; i < 3; i++) {
        v->B[i] += w->B[i];
        v->dB_dtheta[i] += w->dB_dtheta[i];
        for (int j = 0; j < 3; j++) {
            v->G[i][j] += w->G[i][j];
            v->dB_dtip[i][j] += w->dB_dtip[i][j];
        }
    }
}

/* B_theta(p) = R(theta) B_0(R(theta)^T (p - c)) with dR/dtheta = [x_hat]x R
 * gives dB/dtheta = x_hat x B + R G_0 (-R^T [x_hat]x)(p - c)
 *                 = x_hat x B - G (x_hat x (p - c)). */
void somac__rigid_dtheta(somac_field_value *v, const double p[3], const double c[3])
{
    double r[3] = {0, -(p[2] - c[2]), p[1] - c[1]}; /* x_hat x (p - c) */
    double xb[3] = {0, -v->B[2], v->B[1]};           /* x_hat x B */
    for (int i = 0; i < 3; i++)
        v->dB_dtheta[i] = xb[i] - (v->G[i][1] * r[1] + v->G[i][2] * r[2]);
}

/* Gauss-Legendre nodes by Newton's method on P_n (Golub-Welsch would need
 * an eigensolver; Newton from the Chebyshev-like guess converges in a few
 * steps for n <= 16). */
void somac__gauss_legendre(int n, double *x, double *w)
{
    for (int i = 0; i < n; i++) {
        double t = cos(M_PI * (i + 0.75) / (n + 0.5)), dp = 1;
        for (int it = 0; it < 100; it++) {
            double p0 = 1, p1 = t;
            for (int k = 2; k <= n; k++) {
                double p2 = ((2 * k - 1) * t * p1 - (k - 1) * p0) / k;
                p0 = p1;
                p1 = p2;
            }
            dp = n * (t * p1 - p0) / (t * t - 1);
            double dt = p1 / dp;
            t -= dt;
            if (fabs(dt) < 1e-16)
                break;
        }
        x[i] = t;
        w[i] = 2 / ((1 - t * t) * dp * dp);
    }
}
