/* equilibrium.c -- spring equilibria (eq. 8) and the square systems built on
 * them, with analytic Jacobians.
 *
 * Torque on spring n (x-component, world frame):
 *   T_n = |m||B| sum_{i<=n} sin(theta - phi_i) + t_in,n(alpha_n) + t_eq,n(alpha_n)
 * and eq. (8) reads |T_n| = k_b,n alpha_n.  We solve Hooke's law with its sign,
 * T_n = k_b,n alpha_n: on every state with T_n >= 0 (all design and
 * advancement states; tests/test_model.c checks it) the two are the same, and
 * the signed form has no "reflected" roots where a spring bends against its
 * torque, which |T_n| admits in forward solves.  The paper scales each equation
 * by s_n = 10^-floor(lg|T_n|) (eq. 9); we divide by k_b,n instead, which has the
 * same roots, is smooth, and puts every residual in radians:
 *   R_n = T_n / k_b,n - alpha_n.
 * Alignment of z_1 with the lumen centre p_t (eq. 11, 12) is written as the
 * signed angle R_a = phi_1 - angle(p_t - p_1), zero at the same states as the
 * paper's arccos form but with a non-vanishing derivative there.
 *
 * This file only evaluates; solve/ solves these systems and analysis/stage.c
 * turns a solve into a state.  State filling is in state.c.
 */
#define _GNU_SOURCE /* sincos() */
#include <string.h>

#include "model_impl.h"
#include "arc_math.h"

/* The wrap of the alignment angle into [-pi, pi]: remainder() is exact and
 * returns its argument unchanged when |v| <= pi, so the call is needed only
 * beyond (the same result bit for bit, without the call). */
static inline double wrap_pi(double v)
{
    return (v <= M_PI && v >= -M_PI) ? v : remainder(v, 2.0 * M_PI);
}

/* Torque rows n = 1..neq, their Jacobian (neq x (t+1), column 0 = theta)
 * and, when target != NULL, the alignment row. */
static void full_eval(const somac *s, const somac__field *f, int t, double theta,
                      const double *alpha, const double *kb, int neq, double *F, double *J,
                      const double *target, double *Fa, double *Ja)
{
    double phi[SOMAC__NMAX], pos[SOMAC__NMAX][2], dp1[SOMAC__NMAX][2];
    double cphi[SOMAC__NMAX], sphi[SOMAC__NMAX];
    double C[SOMAC__NMAX]; /* cumulative |m||B| cos(theta - phi_i) */
    somac__arc arc[SOMAC__NMAX];
    int nc = t + 1;
    somac__arcs_eval(s, t, alpha, arc);
    somac__chain_arcs(t, arc, phi, cphi, sphi, pos, (target && Ja) ? dp1 : NULL);

    double mB = f->mB;
    double th4[4] = {theta}, st4[4] = {0.0}, ct4[4] = {0.0}; /* as somac__residual_chain() has them */
    if (!f->general) /* (field_eq.c has its own) */
        somac__sincos_n(1, th4, st4, ct4);
    double st = st4[0], ct = ct4[0];
    double S = 0.0, Cs = 0.0;
    if (f->general) /* a general source, or gravity: field_eq.c */
        somac__source_rows(s, f, t, theta, arc, cphi, sphi, (const double(*)[2])pos, alpha, kb,
                           neq, F, J, NULL);
    for (int n = 0; n < neq && !f->general; n++) {
        /* sin and cos of theta - phi_n by angle difference */
        S += mB * (st * cphi[n] - ct * sphi[n]);
        Cs += mB * (ct * cphi[n] + st * sphi[n]);
        C[n] = Cs;
        double dg, tin, teq;
        somac__interaction_arc(s, &arc[n], &tin, &teq, J ? &dg : NULL);
        F[n] = (S + tin + teq) / kb[n] - alpha[n];
        if (!J)
            continue;
        double *row = J + (size_t)n * nc;
        row[0] = Cs / kb[n];
        /* phi_i contains alpha_k for k >= i: dT_n/dalpha_k = -C_min(n,k) */
        for (int k = 0; k < t; k++) {
            double d = -C[k < n ? k : n];
            if (k == n)
                d += dg;
            row[1 + k] = d / kb[n] - (k == n ? 1.0 : 0.0);
        }
    }
    if (target) {
        double wy = target[0] - pos[0][0], wz = target[1] - pos[0][1];
        double phw = atan2(-wy, wz);
        *Fa = wrap_pi(phi[0] - phw);
        if (Ja) {
            double iw2 = 1.0 / (wy * wy + wz * wz);
            Ja[0] = 0.0;
            for (int k = 0; k < t; k++)
                Ja[1 + k] = 1.0 - (wz * dp1[k][0] - wy * dp1[k][1]) * iw2;
        }
    }
}

