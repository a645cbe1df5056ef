/* batch.c -- somac_batch_stage(): the damped, bounded Newton of solve.c run
 * on many lanes at once (somac/batch.h).
 *
 * The lanes are taken in chunks of BL.  Their unknowns, residuals and
 * Jacobian terms are stored by unknown, then lane (structure of arrays), and
 * each step of the evaluation -- arc trigonometry and offsets (eq. 1), chain
 * poses (eq. 5), field and interaction torques (eqs. 4-8) -- is one loop over
 * the lanes under '#pragma omp simd'.  sin and cos there are glibc's libmvec
 * vector functions (_ZGVbN2v_sin, _ZGVdN4v_sin, _ZGVeN8v_sin, the cos and
 * atan2 ones (glibc >= 2.35), declared below under their scalar names; no
 * -ffast-math needed), so
 * the evaluation runs 2, 4 or 8 lanes per instruction (SSE2, AVX2, AVX-512).  The expressions are those of
 * model/chain.c, model/magnet.c and model/equilibrium.c written for a lane
 * (kept in the same order, so that only the vector sin and cos, within a few
 * ulp of the scalar ones, differ); tests/test_batch.c checks every lane
 * against the scalar solve.  The Newton logic per lane is solve.c's: the same
 * step (structured.c, the dense LU on a small pivot), line search, bounds and
 * final check; a lane that fails is solved again by somac__solve() from its
 * start value, fallback included.
 */
#include <string.h>

#include "solve_impl.h"
#include "somac/batch.h"

#define BL 16 /* lanes per chunk */

#if defined(__x86_64__) && defined(_OPENMP) && !defined(SOMAC_NO_MVEC)
#pragma omp declare simd notinbranch
double somac__vsin(double) __asm__("sin");
#pragma omp declare simd notinbranch
double somac__vcos(double) __asm__("cos");
#pragma omp declare simd notinbranch
double somac__vatan2(double, double) __asm__("atan2");
/* the evaluation is compiled for SSE2 (2 lanes), AVX2 (4) and AVX-512 (8),
 * the CPU's best chosen at load time */
#define SOMAC__CLONES __attribute__((target_clones("default", "avx2", "avx512f")))
#else /* scalar fallback */
#define somac__vsin sin
#define somac__vcos cos
#define somac__vatan2 atan2
#define SOMAC__CLONES
#endif

/* One chunk: the lanes' constants and problems. */
typedef struct chunk {
    int n, kind, t;               /* lanes, somac__kind, t */
    double h[BL], ls[BL], mB[BL], kdip[BL]; /* model constants per lane */
    double kb[SOMAC__NMAX][BL];
    double ty[BL], tz[BL], gamma[BL], theta[BL];
    somac__problem p[BL];
} chunk;

/* Residuals F[row][lane] and Jacobian terms at x[unknown][lane]; bad[lane] is
 * non-zero where something is not finite. */
typedef struct evalout {
    double F[SOMAC__NMAX][BL];
    double c[SOMAC__NMAX][BL], e[SOMAC__NMAX][BL], a[SOMAC__NMAX][BL];
    int bad[BL];
} evalout;

