/* cylinder.c -- permanent magnets: the axially magnetised cylinder, exact
 * (Derby & Olbert, Am. J. Phys. 78 (2010) 229, eqs. for a finite solenoid
 * with n I -> J / mu0), or as a point dipole |m| = B_r V / mu0; as a fixed
 * magnet or as the model's EPM above the bending plane.
 *
 * Cylinder of radius a, half length b, polarisation J along +z at the
 * origin; at (rho, z), with z+- = z +- b:
 *   alpha+- = a / sqrt(z+-^2 + (rho + a)^2), beta+- = z+- / sqrt(...),
 *   kc+- = sqrt(z+-^2 + (a - rho)^2) / sqrt(z+-^2 + (a + rho)^2),
 *   gamma = (a - rho) / (a + rho), B0 = J / pi,
 *   B_rho = B0 [alpha+ cel(kc+, 1, 1, -1) - alpha- cel(kc-, 1, 1, -1)],
 *   B_z   = B0 a / (a + rho) [beta+ cel(kc+, gamma^2, 1, gamma)
 *                             - beta- cel(kc-, gamma^2, 1, gamma)].
 * The cylinder is a solenoid sheet of current K = J / mu0 per length, the
 * integral over z' in [-b, b] of loops at z'.  So, with the loop's A_phi
 * (B_rho = -dA_phi/dz) and its field per ampere (somac__loop_axi):
 *   B_rho / rho = K [A_phi/rho (z - b) - A_phi/rho (z + b)]   (= D&O's B_rho)
 *   dB/dz       = K [B_loop(z + b) - B_loop(z - b)]           (both components)
 * and div B = 0 gives dB_rho/drho = -B_rho/rho - dB_z/dz: the gradient is
 * exact and analytic, and finite on the axis.  B_z is D&O's.  Far away the
 * differences between the two ends cancel: absolute error ~1e-16 J, i.e.
 * relative ~1e-16 (r/a)^3 (1e-10 at 100 sizes).  The third derivatives
 * (for the equilibrium's Jacobian) the same way: q_z = K [q_loop(z + b) -
 * q_loop(z - b)], f_zz likewise from the loops' f_z, r = -(4 q + f_zz)/rho^2;
 * the last divides by rho^2, so near the axis (rho^2 < 1e-2 (a^2 + (|z| +
 * b)^2)) the cylinder reports none (SOMAC__NO_DG).  The dipole's gradient
 * and third derivatives are analytic too. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "field_impl.h"

/* somac__cylinder_axi() in two halves around its two cel (one per end, z+-),
 * so that many points' cel can run at once (somac__cel_agm_n): cyl_lanes()
 * forms the ends' arguments, cyl_jet() the jet from their cel, K and sigma. */
typedef struct cyl_pre {
    double r2, rho, zp, zm, ap, dp, dm; /* as in somac__cylinder_axi() */
} cyl_pre;

/* The two ends' arguments of somac__cel_agm(), z+ then z-: kc, m, p, b;
 * what the jet needs besides in c. */
static void cyl_lanes(double a, double b, const double pl[3], cyl_pre *c, double kc[2],
                      double m[2], double p[2], double bb[2])
{
    double x = pl[0], y = pl[1], z = pl[2];
    double r2 = c->r2 = x * x + y * y, rho = c->rho = sqrt(r2);
    double zp = c->zp = z + b, zm = c->zm = z - b, ap = c->ap = a + rho, am = a - rho;
    double dp = c->dp = sqrt(zp * zp + ap * ap), dm = c->dm = sqrt(zm * zm + ap * ap);
    double g = am / ap;
    kc[0] = sqrt(zp * zp + am * am) / dp;
    kc[1] = sqrt(zm * zm + am * am) / dm;
    m[0] = 4 * a * rho / (dp * dp);
    m[1] = 4 * a * rho / (dm * dm);
    p[0] = p[1] = g * g;
    bb[0] = bb[1] = g;
}

/* The jet from the ends' cel cp, cm and their one-ampere loops' jets lp, lm
 * and A_phi/rho Ap, Am (somac__loop_axi_k() at (rho, z+-) with the ends' K and
 * sigma: the loops' q, f_z give the third derivatives of the sheet). */
