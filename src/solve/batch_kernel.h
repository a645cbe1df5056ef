/* batch_kernel.h -- private to src/solve/batch.c: the slot stream of
 * somac_batch_stage() for W slots (see batch.c), included once per width
 * with W and BK(name) (the width's name for a helper) defined. */

#define slots BK(slots)
#define evalout BK(evalout)
#define lane_problem BK(lane_problem)
#define sincos_poly BK(sincos_poly)
#define sincos_row BK(sincos_row)
#define arc_row BK(arc_row)
#define slots_eval BK(slots_eval)
#define elim_row BK(elim_row)
#define elim_keep BK(elim_keep)
#define step_border BK(step_border)
#define slots_step BK(slots_step)
#define slots_step_keep BK(slots_step_keep)
#define lane_step BK(lane_step)
#define next_lane BK(next_lane)
#define load_slot BK(load_slot)
#define copy_slot BK(copy_slot)
#define sum_max BK(sum_max)
#define stream_body BK(stream_body)
#define solve_stream BK(solve_stream)

/* The slots' problems: constants per slot. */
typedef struct slots {
    int kind, t, nu;                       /* somac__kind, t, unknowns */
    double h[W], ls[W], mB[W], kdip[W];    /* h, l_s [m]; |m||B| [N m]; kdip [N m^4] */
    double kb[SOMAC__NMAX][W];             /* k_b,i [N m/rad] */
    double ikb[SOMAC__NMAX][W];            /* 1 / k_b,i [rad/(N m)] */
    double ty[W], tz[W], gamma[W], theta[W]; /* [m], [m], [rad], [rad] */
    double lo[SOMAC__NMAX][W], hi[SOMAC__NMAX][W]; /* bounds [rad] */
    double ftol[W];                        /* residual tolerance [rad] */
    int max_iter[W];
    somac_batch_lane *lane[W];             /* each slot's lane (NULL: idle) */
    const somac *s_of[W];                  /* the context and k_b array whose */
    const double *kb_of[W];                /* constants the slot holds (NULL: none) */
    /* the last context loaded and what depends only on it and the kind */
    const somac *s_last;
    somac__field f_last;
    double lo_last[SOMAC__NMAX], hi_last[SOMAC__NMAX];
    const double *kb_last;                 /* the last k_b array loaded, 1 / k_b */
    double ikb_last[SOMAC__NMAX];
} slots;

/* Lane l's problem (for the scalar paths). */
static somac__problem lane_problem(const slots *ch, const somac_batch_lane *l)
{
    return (somac__problem){.s = l->s, .kind = ch->kind, .t = ch->t, .kb = l->kb,
                            .theta = l->theta, .gamma = l->gamma,
                            .target = {l->target[0], l->target[1]}};
}

/* Residuals F[row][slot] and Jacobian terms at x[unknown][slot]; bad[slot]
 * is non-zero where something is not finite. */
typedef struct evalout {
    double F[SOMAC__NMAX][W];
    double c[SOMAC__NMAX][W], e[SOMAC__NMAX][W], a[SOMAC__NMAX][W];
    int bad[W];
} evalout;

/* s[k] = sin a[k], c[k] = cos a[k] for every slot, within an ulp or two:
 * one reduction by pi/2 for both (k = rint(a 2/pi) by the 1.5 * 2^52 shift,
 * pi/2 in three parts of 33 bits, exact products for |k| < 2^20) and fdlibm's
 * kernels (k_sin.c, k_cos.c: below an ulp on |r| <= pi/4), the quadrant by
 * selects; where some |a| exceeds 1e5 (or is infinite), libmvec's sin and cos
 * as arc_math.h (a NaN gives NaN either way). */
SOMAC__INL void sincos_poly(const double *a, double *s, double *c, int reduce)
{
#pragma omp simd
    for (int k = 0; k < W; k++) {
        double x = a[k], r = x, kd = 0.0;
        if (reduce) {
            kd = (x * 6.36619772367581382433e-01 + 6755399441055744.0) - 6755399441055744.0;
            r = ((x - kd * 1.57079632673412561417e+00) - kd * 6.07710050630396597660e-11)
                - kd * 2.02226624879595063154e-21;
        }
        double z = r * r;
        double ps = 8.33333333332248946124e-03
                    + z * (-1.98412698298579493134e-04
                           + z * (2.75573137070700676789e-06
                                  + z * (-2.50507602534068634195e-08
                                         + z * 1.58969099521155010221e-10)));
        double sn = r + z * r * (-1.66666666666666324348e-01 + z * ps);
        double pc = z * (4.16666666666666019037e-02
                         + z * (-1.38888888888741095749e-03
                                + z * (2.48015872894767294178e-05
                                       + z * (-2.75573143513906633035e-07
                                              + z * (2.08757232129817482790e-09
                                                     + z * -1.13596475577881948265e-11)))));
        double hz = 0.5 * z, w = 1.0 - hz;
        double cs = w + (((1.0 - w) - hz) + z * pc);
        if (reduce) {
            int n = (int)(fabs(kd) < 1e6 ? kd : 0.0); /* the quadrant: n mod 4 */
            double s1 = n & 1 ? cs : sn, c1 = n & 1 ? sn : cs;
            sn = n & 2 ? -s1 : s1;
            cs = (n + 1) & 2 ? -c1 : c1;
        }
        s[k] = sn;
        c[k] = cs;
    }
}

/* sincos_poly() where every |a| <= pi/4 (no reduction: k = 0) or <= 1e5,
 * else libmvec's; amin[0] (and amin[1] where W = 16) gets the smallest |a|
 * of slots 0-7 (8-15), a NaN left out. */
