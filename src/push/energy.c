/* energy.c -- energies of the pushed catheter and their derivatives:
 * point dipoles in all pairs (eq. 4 in the plane), corotational spring
 * beams, Hertz sphere contacts, and the substrate friction (see
 * somac/push.h).  Gradients and Hessians are analytic except the beam's
 * Hessian, a central difference of its analytic gradient. */
#include <math.h>
#include <string.h>

#include "push_impl.h"

/* Add the 6-vector gv and 6x6 block hv of a pair (i, j) into g and H. */
static void scatter(int n, int i, int j, const double gv[6], const double hv[36], double *g,
                    double *H)
{
    int idx[6] = {3 * i, 3 * i + 1, 3 * i + 2, 3 * j, 3 * j + 1, 3 * j + 2};
    if (g)
        for (int a = 0; a < 6; a++)
            g[idx[a]] += gv[a];
    if (H)
        for (int a = 0; a < 6; a++)
            for (int b = 0; b < 6; b++)
                H[idx[a] * 3 * n + idx[b]] += hv[6 * a + b];
}

/* Planar dipoles m_i = m (cos a, sin a), m_j = m (cos b, sin b), r = c_j -
 * c_i = r (cos p, sin p): U = K / r^3 [cos(a - b) - 3 cos(a - p) cos(b - p)]
 * (eq. 4's energy -m_j . B_i).  Derivatives in (r, p, a, b), then to (dx, dy). */
static double dipole_pair(double K, const double *qi, const double *qj, double gv[6],
                          double hv[36])
{
    double dx = qj[0] - qi[0], dy = qj[1] - qi[1];
    double r2 = dx * dx + dy * dy, r = sqrt(r2), p = atan2(dy, dx);
    double a = qi[2], b = qj[2], A = a - p, B = b - p;
    double cA = cos(A), sA = sin(A), cB = cos(B), sB = sin(B);
    double cab = cos(a - b), sab = sin(a - b), cAB = cos(A + B), sAB = sin(A + B);
    double gg = cab - 3 * cA * cB;
    double k3 = K / (r2 * r), k4 = k3 / r, k5 = k4 / r;
    double U = k3 * gg;
    if (!gv)
        return U;
    double ga = -sab + 3 * sA * cB, gb = sab + 3 * cA * sB, gp = -3 * sAB;
    double Ur = -3 * k4 * gg, Up = k3 * gp, Ua = k3 * ga, Ub = k3 * gb;
    double rx = dx / r, ry = dy / r, px = -dy / r2, py = dx / r2;
    double Ux = Ur * rx + Up * px, Uy = Ur * ry + Up * py;
    double G[6] = {-Ux, -Uy, Ua, Ux, Uy, Ub};
    memcpy(gv, G, sizeof G);
    if (!hv)
        return U;
    double gaa = -cab + 3 * cA * cB, gab = cab - 3 * sA * sB, gap = -3 * cAB, gpp = 6 * cAB;
    double Urr = 12 * k5 * gg, Urp = -3 * k4 * gp, Ura = -3 * k4 * ga, Urb = -3 * k4 * gb;
    double Upp = k3 * gpp, Upa = k3 * gap, Upb = k3 * gap;
    double Uaa = k3 * gaa, Ubb = k3 * gaa, Uab = k3 * gab;
    double r3 = r2 * r, r4 = r2 * r2;
    double rxx = dy * dy / r3, rxy = -dx * dy / r3, ryy = dx * dx / r3;
    double pxx = 2 * dx * dy / r4, pxy = (dy * dy - dx * dx) / r4, pyy = -pxx;
    double Hxx = Urr * rx * rx + 2 * Urp * rx * px + Upp * px * px + Ur * rxx + Up * pxx;
    double Hxy = Urr * rx * ry + Urp * (rx * py + px * ry) + Upp * px * py + Ur * rxy + Up * pxy;
    double Hyy = Urr * ry * ry + 2 * Urp * ry * py + Upp * py * py + Ur * ryy + Up * pyy;
    double Hxa = Ura * rx + Upa * px, Hya = Ura * ry + Upa * py;
    double Hxb = Urb * rx + Upb * px, Hyb = Urb * ry + Upb * py;
    /* variables (xi, yi, a, xj, yj, b); d = c_j - c_i */
    double h[36] = {Hxx,  Hxy,  -Hxa, -Hxx, -Hxy, -Hxb,
                    Hxy,  Hyy,  -Hya, -Hxy, -Hyy, -Hyb,
                    -Hxa, -Hya, Uaa,  Hxa,  Hya,  Uab,
                    -Hxx, -Hxy, Hxa,  Hxx,  Hxy,  Hxb,
                    -Hxy, -Hyy, Hya,  Hxy,  Hyy,  Hyb,
                    -Hxb, -Hyb, Uab,  Hxb,  Hyb,  Ubb};
    memcpy(hv, h, sizeof h);
    return U;
}