static int cyl_jet(double J, double a, double b, const double pl[3], int third, const cyl_pre *c,
                   double cp, double cm, const somac__axi *lpp, const somac__axi *lmp, double Ap,
                   double Am, somac__axi *j)
{
    double r2 = c->r2, zp = c->zp, zm = c->zm, ap = c->ap, dp = c->dp, dm = c->dm;
    double B0 = J / M_PI, K = J / SOMAC_MU0;
    somac__axi lp = *lpp, lm = *lmp;
    j->f = K * (Am - Ap);           /* B_rho / rho */
    j->fz = K * (lp.f - lm.f);      /* (dB_rho/dz) / rho */
    double bzz = K * (lp.bz - lm.bz); /* dB_z/dz */
    j->p2 = -2 * j->f - bzz;        /* dB_rho/drho - B_rho/rho = rho^2 q */
    j->q = r2 > 0 ? j->p2 / r2 : 0;
    j->bz = B0 * a / ap * (zp / dp * cp - zm / dm * cm);
    j->r = j->qz = 0;
    double s = fabs(pl[2]) + b;
    if (!third || r2 < 1e-2 * (a * a + s * s))
        return 0;
    j->qz = K * (lp.q - lm.q);
    j->r = -(4 * j->q + K * (lp.fz - lm.fz)) / r2; /* f_zz = -(4 q + rho^2 r) */
    return 1;
}

int somac__cylinder_axi(double J, double a, double b, const double pl[3], int third,
                        somac__axi *j)
{
    cyl_pre c;
    double kc[2], m[2], p[2], bb[2], Kp[2], Km[2];
    cyl_lanes(a, b, pl, &c, kc, m, p, bb);
    double cp = somac__cel_agm(kc[0], m[0], p[0], bb[0], &Kp[0], &Kp[1]);
    double cm = somac__cel_agm(kc[1], m[1], p[1], bb[1], &Km[0], &Km[1]);
    somac__axi lp, lm;
    double Ap, Am;
    somac__loop_axi_k(a, 1, c.rho, c.zp, 0, Kp, &lp, &Ap);
    somac__loop_axi_k(a, 1, c.rho, c.zm, 0, Km, &lm, &Am);
    return cyl_jet(J, a, b, pl, third, &c, cp, cm, &lp, &lm, Ap, Am, j);
}

void somac__cylinder_local(double J, double a, double b, const double pl[3], double B[3],
                           double G[3][3])
{
    somac__axi j;
    somac__cylinder_axi(J, a, b, pl, 0, &j);
    somac__axi_bg(&j, pl, B, G);
}

void somac__dipole_bg(const double m[3], const double r[3], double B[3], double G[3][3])
{
    double r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2], rn = sqrt(r2);
    double k = SOMAC_MU0 / (4 * M_PI * r2 * r2 * rn); /* mu0 / (4 pi r^5) */
    double mr = m[0] * r[0] + m[1] * r[1] + m[2] * r[2];
    for (int i = 0; i < 3; i++) {
        B[i] = k * (3 * mr * r[i] - r2 * m[i]);
        for (int j = 0; j < 3; j++)
            G[i][j] = 3 * k * (m[i] * r[j] + m[j] * r[i] + (i == j ? mr : 0) - 5 * mr * r[i] * r[j] / r2);
    }
}

/* B and G of magnet m with centre c and frame Q (axis = third column) at the
 * n points p; with t4 != NULL also the in-plane third derivatives
 * (somac__axi_t4) in t4[i], rc[i] = SOMAC__NO_DG where the exact cylinder
 * has none, else SOMAC_FIELD_OK.  The exact cylinder's points in blocks: the
 * cel of every point's two ends at once (somac__cel_agm_n), then each
 * point's jet; the numbers are those of the point alone, bit for bit.
 * Returns the error of the first point inside the magnet, else OK. */
