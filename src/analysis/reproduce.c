/* reproduce.c -- the paper's simulation section for one design: Table I,
 * Fig. 5 (pivot errors over gamma), Fig. 6 (|B| and d_p sweeps, efficiency
 * against the non-optimised stiffness), Fig. 7 (forward shapes), Fig. 9 (the
 * advancement toward gamma_max).  The sweep ranges are the paper's, scaled
 * to the design: |B| 35..45 mT around 40 mT, d_p 4..14 cm around 8 cm. */
#include <stdlib.h>
#include <string.h>

#include "io/io_impl.h"
#include "analysis_impl.h"

void somac_reproduction_free(somac_reproduction *r)
{
    if (!r)
        return;
    free(r->advance);
    free(r->advance_nonopt);
    free(r->nonopt_status);
    free(r->eff);
    free(r->eff_nonopt);
    somac_sweep_free(r->field_sweep);
    somac_sweep_free(r->distance_sweep);
    free(r->shapes);
    free(r->shape_status);
    free(r->grad[0]);
    free(r->grad[1]);
    free(r);
}

static somac_axis axis_of(const char *name, double from, double to, int n)
{
    somac_axis a;
    memset(&a, 0, sizeof a);
    a.key = -1;
    if (strcmp(name, "gamma"))
        a.key = somac__key_lookup(name, strlen(name));
    snprintf(a.name, sizeof a.name, "%s", name);
    a.from = from;
    a.to = to;
    a.n = n;
    a.step = n > 1 ? (to - from) / (n - 1) : 1.0;
    return a;
}