static double wrap(double a)
{
    return remainder(a, 2 * M_PI);
}

/* Spring beam between the distal end of body i and the proximal end of
 * body j: 1/2 kc (L - ls)^2 + 2 kb (a^2 + a b + b^2), a, b the end
 * rotations against the chord. */
static double beam(const somac__push_sys *sys, int s, const double *qi, const double *qj,
                   double gv[6])
{
    double h = sys->half, kb = sys->kb[s], kc = sys->kc[s];
    double ci = cos(qi[2]), si = sin(qi[2]), cj = cos(qj[2]), sj = sin(qj[2]);
    double cx = (qj[0] - h * cj) - (qi[0] + h * ci), cy = (qj[1] - h * sj) - (qi[1] + h * si);
    double L2 = cx * cx + cy * cy, L = sqrt(L2), psi = atan2(cy, cx);
    double a = wrap(qi[2] - psi), b = wrap(qj[2] - psi);
    double E = 0.5 * kc * (L - sys->ls) * (L - sys->ls) + 2 * kb * (a * a + a * b + b * b);
    if (gv) {
        double Ma = 2 * kb * (2 * a + b), Mb = 2 * kb * (a + 2 * b), Mp = -(Ma + Mb);
        double fx = kc * (L - sys->ls) * cx / L + Mp * (-cy) / L2;
        double fy = kc * (L - sys->ls) * cy / L + Mp * cx / L2;
        gv[0] = -fx;
        gv[1] = -fy;
        gv[2] = Ma - (fx * (-h * si) + fy * (h * ci));
        gv[3] = fx;
        gv[4] = fy;
        gv[5] = Mb + (fx * (h * sj) + fy * (-h * cj));
    }
    return E;
}

static void beam_hessian(const somac__push_sys *sys, int s, const double *qi, const double *qj,
                         double hv[36])
{
    double v[6], gp[6], gm[6];
    memcpy(v, qi, 3 * sizeof *v);
    memcpy(v + 3, qj, 3 * sizeof *v);
    for (int k = 0; k < 6; k++) {
        double st = (k % 3 == 2) ? 1e-6 : 1e-6 * sys->lr, keep = v[k];
        v[k] = keep + st;
        beam(sys, s, v, v + 3, gp);
        v[k] = keep - st;
        beam(sys, s, v, v + 3, gm);
        v[k] = keep;
        for (int a = 0; a < 6; a++)
            hv[6 * a + k] = (gp[a] - gm[a]) / (2 * st);
    }
    for (int a = 0; a < 6; a++) /* symmetric */
        for (int b = a + 1; b < 6; b++)
            hv[6 * a + b] = hv[6 * b + a] = 0.5 * (hv[6 * a + b] + hv[6 * b + a]);
}

