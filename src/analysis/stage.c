/* stage.c -- the pieces shared by the staged analyses (stiffness design,
 * advancement, synthesis), which sit above the solver: one stage solved into
 * a state, the message for a stage that failed, the reach check and the
 * lumen centre of eq. (12). */
#include "analysis_impl.h"

int somac__solve_state(const somac__problem *p, double *x, somac_state *st)
{
    somac__chainout ch;
    ch.t = 0;
    return somac__solve_state_seeded(p, x, st, &ch);
}

int somac__solve_state_seeded(const somac__problem *p, double *x, somac_state *st,
                              somac__chainout *chain)
{
    somac_stats stats;
    somac__chainout *ch = chain; /* the converged evaluation: no second one for the state */
    int rc = somac__solve_chain(p, x, &stats, ch, ch);
    if (rc == SOMAC_OK) {
        double theta, alpha[SOMAC__NMAX];
        if (p->kind != SOMAC__FORWARD) /* a solved theta: one stated range */
            x[0] = somac_wrap_theta(x[0]);
        somac__unpack(p, x, &theta, alpha);
        somac__field f = somac__problem_field(p);
        if (ch->t == p->t && !f.general)
            somac__fill_state_chain(p->s, &f, p->t, theta, alpha, ch, st);
        else
            somac__fill_state(p->s, &f, p->t, theta, alpha, st);
    }
    st->stats = stats;
    return rc;
}

int somac__source_fail(somac *s, const somac__problem *p, const double *x, const char *what)
{
    somac__field f = somac__problem_field(p);
    if (!f.src) /* uniform (with or without gravity): defined everywhere */
        return SOMAC_OK;
    double theta, alpha[SOMAC__NMAX], phi[SOMAC__NMAX], pos[SOMAC__NMAX][2];
    somac__unpack(p, x, &theta, alpha);
    for (int i = 0; i < p->t; i++)
        if (!isfinite(alpha[i]))
            return SOMAC_OK;
    somac__chain(s, p->t, alpha, phi, pos, NULL);
    double tip[3] = {0.0, pos[0][0], pos[0][1]};
    for (int i = 0; i < p->t; i++) {
        somac_field_value v;
        char why[200];
        double q[3] = {0.0, pos[i][0], pos[i][1]};
        if (somac_source_eval_full(f.src, theta, tip, q, &v, why, sizeof why))
            return somac__fail(s, SOMAC_EDESIGN, "%s: magnet %d at (%.2f, %.2f) mm: %s", what,
                               i + 1, q[1] * 1e3, q[2] * 1e3, why);
        double b = sqrt(v.B[0] * v.B[0] + v.B[1] * v.B[1] + v.B[2] * v.B[2]);
        if (b > SOMAC__NEAR_SOURCE * s->d.field)
            return somac__fail(s, SOMAC_EDESIGN,
                               "%s: magnet %d reaches (%.2f, %.2f) mm, where the %s gives "
                               "|B| = %.4g mT (> %g x field.strength): a coil wire or the "
                               "magnet lies within the catheter's reach", what, i + 1,
                               q[1] * 1e3, q[2] * 1e3, somac_source_name(f.src), b * 1e3,
                               SOMAC__NEAR_SOURCE);
    }
    return somac__contact_walk(s, p, x, what); /* driven into a wire (advance_source.c) */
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
    double mB = somac__field_design(s).mB; /* the design field steers the design */
    if (!(mB >= SOMAC__FIELD_RATIO * mutual))
        return somac__fail(s, SOMAC_EDESIGN,
                           "field.strength = %g mT is too weak to steer: the field torque "
                           "|m||B| = %.3g N m is below %g x the magnets' mutual torque "
                           "mu0 |m|^2/(4 pi rho^3) = %.3g N m (field.strength >= %.3g mT)",
                           s->d.field * 1e3, mB, SOMAC__FIELD_RATIO, mutual,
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

/* The start of stage t >= 3 (eq. 13): theta*_t-1 and [delta, alpha*_t-1],
 * except that the new tip spring starts below delta where the tip angles of
 * the stages before shrink geometrically: alpha_1^0 = min(delta, a1^2 / a0)
 * with a1, a0 the tip angles of states t-1 and t-2 (0 < a1 < a0), the next
 * term of their series.  In long catheters the tip angle falls far below
 * delta (N = 32: 3e-7 at t = 20, 2e-11 at t = 32), and the paper's delta
 * start leaves a residual of order delta that takes an extra Newton step;
 * where a1^2 / a0 >= delta (every state of the paper's N = 6) the start is
 * eq. (13)'s exactly.  Springs 2..t keep alpha*_t-1 bit for bit, so the
 * first evaluation still takes their arcs from the stage before
 * (somac__residual_chain()).  The roots are the same to the solver's
 * tolerance (tests/test_solve.c). */
void somac__advance_start(int t, const somac_state *state, double *x)
{
    somac__advance_start_from(t, &state[t - 3], t >= 4 ? state[t - 4].alpha[0] : 0.0, x);
}

void somac__advance_start_from(int t, const somac_state *prev, double a0, double *x)
{
    x[0] = prev->theta;
    x[1] = SOMAC__DELTA;
    for (int i = 0; i < t - 1; i++)
        x[2 + i] = prev->alpha[i];
    if (t < 4)
        return;
    double a1 = prev->alpha[0];
    if (a1 > 0.0 && a1 < a0) {
        double next = a1 / a0 * a1;
        x[1] = next < SOMAC__DELTA ? next : SOMAC__DELTA;
    }
}
