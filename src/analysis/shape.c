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
#include <stdlib.h>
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

/* The state of a continuation at the top of an iteration of its loop. */
typedef struct cont {
    double at, h, hp;                   /* [rad] reached, next step, previous step */
    double x[SOMAC__NMAX], xp[SOMAC__NMAX]; /* the state there, the one before */
    int steps, snaps;
    somac_stats total;
} cont;

/* The checks and the start of a continuation from x0 at th0 toward theta;
 * target, sgn: |theta - th0| and its direction. */
static int cont_start(somac *s, double th0, const double *x0, double theta, int t,
                      somac_state *out, double kb[SOMAC_MAX_SEGMENTS], cont *c,
                      double *target, double *sgn)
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
    int rc = somac_kb(s, kb);
    if (rc != SOMAC_OK)
        return rc;
    *target = fabs(theta - th0);
    *sgn = theta - th0 < 0.0 ? -1.0 : 1.0;
    memset(c, 0, sizeof *c);
    c->h = fmin(*target, MAX_STEP);
    memcpy(c->x, x0, sizeof c->x);
    c->total = (somac_stats){SOMAC_OK, SOMAC_METHOD_DIRECT, 0, 0, 0.0, 0, 0.0};
    return SOMAC_OK;
}

/* The loop of the continuation: c from the top of an iteration on, toward
 * target.  With rec != NULL (at most nrec entries), the state at the top of
 * every iteration is kept in rec[i] and the largest field angle the
 * iteration stepped toward before its fmin() with target in top[i] (an
 * iteration whose top[i] <= T does the same for any target T: see
 * somac__shape_states()); *nr of them. */
static int cont_loop(somac *s, somac__problem *p, cont *c, double th0, double sgn,
                     double target, double theta, int t, cont *rec, double *top, int nrec,
                     int *nr)
{
    double xs[SOMAC__NMAX];
    somac_stats st;
    int rc;
    while (c->at < target) {
        if (rec && *nr < nrec)
            rec[*nr] = *c;
        double cand = c->at + c->h, next = fmin(target, cand);
        p->theta = th0 + sgn * next;
        memcpy(xs, c->x, sizeof xs);
        if (c->hp > 0.0) /* predict along the branch, then correct */
            for (int i = 0; i < t; i++)
                c->x[i] += (c->x[i] - c->xp[i]) * ((next - c->at) / c->hp);
        rc = somac__solve_local(p, c->x, &st);
        if (rc == SOMAC_OK && max_move(t, c->x, xs) > MAX_MOVE)
            rc = SOMAC_ENOCONV; /* jumped to another branch: step again */
        if (rc != SOMAC_OK) {
            memcpy(c->x, xs, sizeof xs);
            if (c->h > FOLD_STEP) {
                c->h = fmax(0.25 * c->h, FOLD_STEP);
                if (rec && *nr < nrec)
                    top[(*nr)++] = cand;
                continue;
            }
            /* the branch ends: snap to a stable state just beyond the fold */
            c->hp = 0.0;
            double cand2 = c->at + 10.0 * FOLD_STEP;
            cand = fmax(cand, cand2);
            next = fmin(target, cand2);
            p->theta = th0 + sgn * next;
            rc = somac__relax(p, c->x, &st);
            if (rc != SOMAC_OK) {
                if (rec && *nr < nrec)
                    top[(*nr)++] = cand;
                return somac__fail(s, SOMAC_ENOCONV,
                                   "theta = %.4g deg, t = %d: no equilibrium "
                                   "beyond %.4g deg on the way from the straight state "
                                   "(the chain folds onto itself)",
                                   theta * 180.0 / M_PI, t, (th0 + sgn * c->at) * 180.0 / M_PI);
            }
            c->snaps++;
            c->h = 10.0 * FOLD_STEP;
        }
        if (rec && *nr < nrec)
            top[(*nr)++] = cand;
        c->total.iterations += st.iterations;
        c->total.evaluations += st.evaluations;
        c->total.residual = st.residual;
        memcpy(c->xp, xs, sizeof c->xp);
        c->hp = next - c->at;
        c->at = next;
        c->h = fmin(2.0 * c->h, MAX_STEP);
        c->total.method = ++c->steps > 1 ? SOMAC_METHOD_CONTINUATION : st.method;
    }
    return SOMAC_OK;
}

/* The end of a continuation whose loop returned rc: the state at theta, or
 * the failure's statistics. */