somac__field somac__problem_field(const somac__problem *p)
{
    if (p->kind == SOMAC__DESIGN)
        return somac__field_design(p->s);
    /* somac__field_ctx() kept per thread with all it reads, bit for bit (its
     * gravity term costs a sin and a cos); a field it comes to read must
     * join ctx_key */
    typedef struct {
        int general;
        const somac_source *src;
        double m, Bu, dm, rho, lm, g, gdir;
    } ctx_key;
    static _Thread_local struct {
        int valid;
        ctx_key k;
        somac__field f;
    } last;
    const somac *s = p->s;
    const somac_design *d = &s->d;
    ctx_key k;
    memset(&k, 0, sizeof k); /* (the padding too: compared whole) */
    k.general = s->general;
    k.src = s->src;
    k.m = s->m;
    k.Bu = s->Bu;
    k.dm = d->magnet_diameter;
    k.rho = d->magnet_density;
    k.lm = d->magnet_length;
    k.g = d->gravity;
    k.gdir = d->gravity_direction;
    if (!last.valid || memcmp(&k, &last.k, sizeof k) != 0) {
        last.f = somac__field_ctx(s);
        last.k = k;
        last.valid = 1;
    }
    return last.f;
}

int somac__problem_size(const somac__problem *p)
{
    return p->kind == SOMAC__ADVANCE ? p->t + 1 : p->t;
}

void somac__unpack(const somac__problem *p, const double *x, double *theta,
                   double *alpha)
{
    int t = p->t;
    switch (p->kind) {
    case SOMAC__FORWARD:
        *theta = p->theta;
        for (int i = 0; i < t; i++)
            alpha[i] = x[i];
        break;
    case SOMAC__DESIGN:
        *theta = x[0];
        for (int i = 0; i < t - 1; i++)
            alpha[i] = x[1 + i];
        alpha[t - 1] = p->alpha_fix;
        break;
    case SOMAC__ADVANCE:
        *theta = x[0];
        for (int i = 0; i < t; i++)
            alpha[i] = x[1 + i];
        break;
    }
}

void somac__bounds(const somac__problem *p, double *lo, double *hi)
{
    int n = somac__problem_size(p);
    /* design and advancement keep the paper's 0 <= alpha <= alpha_max; a
     * forward shape may bend either way */
    int forward = p->kind == SOMAC__FORWARD;
    double amax = p->s->opts.alpha_max;
    for (int i = 0; i < n; i++) {
        int is_theta = !forward && i == 0;
        lo[i] = is_theta ? -HUGE_VAL : forward ? -amax : p->s->opts.alpha_min;
        hi[i] = is_theta ? HUGE_VAL : amax;
    }
}

int somac__residual(const somac__problem *p, const double *x, double *F, double *J)
{
    const somac *s = p->s;
    int t = p->t, n = somac__problem_size(p), nc = t + 1;
    double theta, alpha[SOMAC__NMAX];
    double Ff[SOMAC__NMAX], Jf[SOMAC__NMAX * SOMAC__NMAX], Fa = 0.0, Ja[SOMAC__NMAX];
    int align = p->kind == SOMAC__DESIGN || (p->kind == SOMAC__ADVANCE && t >= 3);
    int neq = p->kind == SOMAC__DESIGN ? t - 1 : t;

    somac__field f = somac__problem_field(p);
    somac__unpack(p, x, &theta, alpha);
    full_eval(s, &f, t, theta, alpha, p->kb, neq, Ff, J ? Jf : NULL,
              align ? p->target : NULL, &Fa, Ja);

    /* rows: the neq equilibria, then the extra equation if any */
    for (int r = 0; r < neq; r++)
        F[r] = Ff[r];
    if (align)
        F[neq] = Fa;
    else if (p->kind == SOMAC__ADVANCE) /* t = 2: alpha_1 + alpha_2 = gamma */
        F[neq] = alpha[0] + alpha[1] - p->gamma;

    if (J) {
        /* columns: full column c of (theta, alpha_1..t) for unknown j */
        for (int r = 0; r < n; r++) {
            const double *src = r < neq ? Jf + (size_t)r * nc : Ja;
            double extra[SOMAC__NMAX];
            if (r == neq && !align) {
                for (int c = 0; c < nc; c++)
                    extra[c] = (c == 1 || c == 2) ? 1.0 : 0.0;
                src = extra;
            }
            for (int j = 0; j < n; j++) {
                int c = p->kind == SOMAC__FORWARD ? j + 1 : j;
                J[(size_t)r * n + j] = src[c];
            }
        }
    }
    for (int r = 0; r < n; r++)
        if (!isfinite(F[r]))
            return -1;
    if (J)
        for (int r = 0; r < n * n; r++)
            if (!isfinite(J[r]))
                return -1;
    return 0;
}

