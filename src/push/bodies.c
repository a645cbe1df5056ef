/* bodies.c -- the pushed catheter: options, the paper's prototype (Table II)
 * and the bodies, springs, contacts and friction points of somac/push.h. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "model/model_impl.h"
#include "push_impl.h"
#include "somac/spring.h"

void somac_push_default(somac_push_opts *o)
{
    memset(o, 0, sizeof *o);
    o->kind = SOMAC_PUSH_DESIGN;
    o->distance = 15e-3;
    o->steps = 150;
    o->mu_s = 0.6;
    o->mu_k = 0.5;
    o->density = 7500;
    o->gravity = 9.81;
    o->spring_mass = 0;
    o->coil_diameter = 1.25e-3;
    o->ball_diameter = 1e-3;
    o->ball_remanence = 1.42;
    o->nballs = 0;
    o->contact_modulus = 160e9;
    o->contact_poisson = 0.24;
    o->imperfection = 1e-6;
    o->seed = 1;
    o->eps = 1e-9;
    o->buckle_offset = 0.25;
    o->ball_roll = -1;
}

/* Table II of the paper: k_b* [1e-5 N m/rad] and measured k_c* [N/m]. */
void somac_push_table2(somac_design *d, somac_push_opts *o)
{
    static const double kbs[6] = {3.96, 13.69, 18.24, 20.94, 21.54, 23.83};
    static const double kcs[6] = {97.48, 265.93, 419.77, 489.73, 495.63, 548.49};
    d->segments = 6;
    d->n_stiffness = 6;
    o->n_kc = 6;
    for (int n = 0; n < 6; n++) {
        d->stiffness[n] = kbs[n] * 1e-5;
        o->kc[n] = kcs[n];
    }
}

static int bad(char *msg, size_t n, const char *fmt, double v)
{
    if (msg)
        snprintf(msg, n, fmt, v);
    return SOMAC_EINVAL;
}

int somac_push_check(const somac_push_opts *o, char *msg, size_t n)
{
    if (!(o->mu_s >= 0) || !isfinite(o->mu_s))
        return bad(msg, n, "static friction %g must be >= 0 and finite", o->mu_s);
    if (!(o->mu_k >= 0) || !isfinite(o->mu_k))
        return bad(msg, n, "kinetic friction %g must be >= 0 and finite", o->mu_k);
    if (o->mu_k > o->mu_s) {
        if (msg)
            snprintf(msg, n, "kinetic friction %g is above static friction %g", o->mu_k,
                     o->mu_s);
        return SOMAC_EINVAL;
    }
    if (!(o->distance > 0) || !isfinite(o->distance))
        return bad(msg, n, "push distance %g m must be > 0", o->distance);
    if (o->steps < 1 || o->steps > 100000)
        return bad(msg, n, "steps %g must be in 1..100000", o->steps);
    if (o->distance / o->steps > 1e-3)
        return bad(msg, n, "push increment %g mm is above 1 mm: use more steps",
                   o->distance / o->steps * 1e3);
    if (o->kind != SOMAC_PUSH_DESIGN && o->kind != SOMAC_PUSH_BALL)
        return bad(msg, n, "unknown catheter kind %g", o->kind);
    const struct {
        double v;
        const char *what;
        int zero_ok;
    } pos[] = {{o->density, "density %g kg/m^3 must be > 0", 0},
               {o->gravity, "gravity %g m/s^2 must be > 0", 0},
               {o->spring_mass, "spring mass %g kg must be >= 0", 1},
               {o->coil_diameter, "coil diameter %g m must be > 0", 0},
               {o->ball_diameter, "ball diameter %g m must be > 0", 0},
               {o->ball_remanence, "ball remanence %g T must be > 0", 0},
               {o->contact_modulus, "contact modulus %g Pa must be > 0", 0},
               {o->imperfection, "imperfection %g m must be >= 0", 1},
               {o->eps, "friction regularisation %g m must be > 0", 0},
               {o->buckle_offset, "buckling offset %g must be > 0", 0}};
    for (size_t i = 0; i < sizeof pos / sizeof pos[0]; i++)
        if (!isfinite(pos[i].v) || pos[i].v < 0 || (!pos[i].zero_ok && pos[i].v == 0))
            return bad(msg, n, pos[i].what, pos[i].v);
    if (!(o->ball_roll >= -1) || !isfinite(o->ball_roll) || (o->ball_roll < 0 && o->ball_roll != -1))
        return bad(msg, n, "rolling friction %g must be >= 0 (or -1: none)", o->ball_roll);
    if (!(o->contact_poisson >= 0 && o->contact_poisson < 0.5))
        return bad(msg, n, "contact Poisson ratio %g must be in [0, 0.5)", o->contact_poisson);
    for (int i = 0; i < o->n_kc; i++)
        if (!(o->kc[i] > 0) || !isfinite(o->kc[i]))
            return bad(msg, n, "axial stiffness %g N/m must be > 0", o->kc[i]);
    return SOMAC_OK;
}

