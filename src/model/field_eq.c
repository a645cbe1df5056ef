/* field_eq.c -- the equilibrium in a general field source (MODEL.md,
 * "Non-uniform fields"): B, G at every magnet centre p_i, the field torque
 * (m_i x B(p_i))_x and the moments of the gradient forces F_i = G(p_i)^T m_i
 * about the distal end of spring n, s_n = p_n - (l_m/2) z_n:
 *   T_n = sum_{i<=n} [ (m_i x B_i)_x + ((p_i - s_n) x F_i)_x ] + t_in,n + t_eq,n.
 * plus, with [magnet] density and [gravity] g, the weight rho V g of every
 * magnet in F_i (the magnet mass only).  With a uniform field and no gravity
 * F_i = 0 and this is eq. (8); that case takes the fast path of
 * equilibrium.c instead.
 *
 * Jacobian.  The field-torque terms need G (B moves with p_i), dB/dtheta
 * and dB/dtip (sources that follow the tip); the gradient-force terms their
 * lever arms (p_i - s_n), the moment direction (F changes with m_i through
 * G^T dm_i) and the change of G itself with p, theta and the tip: the third
 * derivatives of the potential, which the sources give analytically with
 * the field in one evaluation (somac__source_eval_dG: loops, coil pairs and
 * coils, the exact cylinder off its axis, the dipole, sums of those).  The
 * Jacobian is then exact and Newton quadratic (2-3 steps, as in the uniform
 * field).  A source without them there (a coil system; the cylinder close
 * to its own axis) drops those terms for that magnet: an inexact Newton
 * whose residual, and so root, is still exact, and which still contracts
 * (the dropped terms are the gradient force's, small against the field
 * torque's; tests/test_source_eq.c checks the root).  s->exact_jac (tests)
 * takes the dG terms from central differences of G instead, exact up to
 * O(h^2): the reference the analytic ones are checked against.
 */
#include <stdio.h>
#include <string.h>

#include "field/field_jac.h"
#include "model_impl.h"
#include "arc_math.h"

/* B, G, dB/dtheta, dB/dtip at p (src NULL: the uniform field Bu u(theta)),
 * or -1 when the source rejects p. */
static int eval_uniform(double Bu, double theta, somac_field_value *v)
{
    memset(v, 0, sizeof *v);
    v->B[1] = -Bu * sin(theta);
    v->B[2] = Bu * cos(theta);
    v->dB_dtheta[1] = -Bu * cos(theta);
    v->dB_dtheta[2] = -Bu * sin(theta);
    return 0;
}

static int eval_at(const somac_source *src, double theta, const double tip[3],
                   const double p[3], somac_field_value *v)
{
    if (somac_source_eval_full(src, theta, tip, p, v, NULL, 0) != SOMAC_FIELD_OK)
        return -1;
    return 0;
}

/* Central-difference derivatives of G at magnet p along y, z, theta, tip y,
 * tip z: dG[k] (tests only). */
static int dG_fd(const somac_source *src, double theta, const double tip[3],
                 const double p[3], double dG[5][3][3])
{
    const double hp = 1e-7, ht = 1e-6;
    for (int k = 0; k < 5; k++) {
        somac_field_value a, b;
        double pp[3], pm[3], tp[3], tm[3], thp = theta, thm = theta, h = hp;
        memcpy(pp, p, sizeof pp);
        memcpy(pm, p, sizeof pm);
        memcpy(tp, tip, sizeof tp);
        memcpy(tm, tip, sizeof tm);
        if (k < 2) {
            pp[1 + k] += hp;
            pm[1 + k] -= hp;
        } else if (k == 2) {
            thp += ht;
            thm -= ht;
            h = ht;
        } else {
            tp[k - 2] += hp;
            tm[k - 2] -= hp;
        }
        if (eval_at(src, thp, tp, pp, &a) || eval_at(src, thm, tm, pm, &b))
            return -1;
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                dG[k][i][j] = (a.G[i][j] - b.G[i][j]) / (2.0 * h);
    }
    return 0;
}

/* A magnet's bounding radius hypot(d_m/2, l_m/2) [m], the last one per thread
 * kept (a library call per evaluation otherwise). */
static double ball_radius(const somac *s)
{
    static _Thread_local double d = -1.0, l = -1.0, r = 0.0;
    double dm = 0.5 * s->d.magnet_diameter, lm = 0.5 * s->lm;
    if (dm != d || lm != l) {
        r = hypot(dm, lm);
        d = dm;
        l = lm;
    }
    return r;
}

