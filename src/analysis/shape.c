/* shape.c -- forward kinetostatic solve: the spring angles for a field
 * direction theta and t free segments (the "theoretical shapes" of Fig. 7).
 *
 * The equilibrium can have several branches, so the shape is the one reached
 * by rotating the field quasi-statically from theta = 0, where the straight
 * chain is an exact root: local Newton from the previous state at each step,
 * the step doubled after a success and quartered after a failure.  Where the
 * branch ends (a fold: the step collapses), the chain snaps; the new state is
 * found by pseudo-transient continuation from the last one, which follows the
 * overdamped motion to a stable equilibrium, and the count of such snaps is
 * reported.  A negative theta rotates the field the other way.
 */
#include <string.h>

#include "analysis_impl.h"

#define FOLD_STEP 1e-4 /* [rad] a step this small means the branch ends */
#define MAX_STEP (M_PI / 36.0) /* [rad] largest field step (5 deg) */
#define MAX_MOVE 0.2 /* [rad] largest change of any alpha in one step */

static double max_move(int n, const double *a, const double *b)
{
    double m = 0.0;
    for (int i = 0; i < n; i++)
        m = fmax(m, fabs(a[i] - b[i]));
    return m;
}

static int shape_continue(somac *s, double th0, const double *x0, double theta, int t,
                          somac_state *out);

int somac_shape_state(somac *s, double theta, int t, somac_state *out)
{
    double zero[SOMAC__NMAX] = {0};
    return shape_continue(s, 0.0, zero, theta, t, out);
}

int somac_shape_from(somac *s, const somac_state *from, double theta, somac_state *out)
{
    if (!s->valid)
        return SOMAC_EINVAL;
    if (!from || from->t < 1 || from->t > s->d.segments || !isfinite(from->theta))
        return somac__fail(s, SOMAC_EINVAL, "the start state is not a state of this design");
    double x0[SOMAC__NMAX] = {0};
    for (int i = 0; i < from->t; i++)
        x0[i] = from->alpha[i];
    return shape_continue(s, from->theta, x0, theta, from->t, out);
}

/* Continuation in theta from the equilibrium x0 at th0 to theta. */
static int shape_continue(somac *s, double th0, const double *x0, double theta, int t,
                          somac_state *out)
{
    if (!s->valid)
        return SOMAC_EINVAL;
    memset(out, 0, sizeof *out);
    if (!isfinite(theta) || fabs(theta) > 2.0 * M_PI)
        return somac__fail(s, SOMAC_EINVAL,
                           "field direction %g rad is outside -360..360 deg", theta);
    if (t < 1 || t > s->d.segments)
        return somac__fail(s, SOMAC_EINVAL, "free segments t = %d outside 1..%d", t,
                           s->d.segments);
    double kb[SOMAC_MAX_SEGMENTS];
    int rc = somac_kb(s, kb);
    if (rc != SOMAC_OK)
        return rc;

    double target = fabs(theta - th0), sgn = theta - th0 < 0.0 ? -1.0 : 1.0;
    double at = 0.0, h = fmin(target, MAX_STEP);
    double x[SOMAC__NMAX] = {0}, xs[SOMAC__NMAX];
    memcpy(x, x0, sizeof x);
    somac_stats total = {SOMAC_OK, SOMAC_METHOD_DIRECT, 0, 0, 0.0, 0, 0.0}, st;
    somac__problem p = {.s = s, .kind = SOMAC__FORWARD, .t = t, .kb = kb};
    int steps = 0, snaps = 0;
    double xp[SOMAC__NMAX] = {0}, hp = 0.0; /* previous state and step: secant predictor */
    while (at < target) {
        double next = fmin(target, at + h);
        p.theta = th0 + sgn * next;
        memcpy(xs, x, sizeof xs);
        if (hp > 0.0) /* predict along the branch, then correct */
            for (int i = 0; i < t; i++)
                x[i] += (x[i] - xp[i]) * ((next - at) / hp);
        rc = somac__solve_local(&p, x, &st);
        if (rc == SOMAC_OK && max_move(t, x, xs) > MAX_MOVE)
            rc = SOMAC_ENOCONV; /* jumped to another branch: step again */
        if (rc != SOMAC_OK) {
            memcpy(x, xs, sizeof xs);
            if (h > FOLD_STEP) {
                h = fmax(0.25 * h, FOLD_STEP);
                continue;
            }
            /* the branch ends: snap to a stable state just beyond the fold */
            hp = 0.0;
            next = fmin(target, at + 10.0 * FOLD_STEP);
            p.theta = th0 + sgn * next;
            rc = somac__relax(&p, x, &st);
            if (rc != SOMAC_OK) {
                out->stats = total;
                out->stats.status = SOMAC_ENOCONV;
                return somac__fail(s, SOMAC_ENOCONV,
                                   "theta = %.4g deg, t = %d: no equilibrium "
                                   "beyond %.4g deg on the way from the straight state "
                                   "(the chain folds onto itself)",
                                   theta * 180.0 / M_PI, t, (th0 + sgn * at) * 180.0 / M_PI);
            }
            snaps++;
            h = 10.0 * FOLD_STEP;
        }
        total.iterations += st.iterations;
        total.evaluations += st.evaluations;
        total.residual = st.residual;
        memcpy(xp, xs, sizeof xp);
        hp = next - at;
        at = next;
        h = fmin(2.0 * h, MAX_STEP);
        total.method = ++steps > 1 ? SOMAC_METHOD_CONTINUATION : st.method;
    }
    somac__field f = somac__field_ctx(s);
    somac__fill_state(s, &f, t, theta, x, out);
    out->snaps = snaps;
    out->stats = total;
    out->stats.status = SOMAC_OK;
    return somac__ok(s);
}
