/* advance_source.c -- advancement in a field source against the uniform
 * model (MODEL.md, "Non-uniform fields"), and the study of the paper's claim
 * that the gradient effects are negligible (issue 10, item 7).
 *
 * Compensated: the advancement of advance.c solved in the source (p_t from
 * its own t = 2 state).  Open loop: the uniform model's theta schedule
 * applied in the source, each state a forward solve warm-started from the
 * uniform state of the same t.
 */
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "analysis_impl.h"

/* The uniform model of s's design on the stack (same k_b). */
static void uniform_twin(const somac *s, somac *u)
{
    somac__init(u, &s->d);
    u->opts = s->opts;
    if (s->have_kb) {
        memcpy(u->kb, s->kb, sizeof u->kb);
        u->have_kb = 1;
    }
}

static double dist2(const double a[2], const double b[2])
{
    return hypot(a[0] - b[0], a[1] - b[1]);
}

int somac_advance_source(somac *s, double gamma, int open_loop, somac_source_advance *out)
{
    if (!s->valid)
        return SOMAC_EINVAL;
    memset(out, 0, sizeof *out);
    out->open_loop = open_loop;
    double kb[SOMAC_MAX_SEGMENTS];
    int rc = somac_stiffness(s, kb);
    if (rc)
        return rc;
    somac u;
    uniform_twin(s, &u);
    if ((rc = somac_advance_gamma(&u, gamma, &out->uniform)) != SOMAC_OK)
        return somac__fail(s, rc, "uniform model: %s", somac_errmsg(&u));
    somac_advance *a = &out->adv;
    int N = s->d.segments;
    if (!open_loop) {
        if ((rc = somac_advance_gamma(s, gamma, a)) != SOMAC_OK)
            return rc;
    } else {
        *a = out->uniform; /* header; the states are replaced */
        for (int t = 2; t <= N; t++) {
            const somac_state *us = &out->uniform.state[t - 2];
            somac__problem p = {.s = s, .kind = SOMAC__FORWARD, .t = t, .kb = kb,
                                .theta = us->theta};
            double x[SOMAC__NMAX];
            memcpy(x, us->alpha, sizeof(double) * (size_t)t);
            somac_state *st = &a->state[t - 2];
            if (somac__solve_state(&p, x, st) != SOMAC_OK) {
                char what[96];
                snprintf(what, sizeof what, "open loop toward gamma = %.4g deg: state t = %d",
                         gamma * 180.0 / M_PI, t);
                return somac__stage_fail(s, &p, &st->stats, what);
            }
            a->pivot[t - 2][0] = st->pos[t - 1][0];
            a->pivot[t - 2][1] = st->pos[t - 1][1];
        }
        somac_pivot_errors(N - 1, (const double(*)[2])a->pivot, &a->sigma, &a->dmax);
    }
    for (int t = 2; t <= N; t++) {
        const somac_state *st = &a->state[t - 2], *us = &out->uniform.state[t - 2];
        out->tip_shift = fmax(out->tip_shift, dist2(st->pos[0], us->pos[0]));
        for (int i = 0; i <= t; i++)
            out->shape_shift = fmax(out->shape_shift, dist2(st->pos[i], us->pos[i]));
        if ((rc = somac_state_loads(s, st, &out->loads[t - 2])) != SOMAC_OK)
            return rc;
        const somac_loads *L = &out->loads[t - 2];
        /* the pivot spring of state t is spring t (distal end at magnet t) */
        double r = fabs(L->force_torque[t - 1]) / fabs(L->field_torque[t - 1]);
        out->gradient_ratio = fmax(out->gradient_ratio, r);
        for (int i = 0; i < t; i++)
            out->out_of_plane = fmax(out->out_of_plane, fabs(L->force[i][0]));
    }
    out->shape_error = somac_shape_error(a, &out->uniform);
    a->status = SOMAC_OK;
    return somac__ok(s);
}