int somac__magnet_contact(const somac *s, const somac_source *src, double theta, int t,
                          const double (*pos)[2], double grow, char *what, size_t len)
{
    double r = grow * ball_radius(s);
    double tip[3] = {0.0, pos[0][0], pos[0][1]}, p[SOMAC__NMAX][3];
    for (int i = 0; i <= t; i++) {
        p[i][0] = 0.0;
        p[i][1] = pos[i][0];
        p[i][2] = pos[i][1];
    }
    char w[160];
    int i = somac__source_contact_n(src, theta, tip, t + 1, (const double(*)[3])p, r, w, sizeof w);
    if (i && len) /* (len 0: whether, without the text) */
        snprintf(what, len, "magnet %d %s at (%.2f, %.2f) mm", i, w, p[i - 1][1] * 1e3,
                 p[i - 1][2] * 1e3);
    return i != 0;
}

/* The spring torques T_n + t_in,n + t_eq,n of this thread's last evaluation
 * of F alone with neq = t (a solve's last one is at its converged point,
 * whose state's torques somac__fill_torque_src() asks for at once), with
 * everything they depend on: the context's numbers that enter them, the
 * field, theta, the angles and the magnet centres, bit for bit (a number
 * source_rows() comes to read for F must join rows_key). */
typedef struct rows_key {
    const somac *s;
    unsigned long long serial; /* the source's (0: none) */
    double m, h, ls, kdip, dm, lm, Bu, fg[3], theta;
    int t;
} rows_key;
static _Thread_local struct {
    int valid;
    rows_key k;
    double alpha[SOMAC__NMAX], pos[SOMAC__NMAX][2], tq[SOMAC__NMAX];
} last_rows;

static void rows_key_of(const somac *s, const somac__field *f, int t, double theta,
                        rows_key *k)
{
    memset(k, 0, sizeof *k); /* (the padding too: the keys are compared whole) */
    k->s = s;
    k->serial = somac__source_serial(f->src);
    k->m = s->m;
    k->h = s->h;
    k->ls = s->ls;
    k->kdip = s->kdip;
    k->dm = s->d.magnet_diameter;
    k->lm = s->lm;
    k->Bu = f->Bu;
    memcpy(k->fg, f->fg, sizeof k->fg);
    k->theta = theta;
    k->t = t;
}

/* Four doubles side by side (GCC's vector extension: each lane rounds as
 * the scalar operation, no contraction without FMA in the target), for the
 * Jacobian's columns; masks are lanes of all ones.  Macros, not functions:
 * a call passing 32-byte vectors between the AVX2 clone and code built for
 * the default target would not agree on the ABI (unoptimised builds do not
 * inline). */
typedef double v4 __attribute__((vector_size(32)));
typedef long long v4i __attribute__((vector_size(32)));
#define ld4(p) __extension__({ v4 ld4_; memcpy(&ld4_, (p), sizeof ld4_); ld4_; })
#define st4(p, v) __extension__({ v4 st4_ = (v); memcpy((p), &st4_, sizeof st4_); })
#define bc4(x) ((v4){(x), (x), (x), (x)})
#define bci4(x) ((v4i){(x), (x), (x), (x)})
#define col4(c0) ((v4i){(c0), (c0) + 1, (c0) + 2, (c0) + 3}) /* the block's column numbers */
#define sel4(m, a, b) ((v4)(((v4i)(a) & (m)) | ((v4i)(b) & ~(m)))) /* a where m, else b */

/* somac__source_rows() with, if tq != NULL, tq[n] = T_n + t_in,n + t_eq,n
 * (the torque on spring n: the row's numerator before its division by
 * k_b,n). */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("default", "avx2")))
