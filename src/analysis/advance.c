/* advance.c -- steering-pivot advancement toward gamma (paper Section IV-A).
 *
 * t = 2: solve alpha_1 + alpha_2 = gamma with both equilibria for
 *        (theta, alpha_1, alpha_2); that state fixes p_t = p_1 + d_p z_1.
 * t >= 3: solve the t equilibria and the alignment of z_1 with p_t for
 *        (theta, alpha_1..alpha_t) (eq. 13).
 * Start values as eq. (13): theta_0 = gamma + beta gamma / gamma_max,
 * alpha^0 = [gamma/2, gamma/2] for t = 2; then theta*_t-1 and
 * [delta, alpha*_t-1], the tip spring's delta lowered where the tip angles
 * shrink below it (somac__advance_start(), stage.c).  The pivot magnet of
 * state t is magnet t.
 */
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "analysis_impl.h"

int somac_advance_gamma(somac *s, double gamma, somac_advance *out)
{
    if (!s->valid)
        return SOMAC_EINVAL;
    /* only the header and the states t = 2..N are used: zero just those */
    memset(out, 0, offsetof(somac_advance, state));
    out->status = SOMAC_EINVAL;
    if (!isfinite(gamma) || gamma < 0.0 || gamma > M_PI)
        return somac__fail(s, SOMAC_EINVAL,
                           "gamma = %g rad is outside 0..pi (0..180 deg)", gamma);
    double kb[SOMAC_MAX_SEGMENTS];
    int rc = somac__check_reach(s);
    if (rc == SOMAC_OK)
        rc = somac_kb(s, kb);
    if (rc != SOMAC_OK)
        return out->status = rc;

    const somac_design *d = &s->d;
    int N = d->segments;
    double gmax = 2.0 * d->design_angle;
    out->gamma = gamma;
    out->segments = N;

    double x[SOMAC__NMAX];
    somac__chainout chain; /* the last stage's evaluation, for the next */
    chain.t = 0;
    x[0] = gamma + d->beta * gamma / gmax;
    x[1] = x[2] = 0.5 * gamma;
    for (int t = 2; t <= N; t++) {
        somac__problem p = {.s = s, .kind = SOMAC__ADVANCE, .t = t, .kb = kb,
                            .gamma = gamma,
                            .target = {out->target[0], out->target[1]}};
        somac_state *st = &out->state[t - 2];
        memset(st, 0, sizeof *st);
        if (t >= 3)
            somac__advance_start(t, out->state, x);
        double x0[SOMAC__NMAX];
        memcpy(x0, x, sizeof x0);
        if (somac__solve_state_seeded(&p, x, st, &chain) != SOMAC_OK) {
            char what[80];
            snprintf(what, sizeof what, "advance toward gamma = %.4g deg: state t = %d",
                     gamma * 180.0 / M_PI, t);
            if ((rc = somac__source_fail(s, &p, x0, what)) || (rc = somac__source_fail(s, &p, x, what)))
                return out->status = rc;
            return out->status = somac__stage_fail(s, &p, &st->stats, what);
        }
        if (t == 2)
            somac__lumen_target(s, st, out->target);
        out->pivot[t - 2][0] = st->pos[t - 1][0];
        out->pivot[t - 2][1] = st->pos[t - 1][1];
    }
    somac_pivot_errors(N - 1, (const double (*)[2])out->pivot, &out->sigma, &out->dmax);
    out->status = SOMAC_OK;
    return somac__ok(s);
}
