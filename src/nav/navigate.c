/* navigate.c -- the catheter in the airway and the visual-feedback
 * procedure of the paper's Section VI-D.
 *
 * Each state: the base (magnet N+1) sits on the path's centreline (filleted
 * at the nodes) at the insertion depth, tangent to it; magnets 1..N are the
 * free chain of the model, in the EPM's field (the field-source equilibrium,
 * MODEL.md "Non-uniform fields": the EPM above the tip along the navigation
 * plane's normal) plus the wall contact.  Contact: every magnet is a capsule
 * of the magnet radius whose end spheres are centred on its faces (so it
 * holds the whole cylinder; the two centres are contact points) and
 * seven points along every spring's arc (every 1/8) spheres of that radius.  The wall acts
 * through the barrier b(g) = -(g - dhat)^2 ln(g / dhat) on each point's
 * clearance g = (lumen clearance) - radius (the IPC barrier: zero for
 * g >= dhat, C2, infinite at g = 0), so a force kappa (-b'(g)) along the
 * clearance gradient; a state is accepted only with every g > 0 (no
 * penetration, the line search keeps it).  The contact forces enter the
 * spring balance as extra moments about each spring's distal end, as every
 * load of eq. (8) does: T_n += sum over contact points distal to s_n of
 * ((q - s_n) x f)_x.  Frictionless (no Coulomb friction).
 *
 * The equilibrium is solved by pseudo-transient Newton (the analytic model
 * Jacobian of somac_equilibrium() plus central differences of the contact
 * moments), so that it follows the overdamped motion to a stable state. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model/model_impl.h"
#include "nav/nav_impl.h"
#include "somac/analysis.h"

#define NMAX SOMAC_MAX_SEGMENTS
#define NPT (9 * NMAX)

void somac_nav_default(somac_nav_opts *o)
{
    memset(o, 0, sizeof *o);
    somac_camera_default(&o->camera);
    o->step = 1e-3;
    o->tol_px = 0.0; /* 4 % of the width */
    o->max_dtheta = 5.0 * M_PI / 180.0;
    o->probe = 2.0 * M_PI / 180.0;
    o->budget = 40;
    o->look_ahead = 15e-3;
    o->dhat = 1e-4;
    o->kappa = 50.0;
    o->frames_every = 10;
    o->detect_width = 100;
}

typedef struct {
    somac *ctx;
    const somac_phantom *ph;
    int path;
    somac_nav_opts o;
    int N;
    double kb[NMAX];
    double lm, ls, rm, height;
    /* the path polyline */
    int ne;               /* edges */
    double (*P)[3];       /* ne + 1 nodes */
    double (*D)[3];       /* edge directions */
    double (*nrm)[3];     /* navigation-plane normal per edge */
    double *Lc;           /* arc length at each node (ne + 1) */
    double L;
    /* the filleted centreline, sampled */
    int ns;
    double (*cp)[3], (*ct)[3], *cs;
    double Lf;
    double reach, rbase[3];
} nav;

#define NEAR_MAX 256
typedef struct {
    double B[3], X[3], Y[3], Z[3]; /* base position, plane normal, axes */
    int near[NEAR_MAX], nnear;     /* branches within reach of the chain
                                      (nnear < 0: all) */
} frame;

static void cross(const double a[3], const double b[3], double c[3]) { somac__cross(a, b, c); }

static double angle_between(const double a[3], const double b[3])
{
    double c[3];
    cross(a, b, c);
    return atan2(sqrt(somac__v3_dot(c, c)), somac__v3_dot(a, b));
}

/* ---------------------------------------------------------------------- */
/* The path centreline                                                      */

static int append(nav *v, int *cap, const double p[3], const double t[3])
{
    if (v->ns == *cap) {
        int nc = *cap ? 2 * *cap : 1024;
        double (*np)[3] = realloc(v->cp, (size_t)nc * sizeof *np);
        if (!np)
            return SOMAC_ENOMEM;
        v->cp = np;
        double (*nt)[3] = realloc(v->ct, (size_t)nc * sizeof *nt);
        if (!nt)
            return SOMAC_ENOMEM;
        v->ct = nt;
        double *nsd = realloc(v->cs, (size_t)nc * sizeof *nsd);
        if (!nsd)
            return SOMAC_ENOMEM;
        v->cs = nsd;
        *cap = nc;
    }
    double s = 0.0;
    if (v->ns)
        s = v->cs[v->ns - 1] + somac__v3_dist(v->cp[v->ns - 1], p);
    memcpy(v->cp[v->ns], p, sizeof(double[3]));
    memcpy(v->ct[v->ns], t, sizeof(double[3]));
    v->cs[v->ns] = s;
    v->ns++;
    return SOMAC_OK;
}