SOMAC__CLONES static void batch_eval(const chunk *ch, double (*x)[BL], evalout *o)
{
    int n = ch->n, t = ch->t, adv = ch->kind == SOMAC__ADVANCE, align = adv && t >= 3;
    int off = adv; /* x[0] is theta */
    double sa[SOMAC__NMAX][BL], ca[SOMAC__NMAX][BL];
    double r0[SOMAC__NMAX][BL], r1[SOMAC__NMAX][BL], d0[SOMAC__NMAX][BL], d1[SOMAC__NMAX][BL];
    double phi[SOMAC__NMAX][BL], cph[SOMAC__NMAX][BL], sph[SOMAC__NMAX][BL];
    double p0[SOMAC__NMAX][BL], p1[SOMAC__NMAX][BL];
    double st[BL], ct[BL], S[BL], bad[BL];

    /* arcs: chain.c, somac__arc_eval() */
    for (int i = 0; i < t; i++) {
        const double *al = x[off + i];
        /* GCC 12 if-converts no loop with a call: sin and cos on their own */
#pragma omp simd
        for (int k = 0; k < n; k++) {
            sa[i][k] = somac__vsin(al[k]);
            ca[i][k] = somac__vcos(al[k]);
        }
#pragma omp simd
        for (int k = 0; k < n; k++) {
            double a = al[k], s_ = sa[i][k], c_ = ca[i][k], a2 = a * a;
            double f1s = a * (0.5 - a2 / 24.0 * (1.0 - a2 / 30.0 * (1.0 - a2 / 56.0)));
            double df1s = 0.5 - a2 / 8.0 + a2 * a2 / 144.0 - a2 * a2 * a2 / 5760.0;
            double f2s = 1.0 - a2 / 6.0 * (1.0 - a2 / 20.0 * (1.0 - a2 / 42.0));
            double df2s = a * (-1.0 / 3.0 + a2 / 30.0 - a2 * a2 / 840.0);
            double q = s_ * s_ / (1.0 + c_); /* both sides computed, one kept */
            double omc = c_ > 0.0 ? q : 1.0 - c_;
            double f1c = omc / a, f2c = s_ / a;
            double df1c = (s_ - f1c) / a, df2c = (c_ - f2c) / a;
            int small = fabs(a) < 1e-2;
            double f1 = small ? f1s : f1c, f2 = small ? f2s : f2c;
            double df1 = small ? df1s : df1c, df2 = small ? df2s : df2c;
            double h = ch->h[k], ls = ch->ls[k];
            r0[i][k] = -ls * f1 - h * s_;
            r1[i][k] = h * (1.0 + c_) + ls * f2;
            d0[i][k] = -ls * df1 - h * c_;
            d1[i][k] = -h * s_ + ls * df2;
        }
    }
    /* poses: chain.c, somac__chain_arcs() */
    const double *thp = adv ? x[0] : ch->theta;
#pragma omp simd
    for (int k = 0; k < n; k++) {
        phi[t][k] = 0.0;
        cph[t][k] = 1.0;
        sph[t][k] = 0.0;
        p0[t][k] = p1[t][k] = 0.0;
        double th = thp[k];
        st[k] = somac__vsin(th);
        ct[k] = somac__vcos(th);
        S[k] = 0.0;
        bad[k] = 0.0;
    }
    for (int i = t - 1; i >= 0; i--) {
        const double *al = x[off + i];
#pragma omp simd
        for (int k = 0; k < n; k++) {
            double cp = cph[i + 1][k], sp = sph[i + 1][k];
            p0[i][k] = p0[i + 1][k] + cp * r0[i][k] - sp * r1[i][k];
            p1[i][k] = p1[i + 1][k] + sp * r0[i][k] + cp * r1[i][k];
            phi[i][k] = phi[i + 1][k] + al[k];
            cph[i][k] = cp * ca[i][k] - sp * sa[i][k];
            sph[i][k] = sp * ca[i][k] + cp * sa[i][k];
        }
    }
    /* torque rows: equilibrium.c with magnet.c, somac__interaction_arc() */
    for (int i = 0; i < t; i++) {
        const double *al = x[off + i];
#pragma omp simd
        for (int k = 0; k < n; k++) {
            double sa_ = sa[i][k], ca_ = ca[i][k];
            double ry = r0[i][k], rz = r1[i][k], dry = d0[i][k], drz = d1[i][k];
            double ny = -sa_, nz = ca_, dny = -ca_, dnz = -sa_;
            double P = ny * ry + nz * rz;
            double Q = ny * rz - nz * ry;
            double dP = dny * ry + ny * dry + dnz * rz + nz * drz;
            double dQ = dny * rz + ny * drz - dnz * ry - nz * dry;
            double i2 = 1.0 / (ry * ry + rz * rz);
            double D = ry * dry + rz * drz;
            double i3 = i2 * sqrt(i2), i5 = i3 * i2, i7 = i5 * i2, i9 = i7 * i2;
            double K = ch->kdip[k], h = ch->h[k];
            double tin = K * (3.0 * rz * Q * i5 + sa_ * i3);
            double A = P * ny + nz * Q;
            double C = rz * P * Q;
            double teq = 3.0 * K * h * (A * i5 - 5.0 * C * i7);
            double dtin = K * (3.0 * (drz * Q + rz * dQ) * i5 - 15.0 * rz * Q * D * i7
                               + ca_ * i3 - 3.0 * sa_ * D * i5);
            double dA = dP * ny + P * dny + dnz * Q + nz * dQ;
            double dC = drz * P * Q + rz * dP * Q + rz * P * dQ;
            double dteq = 3.0 * K * h * (dA * i5 - 5.0 * A * D * i7
                                         - 5.0 * dC * i7 + 35.0 * C * D * i9);
            double dg = dtin + dteq, mB = ch->mB[k], kb = ch->kb[i][k];
            S[k] += mB * (st[k] * cph[i][k] - ct[k] * sph[i][k]);
            double F = (S[k] + tin + teq) / kb - al[k];
            double c = mB * (ct[k] * cph[i][k] + st[k] * sph[i][k]);
            double e = dg - kb;
            o->F[i][k] = F;
            o->c[i][k] = c;
            o->e[i][k] = e;
            bad[k] += 0.0 * (F + c + e);
        }
    }
    /* the extra row: alignment (eqs. 11-12) or alpha_1 + alpha_2 = gamma */
    if (align) {
        double w[BL];
#pragma omp simd
        for (int k = 0; k < n; k++)
            w[k] = somac__vatan2(-(ch->ty[k] - p0[0][k]), ch->tz[k] - p1[0][k]);
#pragma omp simd
        for (int k = 0; k < n; k++) {
            /* remainder(v, 2 pi) as v - 2 pi rint(v / 2 pi), rint by the 1.5 * 2^52
             * shift (no call; exact where no turn is taken off, |v| < pi) */
            double v = phi[0][k] - w[k], q = v * (0.5 / M_PI);
            double r = (q + 6755399441055744.0) - 6755399441055744.0;
            o->F[t][k] = r == 0.0 ? v : v - 2.0 * M_PI * r;
            bad[k] += 0.0 * o->F[t][k];
        }
        for (int j = 0; j < t; j++) {
#pragma omp simd
            for (int k = 0; k < n; k++) {
                double wy = ch->ty[k] - p0[0][k], wz = ch->tz[k] - p1[0][k];
                double iw2 = 1.0 / (wy * wy + wz * wz);
                double cp = cph[j + 1][k], sp = sph[j + 1][k];
                double q0 = cp * d0[j][k] - sp * d1[j][k] - (p1[0][k] - p1[j][k]);
                double q1 = sp * d0[j][k] + cp * d1[j][k] + (p0[0][k] - p0[j][k]);
                o->a[j][k] = 1.0 - (wz * q0 - wy * q1) * iw2;
                bad[k] += 0.0 * o->a[j][k];
            }
        }
    } else if (adv) {
        for (int k = 0; k < n; k++) {
            o->F[2][k] = x[1][k] + x[2][k] - ch->gamma[k];
            o->a[0][k] = o->a[1][k] = 1.0;
            bad[k] += 0.0 * o->F[2][k];
        }
    }
    for (int k = 0; k < n; k++)
        o->bad[k] = !(bad[k] == 0.0);
}