#endif
static int source_rows(const somac *s, const somac__field *f, int t, double theta,
                       const somac__arc *arc, const double *cphi, const double *sphi,
                       const double (*pos)[2], const double *alpha, const double *kb, int neq,
                       double *F, double *J, somac_loads *loads, double *tq)
{
    const somac_source *src = f->src;
    int nc = t + 1;
    double m = s->m, h = s->h;
    double tip[3] = {0.0, pos[0][0], pos[0][1]};
    double e[SOMAC__NMAX][2], de[SOMAC__NMAX][2]; /* z_i and dz_i/dphi_i (y, z) */
    double tau[SOMAC__NMAX];                       /* (m_i x B_i)_x */
    double Fo[SOMAC__NMAX][3];                     /* force on magnet i [N] */
    /* by column c = 0 (theta), 1 + k (alpha_k), padded to whole vectors:
     * d tau_i / d(theta, alpha), d F_i (y, z) / d(theta, alpha) and
     * d p_i / d alpha_k (y, z; 0 in column 0 and where p_i does not move) */
    enum { NCP = SOMAC__SINCOS_PAD(SOMAC__NMAX + 1) };
    double dtau[SOMAC__NMAX][NCP], dFy[SOMAC__NMAX][NCP], dFz[SOMAC__NMAX][NCP];
    double dpy[SOMAC__NMAX][NCP], dpz[SOMAC__NMAX][NCP];
    int want = J != NULL, ncp = SOMAC__SINCOS_PAD(nc);
    /* a source that follows the tip: dB/dtip and dG/dtip terms in every
     * column (without it, column alpha_k has terms of magnets i <= k only) */
    int moves = src && somac_source_tip_dependence(src) != SOMAC_TIP_NONE;

    /* cos, sin of phi_i as somac__chain_arcs() forms them (phi_t = 0,
     * phi_i = phi_{i+1} + alpha_i by the arcs' rotations): no sincos; given
     * (cphi, sphi: the chain's own) or formed here the same way */
    double cpb[SOMAC__NMAX], spb[SOMAC__NMAX];
    const double *cph = cphi, *sph = sphi;
    if (!cph || !sph) {
        cpb[t] = 1.0;
        spb[t] = 0.0;
        for (int i = t - 1; i >= 0; i--) {
            cpb[i] = cpb[i + 1] * arc[i].ca - spb[i + 1] * arc[i].sa;
            spb[i] = spb[i + 1] * arc[i].ca + cpb[i + 1] * arc[i].sa;
        }
        cph = cpb;
        sph = spb;
    }
    for (int i = 0; i <= t; i++) {
        e[i][0] = -sph[i];
        e[i][1] = cph[i];
        de[i][0] = -cph[i];
        de[i][1] = -sph[i];
    }
    if (want) { /* (the Jacobian's alone) */
        /* by column c = 1 + k: d p_k / d alpha_k (the arc r(alpha_k) lives in
         * the frame of magnet k+1, angle phi_{k+1}) and p_k */
        double wy[NCP], wz[NCP], qy[NCP], qz[NCP];
        for (int c = 0; c < ncp; c++) {
            int k = c - 1, in = c >= 1 && c < nc;
            double c1 = in ? cph[k + 1] : 0.0, s1 = in ? sph[k + 1] : 0.0;
            double d0 = in ? arc[k].dr[0] : 0.0, d1 = in ? arc[k].dr[1] : 0.0;
            wy[c] = c1 * d0 - s1 * d1;
            wz[c] = s1 * d0 + c1 * d1;
            qy[c] = in ? pos[k][0] : 0.0;
            qz[c] = in ? pos[k][1] : 0.0;
        }
        for (int i = 0; i < t; i++) {
            /* alpha_k, k >= i: the rotation of magnets 1..k about x through
             * p_k, plus the arc; k < i moves magnets 1..k only (0) */
            v4 yi = bc4(pos[i][0]), zi = bc4(pos[i][1]);
            for (int c0 = 0; c0 < ncp; c0 += 4) {
                v4i col = col4(c0), on = (col > bci4(i)) & (col < bci4(nc));
                v4 ry = yi - ld4(qy + c0), rz = zi - ld4(qz + c0);
                st4(dpy[i] + c0, sel4(on, ld4(wy + c0) - rz, bc4(0.0)));
                st4(dpz[i] + c0, sel4(on, ld4(wz + c0) + ry, bc4(0.0)));
            }
        }
    }
    /* the field at every magnet in one call (with the analytic dG for J) */
    somac_field_value vv[SOMAC__NMAX];
    double pp[SOMAC__NMAX][3], dGv[SOMAC__NMAX][5][3][3];
    int have[SOMAC__NMAX], rc = 0;
    for (int i = 0; i <= t; i++) { /* (p_t, the base, for the contact test only) */
        pp[i][0] = 0.0;
        pp[i][1] = pos[i][0];
        pp[i][2] = pos[i][1];
        have[i] = 0;
    }
    if (!src)
        for (int i = 0; i < t; i++)
            eval_uniform(f->Bu, theta, &vv[i]); /* G = 0: no dG terms */
    else if (!want || !s->exact_jac) /* F alone: the field without dG (from the memo
                                      * where these points were evaluated) */
        rc = somac__source_eval_memo(src, theta, tip, t, (const double(*)[3])pp, vv,
                                     want ? dGv : NULL, want ? have : NULL, NULL, 0);
    else
        for (int i = 0; i < t && !rc; i++)
            rc = eval_at(src, theta, tip, pp[i], &vv[i]);
    /* somac__magnet_contact() on the points at hand (finite: the field was
     * evaluated at p_1..p_t, and p_t+1, the base, is the origin) */
    char why[8];
    double rb = ball_radius(s);
    if (rc || (src && somac__source_contact_finite(src, theta, tip, t + 1,
                                                   (const double(*)[3])pp, rb, why, sizeof why))) {
        if (!want)
            last_rows.valid = 0;
        for (int n = 0; n < neq; n++) /* no equilibrium through a wire or a magnet */
            F[n] = NAN;
        return -1;
    }
    for (int i = 0; i < t; i++) {
        const somac_field_value *v = &vv[i];
        const double *p = pp[i];
        double (*dGk)[3][3] = dGv[i];
        int exact = have[i];
        double mv[3] = {0.0, m * e[i][0], m * e[i][1]};
        tau[i] = mv[1] * v->B[2] - mv[2] * v->B[1];
        for (int a = loads ? 0 : 1; a < 3; a++) /* F_a = d(m . B)/dp_a = sum_b m_b G[b][a]
                                                 * (F_x for the loads alone) */
            Fo[i][a] = mv[1] * v->G[1][a] + mv[2] * v->G[2][a] + f->fg[a];
        if (loads) {
            memcpy(loads->B[i], v->B, sizeof v->B);
            memcpy(loads->G[i], v->G, sizeof v->G);
            memcpy(loads->force[i], Fo[i], sizeof Fo[i]);
            loads->torque[i][0] = tau[i];
            loads->torque[i][1] = mv[2] * v->B[0] - mv[0] * v->B[2];
            loads->torque[i][2] = mv[0] * v->B[1] - mv[1] * v->B[0];
        }
        if (!want)
            continue;
        if (s->exact_jac && src)
            exact = dG_fd(src, theta, tip, p, dGk) == 0;
        /* Column c = 0 (theta): dB = dB/dtheta, dG = dG/dtheta; c = 1 + k
         * (alpha_k): dB = G dp_i + dB/dtip dp_1, dG likewise, and m_i turns
         * (dm = m dz_i/dphi_i) if phi_i holds alpha_k (k >= i).  Per magnet
         * the coefficients of dp_i and dp_1 in dtau = (m x dB + dm x B)_x and
         * dF_a = (dm . G)_a + (m . dG)_a: */
        /* (tt and md[3..4], the tip's, are read only if the source follows it) */
        double tg[3], tt[3], fm[3], md[5][3];
        double tb = m * (de[i][0] * v->B[2] - de[i][1] * v->B[1]);
        for (int a = 1; a < 3; a++) {
            tg[a] = mv[1] * v->G[2][a] - mv[2] * v->G[1][a];
            tt[a] = moves ? mv[1] * v->dB_dtip[2][a] - mv[2] * v->dB_dtip[1][a] : 0.0;
            fm[a] = m * (de[i][0] * v->G[1][a] + de[i][1] * v->G[2][a]);
            /* the change of G (see top): sum_b m_b dG_ba/d(k), or none */
            for (int k = 0; k < (moves ? 5 : 3); k++)
                md[k][a] = exact ? mv[1] * dGk[k][1][a] + mv[2] * dGk[k][2][a] : 0.0;
        }
        /* by blocks of 4 columns, the same operations in every lane:
         *   alpha_k, k >= i (phi_i holds alpha_k: m_i turns):
         *     dtau = tb + tg . dp_i [+ tt . dp_1],  dF_a = fm_a + md_a . dp_i [+ ...];
         *   k < i: without the turn; a source that does not follow the tip
         *   has zeros there (p_i, m_i and the source stay), not read below */
        v4 vtb = bc4(tb), vg1 = bc4(tg[1]), vg2 = bc4(tg[2]);
        v4 vf1 = bc4(fm[1]), vf2 = bc4(fm[2]);
        v4 m01 = bc4(md[0][1]), m11 = bc4(md[1][1]), m02 = bc4(md[0][2]), m12 = bc4(md[1][2]);
        for (int c0 = 0; c0 < nc; c0 += 4) {
            v4 py = ld4(dpy[i] + c0), pz = ld4(dpz[i] + c0);
            v4 dt, fy, fz;
            if (!moves) {
                dt = (vtb + vg1 * py) + vg2 * pz;
                fy = (vf1 + m01 * py) + m11 * pz;
                fz = (vf2 + m02 * py) + m12 * pz;
            } else {
                v4i turn = col4(c0) > bci4(i); /* c = 1 + k > i */
                v4 ty = ld4(dpy[0] + c0), tz = ld4(dpz[0] + c0), zero = bc4(0.0);
                dt = (((sel4(turn, vtb, zero) + vg1 * py) + vg2 * pz) + bc4(tt[1]) * ty)
                     + bc4(tt[2]) * tz;
                fy = (((sel4(turn, vf1, zero) + m01 * py) + m11 * pz) + bc4(md[3][1]) * ty)
                     + bc4(md[4][1]) * tz;
                fz = (((sel4(turn, vf2, zero) + m02 * py) + m12 * pz) + bc4(md[3][2]) * ty)
                     + bc4(md[4][2]) * tz;
            }
            st4(dtau[i] + c0, dt);
            st4(dFy[i] + c0, fy);
            st4(dFz[i] + c0, fz);
        }
        dtau[i][0] = mv[1] * v->dB_dtheta[2] - mv[2] * v->dB_dtheta[1];
        dFy[i][0] = md[2][1];
        dFz[i][0] = md[2][2];
    }
    /* Row n sums over magnets i <= n; with r_in = p_i - s_n and
     * d r_in = dp_i - (dp_n - h dz_n) the sums split into running sums over
     * i of terms without n (O(t) per column instead of O(t^2)):
     *   dT_n = sum dtau_i + sum (dp_i x F_i)_x - ((dp_n - h dz_n) x sum F_i)_x
     *        + sum (p_i x dF_i)_x - (s_n x sum dF_i)_x. */
    double S1[NCP], S2[NCP], S3[NCP], Sy[NCP], Sz[NCP], SFy = 0.0, SFz = 0.0, PF = 0.0, T = 0.0;
    /* every spring's interaction torques (somac__interaction_arc()'s numbers)
     * side by side, from the arcs by component */
    double asa[SOMAC__NMAX], aca[SOMAC__NMAX], ary[SOMAC__NMAX], arz[SOMAC__NMAX];
    double adry[SOMAC__NMAX], adrz[SOMAC__NMAX], tinv[SOMAC__NMAX], teqv[SOMAC__NMAX];
    double dgv[SOMAC__NMAX];
    for (int n = 0; n < neq; n++) {
        asa[n] = arc[n].sa;
        aca[n] = arc[n].ca;
        ary[n] = arc[n].r[0];
        arz[n] = arc[n].r[1];
        adry[n] = arc[n].dr[0];
        adrz[n] = arc[n].dr[1];
    }
    const double kd = s->kdip;
    if (want) {
#pragma omp simd
        for (int n = 0; n < neq; n++)
            somac__interaction_math(kd, h, asa[n], aca[n], ary[n], arz[n], adry[n], adrz[n],
                                    &tinv[n], &teqv[n], 1, &dgv[n]);
    } else { /* F alone: the same t_in, t_eq without their derivative */
#pragma omp simd
        for (int n = 0; n < neq; n++)
            somac__interaction_math(kd, h, asa[n], aca[n], ary[n], arz[n], adry[n], adrz[n],
                                    &tinv[n], &teqv[n], 0, &dgv[n]);
    }
    for (int n = 0; n < neq; n++) {
        double tin = tinv[n], teq = teqv[n];
        /* s_n = p_n - h z_n */
        double sy = pos[n][0] - h * e[n][0], sz = pos[n][1] - h * e[n][1];
        /* sum_{i<=n} ((p_i - s_n) x F_i)_x = sum p_i x F_i - s_n x sum F_i */
        T += tau[n];
        SFy += Fo[n][1];
        SFz += Fo[n][2];
        PF += pos[n][0] * Fo[n][2] - pos[n][1] * Fo[n][1];
        double Tfn = PF - (sy * SFz - sz * SFy), Tn = T + Tfn + tin + teq;
        F[n] = Tn / kb[n] - alpha[n];
        if (tq)
            tq[n] = Tn;
        if (!want)
            last_rows.tq[n] = Tn;
        if (loads) {
            loads->field_torque[n] = T;
            loads->force_torque[n] = Tfn;
        }
        if (!want)
            continue;
        double *row = J + (size_t)n * nc, ikb = 1.0 / kb[n], rbuf[4];
        /* by blocks of 4 columns, the same operations in every lane:
         *   theta and alpha_k, k < n (c <= n): dp_n = 0 there (p_n does not
         *   move with them), so only the sums change (magnet n adds zeros
         *   in alpha_k, k < n, for a source that does not follow the tip:
         *   not added);
         *   alpha_k, k >= n (c > n): p_n and z_n move. */
        v4 p0 = bc4(pos[n][0]), p1 = bc4(pos[n][1]), fo1 = bc4(Fo[n][1]), fo2 = bc4(Fo[n][2]);
        v4 hy = bc4(h * de[n][0]), hz = bc4(h * de[n][1]), vsy = bc4(sy), vsz = bc4(sz);
        v4 vSFy = bc4(SFy), vSFz = bc4(SFz), vikb = bc4(ikb);
        for (int c0 = 0; c0 < nc; c0 += 4) {
            v4i col = col4(c0), gt = col > bci4(n);
            v4i add = moves ? bci4(-1) : (gt | (col == bci4(0)));
            v4 dt = ld4(dtau[n] + c0), fy = ld4(dFy[n] + c0), fz = ld4(dFz[n] + c0);
            v4 dpyv = ld4(dpy[n] + c0), dpzv = ld4(dpz[n] + c0);
            v4 s1 = bc4(0.0), s2 = s1, s3 = s1, sY = s1, sZ = s1; /* (the sums start at n = 0) */
            if (n > 0) {
                s1 = ld4(S1 + c0);
                s2 = ld4(S2 + c0);
                s3 = ld4(S3 + c0);
                sY = ld4(Sy + c0);
                sZ = ld4(Sz + c0);
            }
            s1 = sel4(add, s1 + dt, s1);
            s2 = sel4(gt, s2 + (dpyv * fo2 - dpzv * fo1), s2);
            s3 = sel4(add, s3 + (p0 * fz - p1 * fy), s3);
            sY = sel4(add, sY + fy, sY);
            sZ = sel4(add, sZ + fz, sZ);
            v4 dny = dpyv - hy, dnz = dpzv - hz, x = s1 + s2;
            x = sel4(gt, x - (dny * vSFz - dnz * vSFy), x);
            v4 rv = ((x + s3) - (vsy * sZ - vsz * sY)) * vikb;
            if (c0 + 4 <= nc) {
                st4(row + c0, rv);
            } else { /* the last columns (no store past the row) */
                st4(rbuf, rv);
                memcpy(row + c0, rbuf, sizeof *row * (size_t)(nc - c0));
            }
            st4(S1 + c0, s1);
            st4(S2 + c0, s2);
            st4(S3 + c0, s3);
            st4(Sy + c0, sY);
            st4(Sz + c0, sZ);
        }
        row[1 + n] += dgv[n] * ikb - 1.0;
    }
    if (!want) { /* last_rows.tq[0..neq-1] are these rows' */
        last_rows.valid = neq == t;
        if (neq == t) {
            rows_key_of(s, f, t, theta, &last_rows.k);
            memcpy(last_rows.alpha, alpha, sizeof(double) * (size_t)t);
            memcpy(last_rows.pos, pos, sizeof(double) * 2 * (size_t)(t + 1));
        }
    }
    return 0;
}