SOMAC__INL void sincos_row(const double *a, double *s, double *c, double *amin)
{
    enum { H = W < 8 ? W : 8, T = W / H }; /* halves of up to 8 slots */
    double amax = 0.0, m0 = HUGE_VAL, m1 = HUGE_VAL; /* (a NaN left out) */
#pragma omp simd reduction(max : amax) reduction(min : m0, m1)
    for (int k = 0; k < H; k++) {
        double v = fabs(a[k]), u = T > 1 ? fabs(a[k + H * (T > 1)]) : v;
        amax = v > amax ? v : amax;
        amax = u > amax ? u : amax;
        m0 = v < m0 ? v : m0;
        m1 = u < m1 ? u : m1;
    }
    amin[0] = m0;
    amin[T > 1] = m1;
    if (amax <= 0.785398163397448) {
        sincos_poly(a, s, c, 0);
    } else if (amax <= 1e5) {
        sincos_poly(a, s, c, 1);
    } else {
        /* GCC 12 if-converts no loop with a call: sin and cos on their own */
#pragma omp simd
        for (int k = 0; k < W; k++)
            s[k] = somac__vsin(a[k]);
#pragma omp simd
        for (int k = 0; k < W; k++)
            c[k] = somac__vcos(a[k]);
    }
}

/* Arc i of slots k0 .. k0 + n - 1 (chain.c, somac__arc_eval()) from its sin
 * and cos (sincos_row()): offset r and dr/dalpha (eq. 1); the series for
 * |alpha| < 1e-2 only when one of these slots has such an angle (series = 0:
 * none has; the same values either way). */
SOMAC__INL void arc_row(const slots *ch, int k0, int n, const double *al, const double *sa,
                        const double *ca, double *r0, double *r1, double *d0, double *d1,
                        int series)
{
#pragma omp simd
    for (int k = k0; k < k0 + n; k++) {
        double a = al[k], s_ = sa[k], c_ = ca[k];
        /* one reciprocal for the four quotients by a (chain.c divides: the
         * same to an ulp) */
        double q = s_ * s_ / (1.0 + c_); /* both sides computed, one kept */
        double omc = c_ > 0.0 ? q : 1.0 - c_, ia = 1.0 / a;
        double f1 = omc * ia, f2 = s_ * ia;
        double df1 = (s_ - f1) * ia, df2 = (c_ - f2) * ia;
        if (series) {
            /* chain.c's series expanded, in Horner's form (the terms are
             * below 2e-5 of the sums, so the sums are the same to an ulp) */
            double a2 = a * a;
            double f1s = a * (0.5 + a2 * (-1.0 / 24.0 + a2 * (1.0 / 720.0 + a2 * (-1.0 / 40320.0))));
            double df1s = 0.5 + a2 * (-1.0 / 8.0 + a2 * (1.0 / 144.0 + a2 * (-1.0 / 5760.0)));
            double f2s = 1.0 + a2 * (-1.0 / 6.0 + a2 * (1.0 / 120.0 + a2 * (-1.0 / 5040.0)));
            double df2s = a * (-1.0 / 3.0 + a2 * (1.0 / 30.0 + a2 * (-1.0 / 840.0)));
            int small = fabs(a) < 1e-2;
            f1 = small ? f1s : f1;
            f2 = small ? f2s : f2;
            df1 = small ? df1s : df1;
            df2 = small ? df2s : df2;
        }
        double h = ch->h[k], ls = ch->ls[k];
        r0[k] = -ls * f1 - h * s_;
        r1[k] = h * (1.0 + c_) + ls * f2;
        d0[k] = -ls * df1 - h * c_;
        d1[k] = -h * s_ + ls * df2;
    }
}

