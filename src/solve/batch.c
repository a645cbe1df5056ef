/* batch.c -- somac_batch_stage(): the damped, bounded Newton of solve.c run
 * on many lanes at once (somac/batch.h).
 *
 * The lanes stream through W slots, W = 16 for a stream of 64 lanes or more,
 * else 8 (the kernel, batch_kernel.h, is compiled for both).  Each slot's unknowns, residuals,
 * Jacobian terms and constants are stored by unknown, then slot (structure
 * of arrays, the slot index innermost and contiguous), and every loop of the
 * evaluation -- arc trigonometry and offsets (eq. 1), chain poses (eq. 5),
 * field and interaction torques (eqs. 4-8) -- and of the O(t) bordered
 * tridiagonal Newton step is one loop over the W slots, compiled with the
 * width known (no remainder loop, no gathers, the pivoting and every
 * per-slot decision by selects; the step's elimination in one pass without
 * the pivot selects when no row of any slot interchanges, the usual case,
 * and a row per pass otherwise).  sin and cos there are computed together
 * (sincos_row(): one reduction by pi/2, fdlibm's polynomials, about an ulp),
 * and atan2 (and sin, cos where an angle exceeds 1e5) are glibc's libmvec
 * vector functions (_ZGVeN8v_sin, _ZGVdN4v_sin, _ZGVbN2v_sin, the cos and
 * atan2 ones; glibc >= 2.35), declared below under their scalar names; no
 * -ffast-math needed (the file is compiled with -ffp-contract=fast:
 * where the ISA has FMA, a product and a sum may fuse, a rounding less).  The
 * whole slot loop is compiled for SSE2, AVX2 and AVX-512 (target_clones, the
 * CPU's best chosen at load time; a row of W = 8 doubles is one AVX-512
 * register, two AVX2 ones, four SSE2 ones), and for the advancement stages of
 * t <= 6 once more per t with t a constant (passed to the evaluation and
 * the step as an argument: the slots' struct is seen by calls, so its t is
 * not a constant there).
 *
 * All slots run in lock step, one round at a time: a slot at a new point
 * tests convergence and takes its Newton step, then every slot evaluates its
 * trial point (the line search's, or a new lane's start) in one vector
 * evaluation, and each slot accepts, halves its own lambda or gives up.  A
 * slot whose lane is done (converged, or failed) takes the next lane at
 * once, so the slots stay full until the lanes run out and a hard lane only
 * delays its own slot.
 *
 * The expressions are those of model/chain.c, model/magnet.c,
 * model/equilibrium.c and solve/structured.c written for a slot, kept in the
 * same order: only the sin, cos and atan2 (within a few ulp of the scalar
 * ones), the quotients by alpha and by k_b (products with one
 * reciprocal, within an ulp) and the interaction torque (arc_math.h's
 * expressions with P = r_z, Q = r_y, which hold on the circular arc, and
 * the powers of 1/rho factored: the same values to rounding) differ;
 * tests/test_batch.c checks every lane
 * against the scalar solve (1e-13).  The Newton logic per lane is solve.c's: the same step (the
 * dense LU on a small pivot, lane by lane), line search, bounds and final
 * check; a lane that fails is solved again by somac__solve() from its start
 * value, fallback included.
 *
 * somac__batch_states() (batch_impl.h) computes the states of solved lanes
 * the same way, W at a time, for somac_batch_advance_designs(): chain and
 * torques as state.c's somac__fill_state(), its contact test copied here
 * (model/ is not this file's to change).
 */
#include <string.h>

#include "solve_impl.h"
#include "batch_impl.h"


#if defined(__x86_64__) && defined(_OPENMP) && !defined(SOMAC_NO_MVEC)
#pragma omp declare simd notinbranch
double somac__vsin(double) __asm__("sin");
#pragma omp declare simd notinbranch
double somac__vcos(double) __asm__("cos");
#pragma omp declare simd notinbranch
double somac__vatan2(double, double) __asm__("atan2");
#define SOMAC__CLONES __attribute__((target_clones("default", "avx2", "avx512f")))
#else /* scalar fallback */
#define somac__vsin sin
#define somac__vcos cos
#define somac__vatan2 atan2
#define SOMAC__CLONES
#endif
/* the helpers are inlined into the cloned slot loop (compiled for its ISA) */
#define SOMAC__INL static inline __attribute__((always_inline))

enum { EMPTY, INIT, STEP, SEARCH, DONE_OK, DONE_FAIL };

/* the kernel for W = 8 slots (one AVX-512 register a row) and W = 16 (two:
 * twice the independent work between the rounds' serial steps, the rounds'
 * fixed costs shared by twice the lanes; a long stream of lanes runs 8 %
 * faster per lane, a short one leaves more slots idle) */
