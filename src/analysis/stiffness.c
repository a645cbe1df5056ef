/* stiffness.c -- recursive gradient-stiffness design (paper Section III-C).
 *
 * n = 2: theta*_2 = gamma_max + beta with gamma_max = 2 alpha_d and
 *        alpha_1 = alpha_2 = alpha_d; eq. (10) gives k_b,1 and k_b,2, and the
 *        lumen centre p_t lies d_p ahead of magnet 1 along z_1 (eq. 12).
 * n >= 3: with alpha_n = alpha_d fixed, solve the n-1 equilibria of the
 *        springs already designed and the alignment of z_1 with p_t for
 *        (theta, alpha_1..alpha_n-1) -- the square system behind eq. (11) --
 *        then k_b,n = |T_n| / alpha_d (eq. 10).
 * Start values as the paper's: theta_0 = theta*_n-1, alpha^0 =
 * [alpha*_1/2, alpha*_1/2] for n = 3 and [delta, alpha*_{n-2}] for n >= 4.
 *
 * somac_kb(), the context's cached k_b, is here too: when the design
 * has no explicit list it runs this design.
 */
#include <stdio.h>
#include <string.h>

#include "analysis_impl.h"

/* k_b,n from eq. (10) for a solved state; EDESIGN if not positive. */
static int design_k(somac *s, const somac_state *st, int n, double *k)
{
    double ad = s->d.design_angle;
    *k = fabs(st->torque[n - 1]) / ad;
    if (!isfinite(*k) || !(*k > 0.0))
        return somac__fail(s, SOMAC_EDESIGN,
                           "stiffness design: spring %d needs k_b = %g N m/rad; "
                           "no spring can hold the pivot", n, *k);
    return SOMAC_OK;
}

int somac_stiffness_design_of(somac *s, somac_stiffness_design *out)
{
    if (!s->valid)
        return SOMAC_EINVAL;
    const somac_design *d = &s->d;
    int N = d->segments;
    double ad = d->design_angle;
    memset(out, 0, sizeof *out);
    out->segments = N;
    out->status = SOMAC_ENOCONV;
    int rc;
    if ((rc = somac__check_reach(s)))
        return out->status = rc;

    /* n = 2: direct */
    double alpha[SOMAC__NMAX] = {ad, ad};
    somac_state *st = &out->step[0];
    somac__field fd = somac__field_design(s);
    somac__fill_state(s, &fd, 2, 2.0 * ad + d->beta, alpha, st);
    st->stats = (somac_stats){SOMAC_OK, SOMAC_METHOD_DIRECT, 0, 0, 0.0, 0, 0.0};
    if ((rc = design_k(s, st, 1, &out->kb[0])) || (rc = design_k(s, st, 2, &out->kb[1])))
        return out->status = rc;
    somac__lumen_target(s, st, out->target);

    for (int n = 3; n <= N; n++) {
        const somac_state *prev = &out->step[n - 3];
        somac__problem p = {.s = s, .kind = SOMAC__DESIGN, .t = n, .kb = out->kb,
                            .alpha_fix = ad,
                            .target = {out->target[0], out->target[1]}};
        double x[SOMAC__NMAX];
        x[0] = prev->theta;
        if (n == 3) {
            x[1] = x[2] = 0.5 * prev->alpha[0];
        } else {
            x[1] = SOMAC__DELTA;
            for (int i = 0; i < n - 2; i++)
                x[2 + i] = prev->alpha[i];
        }
        st = &out->step[n - 2];
        if (somac__solve_state(&p, x, st) != SOMAC_OK) {
            char what[64];
            snprintf(what, sizeof what, "stiffness design: step n = %d", n);
            return out->status = somac__stage_fail(s, &p, &st->stats, what);
        }
        if ((rc = design_k(s, st, n, &out->kb[n - 1])))
            return out->status = rc;
    }
    if (!s->have_kb) {
        memcpy(s->kb, out->kb, sizeof(double) * (size_t)N);
        s->have_kb = 1;
    }
    out->status = SOMAC_OK;
    return somac__ok(s);
}

/* The context's cached stiffnesses, computed by the recursive design on
 * first use (so this accessor sits here, above the solver, not on the
 * context). */
int somac_kb(somac *s, double kb[SOMAC_MAX_SEGMENTS])
{
    if (!s->have_kb) {
        somac_stiffness_design sd;
        int rc = somac_stiffness_design_of(s, &sd);
        if (rc != SOMAC_OK)
            return rc;
    }
    memcpy(kb, s->kb, sizeof(double) * (size_t)s->d.segments);
    return somac__ok(s);
}