SOMAC__INL void slots_eval(const slots *ch, int t, int kind, double (*x)[W], evalout *o)
{
    int adv = kind == SOMAC__ADVANCE, align = adv && t >= 3;
    int off = adv; /* x[0] is theta */
    double sa[SOMAC__NMAX][W], ca[SOMAC__NMAX][W];
    double r0[SOMAC__NMAX][W], r1[SOMAC__NMAX][W], d0[SOMAC__NMAX][W], d1[SOMAC__NMAX][W];
    double cph[SOMAC__NMAX][W], sph[SOMAC__NMAX][W];
    double p0[SOMAC__NMAX][W], p1[SOMAC__NMAX][W];
    double phi0[W], st[W], ct[W], S[W], bad[W];

    /* the series decided per 8 slots (one AVX-512 register): a lane of
     * gamma = 0 (alpha = 0) makes its own 8 take it, not all W */
    enum { H = W < 8 ? W : 8 };
    for (int i = 0; i < t; i++) {
        const double *al = x[off + i];
        double amin[2];
        sincos_row(al, sa[i], ca[i], amin);
        for (int k0 = 0; k0 < W; k0 += H) {
            if (amin[k0 / H] < 1e-2)
                arc_row(ch, k0, H, al, sa[i], ca[i], r0[i], r1[i], d0[i], d1[i], 1);
            else
                arc_row(ch, k0, H, al, sa[i], ca[i], r0[i], r1[i], d0[i], d1[i], 0);
        }
    }
    /* poses: chain.c, somac__chain_arcs() */
    const double *thp = adv ? x[0] : ch->theta;
    double tmin[2];
    sincos_row(thp, st, ct, tmin);
#pragma omp simd
    for (int k = 0; k < W; k++) {
        phi0[k] = 0.0;
        cph[t][k] = 1.0;
        sph[t][k] = 0.0;
        p0[t][k] = p1[t][k] = 0.0;
        S[k] = 0.0;
        bad[k] = 0.0;
    }
    for (int i = t - 1; i >= 0; i--) {
        const double *al = x[off + i];
#pragma omp simd
        for (int k = 0; k < W; k++) {
            double cp = cph[i + 1][k], sp = sph[i + 1][k];
            p0[i][k] = p0[i + 1][k] + cp * r0[i][k] - sp * r1[i][k];
            p1[i][k] = p1[i + 1][k] + sp * r0[i][k] + cp * r1[i][k];
            phi0[k] = phi0[k] + al[k];
            cph[i][k] = cp * ca[i][k] - sp * sa[i][k];
            sph[i][k] = sp * ca[i][k] + cp * sa[i][k];
        }
    }
    /* torque rows: equilibrium.c with magnet.c, somac__interaction_arc() */
    for (int i = 0; i < t; i++) {
        const double *al = x[off + i];
#pragma omp simd
        for (int k = 0; k < W; k++) {
            double sa_ = sa[i][k], ca_ = ca[i][k];
            double ry = r0[i][k], rz = r1[i][k], dry = d0[i][k], drz = d1[i][k];
            /* arc_math.h's somac__interaction_math() with, on the circular
             * arc, P = n2.r = r_z and Q = n2 x r = r_y (and dP = dr_z, dQ =
             * dr_y): sin a f1 + cos a f2 = f2 and sin a f2 - cos a f1 = f1;
             * the powers of 1/rho as K/rho^3 times powers of 1/rho^2 (the
             * same values to rounding, a third fewer operations) */
            double i2 = 1.0 / (ry * ry + rz * rz); /* 1/rho^2 */
            double D = ry * dry + rz * drz;        /* rho rho' */
            double K = ch->kdip[k], h3 = 3.0 * ch->h[k];
            double u = K * (i2 * sqrt(i2)), w = h3 * u * i2;
            double yz = ry * rz;
            double A = ca_ * ry - sa_ * rz; /* P n2_y + n2_z Q */
            double C = rz * yz;             /* r_z P Q */
            double tin = u * (3.0 * yz * i2 + sa_);
            double teq = w * (A - 5.0 * C * i2);
            /* the derivatives with G = D / rho^2 (rho'/rho) */
            double G = D * i2;
            double dtin = u * (3.0 * i2 * ((drz * ry + rz * dry) - 5.0 * yz * G) + ca_
                               - 3.0 * sa_ * G);
            double dA = ca_ * (dry - rz) - sa_ * (drz + ry);
            double dC = rz * (2.0 * drz * ry + rz * dry);
            double dteq = w * (dA - 5.0 * (A * G + i2 * (dC - 7.0 * C * G)));
            double dg = dtin + dteq, mB = ch->mB[k], kb = ch->kb[i][k];
            S[k] += mB * (st[k] * cph[i][k] - ct[k] * sph[i][k]);
            double F = (S[k] + tin + teq) * ch->ikb[i][k] - al[k]; /* / k_b to an ulp */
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
        double w[W], wy[W], wz[W], iw2[W];
#pragma omp simd
        for (int k = 0; k < W; k++) {
            wy[k] = ch->ty[k] - p0[0][k];
            wz[k] = ch->tz[k] - p1[0][k];
            iw2[k] = 1.0 / (wy[k] * wy[k] + wz[k] * wz[k]);
        }
#pragma omp simd
        for (int k = 0; k < W; k++)
            w[k] = somac__vatan2(-wy[k], wz[k]);
#pragma omp simd
        for (int k = 0; k < W; k++) {
            /* remainder(v, 2 pi) as v - 2 pi rint(v / 2 pi), rint by the 1.5 * 2^52
             * shift (no call; exact where no turn is taken off, |v| < pi) */
            double v = phi0[k] - w[k], q = v * (0.5 / M_PI);
            double r = (q + 6755399441055744.0) - 6755399441055744.0;
            o->F[t][k] = r == 0.0 ? v : v - 2.0 * M_PI * r;
            bad[k] += 0.0 * o->F[t][k];
        }
        for (int j = 0; j < t; j++) {
#pragma omp simd
            for (int k = 0; k < W; k++) {
                double cp = cph[j + 1][k], sp = sph[j + 1][k];
                double q0 = cp * d0[j][k] - sp * d1[j][k] - (p1[0][k] - p1[j][k]);
                double q1 = sp * d0[j][k] + cp * d1[j][k] + (p0[0][k] - p0[j][k]);
                o->a[j][k] = 1.0 - (wz[k] * q0 - wy[k] * q1) * iw2[k];
                bad[k] += 0.0 * o->a[j][k];
            }
        }
    } else if (adv) {
#pragma omp simd
        for (int k = 0; k < W; k++) {
            o->F[2][k] = x[1][k] + x[2][k] - ch->gamma[k];
            o->a[0][k] = o->a[1][k] = 1.0;
            bad[k] += 0.0 * o->F[2][k];
        }
    }
#pragma omp simd
    for (int k = 0; k < W; k++)
        o->bad[k] = !(bad[k] == 0.0);
}

/* Row i of the elimination (structured.c, tri_solve()) in every slot, the
 * row interchange by selects (keep: |d_i| >= |dl_i|; a NaN interchanges, as
 * there); last: i = m - 2, no second superdiagonal. */
SOMAC__INL void elim_row(int i, double (*d)[W], double (*dl)[W], double (*du)[W],
                         double (*du2)[W], double (*u)[W], double (*v)[W], double (*iw)[W],
                         const double *tol, double *good, int last)
{
#pragma omp simd
    for (int j = 0; j < W; j++) {
        /* (the rows selected first, the arithmetic after: selects of one
         * condition around arithmetic are threaded into branches by GCC,
         * then masked stores) */
        double di = d[i][j], li = dl[i][j], d1 = d[i + 1][j], ui = du[i][j];
        double u1n = last ? 0.0 : du[i + 1][j];
        int keep = fabs(di) >= fabs(li);
        double p = keep ? di : li, q = keep ? li : di;
        double tn = keep ? ui : d1, bn = keep ? d1 : ui; /* column i+1: top, bottom row */
        double t2 = keep ? 0.0 : u1n;                    /* column i+2 of the top row */
        double a0 = u[i][j], a1 = u[i + 1][j], b0 = v[i][j], b1 = v[i + 1][j];
        double ut = keep ? a0 : a1, ub = keep ? a1 : a0, vt = keep ? b0 : b1, vb = keep ? b1 : b0;
        double ip = 1.0 / p, l = q * ip;
        good[j] = fabs(p) > tol[j] ? good[j] : 0.0;
        iw[i][j] = ip;
        d[i][j] = p;
        du[i][j] = tn;
        d[i + 1][j] = bn - l * tn;
        du2[i][j] = t2;
        if (!last)
            du[i + 1][j] = keep ? u1n : -l * u1n;
        u[i][j] = ut;
        u[i + 1][j] = ub - l * ut;
        v[i][j] = vt;
        v[i + 1][j] = vb - l * vt;
    }
}

/* elim_row() where no slot interchanges (|d_i| >= |dl_i| in every slot):
 * the same arithmetic without the selects (du2_i stays 0, du_{i+1} as it
 * is). */
SOMAC__INL void elim_keep(int i, double (*d)[W], double (*dl)[W], double (*du)[W],
                          double (*u)[W], double (*v)[W], double (*iw)[W], const double *tol,
                          double *good)
{
#pragma omp simd
    for (int j = 0; j < W; j++) {
        double p = d[i][j], ip = 1.0 / p, l = dl[i][j] * ip;
        good[j] = fabs(p) > tol[j] ? good[j] : 0.0;
        iw[i][j] = ip;
        d[i + 1][j] = d[i + 1][j] - l * du[i][j];
        u[i + 1][j] = u[i + 1][j] - l * u[i][j];
        v[i + 1][j] = v[i + 1][j] - l * v[i][j];
    }
}

/* The end of the step (structured.c): the border row's theta (b: ADVANCE),
 * dx from the solved columns u (right side) and v (theta's), and ok[slot]
 * (good still 1, every value finite). */
SOMAC__INL void step_border(int m, int b, const evalout *o, double (*u)[W], double (*v)[W],
                            double *good, double (*dxo)[W], int *ok)
{
    double dth[W], yn[W];
#pragma omp simd
    for (int j = 0; j < W; j++)
        dth[j] = yn[j] = 0.0;
    if (b) {
        double bu[W], bv[W], bva[W], ap[W];
#pragma omp simd
        for (int j = 0; j < W; j++)
            bu[j] = bv[j] = bva[j] = ap[j] = 0.0;
        for (int i = 0; i < m; i++)
#pragma omp simd
            for (int j = 0; j < W; j++) {
                double ai = o->a[i][j], bb = ai - ap[j];
                ap[j] = ai;
                bu[j] += bb * u[i][j];
                bv[j] += bb * v[i][j];
                bva[j] += fabs(bb * v[i][j]);
            }
#pragma omp simd
        for (int j = 0; j < W; j++) {
            good[j] = fabs(bv[j]) > SOMAC__BORDER_TOL * bva[j] ? good[j] : 0.0;
            dth[j] = (bu[j] - (-o->F[m][j])) / bv[j];
            dxo[0][j] = dth[j];
            good[j] += 0.0 * dth[j];
        }
    }
    for (int i = m - 1; i >= 0; i--)
#pragma omp simd
        for (int j = 0; j < W; j++) {
            double y = u[i][j] - dth[j] * v[i][j];
            double dx = y - yn[j];
            dxo[b + i][j] = dx;
            yn[j] = y;
            good[j] += 0.0 * dx;
        }
#pragma omp simd
    for (int j = 0; j < W; j++)
        ok[j] = good[j] == 1.0;
}

/* structured.c's step for all slots side by side, the pivoting by selects:
 * dx[unknown][slot] and ok[slot] (0: small pivot or border, or not finite;
 * the caller then takes lane_step()).  The operations are those of
 * somac__structured_step(), so the steps are the same to the bit. */
SOMAC__INL void slots_step(const slots *ch, int m, int kind, const evalout *o, double (*dxo)[W],
                           int *ok)
{
    int b = kind == SOMAC__ADVANCE;
    double dl[SOMAC__NMAX][W], d[SOMAC__NMAX][W], du[SOMAC__NMAX][W], du2[SOMAC__NMAX][W];
    double u[SOMAC__NMAX][W], v[SOMAC__NMAX][W], iw[SOMAC__NMAX][W];
    double tol[W], good[W], rp[W], tn[W];
#pragma omp simd
    for (int j = 0; j < W; j++)
        rp[j] = tn[j] = 0.0;
    /* the rows, and their largest absolute row sum (dl_{i-1} = -e_{i-1},
     * du_i = -e_i) */
    for (int i = 0; i < m; i++)
#pragma omp simd
        for (int j = 0; j < W; j++) {
            double e = o->e[i][j], ep = i ? o->e[i - 1][j] : 0.0;
            double r = -ch->kb[i][j] * o->F[i][j];
            double di = e + ep - o->c[i][j];
            d[i][j] = di;
            du[i][j] = dl[i][j] = -e;
            du2[i][j] = 0.0;
            u[i][j] = r - (i ? rp[j] : 0.0);
            v[i][j] = o->c[i][j];
            rp[j] = r;
            double rs = fabs(di) + (i ? fabs(ep) : 0.0) + (i + 1 < m ? fabs(e) : 0.0);
            tn[j] = rs > tn[j] ? rs : tn[j];
        }
#pragma omp simd
    for (int j = 0; j < W; j++) {
        tol[j] = SOMAC__PIVOT_TOL * tn[j];
        good[j] = 1.0;
    }
    /* a row where no slot interchanges (the usual case: the springs make
     * the rows diagonally dominant) by elim_keep(), the same operations less
     * the selects; piv: some row interchanged (else du2 stays zero) */
    int piv = 0;
    for (int i = 0; i < m - 1; i++) {
        int sw = 0;
#pragma omp simd reduction(| : sw)
        for (int j = 0; j < W; j++)
            sw |= !(fabs(d[i][j]) >= fabs(dl[i][j]));
        piv |= sw;
        if (sw && i < m - 2)
            elim_row(i, d, dl, du, du2, u, v, iw, tol, good, 0);
        else if (sw)
            elim_row(i, d, dl, du, du2, u, v, iw, tol, good, 1);
        else
            elim_keep(i, d, dl, du, u, v, iw, tol, good);
    }
    double x1[W], x2[W], y1[W], y2[W];
#pragma omp simd
    for (int j = 0; j < W; j++) {
        double p = d[m - 1][j];
        good[j] = fabs(p) > tol[j] ? good[j] : 0.0;
        iw[m - 1][j] = 1.0 / p;
        x1[j] = x2[j] = y1[j] = y2[j] = 0.0;
    }
    for (int i = m - 1; i >= 0; i--) {
        int lastrow = i + 1 >= m;
        if (piv) {
#pragma omp simd
            for (int j = 0; j < W; j++) {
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
        } else { /* du2 = 0: its terms subtract zeros (x2, y2 finite or the
                    step is declined either way) */
#pragma omp simd
            for (int j = 0; j < W; j++) {
                double a1 = lastrow ? 0.0 : du[i][j];
                double xx = (u[i][j] - a1 * x1[j]) * iw[i][j];
                double yy = (v[i][j] - a1 * y1[j]) * iw[i][j];
                u[i][j] = xx;
                v[i][j] = yy;
                x1[j] = xx;
                y1[j] = yy;
            }
        }
    }
    step_border(m, b, o, u, v, good, dxo, ok);
}

/* slots_step() where no row of any slot interchanges (the usual case: the
 * springs make the rows diagonally dominant), each slot's whole solve in one
 * pass (the rows built as the elimination reaches them, its values in
 * registers): the same operations in the same order, so the same step to the
 * bit.  Returns non-zero where a row of some slot would interchange (dxo and
 * ok then undefined: the caller takes slots_step()).  perslot (a constant):
 * that test kept per slot through the rows and reduced over the slots once
 * after them, not once a row: the advancement stages of t = 3..6 with t a
 * constant, about 5 % less time per lane at t = 4..6 (at t = 2 and in the
 * general stream the reduction a row is as fast).  The two loops contract
 * products and sums (-ffp-contract=fast) in different places, so the form
 * decides the last bit of a step in a few lanes (the reproduce sweeps: 21 of
 * 2090 lanes, 4.4e-16 at most). */
SOMAC__INL int slots_step_keep(const slots *ch, int m, int kind, const evalout *o,
                               double (*dxo)[W], int *ok, int perslot)
{
    int b = kind == SOMAC__ADVANCE, sw = 0;
    double U[SOMAC__NMAX][W], V[SOMAC__NMAX][W], IW[SOMAC__NMAX][W];
    double tn[W], tol[W], good[W], d[W], u[W], v[W], e[W], r[W];
    /* the largest absolute row sum (dl_{i-1} = -e_{i-1}, du_i = -e_i) */
#pragma omp simd
    for (int j = 0; j < W; j++)
        tn[j] = 0.0;
    for (int i = 0; i < m; i++)
#pragma omp simd
        for (int j = 0; j < W; j++) {
            double ei = o->e[i][j], ep = i ? o->e[i - 1][j] : 0.0;
            double di = ei + ep - o->c[i][j];
            double rs = fabs(di) + (i ? fabs(ep) : 0.0) + (i + 1 < m ? fabs(ei) : 0.0);
            tn[j] = rs > tn[j] ? rs : tn[j];
        }
    /* row 0, then each row i + 1 as row i is eliminated */
#pragma omp simd
    for (int j = 0; j < W; j++) {
        tol[j] = SOMAC__PIVOT_TOL * tn[j];
        good[j] = 1.0;
        e[j] = o->e[0][j];
        r[j] = -ch->kb[0][j] * o->F[0][j];
        d[j] = e[j] + 0.0 - o->c[0][j];
        u[j] = r[j] - 0.0;
        v[j] = o->c[0][j];
    }
    /* row i eliminated and row i + 1 built, in slot j, TEST being the
     * interchange test's statement (p: the pivot d_i, li: dl_i); one
     * macro for the two loops below (the same source, so the same code) */
#define SOMAC__KEEP_ROW(TEST)                                                              \
    {                                                                                      \
        double e1 = o->e[i + 1][j], r1 = -ch->kb[i + 1][j] * o->F[i + 1][j];               \
        double d1 = e1 + e[j] - o->c[i + 1][j], u1 = r1 - r[j], v1 = o->c[i + 1][j];       \
        double p = d[j], li = -e[j]; /* dl_i = du_i */                                     \
        TEST;                                                                              \
        double ip = 1.0 / p, l = li * ip;                                                  \
        good[j] = fabs(p) > tol[j] ? good[j] : 0.0;                                        \
        IW[i][j] = ip;                                                                     \
        U[i][j] = u[j];                                                                    \
        V[i][j] = v[j];                                                                    \
        d[j] = d1 - l * li;                                                                \
        u[j] = u1 - l * u[j];                                                              \
        v[j] = v1 - l * v[j];                                                              \
        e[j] = e1;                                                                         \
        r[j] = r1;                                                                         \
    }
    double swj[W]; /* perslot: 1 where slot j would interchange a row */
    for (int i = 0; i < m - 1 && perslot; i++)
#pragma omp simd
        for (int j = 0; j < W; j++)
            SOMAC__KEEP_ROW(swj[j] = fabs(p) >= fabs(li) ? (i ? swj[j] : 0.0) : 1.0)
    if (perslot) {
#pragma omp simd reduction(| : sw)
        for (int j = 0; j < W; j++)
            sw |= m > 1 && swj[j] != 0.0;
    }
    for (int i = 0; i < m - 1 && !perslot; i++)
#pragma omp simd reduction(| : sw)
        for (int j = 0; j < W; j++)
            SOMAC__KEEP_ROW(sw |= !(fabs(p) >= fabs(li)))
#undef SOMAC__KEEP_ROW
    if (sw)
        return sw;
    double x1[W], y1[W];
#pragma omp simd
    for (int j = 0; j < W; j++) {
        good[j] = fabs(d[j]) > tol[j] ? good[j] : 0.0;
        IW[m - 1][j] = 1.0 / d[j];
        U[m - 1][j] = u[j];
        V[m - 1][j] = v[j];
        x1[j] = y1[j] = 0.0;
    }
    /* back substitution (du2 = 0) */
    for (int i = m - 1; i >= 0; i--) {
        int lastrow = i + 1 >= m;
#pragma omp simd
        for (int j = 0; j < W; j++) {
            double a1 = lastrow ? 0.0 : -o->e[i][j];
            double xx = (U[i][j] - a1 * x1[j]) * IW[i][j];
            double yy = (V[i][j] - a1 * y1[j]) * IW[i][j];
            U[i][j] = x1[j] = xx;
            V[i][j] = y1[j] = yy;
        }
    }
    step_border(m, b, o, U, V, good, dxo, ok);
    return 0;
}

/* Slot j's step from the slots' evaluation, lane by lane: the structured
 * step (scalar), else the dense LU (as solve.c's step()). */
static int lane_step(const slots *ch, const evalout *o, int j, double (*x)[W], double (*dx)[W])
{
    int t = ch->t, n = ch->nu;
    somac__jparts jp;
    double F[SOMAC__NMAX], xk[SOMAC__NMAX], d[SOMAC__NMAX];
    jp.m = t;
    jp.bordered = ch->kind == SOMAC__ADVANCE;
    for (int i = 0; i < n; i++) {
        F[i] = o->F[i][j];
        xk[i] = x[i][j];
    }
    for (int i = 0; i < t; i++) {
        jp.c[i] = o->c[i][j];
        jp.e[i] = o->e[i][j];
        jp.kb[i] = ch->kb[i][j];
        jp.a[i] = o->a[i][j];
    }
    int rc = 0;
    if (somac__newton_dense || somac__structured_step(&jp, F, d) != 0) {
        double J[SOMAC__NMAX * SOMAC__NMAX], Fd[SOMAC__NMAX];
        somac__problem p = lane_problem(ch, ch->lane[j]);
        rc = somac__residual(&p, xk, Fd, J) != 0 ? -1 : somac__dense_solve(n, J, F, d);
    }
    for (int i = 0; i < n; i++)
        dx[i][j] = d[i];
    return rc;
}


/* The stream of lanes: the next one on the uniform fast path (a lane in a
 * general source, or with gravity, has no such structure and is solved by
 * the scalar somac__solve() as it is met), its context's field and bounds in
 * ch->f_last, ch->lo_last, ch->hi_last (kept while the context repeats).
 * NULL when none is left. */
static somac_batch_lane *next_lane(slots *ch, int K, somac_batch_lane *lanes, int *k0)
{
    for (; *k0 < K; (*k0)++) {
        somac_batch_lane *l = &lanes[*k0];
        if (l->s != ch->s_last) {
            somac__problem p = lane_problem(ch, l);
            ch->s_last = l->s;
            ch->f_last = somac__field_ctx(l->s);
            somac__bounds(&p, ch->lo_last, ch->hi_last);
        }
        if (!ch->f_last.general) {
            (*k0)++;
            return l;
        }
        somac__problem p = lane_problem(ch, l);
        somac__solve(&p, l->x, &l->stats);
    }
    return NULL;
}

/* Lane l (from next_lane()) into slot j: its constants, bounds and clamped
 * start. */
static void load_slot(slots *ch, int j, somac_batch_lane *l, double (*x)[W])
{
    const somac *s = l->s;
    const double *lo = ch->lo_last, *hi = ch->hi_last;
    ch->lane[j] = l;
    for (int i = 0; i < ch->nu; i++) {
        double v = l->x[i] > lo[i] ? l->x[i] : lo[i];
        x[i][j] = v < hi[i] ? v : hi[i];
    }
    ch->ty[j] = l->target[0];
    ch->tz[j] = l->target[1];
    ch->gamma[j] = l->gamma;
    ch->theta[j] = l->theta;
    /* the constants of the context and k_b, unless the slot has them (its
     * last lane's were the same: not written again, and not waited for) */
    if (ch->s_of[j] == s && ch->kb_of[j] == l->kb)
        return;
    ch->s_of[j] = s;
    ch->kb_of[j] = l->kb;
    ch->h[j] = s->h;
    ch->ls[j] = s->ls;
    ch->mB[j] = ch->f_last.mB;
    ch->kdip[j] = s->kdip;
    if (l->kb != ch->kb_last) { /* (lanes of one context share theirs) */
        ch->kb_last = l->kb;
        for (int i = 0; i < ch->t; i++)
            ch->ikb_last[i] = 1.0 / l->kb[i];
    }
    for (int i = 0; i < ch->t; i++) {
        ch->kb[i][j] = l->kb[i];
        ch->ikb[i][j] = ch->ikb_last[i];
    }
    ch->ftol[j] = s->opts.ftol;
    ch->max_iter[j] = s->opts.max_iter;
    for (int i = 0; i < ch->nu; i++) {
        ch->lo[i][j] = lo[i];
        ch->hi[i][j] = hi[i];
    }
}

/* Slot j (a copy of slot 0, its lane's problem) idle: finite values to
 * evaluate for nothing. */
static void copy_slot(slots *ch, int j, double (*x)[W])
{
    ch->lane[j] = NULL;
    ch->s_of[j] = ch->s_of[0];
    ch->kb_of[j] = ch->kb_of[0];
    ch->h[j] = ch->h[0];
    ch->ls[j] = ch->ls[0];
    ch->mB[j] = ch->mB[0];
    ch->kdip[j] = ch->kdip[0];
    for (int i = 0; i < ch->t; i++) {
        ch->kb[i][j] = ch->kb[i][0];
        ch->ikb[i][j] = ch->ikb[i][0];
    }
    ch->ty[j] = ch->ty[0];
    ch->tz[j] = ch->tz[0];
    ch->gamma[j] = ch->gamma[0];
    ch->theta[j] = ch->theta[0];
    ch->ftol[j] = ch->ftol[0];
    ch->max_iter[j] = ch->max_iter[0];
    for (int i = 0; i < ch->nu; i++) {
        ch->lo[i][j] = ch->lo[i][0];
        ch->hi[i][j] = ch->hi[i][0];
        x[i][j] = x[i][0];
    }
}

/* m[j] = somac__maxabs() and s2[j] = somac__sumsq() of the rows F[0..n-1]
 * of slot j (the same operations in the same order). */
SOMAC__INL void sum_max(int n, double (*F)[W], double *m, double *s2)
{
#pragma omp simd
    for (int j = 0; j < W; j++)
        m[j] = s2[j] = 0.0;
    for (int i = 0; i < n; i++)
#pragma omp simd
        for (int j = 0; j < W; j++) {
            double a = fabs(F[i][j]);
            m[j] = a > m[j] ? a : m[j];
            s2[j] += F[i][j] * F[i][j];
        }
}

/* The lanes of one kind and t through the W slots (see the top). */
SOMAC__INL void stream_body(somac__kind pk, int t, int K, somac_batch_lane *lanes, int perslot)
{
    slots ch;
    /* ev: each slot's last evaluation, which is its point's (x) while the
     * slot is at STEP (a rejected trial point's is never read) */
    evalout ev;
    double x[SOMAC__NMAX][W], xt[SOMAC__NMAX][W], dx[SOMAC__NMAX][W], dxs[SOMAC__NMAX][W];
    double f2[W], lambda[W], res[W];
    int state[W], it[W], nit[W], nev[W], sok[W];
    int k0 = 0, nu = t + (pk == SOMAC__ADVANCE);
    ch.kind = pk;
    ch.t = t;
    ch.nu = nu;
    ch.s_last = NULL;
    ch.kb_last = NULL;
    for (int j = 0; j < W; j++) {
        ch.s_of[j] = NULL;
        ch.kb_of[j] = NULL;
    }
    /* defined values where a slot has none yet (read, then not selected) */
    for (int i = 0; i < nu; i++)
        for (int j = 0; j < W; j++)
            ev.F[i][j] = ev.c[i][j] = ev.e[i][j] = ev.a[i][j] = dx[i][j] = 0.0;
    for (int j = 0; j < W; j++) {
        somac_batch_lane *l = next_lane(&ch, K, lanes, &k0);
        state[j] = l ? INIT : EMPTY;
        if (l)
            load_slot(&ch, j, l, x);
        else if (j == 0)
            return; /* nothing on the fast path */
        else
            copy_slot(&ch, j, x);
        it[j] = nit[j] = 0;
        nev[j] = 1;
        res[j] = HUGE_VAL;
        f2[j] = lambda[j] = 0.0;
    }
    /* m, s2: somac__maxabs() and somac__sumsq() of each slot's last
     * evaluation (read where the slot is at STEP: its point's) */
    double m[W], s2[W];
    for (int j = 0; j < W; j++)
        m[j] = s2[j] = 0.0;
    for (;;) {
        /* slots at a new point: converged, out of iterations, or a step */
        int nstep = 0, ndone = 0, live = 0;
#pragma omp simd reduction(+ : nstep, ndone)
        for (int j = 0; j < W; j++) {
            int at = state[j] == STEP, conv = m[j] <= ch.ftol[j];
            int out = !conv && it[j] >= ch.max_iter[j];
            res[j] = at ? m[j] : res[j];
            f2[j] = at ? s2[j] : f2[j];
            state[j] = !at ? state[j] : conv ? DONE_OK : out ? DONE_FAIL : STEP;
            nstep += at && !conv && !out;
            ndone += state[j] == DONE_OK || state[j] == DONE_FAIL;
        }
        /* lanes done: the final check (else the scalar path from the
         * start), the next lane into the slot */
        double inb[W]; /* somac__check(): x finite and inside the bounds (the
                          residual is below ftol); 1 or 0 (or NaN) */
#pragma omp simd
        for (int j = 0; j < W; j++)
            inb[j] = 1.0;
        for (int i = 0; i < (ndone ? nu : 0); i++)
#pragma omp simd
            for (int j = 0; j < W; j++) {
                double v = x[i][j];
                int fin = (v >= ch.lo[i][j]) & (v <= ch.hi[i][j]) & (fabs(v) < HUGE_VAL);
                inb[j] = fin ? inb[j] : 0.0;
            }
        for (int j = 0; j < (ndone ? W : 0); j++) {
            if (state[j] != DONE_OK && state[j] != DONE_FAIL)
                continue;
            somac_batch_lane *l = ch.lane[j];
            if (state[j] == DONE_OK && inb[j] == 1.0) {
                l->stats = (somac_stats){SOMAC_OK, SOMAC_METHOD_NEWTON, nit[j], nev[j], res[j],
                                         0, 0.0};
                for (int i = 0; i < nu; i++)
                    l->x[i] = x[i][j];
            } else {
                somac__problem p = lane_problem(&ch, l);
                somac__solve(&p, l->x, &l->stats);
            }
            l = next_lane(&ch, K, lanes, &k0);
            state[j] = l ? INIT : EMPTY;
            if (l) {
                load_slot(&ch, j, l, x);
                it[j] = nit[j] = 0;
                nev[j] = 1;
                res[j] = HUGE_VAL;
            }
        }
        /* the steps of the slots side by side, lane by lane where declined */
        if (nstep) {
            if (!somac__newton_dense) { /* (the slots not at STEP keep their dx) */
                if (slots_step_keep(&ch, t, pk, &ev, dxs, sok, perslot))
                    slots_step(&ch, t, pk, &ev, dxs, sok);
                for (int i = 0; i < nu; i++)
#pragma omp simd
                    for (int j = 0; j < W; j++)
                        dx[i][j] = state[j] == STEP ? dxs[i][j] : dx[i][j];
            }
            int nlane = 0; /* slots whose step is taken lane by lane */
#pragma omp simd reduction(+ : nlane)
            for (int j = 0; j < W; j++)
                nlane += state[j] == STEP && (somac__newton_dense || !sok[j]);
            for (int j = 0; j < (nlane ? W : 0); j++)
                if (state[j] == STEP && (somac__newton_dense || !sok[j])
                    && lane_step(&ch, &ev, j, x, dx) != 0)
                    state[j] = DONE_FAIL;
#pragma omp simd
            for (int j = 0; j < W; j++) {
                int at = state[j] == STEP;
                nit[j] += at;
                lambda[j] = at ? 1.0 : lambda[j];
                state[j] = at ? SEARCH : state[j];
            }
        }
#pragma omp simd reduction(+ : live)
        for (int j = 0; j < W; j++)
            live += state[j] != EMPTY;
        if (!live)
            break;
        /* the trial points: the line search's, a new lane's start; all slots
         * evaluated at once */
        for (int i = 0; i < nu; i++)
#pragma omp simd
            for (int j = 0; j < W; j++) {
                double v = x[i][j] + lambda[j] * dx[i][j];
                v = v > ch.lo[i][j] ? v : ch.lo[i][j];
                v = v < ch.hi[i][j] ? v : ch.hi[i][j];
                xt[i][j] = state[j] == SEARCH ? v : x[i][j];
            }
        slots_eval(&ch, t, pk, xt, &ev);
        int acc[W];
        sum_max(nu, ev.F, m, s2);
#pragma omp simd
        for (int j = 0; j < W; j++) {
            int ini = state[j] == INIT, sea = state[j] == SEARCH, bad = ev.bad[j];
            int ok = sea && !bad && s2[j] <= (1.0 - 1e-4 * lambda[j]) * f2[j];
            double lh = sea && !ok ? 0.5 * lambda[j] : lambda[j];
            acc[j] = (ini && !bad) || ok;
            nev[j] += sea;
            it[j] += ok;
            lambda[j] = lh;
            state[j] = ini ? (bad ? DONE_FAIL : STEP)
                     : !sea ? state[j] : ok ? STEP : lh < 1e-10 ? DONE_FAIL : SEARCH;
        }
        /* accepted: the trial point becomes the slot's (its evaluation is
         * in ev already) */
        for (int i = 0; i < nu; i++)
#pragma omp simd
            for (int j = 0; j < W; j++)
                x[i][j] = acc[j] ? xt[i][j] : x[i][j];
    }
}

/* stream_body() for any kind and t, and for the advancement stages of
 * t <= 6 with t a constant (their loops over the rows unrolled, the
 * branches on t and the kind folded) */
SOMAC__CLONES static void solve_stream(somac__kind pk, int t, int K, somac_batch_lane *lanes)
{
    stream_body(pk, t, K, lanes, 0);
}
#define SOMAC__STREAM_T(T)                                                                 \
    SOMAC__CLONES static void BK(solve_stream_##T)(int K, somac_batch_lane *lanes)         \
    {                                                                                      \
        stream_body(SOMAC__ADVANCE, T, K, lanes, T >= 3);                                  \
    }
SOMAC__STREAM_T(2)
SOMAC__STREAM_T(3)
SOMAC__STREAM_T(4)
SOMAC__STREAM_T(5)
SOMAC__STREAM_T(6)
#undef SOMAC__STREAM_T
#undef slots
#undef evalout
#undef lane_problem
#undef sincos_poly
#undef sincos_row
#undef arc_row
#undef slots_eval
#undef elim_row
#undef elim_keep
#undef step_border
#undef slots_step
#undef slots_step_keep
#undef lane_step
#undef next_lane
#undef load_slot
#undef copy_slot
#undef sum_max
#undef stream_body
#undef solve_stream
