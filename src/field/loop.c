/* loop.c -- the circular filament loop (exact, Bulirsch's cel) and the coil
 * source built on it: a filament loop or a thick coil as a Gauss-Legendre
 * quadrature of loops over its winding cross-section.
 *
 * Loop of radius a, current I, at the origin with axis +z; at (rho, z):
 *   alpha^2 = (a - rho)^2 + z^2, beta^2 = (a + rho)^2 + z^2,
 *   k^2 = 4 a rho / beta^2, kc = alpha / beta, C = mu0 I / pi.
 * The textbook form (e.g. Simpson et al., NASA TM 2001)
 *   B_z   = C / (2 alpha^2 beta) [(a^2 - rho^2 - z^2) E + alpha^2 K]
 *   B_rho = C z / (2 alpha^2 beta rho) [(a^2 + rho^2 + z^2) E - alpha^2 K]
 * cancels badly near the axis and far away.  Writing K = cel(kc,1,1,1) and
 * E = cel(kc,1,1,kc^2) and collecting the linear combination inside one cel
 * (cel is linear in its last two arguments) gives forms without it:
 *   B_z       = C a / (alpha^2 beta) cel(kc, 1, a - rho, (a + rho) kc^2)
 *   B_rho/rho = C a z / (alpha^2 beta) cel(kc, 1, 1, -kc^2) / rho,
 * and for k^2 < 1e-2 (near the axis, far away) the power series
 *   cel(kc, 1, 1, -kc^2) = pi sum_{n>=2} d_n k^(2n-2)
 * (d_n from the series of K and E; d_2 = 3/16) makes B_rho/rho exact on the
 * axis.  The gradient is analytic (somac__loop_local_bg below; checked in
 * tests/test_field.c against central differences of B). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "field_impl.h"

/* S(m) = cel(kc, 1, 1, -kc^2) / (pi m) and dS/dm for m = k^2 < 1e-2:
 * S = sum_{n>=2} d_n m^(n-2), d_n = e_n - e_{n-1}/2 - c_n + c_{n-1}, from
 * K = pi/2 sum c_n m^n, E = pi/2 sum e_n m^n, c_n = ((2n-1)!!/(2n)!!)^2,
 * e_n = -c_n/(2n-1); and, if A, A(m) = cel(kc, 1, -1, 1) / (pi m)
 * = sum_{n>=2} a_n m^(n-2), a_n = c_n - c_{n-1}/2 - e_n (from
 * (1 - m/2) K - E).  Terms to n = 12: the next is below 1e-20 relative. */
static void cel_rho_series(double m, double *S, double *Sm, double *A)
{
    double s = 1, c_prev = 1, e_prev = 1, sum = 0, dsum = 0, asum = 0, mp = 1, mq = 0;
    for (int n = 1; n <= 12; n++) {
        s *= (2.0 * n - 1) / (2.0 * n);
        double c = s * s, e = -c / (2.0 * n - 1);
        if (n >= 2) {
            double d = e - 0.5 * e_prev - c + c_prev;
            sum += d * mp;
            dsum += (n - 2) * d * mq;
            asum += (c - 0.5 * c_prev - e) * mp;
            mq = mp;
            mp *= m;
        }
        c_prev = c;
        e_prev = e;
    }
    *S = sum;
    *Sm = dsum;
    if (A)
        *A = asum;
}

void somac__loop_rz(double a, double rho, double z, double out[3])
{
    double al2 = (a - rho) * (a - rho) + z * z, be2 = (a + rho) * (a + rho) + z * z;
    double be = sqrt(be2), kc2 = al2 / be2, kc = sqrt(kc2), m = 4 * a * rho / be2;
    double C = SOMAC_MU0 / M_PI, W = 1 / (al2 * be), U, V;
    if (m < 1e-2) {
        double S, Sm, A;
        cel_rho_series(m, &S, &Sm, &A);
        U = 4 * M_PI * a * S / be2;
        V = 4 * M_PI * a * A / be2;
    } else {
        U = somac__cel(kc, 1, 1, -kc2) / rho;
        V = somac__cel(kc, 1, -1, 1) / rho;
    }
    out[0] = C * a * z * U * W;
    out[1] = C * a * W * somac__cel(kc, 1, a - rho, (a + rho) * kc2);
    out[2] = C * a * V / be;
}

/* Field and gradient in the loop's frame.  With f = B_rho/rho, g = B_z the
 * gradient is, by curl B = 0 (dg/drho = rho df/dz) and div B = 0,
 *   G_xx = f + x^2 q, G_yy = f + y^2 q, G_xy = x y q, G_xz = G_zx = x f_z,
 *   G_yz = G_zy = y f_z, G_zz = -(2 f + rho^2 q),  q = (df/drho) / rho,
 * so only f, f_z and q are needed.  f = C a z U / (alpha^2 beta) with
 * U = cel(kc, 1, 1, -kc^2) / rho = T / rho; T = [(2-m)E - 2(1-m)K]/m gives
 * (from dK/dm, dE/dm) dT/dm = [3 m (K - E)/2 - T]/m, K - E = m cel(kc,1,0,1),
 * evaluated without the cancellation of K - E.  For m < 1e-2 the series S.
 * Near the axis (rho < 1e-3 sqrt(a^2 + z^2)), where q = f_rho/rho would
 * lose digits, the expansion of B in rho about the axis, with
 * B0(z) = mu0 I a^2 / (2 (a^2 + z^2)^(3/2)) and Bn its n-th z-derivative:
 *   q = B3/8 - rho^2 B5/96,  f_z = -B2/2 + rho^2 B4/16
 * (next terms ~1e-12 relative). */
