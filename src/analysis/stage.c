/* stage.c -- the pieces shared by the staged analyses (stiffness design,
 * advancement, synthesis), which sit above the solver: one stage solved into
 * a state, the message for a stage that failed, the reach check and the
 * lumen centre of eq. (12). */
#include "analysis_impl.h"

int somac__solve_state(const somac__problem *p, double *x, somac_state *st)
{
    somac_stats stats;
    int rc = somac__solve(p, x, &stats);
    if (rc == SOMAC_OK) {
        double theta, alpha[SOMAC__NMAX];
        somac__unpack(p, x, &theta, alpha);
        somac__fill_state(p->s, p->t, theta, alpha, st);
    }
    st->stats = stats;
    return rc;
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
    return somac__fail(s, st->status, "%s did not converge (residual %.3g rad after %d iterations)",
                       what, st->residual, st->iterations);
}

int somac__check_reach(somac *s)
{
    const somac_design *d = &s->d;
    double reach = (d->segments - 2) * (s->ls + s->lm);
    if (d->lumen_distance <= reach)
        return somac__fail(s, SOMAC_EDESIGN,
                           "lumen.distance = %g mm lies within the catheter's advance "
                           "(N - 2)(l_s + l_m) = %.4g mm: the tip would reach the lumen centre "
                           "before the last state", d->lumen_distance * 1e3, reach * 1e3);
    return SOMAC_OK;
}
