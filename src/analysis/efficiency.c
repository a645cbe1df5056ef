/* efficiency.c -- bending and propulsion efficiency (Section IV-C).
 *
 * Bending efficiency of state t: the steering part's share of the bending,
 * (alpha_t + alpha_t-1) / sum_i alpha_i.  Propulsion efficiency of the push
 * t -> t+1: the tip (magnet 1) displacement projected on the advancing
 * direction gamma, divided by the push l_s + l_m.  Means over the N-1 lengths
 * and the N-2 pushes, with sample standard deviations.
 */
#include <string.h>

#include "analysis_impl.h"

static void mean_sd(const double *v, int n, double *mean, double *sd)
{
    double m = 0.0, ss = 0.0;
    for (int i = 0; i < n; i++)
        m += v[i] / n;
    for (int i = 0; i < n; i++)
        ss += (v[i] - m) * (v[i] - m);
    *mean = m;
    *sd = n > 1 ? sqrt(ss / (n - 1)) : 0.0;
}

int somac_efficiency_of(const somac *s, const somac_advance *a, somac_efficiency *out)
{
    int N = a->segments;
    memset(out, 0, sizeof *out);
    if (a->status != SOMAC_OK || N < 2)
        return SOMAC_EINVAL;
    out->gamma = a->gamma;
    out->lengths = N - 1;
    out->bending_defined = 1;
    for (int t = 2; t <= N; t++) {
        const somac_state *st = &a->state[t - 2];
        double sum = 0.0;
        for (int i = 0; i < t; i++)
            sum += st->alpha[i];
        if (!(sum > 1e-12))
            out->bending_defined = 0; /* straight chain: 0/0 */
        else
            out->bending[t - 2] = (st->alpha[t - 1] + st->alpha[t - 2]) / sum;
    }
    if (out->bending_defined)
        mean_sd(out->bending, N - 1, &out->bending_mean, &out->bending_sd);
    else
        memset(out->bending, 0, sizeof out->bending);
    double push = s->ls + s->lm, uy = -sin(a->gamma), uz = cos(a->gamma);
    for (int t = 2; t < N; t++) {
        const double *p = a->state[t - 2].pos[0], *q = a->state[t - 1].pos[0];
        out->propulsion[t - 2] = ((q[0] - p[0]) * uy + (q[1] - p[1]) * uz) / push;
    }
    if (N > 2)
        mean_sd(out->propulsion, N - 2, &out->propulsion_mean, &out->propulsion_sd);
    return SOMAC_OK;
}

void somac_nonoptimised_stiffness(int N, const double *kb, double *out)
{
    int rest = N - 2, twice = (rest + 1) / 2;
    for (int i = 0; i < N; i++)
        out[i] = i < 2 ? kb[i] : (i - 2 < twice ? 2.0 : 4.0) * kb[N - 1];
}