static int cont_end(somac *s, const cont *c, int rc, double theta, int t, somac_state *out)
{
    if (rc != SOMAC_OK) {
        out->stats = c->total;
        out->stats.status = SOMAC_ENOCONV;
        return rc;
    }
    somac__field f = somac__field_ctx(s);
    somac__fill_state(s, &f, t, theta, c->x, out);
    out->snaps = c->snaps;
    out->stats = c->total;
    out->stats.status = SOMAC_OK;
    return somac__ok(s);
}

/* Continuation in theta from the equilibrium x0 at th0 to theta. */
static int shape_continue(somac *s, double th0, const double *x0, double theta, int t,
                          somac_state *out)
{
    double kb[SOMAC_MAX_SEGMENTS], target = 0.0, sgn = 1.0;
    cont c;
    int rc = cont_start(s, th0, x0, theta, t, out, kb, &c, &target, &sgn);
    if (rc != SOMAC_OK)
        return rc;
    somac__problem p = {.s = s, .kind = SOMAC__FORWARD, .t = t, .kb = kb};
    rc = cont_loop(s, &p, &c, th0, sgn, target, theta, t, NULL, NULL, 0, NULL);
    return cont_end(s, &c, rc, theta, t, out);
}

#define SHAPE_REC 128 /* iterations kept of the longest continuation (5-degree steps to
                       * 360 deg are 72; beyond, one by one): 77 kB */

void somac__shape_states(somac *s, int t, int n, const double *theta, somac_state *out,
                         int *status)
{
    /* The continuation toward theta_k is the one toward the largest theta,
     * step for step, as long as each of its iterations stepped toward angles
     * <= theta_k (its fmin() with the target returned the same): from the
     * top of the first iteration that did not, it is run on its own.  So
     * every state is the same bits as somac_shape_state()'s, for about the
     * work of the largest alone.  Applies to 0 <= theta_0 < ... < theta_{n-1}
     * from MAX_STEP on (the first step is min(target, MAX_STEP)); anything
     * else is solved one by one. */
    int sorted = n > 0 && theta[0] >= MAX_STEP;
    for (int k = 1; k < n && sorted; k++)
        sorted = theta[k] > theta[k - 1];
    cont *rec = sorted && n > 1 ? malloc(sizeof *rec * SHAPE_REC) : NULL;
    double *top = rec ? malloc(sizeof *top * SHAPE_REC) : NULL;
    if (!top) { /* one by one (also without memory for the record) */
        free(rec);
        for (int k = 0; k < n; k++)
            status[k] = somac_shape_state(s, theta[k], t, &out[k]);
        return;
    }
    double zero[SOMAC__NMAX] = {0}, kb[SOMAC_MAX_SEGMENTS], target = 0.0, sgn = 1.0;
    cont c;
    int last = n - 1, nr = 0;
    status[last] = cont_start(s, 0.0, zero, theta[last], t, &out[last], kb, &c, &target, &sgn);
    if (status[last] != SOMAC_OK) { /* the checks fail alike for all */
        free(rec);
        free(top);
        for (int k = 0; k < last; k++)
            status[k] = somac_shape_state(s, theta[k], t, &out[k]);
        return;
    }
    somac__problem p = {.s = s, .kind = SOMAC__FORWARD, .t = t, .kb = kb};
    int rc = cont_loop(s, &p, &c, 0.0, sgn, target, theta[last], t, rec, top, SHAPE_REC, &nr);
    int complete = nr < SHAPE_REC; /* every iteration recorded */
    status[last] = cont_end(s, &c, rc, theta[last], t, &out[last]);
    for (int k = 0; k < last; k++) {
        double tk = 0.0, sk = 1.0;
        cont ck;
        if (!complete) {
            status[k] = somac_shape_state(s, theta[k], t, &out[k]);
            continue;
        }
        if ((status[k] = cont_start(s, 0.0, zero, theta[k], t, &out[k], kb, &ck, &tk, &sk))
            != SOMAC_OK)
            continue;
        int i = 0; /* the first iteration that stepped beyond theta_k */
        while (i < nr && top[i] <= tk)
            i++;
        if (i < nr) {
            ck = rec[i];
        } else if (rc != SOMAC_OK && nr > 0) { /* the largest failed in an iteration
                                                * theta_k's makes too: the same */
            ck = rec[nr - 1];
        } else { /* (not reached: the largest's last step goes beyond theta_k) */
            status[k] = somac_shape_state(s, theta[k], t, &out[k]);
            continue;
        }
        int r2 = cont_loop(s, &p, &ck, 0.0, sk, tk, theta[k], t, NULL, NULL, 0, NULL);
        status[k] = cont_end(s, &ck, r2, theta[k], t, &out[k]);
    }
    free(rec);
    free(top);
}
