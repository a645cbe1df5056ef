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
 */
#define _GNU_SOURCE /* sincos() */
#include "somac_internal.h"

/* Torque rows n = 1..neq, their Jacobian (neq x (t+1), column 0 = theta)
 * and, when target != NULL, the alignment row. */
static void full_eval(const somac *s, int t, double theta, const double *alpha,
                      const double *kb, int neq, double *F, double *J,
                      const double *target, double *Fa, double *Ja)
{
    double phi[SOMAC__NMAX], pos[SOMAC__NMAX][2], dp1[SOMAC__NMAX][2];
    double cphi[SOMAC__NMAX], sphi[SOMAC__NMAX];
    double C[SOMAC__NMAX]; /* cumulative |m||B| cos(theta - phi_i) */
    somac__arc arc[SOMAC__NMAX];
    int nc = t + 1;
    for (int i = 0; i < t; i++)
        somac__arc_eval(s, alpha[i], &arc[i]);
    somac__chain_arcs(t, arc, phi, cphi, sphi, pos, (target && Ja) ? dp1 : NULL);

    double st, ct;
    sincos(theta, &st, &ct);
    double S = 0.0, Cs = 0.0;
    for (int n = 0; n < neq; n++) {
        /* sin and cos of theta - phi_n by angle difference */
        S += s->mB * (st * cphi[n] - ct * sphi[n]);
        Cs += s->mB * (ct * cphi[n] + st * sphi[n]);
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
        *Fa = remainder(phi[0] - phw, 2.0 * M_PI);
        if (Ja) {
            double iw2 = 1.0 / (wy * wy + wz * wz);
            Ja[0] = 0.0;
            for (int k = 0; k < t; k++)
                Ja[1 + k] = 1.0 - (wz * dp1[k][0] - wy * dp1[k][1]) * iw2;
        }
    }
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

    somac__unpack(p, x, &theta, alpha);
    full_eval(s, t, theta, alpha, p->kb, neq, Ff, J ? Jf : NULL,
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

void somac__fill_state(const somac *s, int t, double theta, const double *alpha,
                       somac_state *st)
{
    st->t = t;
    st->theta = theta;
    for (int i = 0; i < t; i++)
        st->alpha[i] = alpha[i];
    somac__chain(s, t, alpha, st->phi, st->pos, NULL);
    double S = 0.0;
    for (int n = 0; n < t; n++) {
        double tin, teq;
        S += s->mB * sin(theta - st->phi[n]);
        somac__interaction(s, alpha[n], &tin, &teq, NULL);
        st->torque[n] = S + tin + teq;
    }
    /* overlapping magnets: the chain has passed through itself */
    double lim = fmin(s->d.magnet_diameter, s->d.magnet_length);
    st->contact[0] = st->contact[1] = 0;
    for (int i = 0; i <= t && !st->contact[0]; i++)
        for (int j = i + 2; j <= t; j++)
            if (hypot(st->pos[i][0] - st->pos[j][0], st->pos[i][1] - st->pos[j][1]) < lim) {
                st->contact[0] = i + 1;
                st->contact[1] = j + 1;
                break;
            }
}

static int check_state_args(somac *s, int t, double theta, const double *alpha)
{
    if (t < 1 || t > s->d.segments)
        return somac__fail(s, SOMAC_EINVAL, "free segments t = %d outside 1..%d",
                           t, s->d.segments);
    if (!isfinite(theta))
        return somac__fail(s, SOMAC_EINVAL, "field direction is not finite");
    for (int i = 0; i < t; i++)
        if (!isfinite(alpha[i]))
            return somac__fail(s, SOMAC_EINVAL, "alpha_%d is not finite", i + 1);
    return SOMAC_OK;
}

int somac_state_eval(somac *s, int t, double theta, const double *alpha,
                     somac_state *st)
{
    int rc = check_state_args(s, t, theta, alpha);
    if (rc)
        return rc;
    somac__fill_state(s, t, theta, alpha, st);
    st->stats = (somac_stats){SOMAC_OK, SOMAC_METHOD_DIRECT, 0, 0, 0.0, 0, 0.0};
    return somac__ok(s);
}

int somac_equilibrium(const somac *s, int t, double theta, const double *alpha,
                      const double *kb, double *F, double *J)
{
    if (t < 1 || t > SOMAC_MAX_SEGMENTS || !isfinite(theta))
        return SOMAC_EINVAL;
    for (int i = 0; i < t; i++)
        if (!(kb[i] > 0.0) || !isfinite(kb[i]) || !isfinite(alpha[i]))
            return SOMAC_EINVAL;
    full_eval(s, t, theta, alpha, kb, t, F, J, NULL, NULL, NULL);
    return SOMAC_OK;
}

int somac__solve_state(const somac__problem *p, double *x, somac_state *st)
{
    somac_stats stats;
    int rc = somac__solve(p, x, &stats);
    if (rc == SOMAC_OK) {
        double theta, alpha[SOMAC__NMAX];
        if (p->kind != SOMAC__FORWARD) /* a solved theta: one stated range */
            x[0] = somac_wrap_theta(x[0]);
        somac__unpack(p, x, &theta, alpha);
        somac__fill_state(p->s, p->t, theta, alpha, st);
    }
    st->stats = stats;
    return rc;
}

double somac_wrap_theta(double theta)
{
    /* the equations see theta only through sin and cos (eq. 8) */
    double w = theta - 2.0 * M_PI * floor((theta + 0.5 * M_PI) / (2.0 * M_PI));
    if (w >= 1.5 * M_PI) /* rounding at the upper edge */
        w -= 2.0 * M_PI;
    if (w < -0.5 * M_PI)
        w = -0.5 * M_PI;
    return w;
}

void somac__lumen_target(const somac *s, const somac_state *st, double target[2])
{
    target[0] = st->pos[0][0] - s->d.lumen_distance * sin(st->phi[0]);
    target[1] = st->pos[0][1] + s->d.lumen_distance * cos(st->phi[0]);
}

int somac__stage_fail(somac *s, const somac__problem *p, const somac_stats *st,
                      const char *what)
{
    if (st->bound > 0) {
        /* unknown 0 is theta except in forward problems; alpha_k follows */
        int k = p->kind == SOMAC__FORWARD ? st->bound : st->bound - 1;
        return somac__fail(s, SOMAC_EDESIGN,
                           "%s: the equilibrium needs alpha_%d = %.4g deg, outside %.4g..%.4g "
                           "deg (a spring bending %s)",
                           what, k, st->bound_value * 180.0 / M_PI,
                           s->opts.alpha_min * 180.0 / M_PI, s->opts.alpha_max * 180.0 / M_PI,
                           st->bound_value < s->opts.alpha_min ? "backward" : "past alpha_max");
    }
    if (!isfinite(st->residual)) /* no point with a finite residual was reached */
        return somac__fail(s, st->status, "%s did not converge (no finite residual after %d "
                           "iterations)", what, st->iterations);
    return somac__fail(s, st->status, "%s did not converge (residual %.3g rad after %d iterations)",
                       what, st->residual, st->iterations);
}

/* A field too weak for the model's scale.  The field's torque on a magnet is
 * at most |m||B|; neighbouring magnets (centres rho = l_m + l_s apart when
 * straight) exert torques of order mu0 |m|^2 / (4 pi rho^3) on each other
 * (eq. 4-6).  The paper's design has a ratio of 14 (40 mT); designs still
 * solve at 0.17 (0.5 mT) and fail to converge at 0.03.  Below
 * SOMAC__FIELD_RATIO the magnets' mutual torques decide the shape, the
 * residuals' dependence on theta (|m||B| / k_b, with k_b of the order of the
 * mutual torque) falls toward the solver's tolerance, and theta is no longer
 * determined: solves then wander to theta = 1e103 deg and report it.  Such a
 * field is a design error. */
#define SOMAC__FIELD_RATIO 1e-2
int somac__check_field(somac *s)
{
    double rho = s->lm + s->ls;
    double mutual = s->kdip / (rho * rho * rho);
    if (!(s->mB >= SOMAC__FIELD_RATIO * mutual))
        return somac__fail(s, SOMAC_EDESIGN,
                           "field.strength = %g mT is too weak to steer: the field torque "
                           "|m||B| = %.3g N m is below %g x the magnets' mutual torque "
                           "mu0 |m|^2/(4 pi rho^3) = %.3g N m (field.strength >= %.3g mT)",
                           s->d.field * 1e3, s->mB, SOMAC__FIELD_RATIO, mutual,
                           SOMAC__FIELD_RATIO * mutual / s->m * 1e3);
    return SOMAC_OK;
}

int somac__check_reach(somac *s)
{
    const somac_design *d = &s->d;
    int rc = somac__check_field(s);
    if (rc)
        return rc;
    double reach = (d->segments - 2) * (s->ls + s->lm);
    if (d->lumen_distance <= reach)
        return somac__fail(s, SOMAC_EDESIGN,
                           "lumen.distance = %g mm lies within the catheter's advance "
                           "(N - 2)(l_s + l_m) = %.4g mm: the tip would reach the lumen centre "
                           "before the last state", d->lumen_distance * 1e3, reach * 1e3);
    return SOMAC_OK;
}