static int magnet_bg_n(const somac_magnet *m, const double c[3], const double Q[3][3], int n,
                       const double (*p)[3], somac_field_value *v, double (*t4)[4], int *rc,
                       const char *name, char *msg, size_t msglen)
{
    enum { CH = 16 }; /* points per block */
    double a = 0.5 * m->diameter, b = 0.5 * m->length, tol = 1e-9 * fmax(a, b);
    int dipole = m->model == SOMAC_MAGNET_DIPOLE;
    for (int i0 = 0; i0 < n; i0 += CH) {
        int nb = n - i0 < CH ? n - i0 : CH;
        double pl[CH][3], kc[2 * CH], mm[2 * CH], pp[2 * CH], bb[2 * CH];
        double cel[2 * CH], KK[2 * CH], SS[2 * CH];
        cyl_pre pre[CH];
        for (int i = 0; i < nb; i++) {
            somac__frame_in(Q, c, p[i0 + i], pl[i]);
            double rho = sqrt(pl[i][0] * pl[i][0] + pl[i][1] * pl[i][1]);
            /* (fmax(x, 0) without the call: only the squares are used) */
            double dr = rho - a, dz = fabs(pl[i][2]) - b;
            dr = dr > 0 ? dr : 0;
            dz = dz > 0 ? dz : 0;
            if (dr * dr + dz * dz <= tol * tol)
                return somac__msg(msg, msglen, "%s: the point (%g, %g, %g) m is inside the magnet",
                                  name, p[i0 + i][0], p[i0 + i][1], p[i0 + i][2]);
            if (!dipole)
                cyl_lanes(a, b, pl[i], &pre[i], kc + 2 * i, mm + 2 * i, pp + 2 * i, bb + 2 * i);
        }
        somac__axi lj[2 * CH]; /* the ends' loops, all at once */
        double la[2 * CH], lr[2 * CH], lz[2 * CH];
        if (!dipole) {
            somac__cel_agm_n(2 * nb, kc, mm, pp, bb, cel, KK, SS);
            for (int i = 0; i < nb; i++) {
                lr[2 * i] = lr[2 * i + 1] = pre[i].rho;
                lz[2 * i] = pre[i].zp;
                lz[2 * i + 1] = pre[i].zm;
            }
            somac__loop_axi_n(a, 1, 2 * nb, lr, lz, 0, KK, SS, lj, la);
        }
        for (int i = 0; i < nb; i++) {
            double Bl[3], Gl[3][3], *t = t4 ? t4[i0 + i] : NULL;
            somac_field_value *w = &v[i0 + i]; /* (B, G set below) */
            memset(w->dB_dtheta, 0, sizeof w->dB_dtheta);
            memset(w->dB_dtip, 0, sizeof w->dB_dtip);
            rc[i0 + i] = SOMAC_FIELD_OK;
            if (dipole) {
                double mz[3] = {0, 0, m->remanence * M_PI * a * a * m->length / SOMAC_MU0};
                somac__dipole_bg(mz, pl[i], Bl, Gl);
                if (t) {
                    t[0] = t[1] = t[2] = t[3] = 0;
                    somac__dipole_t4(mz, pl[i], Q, t);
                }
            } else {
                somac__axi j;
                int have = cyl_jet(m->remanence, a, b, pl[i], t != NULL, &pre[i], cel[2 * i],
                                   cel[2 * i + 1], &lj[2 * i], &lj[2 * i + 1], la[2 * i],
                                   la[2 * i + 1], &j);
                somac__axi_bg(&j, pl[i], Bl, Gl);
                if (t) {
                    t[0] = t[1] = t[2] = t[3] = 0;
                    if (have)
                        somac__axi_t4(&j, pl[i], Q, t);
                    else
                        rc[i0 + i] = SOMAC__NO_DG;
                }
            }
            somac__frame_out(Q, Bl, Gl, w->B, w->G);
        }
    }
    return SOMAC_FIELD_OK;
}

/* magnet_bg_n() at one point: its rc, or the error. */
static int magnet_bg(const somac_magnet *m, const double c[3], const double Q[3][3],
                     const double p[3], somac_field_value *v, double t4[4], const char *name,
                     char *msg, size_t msglen)
{
    int rc, e = magnet_bg_n(m, c, Q, 1, (const double(*)[3])p, v, (double(*)[4])t4, &rc, name,
                            msg, msglen);
    return e ? e : rc;
}

