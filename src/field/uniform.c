/* uniform.c -- the paper's uniform field B = |B| u(theta), G = 0. */
#include <math.h>
#include <string.h>

#include "field_impl.h"

typedef struct {
    somac_source base;
    double strength; /* |B| [T] */
} uniform_src;

static int uniform_eval(const somac_source *s, double theta, const double tip[3],
                        const double p[3], somac_field_value *v, char *msg, size_t msglen)
{
    (void)tip;
    (void)msg;
    (void)msglen;
    double u[3];
    somac__u(theta, u);
    memset(v, 0, sizeof *v);
    for (int i = 0; i < 3; i++)
        v->B[i] = ((const uniform_src *)s)->strength * u[i];
    somac__rigid_dtheta(v, p, p); /* = |B| x_hat x u */
    return SOMAC_FIELD_OK;
}

static int uniform_eval_dG(const somac_source *s, double theta, const double tip[3], int n,
                           const double (*p)[3], somac_field_value *v, double (*dG)[5][3][3],
                           int *have, char *msg, size_t msglen)
{
    for (int i = 0; i < n; i++) {
        if (dG) {
            memset(dG[i], 0, sizeof dG[i]); /* G = 0 everywhere */
            have[i] = 1;
        }
        uniform_eval(s, theta, tip, p[i], &v[i], msg, msglen);
    }
    return SOMAC_FIELD_OK;
}

static const somac__source_type uniform_type = {"uniform", uniform_eval, NULL, uniform_eval_dG,
                                                NULL};

int somac_source_uniform(double strength, somac_source **out, char *msg, size_t msglen)
{
    *out = NULL;
    if (!isfinite(strength) || strength < 0)
        return somac__msg(msg, msglen, "uniform: strength must be finite and >= 0 (got %g T)",
                          strength);
    uniform_src *u = (uniform_src *)somac__source_alloc(sizeof *u, &uniform_type, SOMAC_TIP_NONE);
    if (!u)
        return SOMAC_FIELD_ENOMEM;
    u->strength = strength;
    *out = &u->base;
    return SOMAC_FIELD_OK;
}

int somac_source_uniform_strength(const somac_source *s, double *strength)
{
    if (!s || s->type != &uniform_type)
        return 0;
    *strength = ((const uniform_src *)s)->strength;
    return 1;
}