/* Hertz contact of spheres i, j: (2/5) k delta^2.5, delta = D - r > 0. */
static double hertz(const somac__push_sys *sys, const double *qi, const double *qj,
                    double gv[6], double hv[36], double *force)
{
    double dx = qj[0] - qi[0], dy = qj[1] - qi[1], D = sys->diameter;
    if (fabs(dx) >= D || fabs(dy) >= D)
        return 0;
    double r = sqrt(dx * dx + dy * dy), del = D - r;
    if (del <= 0)
        return 0;
    double k = sys->khertz, sd = sqrt(del);
    double E = 0.4 * k * del * del * sd, Er = -k * del * sd, Err = 1.5 * k * sd;
    if (force)
        *force = -Er;
    if (gv) {
        double ux = dx / r, uy = dy / r;
        double G[6] = {-Er * ux, -Er * uy, 0, Er * ux, Er * uy, 0};
        memcpy(gv, G, sizeof G);
        if (hv) {
            double t = Er / r;
            double hxx = Err * ux * ux + t * (1 - ux * ux), hxy = (Err - t) * ux * uy;
            double hyy = Err * uy * uy + t * (1 - uy * uy);
            double h[36] = {hxx,  hxy,  0, -hxx, -hxy, 0, hxy,  hyy,  0, -hxy, -hyy, 0,
                            0,    0,    0, 0,    0,    0, -hxx, -hxy, 0, hxx,  hxy,  0,
                            -hxy, -hyy, 0, hxy,  hyy,  0, 0,    0,    0, 0,    0,    0};
            memcpy(hv, h, sizeof h);
        }
    }
    return E;
}

double somac__push_energy(const somac__push_sys *sys, const double *q, double *g, double *H)
{
    int n = sys->n;
    double E = 0, gv[6], hv[36];
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++) {
            E += dipole_pair(sys->K, q + 3 * i, q + 3 * j, g ? gv : NULL, H ? hv : NULL);
            if (g)
                scatter(n, i, j, gv, hv, g, H);
            if (sys->contacts) {
                memset(gv, 0, sizeof gv);
                memset(hv, 0, sizeof hv);
                double e = hertz(sys, q + 3 * i, q + 3 * j, g ? gv : NULL, H ? hv : NULL, NULL);
                if (e > 0) {
                    E += e;
                    if (g)
                        scatter(n, i, j, gv, hv, g, H);
                }
            }
        }
    if (sys->kind == SOMAC_PUSH_DESIGN)
        for (int s = 0; s + 1 < n; s++) {
            E += beam(sys, s, q + 3 * s, q + 3 * s + 3, g ? gv : NULL);
            if (H)
                beam_hessian(sys, s, q + 3 * s, q + 3 * s + 3, hv);
            if (g)
                scatter(n, s, s + 1, gv, hv, g, H);
        }
    return E;
}

void somac__push_point(const somac__push_sys *sys, const double *q, int j, double u[2])
{
    const double *b = q + 3 * sys->fbody[j];
    u[0] = b[0] + sys->fs[j] * cos(b[2]);
    u[1] = b[1] + sys->fs[j] * sin(b[2]);
}

