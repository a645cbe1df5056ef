/* synth.c -- synthetic measurements made from the model (for tests and the
 * shipped example): a "true" prototype with scaled remanence and springs and
 * a field-angle offset, seen by jittered rigid camera poses with noise. */
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include "measure_impl.h"

void somac_synth_default(somac_synth_opts *o)
{
    memset(o, 0, sizeof *o);
    o->ntheta = 6;
    o->ngamma = 6;
    for (int i = 0; i < 6; i++)
        o->theta[i] = o->gamma[i] = (i + 1) * 30.0 * M_PI / 180.0;
    o->trials = 5;
    o->noise = 0.0;
    o->remanence_scale = 1.0;
    o->stiffness_scale = 1.0;
    o->jitter = 0.0;
    o->seed = 1;
}

/* rotation matrix for axis-angle */
static void axis_angle(const double u[3], double a, double R[9])
{
    double c = cos(a), s = sin(a), C = 1 - c, x = u[0], y = u[1], z = u[2];
    double r[9] = {c + x * x * C,     x * y * C - z * s, x * z * C + y * s,
                   y * x * C + z * s, c + y * y * C,     y * z * C - x * s,
                   z * x * C - y * s, z * y * C + x * s, c + z * z * C};
    memcpy(R, r, sizeof r);
}

static void random_rotation(gsl_rng *g, double amax, double R[9])
{
    double u[3];
    gsl_ran_dir_3d(g, &u[0], &u[1], &u[2]);
    axis_angle(u, amax * gsl_rng_uniform(g), R);
}

/* model frame (x, y, z) -> measurement frame, plus noise */
static void place(gsl_rng *g, const double R[9], const double tr[3], double noise,
                  const double Xm[3], double X[3])
{
    for (int i = 0; i < 3; i++)
        X[i] = R[3 * i] * Xm[0] + R[3 * i + 1] * Xm[1] + R[3 * i + 2] * Xm[2] + tr[i]
               + (noise > 0 ? gsl_ran_gaussian(g, noise) : 0.0);
}

int somac_synthesize(somac *s, const somac_synth_opts *o, somac_measurements **out)
{
    *out = NULL;
    if (!s->valid)
        return SOMAC_EINVAL;
    int N = s->d.segments, rc;
    if (o->trials < 1 || o->ntheta < 0 || o->ntheta > 16 || o->ngamma < 0 || o->ngamma > 16
        || !(o->noise >= 0) || !(o->noise_base >= 0) || !(o->remanence_scale > 0)
        || !(o->stiffness_scale > 0))
        return somac__fail(s, SOMAC_EINVAL, "synthesis options out of range");
    double kb[SOMAC_MAX_SEGMENTS];
    if ((rc = somac_kb(s, kb)))
        return rc;
    /* the truth: the prototype's remanence and springs, the real field angle */
    somac_design td = s->d;
    td.remanence *= o->remanence_scale;
    td.n_stiffness = N;
    for (int i = 0; i < N; i++)
        td.stiffness[i] = kb[i] * o->stiffness_scale;
    somac *truth = somac_create(&td);
    int total = (o->ntheta + o->ngamma) * o->trials * (N - 1);
    somac_measurements *m = calloc(1, sizeof *m);
    gsl_rng *g = gsl_rng_alloc(gsl_rng_mt19937);
    somac_advance *adv = malloc(sizeof *adv);
    if (m)
        m->cap = calloc(total ? (size_t)total : 1, sizeof *m->cap);
    rc = SOMAC_ENOMEM;
    if (!truth || !m || !m->cap || !g || !adv)
        goto fail;
    if (somac_status_of(truth) != SOMAC_OK) {
        rc = somac__fail(s, SOMAC_EINVAL, "synthesis: %s", somac_errmsg(truth));
        goto fail;
    }
    gsl_rng_set(g, o->seed);
    const double base[3][3] = {{0, 0, -4e-3}, {0, 3e-3, 0}, {0, -3e-3, 0}};
    for (int ex = 0; ex < 2; ex++) {
        int na = ex == SOMAC_EXP_SHAPE ? o->ntheta : o->ngamma;
        for (int a = 0; a < na; a++) {
            double angle = ex == SOMAC_EXP_SHAPE ? o->theta[a] : o->gamma[a];
            if (ex == SOMAC_EXP_PIVOT && (rc = somac_advance_gamma(s, angle, adv))) {
                somac__fail(s, rc, "synthesis: advance at %g deg did not converge",
                            angle * 180 / M_PI);
                goto fail;
            }
            for (int trial = 1; trial <= o->trials; trial++) {
                /* one camera pose per group, jittered per capture */
                double R0[9], t0[3];
                random_rotation(g, M_PI, R0);
                for (int i = 0; i < 3; i++)
                    t0[i] = 0.1 * (gsl_rng_uniform(g) - 0.5);
                for (int t = 2; t <= N; t++) {
                    somac_state st;
                    if (ex == SOMAC_EXP_SHAPE) {
                        rc = somac_shape_state(truth, angle + o->theta_offset, t, &st);
                    } else {
                        /* open loop: the nominal schedule theta, the real chain;
                         * its state is the equilibrium next to the nominal one */
                        const somac_state *nom = &adv->state[t - 2];
                        somac__problem p = {.s = truth, .kind = SOMAC__FORWARD, .t = t,
                                            .kb = truth->kb,
                                            .theta = nom->theta + o->theta_offset};
                        double x[SOMAC__NMAX];
                        memcpy(x, nom->alpha, sizeof(double) * (size_t)t);
                        rc = somac__solve_state(&p, x, &st);
                    }
                    if (rc) {
                        somac__fail(s, rc, "synthesis: no equilibrium at %s %g deg, t %d",
                                    somac__exp_name(ex), angle * 180 / M_PI, t);
                        goto fail;
                    }
                    double Rj[9], R[9], tr[3];
                    random_rotation(g, o->jitter, Rj);
                    somac__mul33(R0, Rj, R);
                    for (int i = 0; i < 3; i++)
                        tr[i] = t0[i] + o->jitter * (gsl_rng_uniform(g) - 0.5);
                    somac_capture *c = &m->cap[m->n++];
                    c->experiment = ex;
                    c->angle = angle;
                    c->t = t;
                    c->trial = trial;
                    for (int k = 0; k < 3; k++)
                        place(g, R, tr, o->noise_base, base[k], c->base[k]);
                    for (int i = 0; i <= t; i++) {
                        double Xm[3] = {0, st.pos[i][0], st.pos[i][1]};
                        place(g, R, tr, o->noise, Xm, c->magnet[i]);
                    }
                }
            }
        }
    }
    free(adv);
    gsl_rng_free(g);
    somac_free(truth);
    *out = m;
    return somac__ok(s);
fail:
    if (rc == SOMAC_ENOMEM)
        somac__fail(s, rc, "out of memory");
    free(adv);
    gsl_rng_free(g);
    somac_free(truth);
    somac_measurements_free(m);
    return rc;
}