#define W 8
#define BK(name) name##_w8
#include "batch_kernel.h"
#undef BK
#undef W
#define W 16
#define BK(name) name##_w16
#include "batch_kernel.h"
#undef BK
#undef W
#define W 8 /* the states (somac__batch_states) */

/* the fewest lanes that take the 16 slots: below, the tail of the stream
 * (slots idle while the last lanes finish) costs more than the width saves */
#define SOMAC__BATCH_WIDE 64


int somac_batch_stage(somac_batch_kind kind, int t, int K, somac_batch_lane *lanes)
{
    if (K < 0 || (K > 0 && !lanes) || t < 1 || t > SOMAC_MAX_SEGMENTS
        || (kind != SOMAC_BATCH_ADVANCE && kind != SOMAC_BATCH_FORWARD)
        || (kind == SOMAC_BATCH_ADVANCE && t < 2))
        return SOMAC_EINVAL;
    for (int k = 0; k < K; k++)
        if (!lanes[k].s || !lanes[k].kb || t > lanes[k].s->d.segments)
            return SOMAC_EINVAL;
    typedef void (*stream_t)(int, somac_batch_lane *);
    static const stream_t adv8[7] = {NULL,           NULL,           solve_stream_2_w8,
                                     solve_stream_3_w8, solve_stream_4_w8, solve_stream_5_w8,
                                     solve_stream_6_w8};
    static const stream_t adv16[7] = {NULL,            NULL,            solve_stream_2_w16,
                                      solve_stream_3_w16, solve_stream_4_w16, solve_stream_5_w16,
                                      solve_stream_6_w16};
    somac__kind pk = kind == SOMAC_BATCH_ADVANCE ? SOMAC__ADVANCE : SOMAC__FORWARD;
    int wide = K >= SOMAC__BATCH_WIDE; /* enough lanes to keep 16 slots full */
    if (kind == SOMAC_BATCH_ADVANCE && t <= 6)
        (wide ? adv16 : adv8)[t](K, lanes);
    else if (wide)
        solve_stream_w16(pk, t, K, lanes);
    else
        solve_stream_w8(pk, t, K, lanes);
    for (int k = 0; k < K; k++) /* the first lane that failed */
        if (lanes[k].stats.status != SOMAC_OK)
            return lanes[k].stats.status;
    return SOMAC_OK;
}

SOMAC__CLONES void somac__batch_sincos(int n, const double *a, double *s, double *c)
{
    for (int k0 = 0; k0 < n; k0 += W) {
        double ar[W], sr[W], cr[W];
        for (int k = 0; k < W; k++)
            ar[k] = a[k0 + k < n ? k0 + k : n - 1];
        double amin[2];
        sincos_row_w8(ar, sr, cr, amin);
        for (int k = 0; k < W && k0 + k < n; k++) {
            s[k0 + k] = sr[k];
            c[k0 + k] = cr[k];
        }
    }
}

/* ---- the states of solved lanes (somac__batch_states) ---- */

/* The W lanes' chain and torques (state.c, somac__fill_state(), with
 * chain.c and magnet.c): phi, pos and T_n by slot. */
typedef struct stateout {
    double phi[SOMAC__NMAX][W], p0[SOMAC__NMAX][W], p1[SOMAC__NMAX][W];
    double torque[SOMAC__NMAX][W];
} stateout;