int somac__source_rows(const somac *s, const somac__field *f, int t, double theta,
                       const somac__arc *arc, const double *cphi, const double *sphi,
                       const double (*pos)[2], const double *alpha, const double *kb, int neq,
                       double *F, double *J, somac_loads *loads)
{
    return source_rows(s, f, t, theta, arc, cphi, sphi, pos, alpha, kb, neq, F, J, loads, NULL);
}

/* Torque rows of a general-source state (neq = t, k_b = 1): its loads (if
 * not NULL) and its spring torques (tq, if not NULL); pos: the state's
 * magnet centres (NULL: from alpha). */
static int state_rows(const somac *s, const somac__field *f, int t, double theta,
                      const double *alpha, const double (*pos)[2], somac_loads *loads,
                      double *tq)
{
    somac__arc arc[SOMAC__NMAX];
    double phi[SOMAC__NMAX], posb[SOMAC__NMAX][2], kb[SOMAC__NMAX], F[SOMAC__NMAX];
    somac__arcs_eval(s, t, alpha, arc); /* (bit for bit the arcs one by one) */
    for (int i = 0; i < t; i++)
        kb[i] = 1.0;
    if (!pos) {
        somac__chain_arcs(t, arc, phi, NULL, NULL, posb, NULL);
        pos = (const double(*)[2])posb;
    }
    if (loads) {
        memset(loads, 0, sizeof *loads);
        loads->t = t;
    }
    return source_rows(s, f, t, theta, arc, NULL, NULL, pos, alpha, kb, t, F, NULL, loads, tq);
}

