/* push.c -- the incremental quasi-static push (somac/push.h): the catheter
 * is laid on the substrate, then its proximal body is driven along +x in
 * equal increments, each an equilibrium with Coulomb friction; and the
 * stability of the straight state under the sliding friction load. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "push_impl.h"

/* Gaussian numbers from a seeded xorshift64* (Box-Muller): reproducible on
 * every platform, no global state. */
static double uniform01(unsigned long long *s)
{
    *s ^= *s >> 12;
    *s ^= *s << 25;
    *s ^= *s >> 27;
    return ((double)((*s * 2685821657736338717ULL) >> 11) + 0.5) / 9007199254740992.0;
}

static double gauss(unsigned long long *s)
{
    double u = uniform01(s), v = uniform01(s);
    return sqrt(-2 * log(u)) * cos(2 * M_PI * v);
}

/* The laid-down row is not quite straight: lateral offsets y(s) = sum of
 * the first four clamped-free sine modes sin((m - 1/2) pi s / L) with seeded
 * Gaussian weights falling as 1/m^2, scaled to rms `imperfection` over the
 * centres; neighbours keep their rest distance (x follows) and each body
 * lies along its local chord. */
static void imperfect(const somac__push_sys *sys, const somac_push_opts *o, double *q)
{
    int n = sys->n;
    if (o->imperfection <= 0)
        return;
    unsigned long long seed = 0x9E3779B97F4A7C15ULL ^ (unsigned long long)o->seed;
    double c[4], y[SOMAC_PUSH_MAX_BODIES], L = q[3 * (n - 1)] - q[0], ss = 0;
    for (int m = 0; m < 4; m++)
        c[m] = gauss(&seed) / ((m + 1) * (m + 1));
    for (int i = 0; i < n; i++) {
        double t = (q[3 * i] - q[0]) / L;
        y[i] = 0;
        for (int m = 0; m < 4; m++)
            y[i] += c[m] * sin((m + 0.5) * M_PI * t);
        ss += y[i] * y[i];
    }
    double sc = o->imperfection / sqrt(ss / n), step[SOMAC_PUSH_MAX_BODIES];
    for (int i = 1; i < n; i++)
        step[i] = q[3 * i] - q[3 * (i - 1)];
    for (int i = 1; i < n; i++) {
        double dy = sc * (y[i] - y[i - 1]);
        if (fabs(dy) > 0.5 * step[i])
            dy = copysign(0.5 * step[i], dy);
        double dx = sqrt(step[i] * step[i] - dy * dy);
        q[3 * i] = q[3 * (i - 1)] + dx;
        q[3 * i + 1] = q[3 * (i - 1) + 1] + dy;
        q[3 * i + 2] = atan2(dy, dx);
    }
}

static double gtol_of(const somac__push_sys *sys)
{
    double W = 0;
    for (int j = 0; j < sys->nf; j++)
        W += sys->fN[j];
    return 1e-8 * W;
}

/* The straight row at rest under a dead axial load mu per unit normal load
 * (0: the free row): axial unknowns only. */
static int straight(const somac__push_sys *sys, double mu, double *q)
{
    somac__push_row(sys, q);
    somac__push_min m = {.mu_dead = mu, .axial_only = 1, .gtol = gtol_of(sys), .max_iter = 200};
    return somac__push_minimise(sys, q, &m);
}

void somac_push_free(somac_push_result *r)
{
    if (!r)
        return;
    free(r->proximal);
    free(r->distal);
    free(r->shape);
    free(r->force);
    free(r->energy);
    free(r->dissipated);
    r->proximal = r->distal = r->shape = r->force = r->energy = r->dissipated = NULL;
}

static int fail(somac_push_result *r, int status, const char *msg)
{
    r->status = status;
    snprintf(r->msg, sizeof r->msg, "%s", msg);
    return status;
}

int somac_push_stability(const somac_design *d, const double *kb, const somac_push_opts *o,
                         double *lambda, double *mode, int *nbodies)
{
    somac__push_sys *sys = malloc(sizeof *sys);
    double *q = NULL;
    int rc = SOMAC_ENOMEM;
    if (!sys)
        return rc;
    if ((rc = somac__push_build(d, kb, o, sys, NULL, 0)))
        goto done;
    rc = SOMAC_ENOMEM;
    if (!(q = malloc(sizeof(double) * 3 * (size_t)sys->n)))
        goto done;
    if (nbodies)
        *nbodies = sys->n;
    rc = SOMAC_ENOCONV;
    if (straight(sys, o->mu_k, q))
        goto done;
    rc = somac__push_min_eig(sys, q, o->mu_k, lambda, mode);
done:
    free(q);
    free(sys);
    return rc;
}

