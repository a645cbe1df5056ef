/* state.c -- a state from its angles: magnet poses, spring torques (the
 * torque rows of eq. 8 without the spring term) and the overlap check. */
#include "model_impl.h"

/* Whether any pair (i, i + k), k >= 2, of the t + 1 centres (y, z) lies
 * within lim2 in squared distance: by index distance k, in blocks of 4 pairs
 * (2 or 4 per instruction; y and z hold NaN from t + 1 on, which is never
 * near).  The count of such pairs is exact in any order; a coordinate that is
 * not finite adds nothing. */
#define NEAR_PAD 4
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("default", "avx2")))
#endif
static int any_near(int t, const double *y, const double *z, double lim2)
{
    double near[NEAR_PAD] = {0.0, 0.0, 0.0, 0.0};
    for (int k = 2; k <= t; k++)
        for (int i = 0; i <= t - k; i += NEAR_PAD)
            for (int q = 0; q < NEAR_PAD; q++) {
                double dy = y[i + q] - y[i + q + k], dz = z[i + q] - z[i + q + k];
                near[q] += dy * dy + dz * dz < lim2 ? 1.0 : 0.0;
            }
    return near[0] + near[1] + near[2] + near[3] != 0.0;
}

/* st->contact from st->pos: overlapping magnets, the chain has passed through
 * itself.  The first pair (i, j), j >= i + 2, in the order of i then j whose
 * centres lie closer than lim = min(d_m, l_m) (by hypot).  The squared
 * distance (within a few ulp of hypot's square) rules out the far pairs, all
 * of them at once in any_near() (the common case: no pair near); the few
 * within lim (1 + 1e-9) are decided by hypot, as before.  A pair with a
 * coordinate that is not finite is never in contact (its hypot is not below
 * lim). */
static void contact_check(const somac *s, somac_state *st)
{
    int t = st->t;
    double lim = s->d.magnet_diameter < s->d.magnet_length ? s->d.magnet_diameter
                                                           : s->d.magnet_length;
    double lim2 = lim * lim * (1.0 + 1e-9);
    double y[SOMAC__NMAX + 2 * NEAR_PAD], z[SOMAC__NMAX + 2 * NEAR_PAD];
    for (int i = 0; i <= t; i++) {
        y[i] = st->pos[i][0];
        z[i] = st->pos[i][1];
    }
    for (int i = t + 1; i < t + 1 + 2 * NEAR_PAD; i++)
        y[i] = z[i] = NAN;
    st->contact[0] = st->contact[1] = 0;
    if (!any_near(t, y, z, lim2))
        return;
    for (int i = 0; i + 2 <= t; i++)
        for (int j = i + 2; j <= t; j++) {
            double dy = y[i] - y[j], dz = z[i] - z[j];
            if (dy * dy + dz * dz < lim2 && hypot(dy, dz) < lim) {
                st->contact[0] = i + 1;
                st->contact[1] = j + 1;
                return;
            }
        }
}

void somac__fill_state(const somac *s, const somac__field *f, int t, double theta,
                       const double *alpha, somac_state *st)
{
    st->t = t;
    st->theta = theta;
    for (int i = 0; i < t; i++)
        st->alpha[i] = alpha[i];
    somac__chain(s, t, alpha, st->phi, st->pos, NULL);
    double S = 0.0;
    if (f->general)
        somac__fill_torque_src(s, f, st);
    for (int n = 0; n < t && !f->general; n++) {
        double tin, teq;
        S += f->mB * sin(theta - st->phi[n]);
        somac__interaction(s, alpha[n], &tin, &teq, NULL);
        st->torque[n] = S + tin + teq;
    }
    contact_check(s, st);
}

void somac__fill_state_chain(const somac *s, const somac__field *f, int t, double theta,
                             const double *alpha, const somac__chainout *ch,
                             somac_state *st)
{
    st->t = t;
    st->theta = theta;
    for (int i = 0; i < t; i++)
        st->alpha[i] = alpha[i];
    for (int i = 0; i <= t; i++) {
        st->phi[i] = ch->phi[i];
        st->pos[i][0] = ch->pos[i][0];
        st->pos[i][1] = ch->pos[i][1];
    }
    /* the field term as somac__fill_state() has it (theta as stored, which
     * may differ from the solved one by whole turns) */
    double S = 0.0;
    for (int n = 0; n < t; n++) {
        double tin, teq;
        S += f->mB * sin(theta - st->phi[n]);
        if (n < ch->ntq) {
            tin = ch->tin[n];
            teq = ch->teq[n];
        } else {
            somac__interaction(s, alpha[n], &tin, &teq, NULL);
        }
        st->torque[n] = S + tin + teq;
    }
    contact_check(s, st);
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
    somac__field f = somac__field_ctx(s);
    somac__fill_state(s, &f, t, theta, alpha, st);
    st->stats = (somac_stats){SOMAC_OK, SOMAC_METHOD_DIRECT, 0, 0, 0.0, 0, 0.0};
    return somac__ok(s);
}