void somac__fill_torque_src(const somac *s, const somac__field *f, somac_state *st)
{
    int t = st->t;
    rows_key k;
    rows_key_of(s, f, t, st->theta, &k);
    if (last_rows.valid && memcmp(&k, &last_rows.k, sizeof k) == 0
        && memcmp(last_rows.alpha, st->alpha, sizeof(double) * (size_t)t) == 0
        && memcmp(last_rows.pos, st->pos, sizeof(double) * 2 * (size_t)(t + 1)) == 0) {
        /* the solve's last evaluation: its torques, and the memo told that
         * its field was asked for again (so it keeps it for the loads) */
        double tip[3] = {0.0, st->pos[0][0], st->pos[0][1]}, pp[SOMAC__NMAX][3];
        for (int i = 0; i < t; i++) {
            pp[i][0] = 0.0;
            pp[i][1] = st->pos[i][0];
            pp[i][2] = st->pos[i][1];
        }
        if (f->src)
            somac__source_memo_keep(f->src, st->theta, tip, t, (const double(*)[3])pp);
        memcpy(st->torque, last_rows.tq, sizeof(double) * (size_t)t);
        return;
    }
    /* the state's own centres (somac__chain() of its alpha: the same numbers) */
    double tq[SOMAC__NMAX];
    int ok = state_rows(s, f, st->t, st->theta, st->alpha, (const double(*)[2])st->pos, NULL,
                        tq) == 0;
    for (int n = 0; n < st->t; n++)
        st->torque[n] = ok ? tq[n] : NAN;
}