/* batch_eval() for the na lanes idx[] only, packed side by side (the lanes
 * still iterating; the others would be evaluated for nothing). */
static void eval_lanes(const chunk *ch, double (*x)[BL], evalout *o, const int *idx, int na)
{
    static __thread chunk sub;
    static __thread evalout so;
    double xs[SOMAC__NMAX][BL];
    int t = ch->t, nu = t + (ch->kind == SOMAC__ADVANCE);
    if (na == ch->n) {
        batch_eval(ch, x, o);
        return;
    }
    sub.n = na;
    sub.t = t;
    sub.kind = ch->kind;
    for (int j = 0; j < na; j++) {
        int k = idx[j];
        sub.h[j] = ch->h[k];
        sub.ls[j] = ch->ls[k];
        sub.mB[j] = ch->mB[k];
        sub.kdip[j] = ch->kdip[k];
        sub.ty[j] = ch->ty[k];
        sub.tz[j] = ch->tz[k];
        sub.gamma[j] = ch->gamma[k];
        sub.theta[j] = ch->theta[k];
        for (int i = 0; i < t; i++)
            sub.kb[i][j] = ch->kb[i][k];
        for (int i = 0; i < nu; i++)
            xs[i][j] = x[i][k];
    }
    batch_eval(&sub, xs, &so);
    for (int j = 0; j < na; j++) {
        int k = idx[j];
        o->bad[k] = so.bad[j];
        for (int i = 0; i < nu; i++)
            o->F[i][k] = so.F[i][j];
        for (int i = 0; i < t; i++) {
            o->c[i][k] = so.c[i][j];
            o->e[i][k] = so.e[i][j];
            o->a[i][k] = so.a[i][j];
        }
    }
}