int somac_push_critical_mu(const somac_design *d, const double *kb, const somac_push_opts *o,
                           double mu_max, double *mu_cr)
{
    somac_push_opts t = *o;
    double lam;
    int rc;
    t.mu_s = t.mu_k = mu_max;
    if ((rc = somac_push_stability(d, kb, &t, &lam, NULL, NULL)))
        return rc;
    if (lam >= 0) {
        *mu_cr = INFINITY;
        return SOMAC_OK;
    }
    t.mu_s = t.mu_k = 0;
    if ((rc = somac_push_stability(d, kb, &t, &lam, NULL, NULL)))
        return rc;
    if (lam < 0) {
        *mu_cr = 0;
        return SOMAC_OK;
    }
    double lo = 0, hi = mu_max; /* stable at lo, unstable at hi */
    while (hi - lo > 1e-4 * hi) {
        double mid = lo > 0 ? sqrt(lo * hi) : 0.5 * hi;
        if (lo == 0 && hi > 1e-12 * mu_max)
            mid = hi / 8;
        t.mu_s = t.mu_k = mid;
        if ((rc = somac_push_stability(d, kb, &t, &lam, NULL, NULL)))
            return rc;
        if (lam >= 0)
            lo = mid;
        else
            hi = mid;
    }
    *mu_cr = 0.5 * (lo + hi);
    return SOMAC_OK;
}