int somac_state_loads(somac *s, const somac_state *st, somac_loads *out)
{
    if (!st || st->t < 1 || st->t > s->d.segments)
        return somac__fail(s, SOMAC_EINVAL, "loads: the state has t = %d free segments, "
                           "outside 1..%d", st ? st->t : 0, s->d.segments);
    for (int i = 0; i < st->t; i++)
        if (!isfinite(st->alpha[i]))
            return somac__fail(s, SOMAC_EINVAL, "loads: alpha_%d is not finite", i + 1);
    somac__field f = somac__field_ctx(s);
    if (!f.general) { /* the uniform fast path: B = |B| u(theta), G = 0 */
        memset(out, 0, sizeof *out);
        out->t = st->t;
        double S = 0.0;
        for (int i = 0; i < st->t; i++) {
            double mB = f.mB, Bu = s->Bu;
            out->B[i][1] = -Bu * sin(st->theta);
            out->B[i][2] = Bu * cos(st->theta);
            out->torque[i][0] = mB * sin(st->theta - st->phi[i]);
            S += out->torque[i][0];
            out->field_torque[i] = S;
        }
        return somac__ok(s);
    }
    if (state_rows(s, &f, st->t, st->theta, st->alpha, NULL, out, NULL) != 0) {
        char why[200] = "";
        for (int i = 0; i < st->t; i++) {
            somac_field_value v;
            double p[3] = {0.0, st->pos[i][0], st->pos[i][1]};
            double tip[3] = {0.0, st->pos[0][0], st->pos[0][1]};
            if (somac_source_eval_full(f.src, st->theta, tip, p, &v, why, sizeof why))
                return somac__fail(s, SOMAC_EINVAL, "magnet %d: %s", i + 1, why);
        }
        if (somac__magnet_contact(s, f.src, st->theta, st->t, (const double(*)[2])st->pos, 1.0,
                                  why, sizeof why))
            return somac__fail(s, SOMAC_EINVAL, "loads: %s", why);
        return somac__fail(s, SOMAC_EINVAL, "loads: the source is undefined at a magnet");
    }
    return somac__ok(s);
}