static int build_path(nav *v)
{
    const somac_phantom *ph = v->ph;
    int k = v->path, m = ph->plen[k];
    v->ne = m - 1;
    v->P = calloc((size_t)m, sizeof *v->P);
    v->D = calloc((size_t)m, sizeof *v->D);
    v->nrm = calloc((size_t)m, sizeof *v->nrm);
    v->Lc = calloc((size_t)m, sizeof *v->Lc);
    if (!v->P || !v->D || !v->nrm || !v->Lc)
        return SOMAC_ENOMEM;
    for (int i = 0; i < m; i++)
        memcpy(v->P[i], ph->p[ph->pnode[k][i]], sizeof(double[3]));
    for (int e = 0; e < v->ne; e++) {
        for (int j = 0; j < 3; j++)
            v->D[e][j] = v->P[e + 1][j] - v->P[e][j];
        v->Lc[e + 1] = v->Lc[e] + somac__v3_unit(v->D[e]);
    }
    v->L = v->Lc[v->ne];
    /* Plane normals: edge e with the next edge; straight on: inherited.
     * Oriented up (+z of the phantom), where the EPM is. */
    const double up[3] = {0, 0, 1};
    for (int e = 0; e < v->ne; e++) {
        double n[3] = {0, 0, 0};
        if (e + 1 < v->ne) {
            cross(v->D[e], v->D[e + 1], n);
            if (somac__v3_unit(n) < 1e-3)
                n[0] = n[1] = n[2] = 0.0;
        }
        if (n[0] == 0.0 && n[1] == 0.0 && n[2] == 0.0) {
            const double *ref = e > 0 ? v->nrm[e - 1] : up;
            double c = somac__v3_dot(ref, v->D[e]);
            for (int j = 0; j < 3; j++)
                n[j] = ref[j] - c * v->D[e][j];
            if (somac__v3_unit(n) < 1e-6) { /* along up: any normal */
                double x[3] = {1, 0, 0};
                cross(v->D[e], x, n);
                somac__v3_unit(n);
            }
        }
        if (somac__v3_dot(n, up) < 0.0)
            for (int j = 0; j < 3; j++)
                n[j] = -n[j];
        memcpy(v->nrm[e], n, sizeof n);
    }
    for (int e = v->ne - 1; e > 0; e--) /* a straight last edge takes its parent's plane */
        if (fabs(somac__v3_dot(v->D[e - 1], v->D[e])) > 1.0 - 1e-6 && e == v->ne - 1)
            memcpy(v->nrm[e], v->nrm[e - 1], sizeof(double[3]));
    /* Fillets: radius up to 8 mm, the tangent length at most 45 % of either
     * neighbouring edge; the centreline sampled every 0.1 mm. */
    double *tau = calloc((size_t)m, sizeof *tau), *rho = calloc((size_t)m, sizeof *rho);
    if (!tau || !rho) {
        free(tau);
        free(rho);
        return SOMAC_ENOMEM;
    }
    for (int i = 1; i < m - 1; i++) {
        double w = angle_between(v->D[i - 1], v->D[i]);
        if (w < 1e-6)
            continue;
        double Lmin = fmin(v->Lc[i] - v->Lc[i - 1], v->Lc[i + 1] - v->Lc[i]);
        rho[i] = fmin(8e-3, 0.45 * Lmin / tan(0.5 * w));
        tau[i] = rho[i] * tan(0.5 * w);
    }
    int cap = 0, rc = SOMAC_OK;
    const double ds = 1e-4;
    for (int e = 0; e < v->ne && !rc; e++) {
        double a[3], b[3];
        for (int j = 0; j < 3; j++) {
            a[j] = v->P[e][j] + tau[e] * v->D[e][j];
            b[j] = v->P[e + 1][j] - tau[e + 1] * v->D[e][j];
        }
        double len = somac__v3_dist(a, b);
        int nseg = (int)ceil(len / ds);
        for (int i = (e == 0 ? 0 : 1); i <= nseg && !rc; i++) {
            double p[3], f = (double)i / nseg;
            for (int j = 0; j < 3; j++)
                p[j] = a[j] + f * (b[j] - a[j]);
            rc = append(v, &cap, p, v->D[e]);
        }
        if (e + 1 < v->ne && tau[e + 1] > 0.0) { /* the arc at node e+1 */
            double w = angle_between(v->D[e], v->D[e + 1]);
            double arc = rho[e + 1] * w, p[3];
            memcpy(p, b, sizeof p);
            int na = (int)ceil(arc / ds);
            double ax[3];
            cross(v->D[e], v->D[e + 1], ax);
            somac__v3_unit(ax);
            for (int i = 1; i <= na && !rc; i++) {
                /* tangent at the middle of the piece, rotated about ax */
                double ang = w * (i - 0.5) / na, t[3], c = cos(ang), sn = sin(ang), axd[3];
                cross(ax, v->D[e], axd);
                for (int j = 0; j < 3; j++)
                    t[j] = c * v->D[e][j] + sn * axd[j];
                for (int j = 0; j < 3; j++)
                    p[j] += arc / na * t[j];
                double ang2 = w * i / na, t2[3];
                for (int j = 0; j < 3; j++)
                    t2[j] = cos(ang2) * v->D[e][j] + sin(ang2) * axd[j];
                rc = append(v, &cap, p, t2);
            }
        }
    }
    free(tau);
    free(rho);
    if (!rc)
        v->Lf = v->cs[v->ns - 1];
    return rc;
}

/* The base frame at arc length s, in the plane of edge e. */
static void base_frame(const nav *v, double s, int e, frame *f)
{
    int lo = 0, hi = v->ns - 1;
    if (s <= 0.0)
        hi = 1;
    else if (s >= v->Lf)
        lo = v->ns - 2;
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (v->cs[mid] <= s)
            lo = mid;
        else
            hi = mid;
    }
    double span = v->cs[hi] - v->cs[lo];
    double w = span > 0.0 ? (s - v->cs[lo]) / span : 0.0;
    double T[3];
    for (int j = 0; j < 3; j++) {
        f->B[j] = v->cp[lo][j] + w * (v->cp[hi][j] - v->cp[lo][j]);
        T[j] = v->ct[lo][j] + w * (v->ct[hi][j] - v->ct[lo][j]);
    }
    /* the branches the chain can touch: within its length of the base */
    double reach = somac_design_total_length(somac_get_design(v->ctx)) + 5e-3;
    f->nnear = 0;
    for (int k = 0; k < v->ph->nb && f->nnear >= 0; k++) {
        const double *a = v->ph->p[v->ph->br[k][0]], *b = v->ph->p[v->ph->br[k][1]];
        double ab[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        double ap[3] = {f->B[0] - a[0], f->B[1] - a[1], f->B[2] - a[2]};
        double t = somac__v3_dot(ap, ab) / somac__v3_dot(ab, ab);
        t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
        double q[3] = {a[0] + t * ab[0], a[1] + t * ab[1], a[2] + t * ab[2]};
        double rr = fmax(v->ph->r[v->ph->br[k][0]], v->ph->r[v->ph->br[k][1]]);
        if (somac__v3_dist(q, f->B) < reach + rr + 30.0 * SOMAC_LUMEN_BLEND) {
            if (f->nnear == NEAR_MAX)
                f->nnear = -1;
            else
                f->near[f->nnear++] = k;
        }
    }
    memcpy(f->X, v->nrm[e], sizeof f->X);
    double c = somac__v3_dot(T, f->X);
    for (int j = 0; j < 3; j++)
        f->Z[j] = T[j] - c * f->X[j];
    somac__v3_unit(f->Z);
    cross(f->Z, f->X, f->Y);
}

