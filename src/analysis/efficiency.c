/* efficiency.c -- bending and propulsion efficiency (Section IV-C).
 *
 * Bending efficiency of state t: the steering part's share of the bending,
 * (alpha_t + alpha_t-1) / sum_i alpha_i.  Propulsion efficiency of the push
 * t -> t+1: the tip (magnet 1) displacement projected on the advancing
 * direction gamma, divided by the push l_s + l_m.  Means over the N-1 lengths
 * and the N-2 pushes, with sample standard deviations.
 *
 * somac_efficiency_compare() sets the design beside a comparison stiffness
 * (Fig. 6 g-i); reproduce.c and spring/select.c build their comparison
 * contexts with somac__create_with_kb().
 */
#include <stdlib.h>
#include <string.h>

#include "util/util_impl.h"
#include "analysis_impl.h"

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
        somac__mean_sd(out->bending, N - 1, &out->bending_mean, &out->bending_sd);
    else
        memset(out->bending, 0, sizeof out->bending);
    double push = s->ls + s->lm, uy = -sin(a->gamma), uz = cos(a->gamma);
    for (int t = 2; t < N; t++) {
        const double *p = a->state[t - 2].pos[0], *q = a->state[t - 1].pos[0];
        out->propulsion[t - 2] = ((q[0] - p[0]) * uy + (q[1] - p[1]) * uz) / push;
    }
    if (N > 2)
        somac__mean_sd(out->propulsion, N - 2, &out->propulsion_mean, &out->propulsion_sd);
    return SOMAC_OK;
}

void somac_nonoptimised_stiffness(int N, const double *kb, double *out)
{
    int rest = N - 2, twice = (rest + 1) / 2;
    for (int i = 0; i < N; i++)
        out[i] = i < 2 ? kb[i] : (i - 2 < twice ? 2.0 : 4.0) * kb[N - 1];
}

somac *somac__create_with_kb(const somac_design *d, const double *kb,
                             const somac_solver_opts *opts)
{
    somac_design dc = *d;
    dc.n_stiffness = d->segments;
    memcpy(dc.stiffness, kb, sizeof(double) * (size_t)d->segments);
    somac *c = somac_create(&dc);
    if (c && opts)
        somac_set_solver(c, opts);
    return c;
}

int somac_efficiency_compare(somac *s, const double *kb_cmp, int n, const double *gamma,
                             somac_efficiency *ea, int *oka, somac_efficiency *eb, int *okb)
{
    if (!s->valid)
        return somac_status_of(s);
    somac *cmp = somac__create_with_kb(&s->d, kb_cmp, &s->opts);
    somac_advance *adv = malloc(sizeof *adv);
    int rc = SOMAC_OK;
    if (!cmp || !adv) {
        rc = somac__fail(s, SOMAC_ENOMEM, "out of memory");
        goto done;
    }
    if (somac_status_of(cmp) != SOMAC_OK) {
        rc = somac__fail(s, somac_status_of(cmp), "comparison stiffness: %s", somac_errmsg(cmp));
        goto done;
    }
    for (int i = 0; i < n; i++) {
        oka[i] = somac_advance_gamma(s, gamma[i], adv) == SOMAC_OK
                 && somac_efficiency_of(s, adv, &ea[i]) == SOMAC_OK;
        if (!oka[i] && somac_status_of(s) == SOMAC_EDESIGN) {
            rc = SOMAC_EDESIGN;
            goto done;
        }
        okb[i] = somac_advance_gamma(cmp, gamma[i], adv) == SOMAC_OK
                 && somac_efficiency_of(cmp, adv, &eb[i]) == SOMAC_OK;
        ea[i].gamma = eb[i].gamma = gamma[i];
    }
    somac__ok(s);
done:
    free(adv);
    somac_free(cmp);
    return rc;
}
