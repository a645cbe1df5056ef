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
 * axis.  The gradient is the 5-point central difference of this B with step
 * h = 1e-3 of the distance to the wire: truncation ~ (h/dist)^4 ~ 1e-12 and
 * rounding ~ 1e-16 dist/h ~ 1e-13, relative to |B|/dist (checked in
 * tests/test_field.c against an independent difference and div/curl). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "field_impl.h"

/* cel(kc, 1, 1, -kc^2) / k^2 for k^2 < 1e-2: pi sum_{n>=2} d_n k^(2n-4),
 * d_n = e_n - e_{n-1}/2 - c_n + c_{n-1}, K = pi/2 sum c_n k^2n,
 * E = pi/2 sum e_n k^2n, c_n = ((2n-1)!!/(2n)!!)^2, e_n = -c_n/(2n-1).
 * Eleven terms: the next is below 1e-18 relative. */
static double cel_rho_series(double k2)
{
    double s = 1, c_prev = 1, e_prev = 1, sum = 0, kp = 1;
    for (int n = 1; n <= 12; n++) {
        s *= (2.0 * n - 1) / (2.0 * n);
        double c = s * s, e = -c / (2.0 * n - 1);
        if (n >= 2) {
            sum += (e - 0.5 * e_prev - c + c_prev) * kp;
            kp *= k2;
        }
        c_prev = c;
        e_prev = e;
    }
    return M_PI * sum;
}

void somac__loop_local(double a, double I, const double pl[3], double B[3])
{
    double x = pl[0], y = pl[1], z = pl[2];
    double rho = sqrt(x * x + y * y);
    double al2 = (a - rho) * (a - rho) + z * z, be2 = (a + rho) * (a + rho) + z * z;
    double be = sqrt(be2), kc2 = al2 / be2, kc = sqrt(kc2), k2 = 4 * a * rho / be2;
    double C = SOMAC_MU0 * I / M_PI, f = C * a / (al2 * be);
    double brho_over_rho;
    if (k2 < 1e-2)
        brho_over_rho = f * z * (4 * a / be2) * cel_rho_series(k2);
    else
        brho_over_rho = f * z * somac__cel(kc, 1, 1, -kc2) / rho;
    B[0] = brho_over_rho * x;
    B[1] = brho_over_rho * y;
    B[2] = f * somac__cel(kc, 1, a - rho, (a + rho) * kc2);
}

double somac__loop_wire_distance(double a, const double pl[3])
{
    double rho = hypot(pl[0], pl[1]);
    return hypot(rho - a, pl[2]);
}

typedef struct {
    double a, I;
} loop_ctx;

static int loop_bfun(const void *ctx, const double p[3], double B[3])
{
    const loop_ctx *c = ctx;
    somac__loop_local(c->a, c->I, p, B);
    return 0;
}

void somac__loop_local_fd(double a, double I, const double pl[3], double B[3],
                          double G[3][3])
{
    loop_ctx c = {a, I};
    somac__fd_gradient(loop_bfun, &c, pl, 1e-3 * somac__loop_wire_distance(a, pl), B, G);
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
        return somac__field_msg(msg, msglen, "%s: the point (%g, %g, %g) m is %s",
                                s->type->name, p[0], p[1], p[2],
                                c->n == 1 ? "on the loop's wire" : "inside the coil's winding");
    double Bl[3] = {0, 0, 0}, Gl[3][3] = {{0}};
    for (int k = 0; k < c->n; k++) {
        double q[3] = {pl[0], pl[1], pl[2] - c->dz[k]}, b[3], g[3][3];
        somac__loop_local_fd(c->r[k], c->I[k], q, b, g);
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
        return somac__field_msg(msg, msglen, "coil: missing");
    if (!somac__finite3(c->centre))
        return somac__field_msg(msg, msglen, "coil: centre is not finite");
    if (!somac__frame(c->axis, Q))
        return somac__field_msg(msg, msglen, "coil: axis must be a finite non-zero vector");
    if (!(c->r_inner > 0) || !isfinite(c->r_inner))
        return somac__field_msg(msg, msglen, "coil: radius must be positive (got %g m)", c->r_inner);
    if (!(c->r_outer >= c->r_inner) || !isfinite(c->r_outer))
        return somac__field_msg(msg, msglen, "coil: outer radius %g m is below the inner radius %g m",
                                c->r_outer, c->r_inner);
    if (!(c->length >= 0) || !isfinite(c->length))
        return somac__field_msg(msg, msglen, "coil: length must be >= 0 (got %g m)", c->length);
    if (!(c->turns > 0) || !isfinite(c->turns))
        return somac__field_msg(msg, msglen, "coil: turns must be positive (got %g)", c->turns);
    if (!isfinite(c->current))
        return somac__field_msg(msg, msglen, "coil: current is not finite");
    if (c->n_radial < 0 || c->n_radial > MAX_NODES || c->n_axial < 0 || c->n_axial > MAX_NODES)
        return somac__field_msg(msg, msglen, "coil: quadrature nodes must be 0..%d", MAX_NODES);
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