static int magnet_check(const somac_magnet *m, const char *name, char *msg, size_t msglen)
{
    if (!m)
        return somac__msg(msg, msglen, "%s: missing magnet", name);
    if (!isfinite(m->remanence))
        return somac__msg(msg, msglen, "%s: remanence is not finite", name);
    if (!(m->diameter > 0) || !isfinite(m->diameter))
        return somac__msg(msg, msglen, "%s: diameter must be positive (got %g m)", name, m->diameter);
    if (!(m->length > 0) || !isfinite(m->length))
        return somac__msg(msg, msglen, "%s: length must be positive (got %g m)", name, m->length);
    if (m->model != SOMAC_MAGNET_CYLINDER && m->model != SOMAC_MAGNET_DIPOLE)
        return somac__msg(msg, msglen, "%s: model must be cylinder or dipole", name);
    return SOMAC_FIELD_OK;
}

/* ------------------------------------------------------------------------ */
/* Fixed magnet                                                              */

typedef struct {
    somac_source base;
    somac_magnet m;
    double c[3], Q[3][3];
} magnet_src;

static int magnet_eval(const somac_source *s, double theta, const double tip[3],
                       const double p[3], somac_field_value *v, char *msg, size_t msglen)
{
    (void)theta;
    (void)tip;
    const magnet_src *g = (const magnet_src *)s;
    return magnet_bg(&g->m, g->c, g->Q, p, v, NULL, s->type->name, msg, msglen);
}

static int magnet_eval_dG(const somac_source *s, double theta, const double tip[3], int n,
                          const double (*p)[3], somac_field_value *v, double (*dG)[5][3][3],
                          int *have, char *msg, size_t msglen)
{
    (void)theta;
    (void)tip;
    const magnet_src *g = (const magnet_src *)s;
    enum { CH = 16 };
    for (int i0 = 0; i0 < n; i0 += CH) {
        int nb = n - i0 < CH ? n - i0 : CH, rc[CH];
        double t4[CH][4];
        int e = magnet_bg_n(&g->m, g->c, g->Q, nb, p + i0, v + i0, dG ? t4 : NULL, rc,
                            s->type->name, msg, msglen);
        if (e)
            return e;
        for (int i = 0; dG && i < nb; i++)
            if ((have[i0 + i] = rc[i] == SOMAC_FIELD_OK))
                somac__dG_fill(v[i0 + i].G, t4[i], p[i0 + i], NULL, 0, dG[i0 + i]);
    }
    return SOMAC_FIELD_OK;
}

/* The first of the balls of radius r at p[0..n-1] against magnet m's
 * cylinder (centre c, frame Q; the dipole model has the same body), 1-based,
 * or 0. */
static int body_contact(const somac_magnet *m, const double c[3], const double Q[3][3], int n,
                        const double (*p)[3], double r)
{
    double pl[3], a = 0.5 * m->diameter, b = 0.5 * m->length;
    for (int i = 0; i < n; i++) {
        somac__frame_in(Q, c, p[i], pl);
        if (somac__ring_distance(sqrt(pl[0] * pl[0] + pl[1] * pl[1]), pl[2], 0, a, -b, b) < r)
            return i + 1;
    }
    return 0;
}

static int magnet_contact(const somac_source *s, double theta, const double tip[3], int n,
                          const double (*p)[3], double r, char *what, size_t len)
{
    (void)theta;
    (void)tip;
    const magnet_src *g = (const magnet_src *)s;
    int i = body_contact(&g->m, g->c, g->Q, n, p, r);
    if (i)
        snprintf(what, len, "against the magnet");
    return i;
}

static const somac__source_type cylinder_type = {"cylinder", magnet_eval, NULL, magnet_eval_dG,
                                                 magnet_contact};
static const somac__source_type dipole_type = {"dipole", magnet_eval, NULL, magnet_eval_dG,
                                               magnet_contact};