/* The lumen clearance over the branches near the chain (a branch farther
 * than the chain's length from the base cannot hold any of it, and its
 * term of the smooth union is below e^-30). */
static double clearance(const nav *v, const frame *f, const double p[3], double g[3])
{
    if (f->nnear < 0)
        return somac_phantom_clearance(v->ph, p, g);
    if (f->nnear == 0) {
        if (g)
            g[0] = g[1] = g[2] = 0.0;
        return -1.0;
    }
    return somac__clearance_sub(v->ph, f->near, f->nnear, p, g);
}

static void to_world(const frame *f, const double yz[2], double w[3])
{
    for (int j = 0; j < 3; j++)
        w[j] = f->B[j] + yz[0] * f->Y[j] + yz[1] * f->Z[j];
}

static void dir_world(const frame *f, double phi, double w[3])
{
    for (int j = 0; j < 3; j++)
        w[j] = -sin(phi) * f->Y[j] + cos(phi) * f->Z[j];
}

/* Arc length of the projection of q on the path polyline, searched over
 * edges e0..e0+2; *edge the edge it falls on. */
static double path_project(const nav *v, const double q[3], int e0, int *edge, double *dist)
{
    double best = DBL_MAX, sb = 0.0;
    int eb = e0;
    for (int e = e0 < 0 ? 0 : e0; e < v->ne && e <= e0 + 2; e++) {
        double d[3] = {q[0] - v->P[e][0], q[1] - v->P[e][1], q[2] - v->P[e][2]};
        double Le = v->Lc[e + 1] - v->Lc[e];
        double t = somac__v3_dot(d, v->D[e]);
        t = t < 0.0 ? 0.0 : (t > Le ? Le : t);
        double c[3];
        for (int j = 0; j < 3; j++)
            c[j] = v->P[e][j] + t * v->D[e][j];
        double dd = somac__v3_dist(c, q);
        if (dd < best - 1e-12) {
            best = dd;
            sb = v->Lc[e] + t;
            eb = e;
        }
    }
    *edge = eb;
    if (dist)
        *dist = best;
    return sb;
}

static void path_point(const nav *v, double s, double p[3])
{
    s = s < 0.0 ? 0.0 : (s > v->L ? v->L : s);
    int e = 0;
    while (e + 1 < v->ne && v->Lc[e + 1] < s)
        e++;
    for (int j = 0; j < 3; j++)
        p[j] = v->P[e][j] + (s - v->Lc[e]) * v->D[e][j];
}

/* ---------------------------------------------------------------------- */
/* The equilibrium with contact                                             */

typedef struct {
    int n;
    double yz[NPT][2];  /* model frame */
    int from[NPT];      /* in the moment of spring n for n >= from */
    double g[NPT];      /* clearance minus radius [m] */
    double f[NPT][2];   /* contact force (model frame) [N] */
    double fmag[NPT];
} contacts;

/* Contact points of the chain for angles alpha; 0, or -1 if a point is in
 * or behind the wall (g <= 0). */
static int contact_eval(const nav *v, const frame *fr, const double *alpha, double *Tc,
                        contacts *c)
{
    int N = v->N;
    double phi[NMAX + 1], pos[NMAX + 1][2];
    somac__chain(v->ctx, N, alpha, phi, pos, NULL);
    double h = v->lm / 2.0, off = h; /* capsule end spheres on the faces:
                                         it holds the whole cylinder */
    c->n = 0;
    for (int i = 0; i < N; i++) { /* magnet i+1 */
        double zy = -sin(phi[i]), zz = cos(phi[i]);
        for (int sgn = -1; sgn <= 1; sgn += 2) {
            int k = c->n++;
            c->yz[k][0] = pos[i][0] + sgn * off * zy;
            c->yz[k][1] = pos[i][1] + sgn * off * zz;
            c->from[k] = i + 1;
        }
        /* spring i+1 (magnet i+2 to magnet i+1): points every 1/8 of its arc (from the face e of magnet i+2: chord 2 R sin(f a / 2)
         * at the angle phi_{i+2} + f a / 2) */
        double a = alpha[i], p0 = phi[i + 1];
        double e[2] = {pos[i + 1][0] - h * sin(p0), pos[i + 1][1] + h * cos(p0)};
        for (int q = 1; q <= 7; q++) {
            double fq = 0.125 * q;
            double chord = fabs(a) > 1e-9 ? 2.0 * (v->ls / a) * sin(fq * a / 2.0) : fq * v->ls;
            int k = c->n++;
            c->yz[k][0] = e[0] - chord * sin(p0 + fq * a / 2.0);
            c->yz[k][1] = e[1] + chord * cos(p0 + fq * a / 2.0);
            c->from[k] = i + 2;
        }
    }
    int bad = 0;
    const double dh = v->o.dhat;
    for (int k = 0; k < c->n; k++) {
        double w[3], gr[3];
        to_world(fr, c->yz[k], w);
        double g = clearance(v, fr, w, gr) - v->rm;
        c->g[k] = g;
        c->f[k][0] = c->f[k][1] = c->fmag[k] = 0.0;
        if (!(g > 0.0)) {
            bad = 1;
            continue;
        }
        if (g < dh) {
            double db = -2.0 * (g - dh) * log(g / dh) - (g - dh) * (g - dh) / g; /* b'(g) */
            double mag = -v->o.kappa * db;
            double gy = somac__v3_dot(gr, fr->Y), gz = somac__v3_dot(gr, fr->Z);
            c->f[k][0] = mag * gy;
            c->f[k][1] = mag * gz;
            c->fmag[k] = mag * sqrt(gy * gy + gz * gz);
        }
    }
    if (Tc) {
        for (int n = 0; n < N; n++) {
            double s[2] = {pos[n][0] + h * sin(phi[n]), pos[n][1] - h * cos(phi[n])};
            double t = 0.0;
            for (int k = 0; k < c->n; k++)
                if (c->from[k] <= n + 1)
                    t += (c->yz[k][0] - s[0]) * c->f[k][1] - (c->yz[k][1] - s[1]) * c->f[k][0];
            Tc[n] = t;
        }
    }
    return bad ? -1 : 0;
}