double somac__residual_norm(const somac__problem *p, const double *x)
{
    double F[SOMAC__NMAX], m = 0.0;
    if (somac__residual(p, x, F, NULL) != 0)
        return HUGE_VAL;
    for (int i = 0; i < somac__problem_size(p); i++)
        m = fmax(m, fabs(F[i]));
    return m;
}

int somac_equilibrium(const somac *s, int t, double theta, const double *alpha,
                      const double *kb, double *F, double *J)
{
    if (t < 1 || t > SOMAC_MAX_SEGMENTS || !isfinite(theta))
        return SOMAC_EINVAL;
    for (int i = 0; i < t; i++)
        if (!(kb[i] > 0.0) || !isfinite(kb[i]) || !isfinite(alpha[i]))
            return SOMAC_EINVAL;
    somac__field f = somac__field_ctx(s);
    full_eval(s, &f, t, theta, alpha, kb, t, F, J, NULL, NULL, NULL);
    return SOMAC_OK;
}

/* |m||B| of the uniform fast path that problem p sees, or 0 (return value) if
 * its field is general: somac__problem_field() without building the field
 * (whose gravity term costs a sin and a cos per call).  The test is
 * somac__field_ctx()'s: a general source, or a non-zero weight. */
static inline int uniform_mB(const somac__problem *p, double *mB)
{
    const somac *s = p->s;
    if (p->kind == SOMAC__DESIGN) {
        *mB = s->m * s->d.field;
        return 1;
    }
    const somac_design *d = &s->d;
    double r = 0.5 * d->magnet_diameter;
    double w = d->magnet_density * M_PI * r * r * d->magnet_length * d->gravity;
    if (s->general || w != 0.0)
        return 0;
    *mB = s->m * s->Bu;
    return 1;
}

/* somac__residual() with the Jacobian by its terms (somac__jparts) instead of
 * the dense n x n matrix: the same loop as full_eval() with the same rounding
 * of F, O(t) work and memory.  Only on the uniform fast path (somac__field
 * with general = 0: the design field, or a uniform source without gravity); a
 * general source or gravity adds position terms to every row and the
 * structure is lost: such problems return 1 and take the dense path. */
int somac__residual_parts(const somac__problem *p, const double *x, double *F,
                          somac__jparts *jp)
{
    return somac__residual_chain(p, x, F, jp, NULL, NULL);
}

/* (compiled for SSE2 and AVX2, the CPU's best chosen at load time: the loop
 * over springs runs 2 or 4 springs per instruction; the same operations on
 * each, so the same rounding) */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("default", "avx2")))