int somac_source_magnet(const somac_magnet *m, const double centre[3], const double axis[3],
                        somac_source **out, char *msg, size_t msglen)
{
    double Q[3][3];
    *out = NULL;
    int rc = magnet_check(m, "magnet", msg, msglen);
    if (rc)
        return rc;
    if (!centre || !somac__finite3(centre))
        return somac__msg(msg, msglen, "magnet: centre is missing or not finite");
    if (!axis || !somac__frame(axis, Q))
        return somac__msg(msg, msglen, "magnet: axis must be a finite non-zero vector");
    magnet_src *g = (magnet_src *)somac__source_alloc(
        sizeof *g, m->model == SOMAC_MAGNET_DIPOLE ? &dipole_type : &cylinder_type, SOMAC_TIP_NONE);
    if (!g)
        return SOMAC_FIELD_ENOMEM;
    g->m = *m;
    memcpy(g->c, centre, sizeof g->c);
    memcpy(g->Q, Q, sizeof Q);
    *out = &g->base;
    return SOMAC_FIELD_OK;
}

/* ------------------------------------------------------------------------ */
/* EPM above the bending plane                                               */

typedef struct {
    somac_source base;
    somac_magnet m;
    double height;  /* centre above the plane [m] */
    double aim[3];  /* fixed aim point [m] (unused when following the tip) */
    double rbody;   /* the body lies within this of its centre: sqrt(a^2 + b^2) [m] */
} epm_src;

/* The EPM's centre and frame for theta and the tip. */
static void epm_place(const somac_source *s, double theta, const double tip[3], double c[3],
                      double Q[3][3])
{
    const epm_src *g = (const epm_src *)s;
    const double *aim = s->tip == SOMAC_TIP_TRANSLATES ? tip : g->aim;
    double u[3];
    c[0] = aim[0] + g->height;
    c[1] = aim[1];
    c[2] = aim[2];
    somac__frame_theta(theta, -1, Q, u); /* axis -u(theta) */
}

/* The EPM's field at the n points (centre c, frame Q): the magnet's, turned
 * rigidly with theta and moved with the tip (dB/dtheta, dB/dtip, dG). */
static int epm_points(const somac_source *s, const double c[3], const double Q[3][3], int n,
                      const double (*p)[3], somac_field_value *v, double (*dG)[5][3][3],
                      int *have, char *msg, size_t msglen)
{
    const epm_src *g = (const epm_src *)s;
    enum { CH = 16 };
    int moves = s->tip == SOMAC_TIP_TRANSLATES;
    for (int i0 = 0; i0 < n; i0 += CH) {
        int nb = n - i0 < CH ? n - i0 : CH, rc[CH];
        double t4[CH][4];
        int e = magnet_bg_n(&g->m, c, Q, nb, p + i0, v + i0, dG ? t4 : NULL, rc, "epm", msg,
                            msglen);
        if (e)
            return e;
        for (int i = 0; i < nb; i++) {
            somac_field_value *w = &v[i0 + i];
            somac__rigid_dtheta(w, p[i0 + i], c);
            if (moves)
                for (int r = 0; r < 3; r++)
                    for (int k = 0; k < 3; k++)
                        w->dB_dtip[r][k] = -w->G[r][k];
            if (dG && rc[i] == SOMAC_FIELD_OK)
                somac__dG_fill(w->G, t4[i], p[i0 + i], c, moves, dG[i0 + i]);
            if (have)
                have[i0 + i] = dG && rc[i] == SOMAC_FIELD_OK;
        }
    }
    return SOMAC_FIELD_OK;
}

static int epm_eval(const somac_source *s, double theta, const double tip[3],
                    const double p[3], somac_field_value *v, char *msg, size_t msglen)
{
    double c[3], Q[3][3];
    epm_place(s, theta, tip, c, Q);
    return epm_points(s, c, Q, 1, (const double(*)[3])p, v, NULL, NULL, msg, msglen);
}

static int epm_eval_dG(const somac_source *s, double theta, const double tip[3], int n,
                       const double (*p)[3], somac_field_value *v, double (*dG)[5][3][3],
                       int *have, char *msg, size_t msglen)
{
    double c[3], Q[3][3];
    epm_place(s, theta, tip, c, Q);
    return epm_points(s, c, Q, n, p, v, dG, have, msg, msglen);
}