/* R = F (model, eq. 8 scaled) + contact moments / k_b; -1 if infeasible. */
static int residual(const nav *v, const frame *fr, double theta, const double *alpha, double *R,
                    double *J, contacts *c)
{
    double Tc[NMAX];
    if (contact_eval(v, fr, alpha, Tc, c))
        return -1;
    int N = v->N;
    double Jm[NMAX * (NMAX + 1)];
    if (somac_equilibrium(v->ctx, N, theta, alpha, v->kb, R, J ? Jm : NULL))
        return -2;
    for (int n = 0; n < N; n++) {
        R[n] += Tc[n] / v->kb[n];
        if (!isfinite(R[n]))
            return -2;
    }
    if (J) {
        for (int n = 0; n < N; n++)
            for (int j = 0; j < N; j++)
                J[n * N + j] = Jm[n * (N + 1) + j + 1];
        double a2[NMAX], Tp[NMAX];
        contacts cc;
        for (int j = 0; j < N; j++) { /* forward differences, backward at the wall */
            double hh = 1e-7;
            memcpy(a2, alpha, (size_t)N * sizeof *a2);
            a2[j] += hh;
            if (contact_eval(v, fr, a2, Tp, &cc)) {
                a2[j] -= 2.0 * hh;
                hh = -hh;
                if (contact_eval(v, fr, a2, Tp, &cc))
                    memcpy(Tp, Tc, sizeof Tp);
            }
            for (int n = 0; n < N; n++)
                J[n * N + j] += (Tp[n] - Tc[n]) / hh / v->kb[n];
        }
    }
    return 0;
}

static double nrm2(int n, const double *x)
{
    double s = 0.0;
    for (int i = 0; i < n; i++)
        s += x[i] * x[i];
    return sqrt(s);
}

/* Pseudo-transient Newton from alpha (updated on success). */
static int solve_state(const nav *v, const frame *fr, double theta, double *alpha, contacts *c,
                       char *why, size_t nwhy)
{
    int N = v->N;
    double R[NMAX], J[NMAX * NMAX], A[(NMAX + 1) * (NMAX + 1)], d[NMAX], a2[NMAX], R2[NMAX];
    int rc = residual(v, fr, theta, alpha, R, J, c);
    if (rc) {
        snprintf(why, nwhy, rc == -1 ? "the start of the solve is in the wall"
                                     : "the field is not defined at a magnet");
        return SOMAC_ENOCONV;
    }
    double dt = 10.0, r0 = nrm2(N, R);
    for (int it = 0; it < 1000; it++) {
        double rmax = 0.0;
        for (int n = 0; n < N; n++)
            rmax = fmax(rmax, fabs(R[n]));
        if (rmax < 1e-10)
            return SOMAC_OK;
        for (int i = 0; i < N; i++)
            for (int j = 0; j < N; j++)
                A[i * N + j] = (i == j ? 1.0 / dt : 0.0) - J[i * N + j];
        double mR[NMAX];
        for (int i = 0; i < N; i++)
            mR[i] = -R[i];
        if (somac__dense_solve(N, A, mR, d)) {
            dt *= 0.25;
            continue;
        }
        double big = 0.0;
        for (int i = 0; i < N; i++)
            big = fmax(big, fabs(d[i]));
        double sc = big > 0.2 ? 0.2 / big : 1.0;
        for (int i = 0; i < N; i++) {
            a2[i] = alpha[i] + sc * d[i];
            if (a2[i] > M_PI)
                a2[i] = M_PI;
            if (a2[i] < -M_PI)
                a2[i] = -M_PI;
        }
        contacts c2;
        int ok = residual(v, fr, theta, a2, R2, NULL, &c2) == 0;
        double r2 = ok ? nrm2(N, R2) : INFINITY;
        /* Newton-like steps must lower |R|; small pseudo-time steps follow
         * the overdamped motion and may raise it a little */
        if (ok && (r2 < r0 || (dt < 0.05 && r2 < 1.5 * r0))) {
            memcpy(alpha, a2, (size_t)N * sizeof *alpha);
            residual(v, fr, theta, alpha, R, J, c);
            r0 = nrm2(N, R);
            dt = fmin(dt * 4.0, 1e8);
        } else {
            dt *= 0.25;
            if (dt < 1e-10)
                break;
        }
    }
    snprintf(why, nwhy, "no equilibrium in the airway (residual %.3g rad)", r0);
    return SOMAC_ENOCONV;
}

/* ---------------------------------------------------------------------- */
/* Setup                                                                    */

static void nav_free(nav *v)
{
    somac_free(v->ctx);
    free(v->P);
    free(v->D);
    free(v->nrm);
    free(v->Lc);
    free(v->cp);
    free(v->ct);
    free(v->cs);
}