double somac__push_friction(const somac__push_sys *sys, const double *q, const double *qprev,
                            const double *mu, double *g, double *H, double *slip,
                            double *force)
{
    int N3 = 3 * sys->n;
    double D = 0, eps = sys->eps;
    for (int j = 0; j < sys->nf; j++) {
        double u[2], u0[2];
        somac__push_point(sys, q, j, u);
        somac__push_point(sys, qprev, j, u0);
        double dx = u[0] - u0[0], dy = u[1] - u0[1];
        /* elliptic Coulomb law in the body's axes at the increment's start:
         * c_a along the axis (sliding), c_t across (rolling, if less) */
        int b = sys->fbody[j], k = 3 * b;
        double ca = mu[j] * sys->fN[j], ct = fmin(mu[j], sys->mu_roll) * sys->fN[j];
        double th0 = qprev[k + 2], ex = cos(th0), ey = sin(th0);
        double da = dx * ex + dy * ey, dt = -dx * ey + dy * ex;
        double M00 = ca * ca * ex * ex + ct * ct * ey * ey, M11 = ca * ca * ey * ey + ct * ct * ex * ex;
        double M01 = (ca * ca - ct * ct) * ex * ey;
        double Q = ca * ca * da * da + ct * ct * dt * dt, ce = ca * eps;
        double rho = sqrt(Q + ce * ce);
        if (slip)
            slip[j] = sqrt(dx * dx + dy * dy);
        if (ca == 0) { /* no friction */
            if (force)
                force[j] = 0;
            continue;
        }
        D += Q / (rho + ce); /* = rho - ce, without cancellation */
        if (force)
            force[j] = Q > 0 ? sqrt((M00 * dx + M01 * dy) * (M00 * dx + M01 * dy)
                                    + (M01 * dx + M11 * dy) * (M01 * dx + M11 * dy)) / rho
                             : 0;
        if (!g)
            continue;
        double s = sys->fs[j], th = q[k + 2], es = -s * sin(th), ec = s * cos(th);
        double mx = M00 * dx + M01 * dy, my = M01 * dx + M11 * dy;
        double fx = mx / rho, fy = my / rho;
        g[k] += fx;
        g[k + 1] += fy;
        g[k + 2] += fx * es + fy * ec;
        if (!H)
            continue;
        double r3 = rho * rho * rho;
        double Hu[2][2] = {{M00 / rho - mx * mx / r3, M01 / rho - mx * my / r3},
                           {M01 / rho - mx * my / r3, M11 / rho - my * my / r3}};
        double J[2][3] = {{1, 0, es}, {0, 1, ec}};
        for (int a = 0; a < 3; a++)
            for (int bb = 0; bb < 3; bb++) {
                double v = 0;
                for (int p = 0; p < 2; p++)
                    for (int r = 0; r < 2; r++)
                        v += J[p][a] * Hu[p][r] * J[r][bb];
                H[(k + a) * N3 + k + bb] += v;
            }
        /* d2u/dtheta2 = -s (cos, sin) */
        H[(k + 2) * N3 + k + 2] += -(fx * s * cos(th) + fy * s * sin(th));
    }
    return D;
}

/* Coulomb dissipation of the increment, sum_j sqrt(du^T M_j du) (as above,
 * unregularised). */
double somac__push_dissipation(const somac__push_sys *sys, const double *q, const double *qprev,
                               const double *mu)
{
    double D = 0;
    for (int j = 0; j < sys->nf; j++) {
        double u[2], u0[2];
        somac__push_point(sys, q, j, u);
        somac__push_point(sys, qprev, j, u0);
        int k = 3 * sys->fbody[j];
        double ca = mu[j] * sys->fN[j], ct = fmin(mu[j], sys->mu_roll) * sys->fN[j];
        double ex = cos(qprev[k + 2]), ey = sin(qprev[k + 2]);
        double dx = u[0] - u0[0], dy = u[1] - u0[1];
        double da = dx * ex + dy * ey, dt = -dx * ey + dy * ex;
        D += sqrt(ca * ca * da * da + ct * ct * dt * dt);
    }
    return D;
}

double somac__push_deadload(const somac__push_sys *sys, const double *q, double mu, double *g,
                            double *H)
{
    int N3 = 3 * sys->n;
    double P = 0;
    for (int j = 0; j < sys->nf; j++) {
        double u[2], c = mu * sys->fN[j];
        somac__push_point(sys, q, j, u);
        P += c * u[0];
        int k = 3 * sys->fbody[j];
        double s = sys->fs[j], th = q[k + 2];
        if (g) {
            g[k] += c;
            g[k + 2] += -c * s * sin(th);
        }
        if (H)
            H[(k + 2) * N3 + k + 2] += -c * s * cos(th);
    }
    return P;
}

void somac__push_contacts(const somac__push_sys *sys, const double *q, double *fc,
                          double *overlap)
{
    *fc = 0;
    *overlap = 0;
    if (!sys->contacts)
        return;
    for (int i = 0; i < sys->n; i++)
        for (int j = i + 1; j < sys->n; j++) {
            double f = 0, gv[6];
            if (hertz(sys, q + 3 * i, q + 3 * j, gv, NULL, &f) > 0) {
                double dx = q[3 * j] - q[3 * i], dy = q[3 * j + 1] - q[3 * i + 1];
                *fc = fmax(*fc, f);
                *overlap = fmax(*overlap, sys->diameter - sqrt(dx * dx + dy * dy));
            }
        }
}