#endif
int somac__residual_chain(const somac__problem *p, const double *x, double *F,
                          somac__jparts *jp, somac__chainout *ch,
                          const somac__chainout *seed)
{
    const somac *s = p->s;
    double mB;
    if (ch)
        ch->t = 0;
    if (!uniform_mB(p, &mB))
        return 1;
    int t = p->t;
    int align = p->kind == SOMAC__DESIGN || (p->kind == SOMAC__ADVANCE && t >= 3);
    int neq = p->kind == SOMAC__DESIGN ? t - 1 : t;
    const double *kb = p->kb;
    const double K = s->kdip, h = s->h, ls = s->ls;
    enum { B = SOMAC__SINCOS_PAD(SOMAC__NMAX + 1) }; /* angles and theta, padded */
    double theta, alpha[B];
    double phib[SOMAC__NMAX], posb[SOMAC__NMAX][2], dp1[SOMAC__NMAX][2];
    double cphi[SOMAC__NMAX], sphi[SOMAC__NMAX], tinb[SOMAC__NMAX], teqb[SOMAC__NMAX];
    double fs[SOMAC__NMAX], dg[SOMAC__NMAX];
    double *phi = ch ? ch->phi : phib, (*pos)[2] = ch ? ch->pos : posb;
    double *tin = ch ? ch->tin : tinb, *teq = ch ? ch->teq : teqb;
    somac__arc arcb[SOMAC__NMAX], *arc = ch ? ch->arc : arcb; /* kept for the next stage */
    /* the arcs again by component, for the loop over springs below */
    double sa[B], ca[B], ry[SOMAC__NMAX], rz[SOMAC__NMAX];
    double dry[SOMAC__NMAX], drz[SOMAC__NMAX];

    somac__unpack(p, x, &theta, alpha);
    /* springs 2..t from the seed when their angles are its angles, bit for
     * bit (the start of a stage); else every arc here */
    int from = 0;
    if (seed && seed->t == t - 1 && t > 1) {
        from = 1;
        for (int i = 1; i < t && from; i++)
            from = memcmp(&seed->arc[i - 1].a, &alpha[i], sizeof(double)) == 0;
    }
    /* sin and cos of the new arcs' angles and theta in one go, into sa, ca
     * (before the seed's arcs: the padding overwrites sa, ca past na + 1) */
    int na = from ? 1 : t;
    double two[4], *ang = alpha;
    if (from) {
        two[0] = alpha[0];
        two[1] = theta;
        ang = two;
    } else {
        alpha[t] = theta; /* (alpha[t] is not an angle of this problem) */
    }
    sa[na] = 0.0; /* (set by the call; for the compiler's flow analysis) */
    ca[na] = 1.0;
    somac__sincos_n(na + 1, ang, sa, ca);
    const double st = sa[na], ct = ca[na];
    for (int i = (from ? 1 : t); i < t; i++) {
        arc[i] = seed->arc[i - 1];
        sa[i] = arc[i].sa;
        ca[i] = arc[i].ca;
        ry[i] = arc[i].r[0];
        rz[i] = arc[i].r[1];
        dry[i] = arc[i].dr[0];
        drz[i] = arc[i].dr[1];
    }
    for (int i = 0; i < na; i++) { /* somac__arcs_eval(), inline */
        double a = alpha[i];
        arc[i].a = a;
        arc[i].sa = sa[i];
        arc[i].ca = ca[i];
        somac__arc_math(h, ls, a, sa[i], ca[i], arc[i].r, arc[i].dr);
        ry[i] = arc[i].r[0];
        rz[i] = arc[i].r[1];
        dry[i] = arc[i].dr[0];
        drz[i] = arc[i].dr[1];
    }
    somac__chain_arcs(t, arc, phi, cphi, sphi, pos, (align && jp) ? dp1 : NULL);
    /* the interaction and field terms of every spring side by side, then the
     * field torques summed from the tip in order, as full_eval() */
    const double *c_ = cphi, *s_ = sphi;
    if (jp) {
#pragma omp simd
        for (int n = 0; n < neq; n++) {
            somac__interaction_math(K, h, sa[n], ca[n], ry[n], rz[n], dry[n], drz[n], &tin[n],
                                    &teq[n], 1, &dg[n]);
            fs[n] = mB * (st * c_[n] - ct * s_[n]);
            jp->c[n] = mB * (ct * c_[n] + st * s_[n]);
        }
    } else { /* F alone: no derivatives */
#pragma omp simd
        for (int n = 0; n < neq; n++) {
            somac__interaction_math(K, h, sa[n], ca[n], ry[n], rz[n], dry[n], drz[n], &tin[n],
                                    &teq[n], 0, &dg[n]);
            fs[n] = mB * (st * c_[n] - ct * s_[n]);
        }
    }
    double S = 0.0;
    for (int n = 0; n < neq; n++) {
        S += fs[n];
        F[n] = (S + tin[n] + teq[n]) / kb[n] - alpha[n];
    }
    double bad = 0.0; /* 0 * (sum of everything), NaN if any is not finite */
    for (int n = 0; n < neq; n++)
        bad += 0.0 * F[n];
    for (int n = 0; n < neq && jp; n++) {
        jp->e[n] = dg[n] - kb[n];
        jp->kb[n] = kb[n];
        bad += 0.0 * (jp->c[n] + jp->e[n]);
    }
    if (jp) {
        jp->m = neq;
        jp->bordered = p->kind != SOMAC__FORWARD;
    }
    if (align) {
        double wy = p->target[0] - pos[0][0], wz = p->target[1] - pos[0][1];
        F[neq] = wrap_pi(phi[0] - atan2(-wy, wz));
        bad += 0.0 * F[neq];
        if (jp) {
            double iw2 = 1.0 / (wy * wy + wz * wz);
            for (int k = 0; k < neq; k++) {
                jp->a[k] = 1.0 - (wz * dp1[k][0] - wy * dp1[k][1]) * iw2;
                bad += 0.0 * jp->a[k];
            }
        }
    } else if (p->kind == SOMAC__ADVANCE) { /* t = 2: alpha_1 + alpha_2 = gamma */
        F[neq] = alpha[0] + alpha[1] - p->gamma;
        bad += 0.0 * F[neq];
        if (jp)
            jp->a[0] = jp->a[1] = 1.0;
    }
    if (ch) {
        ch->t = t;
        ch->ntq = neq;
    }
    return bad == 0.0 ? 0 : -1;
}