static int nav_init(somac *s, const somac_phantom *ph, int path, const somac_nav_opts *o, nav *v)
{
    memset(v, 0, sizeof *v);
    if (!s || !ph || !o || path < 0 || path >= ph->np)
        return s ? somac__fail(s, SOMAC_EINVAL, "navigate: no such path") : SOMAC_EINVAL;
    if (!(o->step > 0.0 && o->step <= 0.01) || !(o->max_dtheta > 0.0) || !(o->probe > 0.0) ||
        o->budget < 1 || !(o->look_ahead > 0.0) || !(o->dhat > 0.0) || !(o->kappa > 0.0) ||
        !isfinite(o->theta0) || !(o->tol_px >= 0.0) || !somac__camera_ok(&o->camera))
        return somac__fail(s, SOMAC_EINVAL, "navigate: an option is out of range");
    v->o = *o;
    if (v->o.tol_px == 0.0)
        v->o.tol_px = 0.04 * o->camera.width;
    if (v->o.frames_every < 1)
        v->o.frames_every = 10;
    v->ph = ph;
    v->path = path;
    somac_design d = *somac_get_design(s);
    if (d.source.kind != SOMAC_SOURCE_MAGNET || !d.source.aim_tip)
        somac_setup_epm_ur5e(&d.source);
    v->ctx = somac_create(&d);
    if (!v->ctx)
        return SOMAC_ENOMEM;
    if (somac_status_of(v->ctx))
        return somac__fail(s, somac_status_of(v->ctx), "%s", somac_errmsg(v->ctx));
    int rc = somac_kb(v->ctx, v->kb);
    if (rc)
        return somac__fail(s, rc, "%s", somac_errmsg(v->ctx));
    v->N = d.segments;
    v->lm = d.magnet_length;
    v->ls = somac_design_spring_length(&d);
    v->rm = d.magnet_diameter / 2.0;
    v->height = d.source.height;
    if (o->reach > 0.0) {
        v->reach = o->reach;
        memcpy(v->rbase, o->robot_base, sizeof v->rbase);
    } else if (ph->has_robot) {
        v->reach = ph->reach;
        memcpy(v->rbase, ph->robot_base, sizeof v->rbase);
    }
    rc = build_path(v);
    if (rc)
        return somac__fail(s, rc, "navigate: out of memory");
    return SOMAC_OK;
}

/* ---------------------------------------------------------------------- */
/* The procedure                                                            */

typedef struct {
    nav *v;
    frame fr;
    int plane;          /* edge whose plane is used */
    int tip_edge;
    double s;           /* insertion [m] */
    double theta;       /* from the base axis [rad] */
    double psi;         /* base axis angle in the plane, accumulated [rad] */
    double alpha[NMAX];
    contacts c;
    double tip[3], eye[3], dir[3];
    double sig_tip;     /* tip's arc length on the path [m] */
} run;

static int run_solve(run *r, char *why, size_t n)
{
    base_frame(r->v, r->s, r->plane, &r->fr);
    int rc = solve_state(r->v, &r->fr, r->theta, r->alpha, &r->c, why, n);
    if (rc)
        return rc;
    double phi[NMAX + 1], pos[NMAX + 1][2];
    somac__chain(r->v->ctx, r->v->N, r->alpha, phi, pos, NULL);
    to_world(&r->fr, pos[0], r->tip);
    dir_world(&r->fr, phi[0], r->dir);
    for (int j = 0; j < 3; j++)
        r->eye[j] = r->tip[j] + 0.5 * r->v->lm * r->dir[j];
    r->sig_tip = path_project(r->v, r->tip, r->tip_edge, &r->tip_edge, NULL);
    return SOMAC_OK;
}

/* Fill the record of the current state. */
static void record(run *r, somac_nav_step *st)
{
    nav *v = r->v;
    memset(st, 0, sizeof *st);
    st->insertion = r->s;
    st->theta = r->theta;
    st->theta_world = r->theta + r->psi;
    double phi[NMAX + 1], pos[NMAX + 1][2];
    somac__chain(v->ctx, v->N, r->alpha, phi, pos, NULL);
    for (int i = 0; i <= v->N; i++)
        to_world(&r->fr, pos[i], st->magnets[i]);
    memcpy(st->alpha, r->alpha, (size_t)v->N * sizeof(double));
    memcpy(st->normal, r->fr.X, sizeof st->normal);
    double u[3];
    dir_world(&r->fr, r->theta, u);
    for (int j = 0; j < 3; j++) {
        st->epm[j] = r->tip[j] + v->height * r->fr.X[j];
        st->epm_axis[j] = -u[j];
    }
    somac_state sst;
    somac_loads ld;
    if (somac_state_eval(v->ctx, v->N, r->theta, r->alpha, &sst) == SOMAC_OK &&
        somac_state_loads(v->ctx, &sst, &ld) == SOMAC_OK)
        for (int j = 0; j < 3; j++)
            st->B_tip[j] = ld.B[0][0] * r->fr.X[j] + ld.B[0][1] * r->fr.Y[j] +
                           ld.B[0][2] * r->fr.Z[j];
    st->clearance = INFINITY;
    for (int k = 0; k < r->c.n; k++) {
        st->contact_max = fmax(st->contact_max, r->c.fmag[k]);
        st->contact_sum += r->c.fmag[k];
    }
    /* the wall check on the whole body, denser than the contact points:
     * the centreline of the free chain, 8 pieces per spring */
    double pts[4 * NMAX + 8 * NMAX + 8][2];
    int np = somac_centreline(v->ctx, &sst, 8, pts, (int)(sizeof pts / sizeof pts[0]));
    for (int k = 0; k < np - 2; k++) { /* the last two: the base magnet */
        double w[3];
        to_world(&r->fr, pts[k], w);
        st->clearance = fmin(st->clearance, clearance(v, &r->fr, w, NULL) - v->rm);
    }
    st->det_err = NAN;
}

typedef struct {
    somac_nav_result *res;
    int cap;
} steps_buf;

static somac_nav_step *new_step(steps_buf *b)
{
    somac_nav_result *r = b->res;
    if (r->n == b->cap) {
        int nc = b->cap ? 2 * b->cap : 256;
        somac_nav_step *ns = realloc(r->steps, (size_t)nc * sizeof *ns);
        if (!ns)
            return NULL;
        r->steps = ns;
        b->cap = nc;
    }
    return &r->steps[r->n++];
}

static void target_point(const run *r, double q[3]);

/* Look through the camera: render, detect, pick the blob nearest the
 * projected target (the operator's choice).  Returns 1 with e (image
 * error) when a lumen is seen, 0 when not; det the detection error. */
