/* sample.c -- one perturbed prototype: its random draws (Philox4x64-10 keyed
 * by the seed, counted by sample, factor and stream) and its evaluation, the
 * nominal advancement schedule applied open loop.
 *
 * What a lab's experiment is (Section VI-C): "Using the theoretical magnetic
 * field directions theta derived in Section IV, we performed open-loop
 * control".  So each state t of the prototype is a forward equilibrium at the
 * nominal schedule theta_t(gamma) plus that state's protractor error, less
 * the clamp's angle error (the field is fixed in the world, the chain turns
 * with its clamp); the lumen plays no part.  The measured centres are the
 * model's in the world frame (the clamp's pose applied) plus the measurement
 * error; they are compared with the nominal model's states.
 */
#include <string.h>

#include <Random123/philox.h>

#include "mc_impl.h"
#include "somac/batch.h"

int somac__tol_scalar = 0;

#define KEY_TAG 0x736f6d6163746f6cULL /* "somactol" */

static double u01(uint64_t v) /* (0, 1) */
{
    return ((double)(v >> 11) + 0.5) * 0x1.0p-53;
}

void somac__tol_draw(const somac_tol_study *st, long j, int stream, int f, double *x)
{
    int n = st->fdim[f];
    const somac_tol *t = f < st->N ? &st->sp.kb[f] : &st->sp.param[f - st->N];
    if (t->dist == SOMAC_TOL_NONE || t->value == 0.0) {
        for (int i = 0; i < n; i++)
            x[i] = 0.0;
        return;
    }
    philox4x64_key_t key = {{st->o.seed, KEY_TAG}};
    for (int b = 0; b * 4 < n; b++) {
        philox4x64_ctr_t ctr = {{(uint64_t)j, (uint64_t)f, (uint64_t)stream, (uint64_t)b}};
        philox4x64_ctr_t r = philox4x64(ctr, key);
        double z[4];
        if (t->dist == SOMAC_TOL_NORMAL) { /* Box-Muller, both variates */
            for (int k = 0; k < 4; k += 2) {
                double rad = sqrt(-2.0 * log(u01(r.v[k])));
                double a = 2.0 * M_PI * u01(r.v[k + 1]);
                z[k] = rad * cos(a);
                z[k + 1] = rad * sin(a);
            }
        } else {
            for (int k = 0; k < 4; k++)
                z[k] = 2.0 * u01(r.v[k]) - 1.0;
        }
        for (int k = 0; k < 4 && b * 4 + k < n; k++)
            x[b * 4 + k] = t->value * z[k];
    }
}

static double perturb(double nominal, const somac_tol *t, double x)
{
    return t->relative ? nominal * (1.0 + x) : nominal + x;
}