static int epm_contact(const somac_source *s, double theta, const double tip[3], int n,
                       const double (*p)[3], double r, char *what, size_t len)
{
    const epm_src *g = (const epm_src *)s;
    const double *aim = s->tip == SOMAC_TIP_TRANSLATES ? tip : g->aim;
    double c[3] = {aim[0] + g->height, aim[1], aim[2]}, Q[3][3];
    double rb = g->rbody + r;
    int near = 0;
    for (int i = 0; i < n && !near; i++) {
        double d[3] = {p[i][0] - c[0], p[i][1] - c[1], p[i][2] - c[2]};
        near = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < rb * rb;
    }
    if (!near)
        return 0;
    epm_place(s, theta, tip, c, Q);
    int i = body_contact(&g->m, c, Q, n, p, r);
    if (i)
        snprintf(what, len, "against the EPM");
    return i;
}

static const somac__source_type epm_type = {"epm", epm_eval, NULL, epm_eval_dG, epm_contact};

int somac_source_epm(const somac_magnet *m, double height, const double aim[3],
                     somac_source **out, char *msg, size_t msglen)
{
    *out = NULL;
    int rc = magnet_check(m, "epm", msg, msglen);
    if (rc)
        return rc;
    if (!(height > 0.5 * m->diameter) || !isfinite(height))
        return somac__msg(msg, msglen,
                          "epm: height %g m must exceed the magnet's radius (%g m)",
                          height, 0.5 * m->diameter);
    if (aim && !somac__finite3(aim))
        return somac__msg(msg, msglen, "epm: aim point is not finite");
    if (aim && aim[0] != 0)
        return somac__msg(msg, msglen, "epm: aim point must lie in the bending plane (x = 0, got %g m)",
                          aim[0]);
    epm_src *g = (epm_src *)somac__source_alloc(sizeof *g, &epm_type,
                                                aim ? SOMAC_TIP_NONE : SOMAC_TIP_TRANSLATES);
    if (!g)
        return SOMAC_FIELD_ENOMEM;
    g->m = *m;
    g->height = height;
    g->rbody = hypot(0.5 * m->diameter, 0.5 * m->length);
    if (aim)
        memcpy(g->aim, aim, sizeof g->aim);
    *out = &g->base;
    return SOMAC_FIELD_OK;
}

double somac_magnet_axial_field(const somac_magnet *m, double d)
{
    double a = 0.5 * m->diameter, b = 0.5 * m->length, J = m->remanence;
    if (m->model == SOMAC_MAGNET_DIPOLE)
        return J * a * a * m->length / (2 * d * d * d); /* mu0 m / (2 pi d^3) */
    return 0.5 * J * ((d + b) / hypot(a, d + b) - (d - b) / hypot(a, d - b));
}

double somac_magnet_side_field(const somac_magnet *m, double d)
{
    double a = 0.5 * m->diameter, b = 0.5 * m->length, J = m->remanence;
    if (m->model == SOMAC_MAGNET_DIPOLE)
        return J * a * a * m->length / (4 * d * d * d); /* mu0 m / (4 pi d^3) */
    double pl[3] = {d, 0, 0}, B[3], G[3][3];
    somac__cylinder_local(J, a, b, pl, B, G);
    return -B[2];
}

int somac_epm_height(const somac_magnet *m, double strength, double *height,
                     char *msg, size_t msglen)
{
    int rc = magnet_check(m, "epm height", msg, msglen);
    if (rc)
        return rc;
    double lo = 0.5 * m->diameter * (1 + 1e-12), J = fabs(m->remanence);
    somac_magnet mm = *m;
    mm.remanence = J;
    double top = somac_magnet_side_field(&mm, lo);
    if (!(strength > 0) || !isfinite(strength) || strength >= top)
        return somac__msg(msg, msglen,
                          "epm height: |B| = %g T is not reached below the magnet (0 < |B| < %g T at its face)",
                          strength, top);
    double hi = 2 * lo;
    while (somac_magnet_side_field(&mm, hi) > strength)
        hi *= 2; /* terminates: the field falls like 1/d^3 */
    for (int it = 0; it < 200 && hi - lo > 1e-12 * hi; it++) {
        double mid = 0.5 * (lo + hi);
        if (somac_magnet_side_field(&mm, mid) > strength)
            lo = mid;
        else
            hi = mid;
    }
    *height = 0.5 * (lo + hi);
    return SOMAC_FIELD_OK;
}