static int look(run *r, unsigned char *img, double e[2], double *det, int *nblobs, double tpx[2],
                int *tvis)
{
    nav *v = r->v;
    /* detection on the camera's view at detect_width, errors in the
     * camera's pixels */
    somac_camera dc = v->o.camera;
    const somac_camera *cam = &dc;
    double scale = 1.0;
    if (v->o.detect_width > 0 && v->o.detect_width < dc.width) {
        scale = (double)dc.width / v->o.detect_width;
        dc.width = v->o.detect_width;
        dc.height = (int)lrint(dc.height / scale);
    }
    somac_camera_render(v->ph, cam, r->eye, r->dir, r->fr.X, img);
    double target[3];
    target_point(r, target);
    *tvis = somac_camera_project(cam, r->eye, r->dir, r->fr.X, target, tpx);
    if (*tvis && (tpx[0] < 0 || tpx[1] < 0 || tpx[0] > cam->width || tpx[1] > cam->height))
        *tvis = 0;
    *det = NAN;
    /* Dark regions at Otsu's level and below it (two lumens seen far off
     * merge at Otsu's level); the operator's choice: the region whose
     * centre is nearest the intended lumen over the levels, or with no
     * intended lumen in view, the largest at Otsu's level. */
    somac_blob bl[16], pick = {{0, 0}, 0};
    int minarea = cam->width * cam->height / 2000 + 1, otsu_level = 0, found = 0;
    static const double frac[] = {1.0, 0.6, 0.35, 0.2};
    double bd = DBL_MAX;
    *nblobs = 0;
    for (int i = 0; i < 4; i++) {
        int lv = i == 0 ? -1 : (int)(frac[i] * otsu_level);
        int m = somac_lumen_detect(img, cam->width, cam->height, minarea, lv, bl, 16,
                                   i == 0 ? &otsu_level : NULL);
        if (m < 0)
            m = 0;
        if (i == 0)
            *nblobs = m;
        for (int k = 0; k < m; k++) {
            if (bl[k].area > 0.7 * cam->width * cam->height)
                continue; /* no contrast: not a lumen */
            double d = *tvis ? hypot(bl[k].c[0] - tpx[0], bl[k].c[1] - tpx[1])
                             : (i == 0 ? -(double)bl[k].area : DBL_MAX);
            if (d < bd) {
                bd = d;
                pick = bl[k];
                found = 1;
            }
        }
    }
    if (!found)
        return 0;
    somac_blob *blp = &pick;
    e[0] = scale * (blp->c[0] - 0.5 * cam->width);
    e[1] = scale * (blp->c[1] - 0.5 * cam->height);
    /* the detection error: only with the intended lumen open ahead (not
     * the dead end of the path within the look-ahead) */
    if (*tvis && r->sig_tip + v->o.look_ahead < v->L)
        *det = scale * hypot(blp->c[0] - tpx[0], blp->c[1] - tpx[1]);
    tpx[0] *= scale;
    tpx[1] *= scale;
    return 1;
}

/* The signed in-plane image error of the true target, for the model-based
 * mode [px]: the target's u minus the centre. */
static int model_error(run *r, double e[2])
{
    nav *v = r->v;
    double target[3], px[2];
    target_point(r, target);
    if (!somac_camera_project(&v->o.camera, r->eye, r->dir, r->fr.X, target, px))
        return 0;
    e[0] = px[0] - 0.5 * v->o.camera.width;
    e[1] = px[1] - 0.5 * v->o.camera.height;
    return 1;
}

/* The true lumen centre the operator aims at: the path point look_ahead
 * beyond the tip, or, when a path node (a bifurcation) lies within twice
 * that, the middle of the branch after it (the chosen child's lumen). */
static void target_point(const run *r, double q[3])
{
    const nav *v = r->v;
    double s = r->sig_tip + v->o.look_ahead;
    for (int i = 1; i < v->ne; i++)
        if (v->Lc[i] > r->sig_tip + 1e-3 && v->Lc[i] < r->sig_tip + 2.0 * v->o.look_ahead) {
            s = fmax(s, 0.5 * (v->Lc[i] + v->Lc[i + 1]));
            break;
        }
    path_point(v, s, q);
}

static int on_path_branch(const nav *v, int b)
{
    for (int e = 0; e < v->ne; e++)
        if (v->ph->pbr[v->path][e] == b)
            return 1;
    return 0;
}

static int fail_run(somac_nav_result *res, const char *fmt, double a, double b)
{
    res->reached = 0;
    snprintf(res->reason, sizeof res->reason, fmt, a, b);
    return SOMAC_OK;
}

/* Move the base to s (sub-steps when the chain would enter the wall). */
static int push_to(run *r, double s_new, char *why, size_t n)
{
    double s0 = r->s, a0[NMAX], th0 = r->theta, psi0 = r->psi;
    memcpy(a0, r->alpha, sizeof a0);
    int parts = 1;
    for (int tries = 0; tries < 7; tries++, parts *= 2) {
        r->s = s0;
        r->theta = th0;
        r->psi = psi0;
        memcpy(r->alpha, a0, sizeof a0);
        int ok = 1;
        for (int k = 1; k <= parts && ok; k++) {
            double Zold[3];
            memcpy(Zold, r->fr.Z, sizeof Zold);
            r->s = s0 + (s_new - s0) * k / parts;
            frame f2;
            base_frame(r->v, r->s, r->plane, &f2);
            double cz[3];
            cross(Zold, f2.Z, cz);
            double dpsi = atan2(somac__v3_dot(cz, f2.X), somac__v3_dot(Zold, f2.Z));
            r->psi += dpsi;     /* keep the field's direction in the plane */
            r->theta -= dpsi;
            /* warm start: the base spring takes the base's turn, so the
             * distal chain keeps its direction; else the chain as it was */
            double keep[NMAX];
            memcpy(keep, r->alpha, sizeof keep);
            r->alpha[r->v->N - 1] -= dpsi;
            ok = run_solve(r, why, n) == SOMAC_OK;
            if (!ok) {
                memcpy(r->alpha, keep, sizeof keep);
                ok = run_solve(r, why, n) == SOMAC_OK;
            }
        }
        if (ok)
            return SOMAC_OK;
    }
    return SOMAC_ENOCONV;
}