int somac_reproduce(somac *s, int nthreads, somac_progress_fn progress, void *user,
                    somac_reproduction **out)
{
    *out = NULL;
    if (!s->valid)
        return SOMAC_EINVAL;
    const somac_design *d = &s->d;
    int N = d->segments, rc;
    somac_reproduction *r = calloc(1, sizeof *r);
    somac *cmp = NULL;
    if (!r)
        return somac__fail(s, SOMAC_ENOMEM, "out of memory");
    if ((rc = somac_stiffness_design_of(s, &r->design)) != SOMAC_OK)
        goto fail;
    double kb[SOMAC_MAX_SEGMENTS];
    if ((rc = somac_kb(s, kb)) != SOMAC_OK)
        goto fail;

    /* gamma = 0, 10, ... deg up to the largest steering angle */
    double gmax = fmin(M_PI, 2.0 * d->design_angle);
    somac_axis gam = axis_of("gamma", 0.0, 0.0, 1);
    gam.n = (int)floor(gmax / (10.0 * M_PI / 180.0) + 1e-9) + 1;
    gam.step = 10.0 * M_PI / 180.0;
    gam.to = (gam.n - 1) * gam.step;
    r->ngamma = gam.n;
    int ng = gam.n;
    r->advance = calloc((size_t)ng, sizeof *r->advance);
    r->advance_nonopt = calloc((size_t)ng, sizeof *r->advance_nonopt);
    r->nonopt_status = calloc((size_t)ng, sizeof *r->nonopt_status);
    r->eff = calloc((size_t)ng, sizeof *r->eff);
    r->eff_nonopt = calloc((size_t)ng, sizeof *r->eff_nonopt);
    r->nshape_t = N - 1;
    r->nshape_theta = 6;
    r->shapes = calloc((size_t)(N - 1) * 6, sizeof *r->shapes);
    r->shape_status = calloc((size_t)(N - 1) * 6, sizeof *r->shape_status);
    rc = SOMAC_ENOMEM;
    if (!r->advance || !r->advance_nonopt || !r->nonopt_status || !r->eff || !r->eff_nonopt
        || !r->shapes || !r->shape_status)
        goto fail;

    /* Fig. 5 and the design's efficiency */
    for (int g = 0; g < ng; g++) {
        double gamma = somac_axis_value(&gam, g);
        if ((rc = somac_advance_gamma(s, gamma, &r->advance[g])) != SOMAC_OK)
            goto fail;
        somac_efficiency_of(s, &r->advance[g], &r->eff[g]);
        if (r->advance[g].sigma > r->sigma_max) {
            r->sigma_max = r->advance[g].sigma;
            r->gamma_sigma_max = gamma;
        }
        if (r->advance[g].dmax > r->dmax_max) {
            r->dmax_max = r->advance[g].dmax;
            r->gamma_dmax_max = gamma;
        }
    }
    /* the non-optimised comparison: its advancements may fail, which is data */
    somac_nonoptimised_stiffness(N, kb, r->kb_nonopt);
    cmp = somac__create_with_kb(d, r->kb_nonopt, &s->opts);
    rc = SOMAC_ENOMEM;
    if (!cmp)
        goto fail;
    for (int g = 0; g < ng; g++) {
        r->nonopt_status[g] = somac_advance_gamma(cmp, somac_axis_value(&gam, g),
                                                  &r->advance_nonopt[g]);
        if (r->nonopt_status[g] == SOMAC_OK)
            somac_efficiency_of(cmp, &r->advance_nonopt[g], &r->eff_nonopt[g]);
    }
    /* Fig. 6 a-f */
    somac_axis fb = axis_of("field.strength", 0.875 * d->field, 1.125 * d->field, 11);
    somac_axis fd = axis_of("lumen.distance", 0.5 * d->lumen_distance,
                            1.75 * d->lumen_distance, 11);
    if ((rc = somac_sweep_run(s, &fb, 1, &gam, nthreads, progress, user, &r->field_sweep)))
        goto fail;
    if ((rc = somac_sweep_run(s, &fd, 1, &gam, nthreads, progress, user, &r->distance_sweep)))
        goto fail;
    /* Fig. 7: forward shapes (a branch that ends is recorded, not fatal) */
    for (int j = 0; j < 6; j++)
        r->shape_theta[j] = (j + 1) * 30.0 * M_PI / 180.0;
    for (int t = 2; t <= N; t++)
        for (int j = 0; j < 6; j++) {
            int k = (t - 2) * 6 + j;
            r->shape_status[k] = somac_shape_state(s, r->shape_theta[j], t, &r->shapes[k]);
        }
    /* the gradient study in the paper's two setups (gamma from 10 deg) */
    r->ngrad = ng - 1;
    if (r->ngrad > 0) {
        double gg[64];
        for (int g = 1; g < ng; g++)
            gg[g - 1] = somac_axis_value(&gam, g);
        for (int k = 0; k < 2; k++) {
            somac_design dg = *d;
            if (k == 0)
                somac_setup_coils_paper(&dg.source);
            else
                somac_setup_epm_ur5e(&dg.source);
            rc = SOMAC_ENOMEM;
            if (!(r->grad[k] = calloc((size_t)r->ngrad, sizeof *r->grad[k])))
                goto fail;
            char why[256];
            if ((rc = somac_gradient_study(&dg, r->ngrad, gg, r->grad[k], why, sizeof why))) {
                somac__fail(s, rc, "gradient study: %s", why);
                goto fail;
            }
        }
    }
    /* solver noise as 0 in every table (gamma = 0: theta ~ 1.5e-11 deg) */
    for (int g = 0; g < r->ngamma; g++) {
        somac_advance_denoise(d, &r->advance[g]);
        if (r->advance_nonopt && r->nonopt_status && r->nonopt_status[g] == SOMAC_OK)
            somac_advance_denoise(d, &r->advance_nonopt[g]);
    }
    for (int i = 0; r->shapes && i < r->nshape_t * r->nshape_theta; i++)
        somac_state_denoise(d, &r->shapes[i]);
    somac_free(cmp);
    *out = r;
    return somac__ok(s);
fail:
    if (rc == SOMAC_ENOMEM)
        somac__fail(s, rc, "out of memory");
    somac_free(cmp);
    somac_reproduction_free(r);
    return rc;
}