void somac__loop_local_bg(double a, double I, const double pl[3], double B[3],
                          double G[3][3])
{
    double x = pl[0], y = pl[1], z = pl[2];
    double rho = sqrt(x * x + y * y);
    double al2 = (a - rho) * (a - rho) + z * z, be2 = (a + rho) * (a + rho) + z * z;
    double be = sqrt(be2), kc2 = al2 / be2, kc = sqrt(kc2), m = 4 * a * rho / be2;
    double C = SOMAC_MU0 * I / M_PI, W = 1 / (al2 * be);
    double be_r = (a + rho) / be, be_z = z / be, be4 = be2 * be2;
    double m_r = 4 * a / be2 - 8 * a * rho * (a + rho) / be4;
    double U, Ur, Uz;
    if (m < 1e-2) {
        double S, Sm;
        cel_rho_series(m, &S, &Sm, NULL);
        double k4 = 4 * M_PI * a;
        U = k4 * S / be2;
        Ur = k4 * (Sm * m_r / be2 - 2 * S * be_r / (be2 * be));
        Uz = k4 * (Sm * (-8 * a * rho * z / be4) / be2 - 2 * S * be_z / (be2 * be));
    } else {
        double T = somac__cel(kc, 1, 1, -kc2), c0 = somac__cel(kc, 1, 0, 1);
        double Tm = (1.5 * m * c0 - T) / m;
        U = T / rho;
        Ur = Tm * m_r / rho - T / (rho * rho);
        Uz = Tm * (-8 * a * z / be4);
    }
    double f = C * a * z * U * W;
    double Wr = -W * (-2 * (a - rho) / al2 + be_r / be), Wz = -W * (2 * z / al2 + be_z / be);
    double fr = C * a * z * (Ur * W + U * Wr);
    double fz = C * a * (U * W + z * (Uz * W + U * Wz));
    double s2 = a * a + z * z, q;
    if (rho < 1e-3 * sqrt(s2)) {
        double a2 = a * a, z2 = z * z, w1 = 1 / s2, k0 = SOMAC_MU0 * I * a2 / sqrt(s2 * s2 * s2);
        double B2 = k0 * w1 * w1 * 1.5 * (4 * z2 - a2);
        double B3 = k0 * w1 * w1 * w1 * 7.5 * z * (3 * a2 - 4 * z2);
        double B4 = k0 * w1 * w1 * w1 * w1 * 22.5 * (a2 * a2 - 12 * a2 * z2 + 8 * z2 * z2);
        double B5 = -k0 * w1 * w1 * w1 * w1 * w1 * 157.5 * z * (5 * a2 * a2 - 20 * a2 * z2 + 8 * z2 * z2);
        q = B3 / 8 - rho * rho * B5 / 96;
        fz = -B2 / 2 + rho * rho * B4 / 16;
    } else {
        q = fr / rho;
    }
    B[0] = f * x;
    B[1] = f * y;
    B[2] = C * a * W * somac__cel(kc, 1, a - rho, (a + rho) * kc2);
    G[0][0] = f + x * x * q;
    G[1][1] = f + y * y * q;
    G[0][1] = G[1][0] = x * y * q;
    G[0][2] = G[2][0] = x * fz;
    G[1][2] = G[2][1] = y * fz;
    G[2][2] = -(2 * f + rho * rho * q);
}

double somac__loop_wire_distance(double a, const double pl[3])
{
    double rho = hypot(pl[0], pl[1]);
    return hypot(rho - a, pl[2]);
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

static int coil_eval(const somac_source *s, double theta, const double tip[3],
                     const double p[3], somac_field_value *v, char *msg, size_t msglen)
{
    (void)theta;
    (void)tip;
    const coil_src *c = (const coil_src *)s;
    double pl[3];
    somac__frame_in(c->Q, c->c.centre, p, pl);
    double rho = hypot(pl[0], pl[1]);
    double dr = fmax(fmax(c->c.r_inner - rho, rho - c->c.r_outer), 0);
    double dz = fmax(fabs(pl[2]) - 0.5 * c->c.length, 0);
    if (hypot(dr, dz) <= 1e-9 * c->c.r_outer)
        return somac__msg(msg, msglen, "%s: the point (%g, %g, %g) m is %s",
                          s->type->name, p[0], p[1], p[2],
                          c->n == 1 ? "on the loop's wire" : "inside the coil's winding");
    double Bl[3] = {0, 0, 0}, Gl[3][3] = {{0}};
    for (int k = 0; k < c->n; k++) {
        double q[3] = {pl[0], pl[1], pl[2] - c->dz[k]}, b[3], g[3][3];
        somac__loop_local_bg(c->r[k], c->I[k], q, b, g);
        for (int i = 0; i < 3; i++) {
            Bl[i] += b[i];
            for (int j = 0; j < 3; j++)
                Gl[i][j] += g[i][j];
        }
    }
    memset(v, 0, sizeof *v);
    somac__frame_out(c->Q, Bl, Gl, v->B, v->G);
    return SOMAC_FIELD_OK;
}

static void coil_free(somac_source *s)
{
    free(((coil_src *)s)->r);
}

static const somac__source_type coil_type = {"coil", coil_eval, coil_free};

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