int somac__tol_eval(const somac_tol_study *st, const double *x, somac__tol_ws *w,
                    double *r, long *solves)
{
    const int N = st->N, L = st->L, G = st->G;
    const somac_tol *P = st->sp.param;
    /* the prototype */
    somac_design d = st->d;
    double kb[SOMAC_MAX_SEGMENTS];
    for (int n = 0; n < N; n++) {
        kb[n] = perturb(st->kb[n], &st->sp.kb[n], x[st->foff[n]]);
        if (!(kb[n] > 0.0))
            return SOMAC_EDESIGN;
        d.stiffness[n] = kb[n];
    }
    d.n_stiffness = N;
    d.remanence = perturb(d.remanence, &P[SOMAC_TOL_REMANENCE], x[st->foff[N + SOMAC_TOL_REMANENCE]]);
    d.magnet_length = perturb(d.magnet_length, &P[SOMAC_TOL_MAGNET_LENGTH],
                              x[st->foff[N + SOMAC_TOL_MAGNET_LENGTH]]);
    d.magnet_diameter = perturb(d.magnet_diameter, &P[SOMAC_TOL_MAGNET_DIAMETER],
                                x[st->foff[N + SOMAC_TOL_MAGNET_DIAMETER]]);
    double ls = somac_design_spring_length(&st->d);
    double ls2 = perturb(ls, &P[SOMAC_TOL_SPRING_LENGTH], x[st->foff[N + SOMAC_TOL_SPRING_LENGTH]]);
    d.bend_radius *= ls2 / ls; /* alpha_d kept: l_s = r_d alpha_d */
    d.field = perturb(d.field, &P[SOMAC_TOL_FIELD], x[st->foff[N + SOMAC_TOL_FIELD]]);
    somac__init(&w->ctx, &d);
    if (!w->ctx.valid)
        return SOMAC_EDESIGN;
    const double *prot = x + st->foff[N + SOMAC_TOL_PROTRACTOR];
    const double *bpos = x + st->foff[N + SOMAC_TOL_BASE_POSITION];
    double psi = x[st->foff[N + SOMAC_TOL_BASE_ANGLE]];
    const double *meas = x + st->foff[N + SOMAC_TOL_MEASUREMENT];
    double cp = cos(psi), sp = sin(psi);

    somac__problem p = {.s = &w->ctx, .kind = SOMAC__FORWARD, .kb = kb};
    /* stage by stage, the G directions' forward solves side by side in the
     * batch kernel (their Newton only, as somac__solve_local(): no hybrid
     * fallback); per direction the same operations in the same order as one
     * direction at a time, and the same solve and fallback counts: a sample
     * fails where the first direction (g, then t) fails */
    double (*piv)[SOMAC_MAX_SEGMENTS][2] = w->piv;
    double *tipsum = w->tipsum, *shsum = w->shsum;
    int *failed = w->failed_at; /* l of the first failed state of g, or L */
    int fb_at[SOMAC_TOL_MAX_GAMMA][SOMAC_MAX_SEGMENTS]; /* fallback at (g, l) */
    for (int g = 0; g < G; g++) {
        tipsum[g] = shsum[g] = 0.0;
        failed[g] = L;
    }
    int fallback = w->ctx.opts.fallback;
    for (int t = 2; t <= N; t++) {
        int l = t - 2, K = 0;
        p.t = t;
        for (int g = 0; g < G; g++) {
            if (failed[g] < L)
                continue;
            somac_batch_lane *ln = &w->lane[K++];
            p.theta = st->theta[g][l] + prot[g * L + l] - psi;
            *ln = (somac_batch_lane){.s = &w->ctx, .kb = kb, .theta = p.theta};
            double *a = ln->x;
            memcpy(a, st->alpha[g][l], sizeof(double) * (size_t)t); /* warm start */
            w->lane_g[K - 1] = g;
            /* chord predictor: one step with the nominal Jacobian, x0 = x_nom -
             * J_nom^-1 F(x_nom), saves Newton one full evaluation; skipped
             * when x_nom already solves (a zero tolerance stays exact) */
            double F[SOMAC__NMAX];
            const double *Ji = st->jinv + ((size_t)g * L + l) * SOMAC__NMAX * SOMAC__NMAX;
            if (somac__residual(&p, a, F, NULL) == 0) {
                double m = 0.0;
                for (int i = 0; i < t; i++)
                    m = fmax(m, fabs(F[i]));
                if (m > w->ctx.opts.ftol)
                    for (int i = 0; i < t; i++) {
                        double dx = 0.0;
                        for (int k = 0; k < t; k++)
                            dx -= Ji[i * t + k] * F[k];
                        a[i] += dx;
                    }
            }
        }
        if (somac__tol_scalar) { /* the reference: one direction at a time */
            for (int k = 0; k < K; k++) {
                p.theta = w->lane[k].theta;
                somac__solve_local(&p, w->lane[k].x, &w->lane[k].stats);
            }
        } else {
            w->ctx.opts.fallback = 0; /* a failed lane: Newton again, as solve_local */
            somac_batch_stage(SOMAC_BATCH_FORWARD, t, K, w->lane);
            w->ctx.opts.fallback = fallback;
        }
        for (int k = 0; k < K; k++) {
            int g = w->lane_g[k];
            double *a = w->lane[k].x, phi[SOMAC_MAX_SEGMENTS + 1];
            double pos[SOMAC_MAX_SEGMENTS + 1][2];
            double *rg = r + somac__tol_idx(st, g, 0);
            somac_stats ss;
            p.theta = w->lane[k].theta;
            fb_at[g][l] = 0;
            if (w->lane[k].stats.status != SOMAC_OK
                && (memcpy(a, st->alpha[g][l], sizeof(double) * (size_t)t),
                    somac__solve_local(&p, a, &ss) != SOMAC_OK)) {
                /* far from the nominal state: the shape reached by turning
                 * the field from 0 (continuation, snaps included) */
                somac_state *z = &w->state;
                if (somac_shape_state(&w->ctx, p.theta, t, z) != SOMAC_OK) {
                    failed[g] = l; /* no contact-free equilibrium */
                    continue;
                }
                memcpy(a, z->alpha, sizeof(double) * (size_t)t);
                fb_at[g][l] = 1;
            }
            somac__chain(&w->ctx, t, a, phi, pos, NULL);
            /* world frame (clamp pose), then the measurement error */
            double e2 = 0.0;
            for (int i = 0; i <= t; i++) {
                double y = cp * pos[i][0] - sp * pos[i][1] + bpos[0];
                double z = sp * pos[i][0] + cp * pos[i][1] + bpos[1];
                int m = (g * L + l) * (N + 1) + i;
                y += meas[2 * m];
                z += meas[2 * m + 1];
                pos[i][0] = y;
                pos[i][1] = z;
                double dy = y - st->pos[g][l][i][0], dz = z - st->pos[g][l][i][1];
                e2 += dy * dy + dz * dz;
            }
            piv[g][l][0] = pos[t - 1][0];
            piv[g][l][1] = pos[t - 1][1];
            double tip = hypot(pos[0][0] - st->pos[g][l][0][0], pos[0][1] - st->pos[g][l][0][1]);
            double sh = sqrt(e2 / (t + 1));
            rg[4 + l] = tip;
            rg[4 + L + l] = sh;
            tipsum[g] += tip;
            shsum[g] += sh;
        }
    }
    /* solves and fallbacks up to the first failure in (g, t) order */
    for (int g = 0; g < G; g++) {
        int last = failed[g] < L ? failed[g] : L - 1;
        for (int l = 0; l <= last; l++) {
            ++*solves;
            if (l < failed[g] && fb_at[g][l])
                w->fallbacks++;
        }
        if (failed[g] < L)
            return SOMAC_ENOCONV;
    }
    double ymean[4] = {0};
    for (int g = 0; g < G; g++) {
        double *rg = r + somac__tol_idx(st, g, 0);
        somac_pivot_errors(L, (const double (*)[2])piv[g], &rg[SOMAC_TOLQ_SIGMA], &rg[SOMAC_TOLQ_DMAX]);
        rg[SOMAC_TOLQ_TIP] = tipsum[g] / L;
        rg[SOMAC_TOLQ_SHAPE] = shsum[g] / L;
        for (int q = 0; q < 4; q++)
            ymean[q] += rg[q];
    }
    for (int q = 0; q < 4; q++)
        r[somac__tol_idx(st, G, q)] = ymean[q] / G;
    return SOMAC_OK;
}