int somac_navigate(somac *s, const somac_phantom *ph, int path, const somac_nav_opts *o,
                   somac_nav_frame_fn frame_fn, void *user,
                   void (*progress)(int done, int total, void *), void *puser,
                   somac_nav_result *res)
{
    if (!res)
        return s ? somac__fail(s, SOMAC_EINVAL, "navigate: no result") : SOMAC_EINVAL;
    memset(res, 0, sizeof *res);
    nav v;
    int rc = nav_init(s, ph, path, o, &v);
    if (rc) {
        nav_free(&v);
        return rc;
    }
    res->path_length = v.L;
    res->min_clearance = INFINITY;
    /* A lumen narrower than the catheter is refused before the run. */
    for (int i = 0; i < ph->plen[path]; i++) {
        int nd = ph->pnode[path][i];
        if (ph->r[nd] <= v.rm) {
            snprintf(res->reason, sizeof res->reason,
                     "the lumen at node \"%s\" (radius %.3g mm) is narrower than the magnets "
                     "(radius %.3g mm)", ph->id[nd], ph->r[nd] * 1e3, v.rm * 1e3);
            nav_free(&v);
            return somac__ok(s);
        }
    }
    const somac_camera *cam = &v.o.camera;
    unsigned char *img = malloc((size_t)cam->width * (size_t)cam->height);
    unsigned char *frame_img = malloc((size_t)cam->width * (size_t)cam->height);
    if (!img || !frame_img) {
        free(frame_img);
        free(img);
        nav_free(&v);
        return somac__fail(s, SOMAC_ENOMEM, "navigate: out of memory");
    }
    run r;
    memset(&r, 0, sizeof r);
    r.v = &v;
    r.theta = v.o.theta0;
    char why[200] = "";
    steps_buf sb = {res, 0};
    int total = (int)ceil(v.Lf / v.o.step);
    rc = run_solve(&r, why, sizeof why);
    if (rc) {
        fail_run(res, "the start state cannot be solved", 0, 0);
        snprintf(res->reason, sizeof res->reason, "the start state cannot be solved: %.120s", why);
        goto done;
    }
    double J[2] = {0, 0}, e[2] = {0, 0};
    int jinit = 0, iters = 0, pushed = 1, pushes = 0, oom = 0, reprobe = 0;
    int since_best = 0, stalled_run = 0, force_stall = 0;
    double best_e = INFINITY, best_th = r.theta;
    for (;;) {
        somac_nav_step *st = new_step(&sb);
        if (!st) {
            oom = 1;
            break;
        }
        record(&r, st);
        st->push = pushed;
        double det, tpx[2];
        int tvis, nbl;
        int seen = look(&r, img, e, &det, &nbl, tpx, &tvis);
        st->blobs = nbl;
        st->det_err = det;
        if (seen) {
            st->err[0] = e[0];
            st->err[1] = e[1];
        } else {
            st->err[0] = st->err[1] = NAN;
        }
        res->max_force = fmax(res->max_force, st->contact_max);
        res->min_clearance = fmin(res->min_clearance, st->clearance);
        if (isfinite(det))
            res->max_image_error = fmax(res->max_image_error, det);
        if (frame_fn && (pushes % v.o.frames_every == 0)) { /* at the camera's size */
            somac_camera_render(ph, cam, r.eye, r.dir, r.fr.X, frame_img);
            frame_fn(frame_img, cam->width, cam->height, res->n - 1, user);
        }
        pushed = 0;
        /* the EPM's reach */
        if (v.reach > 0.0 && somac__v3_dist(st->epm, v.rbase) > v.reach) {
            fail_run(res, "the EPM cannot reach: it would be %.1f mm from the robot base "
                     "(reach %.1f mm)", somac__v3_dist(st->epm, v.rbase) * 1e3, v.reach * 1e3);
            break;
        }
        /* arrived? */
        if (r.tip_edge == v.ne - 1 && r.sig_tip >= v.L - 3e-3) {
            res->reached = 1;
            break;
        }
        /* in a branch off the path? */
        int b = somac__branch_at(ph, r.tip);
        if (b >= 0 && !on_path_branch(&v, b)) {
            double dpath;
            int ee;
            path_project(&v, r.tip, 0, &ee, &dpath);
            int inside_path = 0;
            for (int k = 0; k < v.ne && !inside_path; k++) {
                int br = ph->pbr[path][k];
                int idx[1] = {br};
                if (somac__clearance_sub(ph, idx, 1, r.tip, NULL) > -v.rm)
                    inside_path = 1;
            }
            if (!inside_path) {
                snprintf(res->reason, sizeof res->reason,
                         "the tip entered branch \"%s\"-\"%s\", off the path, at insertion %.1f mm",
                         ph->id[ph->br[b][0]], ph->id[ph->br[b][1]], r.s * 1e3);
                break;
            }
        }
        double em[2] = {0, 0};
        int have = v.o.model_based ? model_error(&r, em) : seen;
        if (v.o.model_based)
            e[0] = em[0], e[1] = em[1];
        int final_edge = r.tip_edge == v.ne - 1;
        if (!have && !final_edge) {
            double tq[3], dq[3];
            target_point(&r, tq);
            for (int j = 0; j < 3; j++)
                dq[j] = tq[j] - r.eye[j];
            fail_run(res, "no lumen in view at insertion %.1f mm: the intended lumen is %.0f deg "
                     "off the tip's axis (a turn the tip cannot be steered into view of)",
                     r.s * 1e3, angle_between(r.dir, dq) * 180.0 / M_PI);
            break;
        }
        /* The planar model steers in the plane only: the image's u (the
         * in-plane direction) is the error; v (out of the plane) is recorded. */
        /* best error of this push so far, and a stall: no better in 8 */
        if (have && fabs(e[0]) < best_e - 0.05 * v.o.tol_px) {
            best_e = fabs(e[0]);
            best_th = r.theta;
            since_best = 0;
        } else if (have) {
            since_best++;
        }
        int stall = have && ((since_best >= 8 && iters >= 8) || force_stall);
        force_stall = 0;
        if (stall) {
            /* the field cannot bring the lumen nearer the centre here (the
             * tip's reach is at its limit): push at the best field found,
             * as the operator does, while the lumen stays in view; a run of
             * more than 40 such pushes is a failure */
            if (++stalled_run > 40) {
                fail_run(res, "the design cannot bend toward the lumen: %.1f px off after 40 "
                         "stalled pushes at insertion %.1f mm", best_e, r.s * 1e3);
                break;
            }
            res->stalled++;
            r.theta = best_th;
            if (run_solve(&r, why, sizeof why)) {
                snprintf(res->reason, sizeof res->reason, "the best state cannot be solved: %.120s",
                         why);
                break;
            }
        }
        if (!have || stall || fabs(e[0]) < v.o.tol_px) {
            if (!stall)
                stalled_run = 0;
            best_e = INFINITY;
            since_best = 0;
            /* push */
            if (have && !stall)
                res->max_ctrl_error = fmax(res->max_ctrl_error, fabs(e[0]));
            if (r.s + v.o.step > v.Lf + 1e-12) {
                fail_run(res, "the base reached the path's end before the tip (tip %.1f mm short)",
                         (v.L - r.sig_tip) * 1e3, 0);
                break;
            }
            if (push_to(&r, r.s + v.o.step, why, sizeof why)) {
                snprintf(res->reason, sizeof res->reason,
                         "the push to insertion %.1f mm cannot be solved: %.120s",
                         (r.s + v.o.step) * 1e3, why);
                break;
            }
            /* the plane of the edge the tip is on */
            r.plane = r.tip_edge;
            pushes++;
            pushed = 1;
            iters = 0;
            if (progress)
                progress(pushes, total, puser);
            continue;
        }
        if (++iters > v.o.budget) {
            fail_run(res, "the controller did not bring the image error under the tolerance "
                     "within its budget (%.1f px at insertion %.1f mm)", fabs(e[0]),
                     r.s * 1e3);
            break;
        }
        /* the controller */
        double th_old = r.theta, e_old[2] = {e[0], e[1]}, a_old[NMAX];
        memcpy(a_old, r.alpha, sizeof a_old);
        if (!jinit || v.o.model_based) {
            /* probing move (model-free: once; model-based: the model's derivative) */
            r.theta = th_old + v.o.probe;
            if (run_solve(&r, why, sizeof why)) {
                snprintf(res->reason, sizeof res->reason, "a probing move cannot be solved: %.120s",
                         why);
                break;
            }
            double ep[2], d2, t2[2];
            int tv2, nb2, ok2;
            if (v.o.model_based)
                ok2 = model_error(&r, ep);
            else
                ok2 = look(&r, img, ep, &d2, &nb2, t2, &tv2);
            if (!ok2) {
                fail_run(res, "the lumen left the view while probing at insertion %.1f mm",
                         r.s * 1e3, 0);
                break;
            }
            J[0] = (ep[0] - e_old[0]) / v.o.probe;
            J[1] = (ep[1] - e_old[1]) / v.o.probe;
            jinit = 1;
            r.theta = th_old;
            memcpy(r.alpha, a_old, sizeof a_old);
            if (run_solve(&r, why, sizeof why))
                break;
        }
        double jj = J[0] * J[0];
        if (!(jj > 1.0)) { /* under 1 px/rad: probe again, once */
            if (reprobe++ == 0) {
                jinit = 0;
                continue;
            }
            /* the tip is held by the wall: push on (a stall) */
            reprobe = 0;
            force_stall = 1;
            continue;
        }
        reprobe = 0;
        double dth = -e[0] / J[0];
        if (dth > v.o.max_dtheta)
            dth = v.o.max_dtheta;
        if (dth < -v.o.max_dtheta)
            dth = -v.o.max_dtheta;
        r.theta = th_old + dth;
        int bad = run_solve(&r, why, sizeof why);
        for (int h = 0; bad && h < 4; h++) { /* a smaller turn of the field */
            memcpy(r.alpha, a_old, sizeof a_old);
            dth *= 0.5;
            r.theta = th_old + dth;
            bad = run_solve(&r, why, sizeof why);
        }
        if (bad) {
            snprintf(res->reason, sizeof res->reason,
                     "the state at theta = %.1f deg, insertion %.1f mm cannot be solved: %.120s",
                     r.theta * 180.0 / M_PI, r.s * 1e3, why);
            break;
        }
        if (!v.o.model_based) { /* Broyden's update with the new image */
            double en[2], d3, t3[2];
            int tv3, nb3;
            if (look(&r, img, en, &d3, &nb3, t3, &tv3)) {
                double de[2] = {en[0] - e_old[0] - J[0] * dth, en[1] - e_old[1] - J[1] * dth};
                J[0] += de[0] / dth;
                J[1] += de[1] / dth;
                /* the error grew against the model of J: a jump (a lumen
                 * came into or left view, the chain snapped): probe again */
                if (fabs(en[0]) > 1.5 * fabs(e_old[0]) + v.o.tol_px)
                    jinit = 0;
            }
        }
    }
    if (oom) {
        rc = somac__fail(s, SOMAC_ENOMEM, "navigate: out of memory");
        goto out;
    }
done:
    res->pushes = r.s > 0 ? (int)lrint(r.s / v.o.step) : 0;
    res->max_penetration = res->min_clearance < 0.0 ? -res->min_clearance : 0.0;
    rc = somac__ok(s);
out:
    free(img);
    free(frame_img);
    nav_free(&v);
    if (rc)
        somac_nav_result_free(res);
    return rc;
}

void somac_nav_result_free(somac_nav_result *r)
{
    if (!r)
        return;
    free(r->steps);
    r->steps = NULL;
    r->n = 0;
}

int somac_nav_solve(somac *s, const somac_phantom *ph, int path, const somac_nav_opts *o,
                    double insertion, double theta, double *alpha, somac_nav_step *st)
{
    nav v;
    int rc = nav_init(s, ph, path, o, &v);
    if (!rc) {
        run r;
        memset(&r, 0, sizeof r);
        r.v = &v;
        r.s = insertion;
        r.theta = theta;
        memcpy(r.alpha, alpha, (size_t)v.N * sizeof(double));
        char why[200];
        if (run_solve(&r, why, sizeof why)) {
            rc = somac__fail(s, SOMAC_ENOCONV, "%s", why);
        } else {
            memcpy(alpha, r.alpha, (size_t)v.N * sizeof(double));
            record(&r, st);
            rc = somac__ok(s);
        }
    }
    nav_free(&v);
    return rc;
}