/* structured.c's step for the na lanes idx[] side by side (packed), the
 * pivoting by selects: dx[idx[j]] and ok[j] (0: small pivot or border, or
 * not finite; the caller then takes lane_step()).  The operations are those
 * of somac__structured_step(), so the steps are the same to the bit. */
SOMAC__CLONES static void batch_steps(const chunk *ch, const evalout *o, const int *idx, int na,
                                      double (*dxo)[SOMAC__NMAX], int *ok)
{
    int m = ch->t, b = ch->kind == SOMAC__ADVANCE;
    double dl[SOMAC__NMAX][BL], d[SOMAC__NMAX][BL], du[SOMAC__NMAX][BL], du2[SOMAC__NMAX][BL];
    double u[SOMAC__NMAX][BL], v[SOMAC__NMAX][BL], iw[SOMAC__NMAX][BL], dx[SOMAC__NMAX][BL];
    double tol[BL], good[BL], rp[BL], fx[BL];
    for (int i = 0; i < m; i++)
        for (int j = 0; j < na; j++) {
            int k = idx[j];
            double e = o->e[i][k], ep = i ? o->e[i - 1][k] : 0.0;
            double r = -ch->kb[i][k] * o->F[i][k];
            d[i][j] = e + ep - o->c[i][k];
            du[i][j] = dl[i][j] = -e;
            du2[i][j] = 0.0;
            u[i][j] = r - (i ? rp[j] : 0.0);
            v[i][j] = o->c[i][k];
            rp[j] = r;
        }
    for (int j = 0; j < na; j++) {
        fx[j] = b ? o->F[m][idx[j]] : 0.0;
        double tn = 0.0;
        for (int i = 0; i < m; i++) {
            double rs = fabs(d[i][j]) + (i ? fabs(dl[i - 1][j]) : 0.0)
                        + (i + 1 < m ? fabs(du[i][j]) : 0.0);
            tn = rs > tn ? rs : tn;
        }
        tol[j] = SOMAC__PIVOT_TOL * tn;
        good[j] = 1.0;
    }
    for (int i = 0; i < m - 1; i++) {
        int last = i >= m - 2;
#pragma omp simd
        for (int j = 0; j < na; j++) {
            double di = d[i][j], li = dl[i][j], d1 = d[i + 1][j], ui = du[i][j];
            double u1n = last ? 0.0 : du[i + 1][j];
            int sw = !(fabs(di) >= fabs(li));
            double p = sw ? li : di, ip = 1.0 / p, l = (sw ? di : li) * ip;
            good[j] = fabs(p) > tol[j] ? good[j] : 0.0;
            iw[i][j] = ip;
            d[i][j] = p;
            d[i + 1][j] = sw ? ui - l * d1 : d1 - l * ui;
            du2[i][j] = sw && !last ? u1n : 0.0;
            if (!last)
                du[i + 1][j] = sw ? -l * u1n : u1n;
            du[i][j] = sw ? d1 : ui;
            double a0 = u[i][j], a1 = u[i + 1][j], b0 = v[i][j], b1 = v[i + 1][j];
            u[i][j] = sw ? a1 : a0;
            u[i + 1][j] = sw ? a0 - l * a1 : a1 - l * a0;
            v[i][j] = sw ? b1 : b0;
            v[i + 1][j] = sw ? b0 - l * b1 : b1 - l * b0;
        }
    }
#pragma omp simd
    for (int j = 0; j < na; j++) {
        double p = d[m - 1][j];
        good[j] = fabs(p) > tol[j] ? good[j] : 0.0;
        iw[m - 1][j] = 1.0 / p;
    }
    double x1[BL], x2[BL], y1[BL], y2[BL];
    for (int j = 0; j < na; j++)
        x1[j] = x2[j] = y1[j] = y2[j] = 0.0;
    for (int i = m - 1; i >= 0; i--) {
        int lastrow = i + 1 >= m;
#pragma omp simd
        for (int j = 0; j < na; j++) {
            double a1 = lastrow ? 0.0 : du[i][j];
            double xx = (u[i][j] - a1 * x1[j] - du2[i][j] * x2[j]) * iw[i][j];
            double yy = (v[i][j] - a1 * y1[j] - du2[i][j] * y2[j]) * iw[i][j];
            u[i][j] = xx;
            v[i][j] = yy;
            x2[j] = x1[j];
            x1[j] = xx;
            y2[j] = y1[j];
            y1[j] = yy;
        }
    }
    double dth[BL];
    for (int j = 0; j < na; j++)
        dth[j] = 0.0;
    if (b) {
        double bu[BL], bv[BL], bva[BL], ap[BL];
        for (int j = 0; j < na; j++)
            bu[j] = bv[j] = bva[j] = ap[j] = 0.0;
        for (int i = 0; i < m; i++)
#pragma omp simd
            for (int j = 0; j < na; j++) {
                double ai = o->a[i][idx[j]], bb = ai - ap[j];
                ap[j] = ai;
                bu[j] += bb * u[i][j];
                bv[j] += bb * v[i][j];
                bva[j] += fabs(bb * v[i][j]);
            }
#pragma omp simd
        for (int j = 0; j < na; j++) {
            good[j] = fabs(bv[j]) > SOMAC__BORDER_TOL * bva[j] ? good[j] : 0.0;
            dth[j] = (bu[j] - (-fx[j])) / bv[j];
        }
    }
    double yn[BL];
    for (int j = 0; j < na; j++)
        yn[j] = 0.0;
    for (int i = m - 1; i >= 0; i--)
#pragma omp simd
        for (int j = 0; j < na; j++) {
            double y = u[i][j] - dth[j] * v[i][j];
            dx[i][j] = y - yn[j];
            yn[j] = y;
            good[j] += 0.0 * dx[i][j];
        }
    for (int j = 0; j < na; j++) {
        double *out = dxo[idx[j]];
        ok[j] = good[j] == 1.0 && isfinite(dth[j]);
        if (b)
            out[0] = dth[j];
        for (int i = 0; i < m; i++)
            out[b + i] = dx[i][j];
    }
}