int somac_push_run(const somac_design *d, const double *kb, const somac_push_opts *o,
                   somac_push_result *r)
{
    memset(r, 0, sizeof *r);
    r->buckle_step = -1;
    somac__push_sys *sys = malloc(sizeof *sys);
    if (!sys)
        return fail(r, SOMAC_ENOMEM, "out of memory");
    char msg[256];
    int rc = somac__push_build(d, kb, o, sys, msg, sizeof msg);
    if (rc) {
        free(sys);
        return fail(r, rc, msg);
    }
    int n = sys->n, N3 = 3 * n, K = o->steps, nf = sys->nf;
    r->kind = o->kind;
    r->nbodies = n;
    r->steps = K;
    r->body_length = 2 * sys->half;
    r->body_diameter = sys->diameter;
    size_t S = (size_t)K + 1;
    r->proximal = calloc(S, sizeof(double));
    r->distal = calloc(S, sizeof(double));
    r->force = calloc(S, sizeof(double));
    r->energy = calloc(S, sizeof(double));
    r->dissipated = calloc(S, sizeof(double));
    r->shape = calloc(S * (size_t)N3, sizeof(double));
    double *q = malloc(sizeof(double) * (size_t)N3), *qp = malloc(sizeof(double) * (size_t)N3);
    double *q0 = malloc(sizeof(double) * (size_t)N3), *dq = calloc((size_t)N3, sizeof(double));
    double *g = malloc(sizeof(double) * (size_t)N3);
    double *Hs = malloc(sizeof(double) * (size_t)N3 * (size_t)N3);
    double mu[SOMAC__PUSH_NF], slip[SOMAC__PUSH_NF], ff[SOMAC__PUSH_NF];
    int stuck[SOMAC__PUSH_NF];
    if (!r->proximal || !r->distal || !r->force || !r->energy || !r->dissipated || !r->shape
        || !q || !qp || !q0 || !dq || !g || !Hs) {
        rc = fail(r, SOMAC_ENOMEM, "out of memory");
        goto done;
    }
    for (int j = 0; j < nf; j++)
        r->weight += sys->fN[j];
    double gtol = gtol_of(sys), tiny = 10 * sys->eps;

    /* lay it down: the free row at rest, the seeded imperfection, then held
     * by static friction where it lies */
    if (straight(sys, 0, q)) {
        rc = fail(r, SOMAC_ENOCONV, "the straight row found no rest spacing");
        goto done;
    }
    imperfect(sys, o, q);
    for (int j = 0; j < nf; j++) {
        mu[j] = o->mu_s;
        stuck[j] = 1;
    }
    memcpy(qp, q, sizeof(double) * (size_t)N3);
    somac__push_min m = {.qprev = qp, .mu = mu, .gtol = gtol, .max_iter = 200};
    if (somac__push_minimise(sys, q, &m)) {
        rc = fail(r, SOMAC_ENOCONV, "the catheter found no rest on the substrate");
        goto done;
    }
    r->iterations += m.iterations;
    memcpy(q0, q, sizeof(double) * (size_t)N3);
    r->total_length = q[3 * (n - 1)] - q[0] + 2 * sys->half;
    if (somac_push_stability(d, kb, o, &r->lambda0, NULL, NULL))
        r->lambda0 = NAN;

    double ds = o->distance / K;
    for (int k = 0; k <= K; k++) {
        if (k > 0) {
            memcpy(qp, q, sizeof(double) * (size_t)N3);
            /* predictor: the last increment again (the first: a rigid shift) */
            for (int a = 0; a < N3; a++)
                q[a] += k == 1 ? (a % 3 == 0 ? ds : 0) : dq[a];
            q[0] = q0[0] + k * ds;
            q[1] = q0[1];
            q[2] = q0[2];
            for (int j = 0; j < nf; j++)
                mu[j] = stuck[j] ? o->mu_s : o->mu_k;
            for (;;) {
                if (somac__push_minimise(sys, q, &m)) {
                    /* retry from the last state without the predictor */
                    memcpy(q, qp, sizeof(double) * (size_t)N3);
                    for (int a = 0; a < N3; a += 3)
                        q[a] += ds;
                    if (somac__push_minimise(sys, q, &m)) {
                        snprintf(msg, sizeof msg, "increment %d (push %.4g mm) did not converge",
                                 k, k * ds * 1e3);
                        rc = fail(r, SOMAC_ENOCONV, msg);
                        goto done;
                    }
                }
                r->iterations += m.iterations;
                somac__push_friction(sys, q, qp, mu, NULL, NULL, slip, ff);
                int sw = 0;
                for (int j = 0; j < nf; j++)
                    if (mu[j] > o->mu_k && slip[j] > tiny) {
                        mu[j] = o->mu_k; /* broke loose: kinetic from here */
                        sw = 1;
                    }
                if (!sw)
                    break;
                r->resolves++;
            }
            for (int j = 0; j < nf; j++)
                stuck[j] = slip[j] <= tiny;
            double D = somac__push_dissipation(sys, q, qp, mu);
            r->dissipated[k] = D;
            for (int a = 0; a < N3; a++)
                dq[a] = q[a] - qp[a];
            dq[0] = dq[1] = dq[2] = 0;
            /* largest friction force on one body */
            for (int j = 0; j < nf;) {
                double f = 0;
                int b = sys->fbody[j];
                for (; j < nf && sys->fbody[j] == b; j++)
                    f += ff[j];
                r->max_friction = fmax(r->max_friction, f);
            }
        }
        memset(g, 0, sizeof(double) * (size_t)N3);
        r->energy[k] = somac__push_energy(sys, q, g, NULL);
        r->force[k] = g[0];
        r->proximal[k] = q[0] - q0[0];
        r->distal[k] = q[3 * (n - 1)] - q0[3 * (n - 1)];
        memcpy(r->shape + (size_t)k * N3, q, sizeof(double) * (size_t)N3);
        double fc, ov;
        somac__push_contacts(sys, q, &fc, &ov);
        r->max_contact = fmax(r->max_contact, fc);
        r->max_penetration = fmax(r->max_penetration, ov);
        if (k > 0) {
            /* work in over the increment: F_k ds - (1/2) dq^T K_k dq, the work
             * of the rod force of an energy quadratic over the increment; the
             * balance then checks the equilibrium with friction and that the
             * dissipation is Coulomb's mu N |du| (see somac/push.h) */
            memset(Hs, 0, sizeof(double) * (size_t)N3 * (size_t)N3);
            memset(g, 0, sizeof(double) * (size_t)N3);
            somac__push_energy(sys, q, g, Hs);
            double quad = 0;
            for (int a = 0; a < N3; a++) {
                double da = q[a] - r->shape[(size_t)(k - 1) * N3 + a], row = 0;
                for (int b = 0; b < N3; b++)
                    row += Hs[a * N3 + b] * (q[b] - r->shape[(size_t)(k - 1) * N3 + b]);
                quad += da * row;
            }
            double W = r->force[k] * ds - 0.5 * quad;
            double dE = r->energy[k] - r->energy[k - 1], D = r->dissipated[k];
            double scale = fmax(fabs(W), fmax(fabs(dE), D)) + 1e-9 * r->weight * ds;
            r->energy_error = fmax(r->energy_error, fabs(W - dE - D) / scale);
        }
        double off = 0;
        for (int i = 0; i < n; i++)
            off = fmax(off, fabs(q[3 * i + 1]));
        if (r->buckle_step < 0 && off > o->buckle_offset * sys->diameter) {
            r->buckle_step = k;
            r->buckle_push = r->proximal[k];
            r->buckled = 1;
        }
        r->steps_done = k;
    }
    r->transmission = r->distal[K] / r->proximal[K];
    r->status = SOMAC_OK;
    snprintf(r->msg, sizeof r->msg, "ok");
    rc = SOMAC_OK;
done:
    free(q);
    free(qp);
    free(q0);
    free(dq);
    free(g);
    free(Hs);
    free(sys);
    return rc;
}