/* Friction point of body b at offset s with load N. */
static void point(somac__push_sys *sys, int b, double s, double N)
{
    sys->fbody[sys->nf] = b;
    sys->fs[sys->nf] = s;
    sys->fN[sys->nf] = N;
    sys->nf++;
}

int somac__push_build(const somac_design *d, const double *kb, const somac_push_opts *o,
                      somac__push_sys *sys, char *msg, size_t msglen)
{
    int rc = somac_push_check(o, msg, msglen);
    if (rc)
        return rc;
    if (somac_design_check(d, msg, msglen))
        return SOMAC_EINVAL;
    memset(sys, 0, sizeof *sys);
    sys->kind = o->kind;
    sys->eps = o->eps;
    sys->mu_roll = o->kind == SOMAC_PUSH_BALL && o->ball_roll >= 0 ? o->ball_roll : INFINITY;
    double g = o->gravity, rho = o->density;
    if (o->kind == SOMAC_PUSH_DESIGN) {
        int N = d->segments;
        if (!kb)
            return bad(msg, msglen, "a design push needs %g bending stiffnesses", N);
        if (o->n_kc && o->n_kc != N) {
            if (msg)
                snprintf(msg, msglen, "%d axial stiffnesses for %d springs", o->n_kc, N);
            return SOMAC_EINVAL;
        }
        sys->n = N + 1;
        sys->half = d->magnet_length / 2;
        sys->diameter = d->magnet_diameter;
        sys->lr = d->magnet_diameter / 2;
        sys->ls = somac_design_spring_length(d);
        double m = somac_design_dipole_moment(d);
        sys->K = SOMAC__MU0 * m * m / (4 * M_PI);
        for (int j = 0; j < N; j++) {
            int n = N - 1 - j; /* paper's spring n + 1 */
            if (!(kb[n] > 0) || !isfinite(kb[n]))
                return bad(msg, msglen, "bending stiffness %g N m/rad must be > 0", kb[n]);
            sys->kb[j] = kb[n];
            sys->kc[j] = o->n_kc ? o->kc[n]
                                 : somac_spring_kc_from_kb(kb[n], o->coil_diameter, 200e9, 0.3);
        }
        double V = M_PI / 4 * d->magnet_diameter * d->magnet_diameter * d->magnet_length;
        double a = d->magnet_length / (2 * sqrt(3.0)); /* two-point Gauss rule on l_m */
        for (int i = 1; i < sys->n; i++) {
            double W = rho * V * g + o->spring_mass * g * ((i < sys->n - 1) ? 1.0 : 0.5);
            point(sys, i, -a, W / 2);
            point(sys, i, a, W / 2);
        }
    } else {
        double D = o->ball_diameter;
        int nb = o->nballs ? o->nballs : (int)lround(somac_design_total_length(d) / D);
        if (nb < 2 || nb > SOMAC_PUSH_MAX_BODIES) {
            if (msg)
                snprintf(msg, msglen, "%d balls: need 2..%d", nb, SOMAC_PUSH_MAX_BODIES);
            return SOMAC_EINVAL;
        }
        sys->n = nb;
        sys->half = D / 2;
        sys->diameter = D;
        sys->lr = D / 2;
        double V = M_PI / 6 * D * D * D, m = o->ball_remanence * V / SOMAC__MU0;
        sys->K = SOMAC__MU0 * m * m / (4 * M_PI);
        sys->contacts = 1;
        /* Hertz: F = (4/3) E* sqrt(R*) delta^1.5, E* = E / (2 (1 - nu^2)), R* = D / 4 */
        double nu = o->contact_poisson;
        sys->khertz = 4.0 / 3.0 * o->contact_modulus / (2 * (1 - nu * nu)) * sqrt(D / 4);
        for (int i = 1; i < nb; i++)
            point(sys, i, 0, rho * V * g);
    }
    return SOMAC_OK;
}

void somac__push_row(const somac__push_sys *sys, double *q)
{
    double step = sys->kind == SOMAC_PUSH_DESIGN ? 2 * sys->half + sys->ls : sys->diameter;
    for (int i = 0; i < sys->n; i++) {
        q[3 * i] = i * step;
        q[3 * i + 1] = 0;
        q[3 * i + 2] = 0;
    }
}