/* Lane k's step from the chunk's evaluation (structured, else dense). */
static int lane_step(const chunk *ch, const evalout *o, int k, const double *x, double *dx)
{
    int t = ch->t, adv = ch->kind == SOMAC__ADVANCE, n = t + adv;
    somac__jparts jp;
    double F[SOMAC__NMAX];
    jp.m = t;
    jp.bordered = adv;
    for (int i = 0; i < n; i++)
        F[i] = o->F[i][k];
    for (int i = 0; i < t; i++) {
        jp.c[i] = o->c[i][k];
        jp.e[i] = o->e[i][k];
        jp.kb[i] = ch->kb[i][k];
        jp.a[i] = o->a[i][k];
    }
    if (!somac__newton_dense && somac__structured_step(&jp, F, dx) == 0)
        return 0;
    double J[SOMAC__NMAX * SOMAC__NMAX], Fd[SOMAC__NMAX];
    if (somac__residual(&ch->p[k], x, Fd, J) != 0)
        return -1;
    return somac__dense_solve(n, J, F, dx);
}

enum { DONE_OK, DONE_FAIL, STEP, SEARCH };

static void solve_chunk(chunk *ch, somac_batch_lane *lanes)
{
    int n = ch->n, t = ch->t, nu = t + (ch->kind == SOMAC__ADVANCE);
    double x[SOMAC__NMAX][BL], xt[SOMAC__NMAX][BL];
    double lo[BL][SOMAC__NMAX], hi[BL][SOMAC__NMAX], dx[BL][SOMAC__NMAX];
    double f2[BL], lambda[BL];
    int state[BL], it[BL];
    static __thread evalout ev, evt; /* large: kept off the stack */

    for (int k = 0; k < n; k++) {
        somac_stats *st = &lanes[k].stats;
        *st = (somac_stats){SOMAC_ENOCONV, SOMAC_METHOD_NEWTON, 0, 0, HUGE_VAL, 0, 0.0};
        somac__bounds(&ch->p[k], lo[k], hi[k]);
        for (int j = 0; j < nu; j++) {
            double v = lanes[k].x[j] > lo[k][j] ? lanes[k].x[j] : lo[k][j];
            x[j][k] = v < hi[k][j] ? v : hi[k][j];
        }
        st->evaluations++;
        it[k] = 0;
        state[k] = STEP;
    }
    batch_eval(ch, x, &ev);
    for (int k = 0; k < n; k++)
        if (ev.bad[k])
            state[k] = DONE_FAIL;
    for (;;) {
        /* lanes at a new point: converged, out of iterations, or a step */
        int searching = 0, nstep = 0, sidx[BL], sok[BL];
        for (int k = 0; k < n; k++) {
            if (state[k] != STEP)
                continue;
            const somac_solver_opts *op = &ch->p[k].s->opts;
            somac_stats *st = &lanes[k].stats;
            double F[SOMAC__NMAX];
            for (int j = 0; j < nu; j++)
                F[j] = ev.F[j][k];
            st->residual = somac__maxabs(nu, F);
            if (st->residual <= op->ftol) {
                state[k] = DONE_OK;
                continue;
            }
            if (it[k] >= op->max_iter) {
                state[k] = DONE_FAIL;
                continue;
            }
            f2[k] = somac__sumsq(nu, F);
            sidx[nstep++] = k;
        }
        /* the steps of those lanes side by side, lane by lane where declined */
        if (nstep && !somac__newton_dense)
            batch_steps(ch, &ev, sidx, nstep, dx, sok);
        for (int q = 0; q < nstep; q++) {
            int k = sidx[q];
            if (somac__newton_dense || !sok[q]) {
                double xk[SOMAC__NMAX];
                for (int j = 0; j < nu; j++)
                    xk[j] = x[j][k];
                if (lane_step(ch, &ev, k, xk, dx[k]) != 0) {
                    state[k] = DONE_FAIL;
                    continue;
                }
            }
            lanes[k].stats.iterations++;
            lambda[k] = 1.0;
            state[k] = SEARCH;
        }
        int idx[BL];
        for (int k = 0; k < n; k++)
            if (state[k] == SEARCH)
                idx[searching++] = k;
        if (!searching)
            break;
        /* one round of the line search for every searching lane */
        for (int q = 0; q < searching; q++) {
            int k = idx[q];
            for (int j = 0; j < nu; j++) {
                double v = x[j][k] + lambda[k] * dx[k][j];
                v = v > lo[k][j] ? v : lo[k][j];
                xt[j][k] = v < hi[k][j] ? v : hi[k][j];
            }
        }
        eval_lanes(ch, xt, &evt, idx, searching);
        for (int k = 0; k < n; k++) {
            if (state[k] != SEARCH)
                continue;
            lanes[k].stats.evaluations++;
            double Ft[SOMAC__NMAX];
            for (int j = 0; j < nu; j++)
                Ft[j] = evt.F[j][k];
            if (!evt.bad[k] && somac__sumsq(nu, Ft) <= (1.0 - 1e-4 * lambda[k]) * f2[k]) {
                for (int j = 0; j < nu; j++) {
                    x[j][k] = xt[j][k];
                    ev.F[j][k] = evt.F[j][k];
                    ev.c[j][k] = evt.c[j][k];
                    ev.e[j][k] = evt.e[j][k];
                    ev.a[j][k] = evt.a[j][k];
                }
                it[k]++;
                state[k] = STEP;
            } else if ((lambda[k] *= 0.5) < 1e-10) {
                state[k] = DONE_FAIL;
            }
        }
    }
    /* as somac__solve(): the final check, else the scalar path from the start */
    for (int k = 0; k < n; k++) {
        somac_batch_lane *l = &lanes[k];
        double xk[SOMAC__NMAX];
        for (int j = 0; j < nu; j++)
            xk[j] = x[j][k];
        if (state[k] == DONE_OK && somac__check(&ch->p[k], xk, &l->stats, 0) == SOMAC_OK) {
            l->stats.status = SOMAC_OK;
            memcpy(l->x, xk, sizeof(double) * (size_t)nu);
        } else {
            somac__solve(&ch->p[k], l->x, &l->stats);
        }
    }
}