SOMAC__CLONES static void states_block(const slots_w8 *ch, double (*x)[W], stateout *o)
{
    int t = ch->t;
    double sa[SOMAC__NMAX][W], ca[SOMAC__NMAX][W];
    double r0[SOMAC__NMAX][W], r1[SOMAC__NMAX][W], d0[SOMAC__NMAX][W], d1[SOMAC__NMAX][W];
    double cph[SOMAC__NMAX][W], sph[SOMAC__NMAX][W], S[W];
    for (int i = 0; i < t; i++) {
        double amin[2];
        sincos_row_w8(x[1 + i], sa[i], ca[i], amin);
        arc_row_w8(ch, 0, W, x[1 + i], sa[i], ca[i], r0[i], r1[i], d0[i], d1[i], 1);
    }
#pragma omp simd
    for (int k = 0; k < W; k++) {
        o->phi[t][k] = 0.0;
        cph[t][k] = 1.0;
        sph[t][k] = 0.0;
        o->p0[t][k] = o->p1[t][k] = 0.0;
        S[k] = 0.0;
    }
    for (int i = t - 1; i >= 0; i--) /* chain.c, somac__chain_arcs() */
#pragma omp simd
        for (int k = 0; k < W; k++) {
            double cp = cph[i + 1][k], sp = sph[i + 1][k];
            o->p0[i][k] = o->p0[i + 1][k] + cp * r0[i][k] - sp * r1[i][k];
            o->p1[i][k] = o->p1[i + 1][k] + sp * r0[i][k] + cp * r1[i][k];
            o->phi[i][k] = o->phi[i + 1][k] + x[1 + i][k];
            cph[i][k] = cp * ca[i][k] - sp * sa[i][k];
            sph[i][k] = sp * ca[i][k] + cp * sa[i][k];
        }
    for (int i = 0; i < t; i++) {
        double sd[W];
#pragma omp simd
        for (int k = 0; k < W; k++)
            sd[k] = somac__vsin(x[0][k] - o->phi[i][k]);
#pragma omp simd
        for (int k = 0; k < W; k++) { /* magnet.c, somac__interaction_arc() */
            double sa_ = sa[i][k], ca_ = ca[i][k], ry = r0[i][k], rz = r1[i][k];
            double ny = -sa_, nz = ca_;
            double P = ny * ry + nz * rz;
            double Q = ny * rz - nz * ry;
            double i2 = 1.0 / (ry * ry + rz * rz);
            double i3 = i2 * sqrt(i2), i5 = i3 * i2, i7 = i5 * i2;
            double K = ch->kdip[k], h = ch->h[k];
            double tin = K * (3.0 * rz * Q * i5 + sa_ * i3);
            double A = P * ny + nz * Q;
            double C = rz * P * Q;
            double teq = 3.0 * K * h * (A * i5 - 5.0 * C * i7);
            S[k] += ch->mB[k] * sd[k];
            o->torque[i][k] = S[k] + tin + teq;
        }
    }
}

void somac__batch_states(int t, int L, const somac_batch_lane *lanes, somac_state *const *out)
{
    slots_w8 ch;
    stateout so;
    double x[SOMAC__NMAX][W];
    int idx[W];
    ch.kind = SOMAC__ADVANCE;
    ch.t = t;
    ch.nu = t + 1;
    ch.s_last = NULL;
    for (int k0 = 0; k0 < L;) {
        int n = 0;
        for (; k0 < L && n < W; k0++) {
            const somac_batch_lane *l = &lanes[k0];
            if (!out[k0])
                continue;
            if (l->s != ch.s_last) {
                ch.s_last = l->s;
                ch.f_last = somac__field_ctx(l->s);
            }
            ch.h[n] = l->s->h;
            ch.ls[n] = l->s->ls;
            ch.mB[n] = ch.f_last.mB;
            ch.kdip[n] = l->s->kdip;
            for (int i = 0; i <= t; i++)
                x[i][n] = l->x[i];
            idx[n++] = k0;
        }
        if (n == 0)
            break;
        for (int j = n; j < W; j++) { /* idle slots: lane 0's values */
            ch.h[j] = ch.h[0];
            ch.ls[j] = ch.ls[0];
            ch.mB[j] = ch.mB[0];
            ch.kdip[j] = ch.kdip[0];
            for (int i = 0; i <= t; i++)
                x[i][j] = x[i][0];
        }
        states_block(&ch, x, &so);
        for (int j = 0; j < n; j++) {
            const somac_batch_lane *l = &lanes[idx[j]];
            somac_state *st = out[idx[j]];
            st->t = t;
            st->theta = x[0][j];
            for (int i = 0; i < t; i++) {
                st->alpha[i] = x[1 + i][j];
                st->torque[i] = so.torque[i][j];
            }
            for (int i = 0; i <= t; i++) {
                st->phi[i] = so.phi[i][j];
                st->pos[i][0] = so.p0[i][j];
                st->pos[i][1] = so.p1[i][j];
            }
            /* overlapping magnets (state.c): the squared distance rules out
             * the far pairs, hypot decides the few within lim (1 + 1e-9) */
            const somac_design *d = &l->s->d;
            double lim = d->magnet_diameter < d->magnet_length ? d->magnet_diameter
                                                               : d->magnet_length;
            double lim2 = lim * lim * (1.0 + 1e-9);
            st->contact[0] = st->contact[1] = 0;
            for (int i = 0; i <= t && !st->contact[0]; i++)
                for (int m = i + 2; m <= t; m++) {
                    double dy = st->pos[i][0] - st->pos[m][0], dz = st->pos[i][1] - st->pos[m][1];
                    if (!(dy * dy + dz * dz < lim2) && isfinite(dy) && isfinite(dz))
                        continue;
                    if (hypot(dy, dz) < lim) {
                        st->contact[0] = i + 1;
                        st->contact[1] = m + 1;
                        break;
                    }
                }
        }
    }
}
