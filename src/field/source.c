/* source.c -- what every source shares: evaluation through the type table,
 * name, tip dependence, free; messages, frames, Gauss-Legendre nodes. */
#define _GNU_SOURCE /* sincos() */
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "field_impl.h"

_Static_assert((int)SOMAC_FIELD_EINVAL == (int)SOMAC_EINVAL, "somac__msg() returns SOMAC_EINVAL");

/* the next source's serial number (0 is never one: the memo's empty slot) */
static atomic_ullong next_serial = 1;

somac_source *somac__source_alloc(size_t size, const somac__source_type *type,
                                  somac_tip_dependence tip)
{
    somac_source *s = calloc(1, size);
    if (s) {
        s->type = type;
        s->tip = tip;
        s->serial = atomic_fetch_add(&next_serial, 1);
    }
    return s;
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

int somac__source_eval_dG(const somac_source *s, double theta, const double tip[3], int n,
                          const double (*p)[3], somac_field_value *v, double (*dG)[5][3][3],
                          int *have, char *msg, size_t msglen)
{
    int bad = !s || !isfinite(theta) || (s->tip != SOMAC_TIP_NONE && (!tip || !somac__finite3(tip)));
    for (int i = 0; i < n && !bad; i++)
        bad = !somac__finite3(p[i]);
    if (bad || !s->type->eval_dG) { /* one at a time, with its messages */
        for (int i = 0; i < n; i++) {
            if (have)
                have[i] = 0;
            int rc = somac_source_eval_full(s, theta, tip, p[i], &v[i], msg, msglen);
            if (rc)
                return rc;
        }
        return SOMAC_FIELD_OK;
    }
    return s->type->eval_dG(s, theta, tip, n, p, v, dG, have, msg, msglen);
}

unsigned long long somac__source_serial(const somac_source *s)
{
    return s ? s->serial : 0;
}

/* The evaluation memo (field_jac.h), per thread, in two rings: the last
 * MEMO_NEW evaluations, and MEMO_KEPT of them that were asked for again.  A
 * solve's converged point is asked for again at once (the state's torques)
 * and once more after the next states' solves (its loads, a few dozen
 * evaluations later): the first hit keeps it. */
enum { MEMO_NEW = 4, MEMO_KEPT = 8, MEMO_KEY = 4 + 3 * SOMAC__MEMO_N };
typedef struct memo_entry {
    unsigned long long serial; /* the source's; 0: empty */
    int n;                     /* points */
    double key[MEMO_KEY];      /* theta, the tip (0 if not followed), the points [rad, m] */
    somac_field_value v[SOMAC__MEMO_N];
} memo_entry;
typedef struct memo_ring {
    memo_entry e[MEMO_NEW + MEMO_KEPT]; /* new ones in [0, MEMO_NEW), kept ones after */
    int next_new, next_kept;            /* the slots written next */
} memo_ring;
/* This thread's memo, allocated on its first evaluation and freed when the
 * thread ends (memo_key): not 21 kB of static TLS, which every new thread
 * (the CLI's writers too) zeroes at its start, ~6 page faults each. */
static _Thread_local memo_ring *memo_tls;
static pthread_key_t memo_key;
static pthread_once_t memo_once = PTHREAD_ONCE_INIT;
static int memo_key_ok;

static void memo_key_make(void)
{
    memo_key_ok = pthread_key_create(&memo_key, free) == 0;
}

/* this thread's memo, NULL when out of memory (then nothing is memoised) */
static memo_ring *memo_get(void)
{
    if (!memo_tls) {
        pthread_once(&memo_once, memo_key_make);
        memo_ring *m = memo_key_ok ? calloc(1, sizeof *m) : NULL;
        if (m && pthread_setspecific(memo_key, m) != 0) {
            free(m);
            m = NULL;
        }
        memo_tls = m;
    }
    return memo_tls;
}

/* The memo's key of an evaluation (theta, the tip where s follows it, the
 * points) in key; its length in bytes. */
static size_t memo_key_of(const somac_source *s, double theta, const double tip[3], int n,
                          const double (*p)[3], double key[MEMO_KEY])
{
    int follows = s->tip != SOMAC_TIP_NONE && tip;
    key[0] = theta;
    for (int i = 0; i < 3; i++)
        key[1 + i] = follows ? tip[i] : 0.0;
    for (int i = 0; i < n; i++)
        for (int k = 0; k < 3; k++)
            key[4 + 3 * i + k] = p[i][k];
    return sizeof(double) * (size_t)(4 + 3 * n);
}

/* The entry of mr with s's serial, n points and key (kb bytes), kept if it
 * was a new one (it was asked for again); NULL if none. */
static const memo_entry *memo_find(memo_ring *mr, const somac_source *s, int n,
                                   const double *key, size_t kb)
{
    for (int e = 0; e < MEMO_NEW + MEMO_KEPT; e++) {
        memo_entry *m = &mr->e[e];
        /* theta first (bit for bit): most entries of a solve differ there */
        if (m->serial != s->serial || m->n != n || memcmp(m->key, key, sizeof key[0]) != 0
            || memcmp(m->key, key, kb) != 0)
            continue;
        if (e < MEMO_NEW) { /* asked for again: kept */
            memo_entry *k = &mr->e[MEMO_NEW + mr->next_kept];
            *k = *m;
            mr->next_kept = (mr->next_kept + 1) % MEMO_KEPT;
            return k;
        }
        return m;
    }
    return NULL;
}

int somac__source_eval_memo(const somac_source *s, double theta, const double tip[3], int n,
                            const double (*p)[3], somac_field_value *v, double (*dG)[5][3][3],
                            int *have, char *msg, size_t msglen)
{
    /* (an evaluation with dG is a Newton step's: its point is not asked for
     * again, the solves' last points are evaluated without dG) */
    if (dG)
        return somac__source_eval_dG(s, theta, tip, n, p, v, dG, have, msg, msglen);
    memo_ring *mr = s && n >= 1 && n <= SOMAC__MEMO_N ? memo_get() : NULL;
    if (!mr)
        return somac__source_eval_dG(s, theta, tip, n, p, v, dG, have, msg, msglen);
    double key[MEMO_KEY];
    size_t kb = memo_key_of(s, theta, tip, n, p, key);
    const memo_entry *hit = memo_find(mr, s, n, key, kb);
    if (hit) {
        memcpy(v, hit->v, sizeof *v * (size_t)n);
        if (have)
            for (int i = 0; i < n; i++)
                have[i] = 0;
        return SOMAC_FIELD_OK;
    }
    int rc = somac__source_eval_dG(s, theta, tip, n, p, v, NULL, have, msg, msglen);
    if (rc == SOMAC_FIELD_OK) {
        memo_entry *m = &mr->e[mr->next_new];
        mr->next_new = (mr->next_new + 1) % MEMO_NEW;
        m->serial = s->serial;
        m->n = n;
        memcpy(m->key, key, kb);
        memcpy(m->v, v, sizeof *v * (size_t)n);
    }
    return rc;
}

int somac__source_memo_keep(const somac_source *s, double theta, const double tip[3], int n,
                            const double (*p)[3])
{
    memo_ring *mr = s && n >= 1 && n <= SOMAC__MEMO_N ? memo_get() : NULL;
    if (!mr)
        return 0;
    double key[MEMO_KEY];
    size_t kb = memo_key_of(s, theta, tip, n, p, key);
    return memo_find(mr, s, n, key, kb) != NULL;
}

int somac__source_contact_n(const somac_source *s, double theta, const double tip[3], int n,
                            const double (*p)[3], double r, char *what, size_t len)
{
    if (!s || !s->type->contact || !isfinite(theta)
        || (s->tip != SOMAC_TIP_NONE && (!tip || !somac__finite3(tip))))
        return 0;
    for (int i = 0; i < n; i++)
        if (!somac__finite3(p[i]))
            return 0;
    return somac__source_contact_finite(s, theta, tip, n, p, r, what, len);
}

int somac__source_contact_finite(const somac_source *s, double theta, const double tip[3], int n,
                                 const double (*p)[3], double r, char *what, size_t len)
{
    return s && s->type->contact ? s->type->contact(s, theta, tip, n, p, r, what, len) : 0;
}

int somac__source_contact(const somac_source *s, double theta, const double tip[3],
                          const double p[3], double r, char *what, size_t len)
{
    return somac__source_contact_n(s, theta, tip, 1, (const double(*)[3])p, r, what, len) != 0;
}

int somac__parts_contact(somac_source *const *parts, int np, double theta, const double tip[3],
                         int n, const double (*p)[3], double r, int *part, char *what,
                         size_t len)
{
    int first = 0;
    for (int k = 0; k < np; k++) {
        char w[96];
        int i = somac__source_contact_n(parts[k], theta, tip, first ? first - 1 : n, p, r, w,
                                        sizeof w);
        if (i && (!first || i < first)) { /* an earlier point than the parts before */
            first = i;
            *part = k + 1;
            snprintf(what, len, "%s", w);
        }
    }
    return first;
}

double somac__ring_distance(double rho, double z, double r0, double r1, double z0, double z1)
{
    double dr = fmax(fmax(r0 - rho, rho - r1), 0), dz = fmax(fmax(z0 - z, z - z1), 0);
    return sqrt(dr * dr + dz * dz);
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

void somac__frame_theta(double theta, double sign, double Q[3][3], double u[3])
{
    /* the last theta's sincos per thread (a forward solve, and a solve's
     * contact tests, turn the same theta again and again) */
    static _Thread_local double th_last = NAN, st_last = NAN, ct_last = NAN;
    double st, ct;
    if (memcmp(&theta, &th_last, sizeof theta) == 0) {
        st = st_last;
        ct = ct_last;
    } else {
        sincos(theta, &st, &ct);
        th_last = theta;
        st_last = st;
        ct_last = ct;
    }
    u[0] = 0;
    u[1] = -st;
    u[2] = ct;
    Q[0][0] = 1;
    Q[0][1] = Q[0][2] = Q[1][0] = Q[2][0] = 0;
    Q[1][1] = sign * ct; /* e2 = e3 x x_hat = (0, e3_z, -e3_y) */
    Q[2][1] = sign * st;
    Q[1][2] = -sign * st;
    Q[2][2] = sign * ct;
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


/* The form T(u, v, w) of somac__axi (field_impl.h) from xu = X.u, uz = u_z,
 * uv = (u.v) across the axis, ...  (Inlined: the four forms of a point share
 * their products.) */
static inline __attribute__((always_inline)) double
axi_form(const somac__axi *j, double r2, double xu, double xv, double xw, double uz, double vz,
         double wz, double uv, double uw, double vw)
{
    return j->q * (xu * vw + xv * uw + xw * uv) + j->r * xu * xv * xw
           + j->fz * (uz * vw + vz * uw + wz * uv)
           + j->qz * (uz * xv * xw + vz * xu * xw + wz * xu * xv)
           - (4 * j->q + r2 * j->r) * (uz * vz * xw + uz * wz * xv + vz * wz * xu)
           - (2 * j->fz + r2 * j->qz) * uz * vz * wz;
}

/* World e_y, e_z in the local frame: Y = Q^T e_y (row 1 of Q), Z = row 2. */
void somac__axi_t4(const somac__axi *j, const double pl[3], const double Q[3][3],
                   double t4[4])
{
    const double *Y = Q[1], *Z = Q[2];
    double r2 = pl[0] * pl[0] + pl[1] * pl[1];
    double xy = pl[0] * Y[0] + pl[1] * Y[1], xz = pl[0] * Z[0] + pl[1] * Z[1];
    double yy = Y[0] * Y[0] + Y[1] * Y[1], yz = Y[0] * Z[0] + Y[1] * Z[1];
    double zz = Z[0] * Z[0] + Z[1] * Z[1], Yz = Y[2], Zz = Z[2];
    t4[0] += axi_form(j, r2, xy, xy, xy, Yz, Yz, Yz, yy, yy, yy);
    t4[1] += axi_form(j, r2, xy, xy, xz, Yz, Yz, Zz, yy, yz, yz);
    t4[2] += axi_form(j, r2, xy, xz, xz, Yz, Zz, Zz, yz, yz, zz);
    t4[3] += axi_form(j, r2, xz, xz, xz, Zz, Zz, Zz, zz, zz, zz);
}

/* The form at X = (0, y) with u, v, w in the y-z plane. */

/* T(u, v, w) = sum L_{abc} u_a v_b w_c of a symmetric 2-D tensor (a, b, c in
 * local y, z), at u, v, w = the local images of world e_y, e_z. */

/* T_ijk = 3 mu0 / (4 pi r^5) [delta_ij m_k + delta_ik m_j + delta_jk m_i
 *   - 5/r^2 ((m.r)(delta_ij r_k + delta_ik r_j + delta_jk r_i)
 *            + m_i r_j r_k + m_j r_i r_k + m_k r_i r_j)
 *   + 35 (m.r) r_i r_j r_k / r^4]   (the derivative of somac__dipole_bg's G),
 * as T(u, v, w) from the products d_ab = e_a.e_b, mu_a = m.e_a, ru_a = r.e_a of
 * (e_0, e_1, e_2) = (u, v, w); k = 3 mu0 / (4 pi r^5), q5 = 5 / r^2, c35 = 35 (m.r),
 * r4 = r^4 (formed once for the four forms below). */
static inline __attribute__((always_inline)) double
dipole_form(double k, double mr, double q5, double c35, double r4, double d01, double d02,
            double d12, double mu0, double mu1, double mu2, double ru0, double ru1, double ru2)
{
    return k * (d01 * mu2 + d02 * mu1 + d12 * mu0
                - q5 * (mr * (d01 * ru2 + d02 * ru1 + d12 * ru0) + mu0 * ru1 * ru2 + mu1 * ru0 * ru2
                        + mu2 * ru0 * ru1)
                + c35 * ru0 * ru1 * ru2 / r4);
}

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

void somac__dipole_t4(const double m[3], const double r[3], const double Q[3][3],
                      double t4[4])
{
    const double *Y = Q[1], *Z = Q[2];
    double r2 = dot3(r, r), mr = dot3(m, r);
    double k = 3 * SOMAC_MU0 / (4 * M_PI * r2 * r2 * sqrt(r2)), q5 = 5 / r2, c35 = 35 * mr;
    double r4 = r2 * r2, yy = dot3(Y, Y), yz = dot3(Y, Z), zz = dot3(Z, Z);
    double my = dot3(m, Y), mz = dot3(m, Z), ry = dot3(r, Y), rz = dot3(r, Z);
    t4[0] += dipole_form(k, mr, q5, c35, r4, yy, yy, yy, my, my, my, ry, ry, ry);
    t4[1] += dipole_form(k, mr, q5, c35, r4, yy, yz, yz, my, my, mz, ry, ry, rz);
    t4[2] += dipole_form(k, mr, q5, c35, r4, yz, yz, zz, my, mz, mz, ry, rz, rz);
    t4[3] += dipole_form(k, mr, q5, c35, r4, zz, zz, zz, mz, mz, mz, rz, rz, rz);
}

/* G_theta(p) = R G_0(R^T (p - c)) R^T gives, as somac__rigid_dtheta() for B,
 * dG/dtheta = [x]G - G[x] - T (x_hat x (p - c)); its in-plane block of
 * [x]G - G[x] is ((-2 G_yz, G_yy - G_zz), (G_yy - G_zz, 2 G_yz)). */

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