int somac_batch_stage(somac_batch_kind kind, int t, int K, somac_batch_lane *lanes)
{
    if (K < 0 || (K > 0 && !lanes) || t < 1 || t > SOMAC_MAX_SEGMENTS
        || (kind != SOMAC_BATCH_ADVANCE && kind != SOMAC_BATCH_FORWARD)
        || (kind == SOMAC_BATCH_ADVANCE && t < 2))
        return SOMAC_EINVAL;
    for (int k = 0; k < K; k++)
        if (!lanes[k].s || !lanes[k].kb || t > lanes[k].s->d.segments)
            return SOMAC_EINVAL;
    static __thread chunk ch;
    somac_batch_lane buf[BL]; /* the uniform-field lanes of one chunk */
    int idx[BL];
    int rc = SOMAC_OK;
    somac__kind pk = kind == SOMAC_BATCH_ADVANCE ? SOMAC__ADVANCE : SOMAC__FORWARD;
    for (int k0 = 0; k0 < K;) {
        /* the next up to BL lanes on the uniform fast path; a lane in a
         * general source (or with gravity) has no such structure and goes to
         * the scalar somac__solve() as it is */
        int n = 0;
        for (; k0 < K && n < BL; k0++) {
            somac_batch_lane *l = &lanes[k0];
            const somac *s = l->s;
            somac__field f = somac__field_ctx(s);
            somac__problem p = {.s = s, .kind = pk, .t = t, .kb = l->kb, .theta = l->theta,
                                .gamma = l->gamma, .target = {l->target[0], l->target[1]}};
            if (f.general) {
                somac__solve(&p, l->x, &l->stats);
                continue;
            }
            ch.h[n] = s->h;
            ch.ls[n] = s->ls;
            ch.mB[n] = f.mB;
            ch.kdip[n] = s->kdip;
            for (int i = 0; i < t; i++)
                ch.kb[i][n] = l->kb[i];
            ch.ty[n] = l->target[0];
            ch.tz[n] = l->target[1];
            ch.gamma[n] = l->gamma;
            ch.theta[n] = l->theta;
            ch.p[n] = p;
            buf[n] = *l;
            idx[n++] = k0;
        }
        if (n == 0)
            continue;
        ch.n = n;
        ch.t = t;
        ch.kind = pk;
        solve_chunk(&ch, buf);
        for (int k = 0; k < n; k++)
            lanes[idx[k]] = buf[k];
    }
    for (int k = 0; k < K; k++) /* the first lane that failed */
        if (lanes[k].stats.status != SOMAC_OK) {
            rc = lanes[k].stats.status;
            break;
        }
    return rc;
}
