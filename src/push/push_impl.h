/* push_impl.h -- private to libsomac: the bodies, energies and the
 * incremental frictional solve behind somac/push.h.  Nothing below push/
 * includes it; tests/ and bench/ may. */
#ifndef SOMAC_PUSH_IMPL_H
#define SOMAC_PUSH_IMPL_H

#include "somac/core.h"
#include "somac/push.h"

#define SOMAC__PUSH_NF (2 * SOMAC_PUSH_MAX_BODIES) /* friction points */

/* The pushed system.  q = (x_i, y_i, theta_i) per body, i = 0 proximal. */
typedef struct somac__push_sys {
    int kind;
    int n;              /* bodies */
    double half;        /* body centre to its end along its axis [m] */
    double diameter;    /* body diameter [m] */
    double lr;          /* angle scale (body radius) for the solver [m] */
    double K;           /* mu0 |m|^2 / (4 pi) [N m^4] */
    /* springs (DESIGN): spring j joins bodies j and j+1 */
    double kb[SOMAC_PUSH_MAX_BODIES]; /* [N m/rad] */
    double kc[SOMAC_PUSH_MAX_BODIES]; /* [N/m] */
    double ls;          /* spring free length [m] */
    /* sphere contacts (BALL) */
    int contacts;
    double khertz;      /* F = khertz delta^1.5 [N/m^1.5] */
    /* friction points */
    int nf;
    int fbody[SOMAC__PUSH_NF];
    double fs[SOMAC__PUSH_NF]; /* offset along the body axis [m] */
    double fN[SOMAC__PUSH_NF]; /* normal load [N] */
    double eps;         /* regularisation [m] */
    double mu_roll;     /* friction across a sphere's axis (rolling); +inf: none */
} somac__push_sys;

/* bodies.c: build the system from a design and options; msg on failure. */
int somac__push_build(const somac_design *d, const double *kb, const somac_push_opts *o,
                      somac__push_sys *sys, char *msg, size_t msglen);
/* The straight row at rest spacing (centres on the x axis). */
void somac__push_row(const somac__push_sys *sys, double *q);

/* energy.c: elastic + magnetic energy E(q); adds its gradient to g and its
 * Hessian (3n x 3n row-major) to H when they are not NULL. */
double somac__push_energy(const somac__push_sys *sys, const double *q, double *g, double *H);
/* Regularised dissipation sum_j (sqrt(du_j^T M_j du_j + (c_j eps)^2) - c_j eps),
 * du_j = u_j(q) - u_j(qprev), M_j = c_a^2 along the body axis (at qprev) and
 * c_t^2 across, c_a = mu_j N_j, c_t = min(mu_j, mu_roll) N_j (isotropic
 * Coulomb when mu_roll >= mu_j); adds gradient and Hessian.  slip[j] (if not
 * NULL) receives |du_j| and force[j] the friction force magnitude. */
double somac__push_friction(const somac__push_sys *sys, const double *q, const double *qprev,
                            const double *mu, double *g, double *H, double *slip,
                            double *force);
double somac__push_dissipation(const somac__push_sys *sys, const double *q, const double *qprev,
                               const double *mu);
/* Dead axial loads mu N_j along +x at every friction point (the sliding
 * friction of a straight push), as a potential. */
double somac__push_deadload(const somac__push_sys *sys, const double *q, double mu, double *g,
                            double *H);
/* Friction point j's position. */
void somac__push_point(const somac__push_sys *sys, const double *q, int j, double u[2]);
/* The largest sphere contact force and overlap at q. */
void somac__push_contacts(const somac__push_sys *sys, const double *q, double *fmax,
                          double *overlap);

/* step.c: minimise E + friction (mu != NULL, anchored at qprev) or E + the
 * dead load (mu == NULL, load mu_dead) over the free unknowns (body 0 and,
 * if axial_only, every y and theta held); q in/out.  Returns 0, or -1
 * after max_iter iterations / a failed line search. */
typedef struct somac__push_min {
    const double *qprev;
    const double *mu;
    double mu_dead;
    int axial_only;
    double gtol;        /* force tolerance [N] */
    int max_iter;
    int iterations;     /* out */
} somac__push_min;
int somac__push_minimise(const somac__push_sys *sys, double *q, somac__push_min *m);
/* Smallest eigenvalue (scaled as the solver) of the Hessian of E + dead
 * load at q over the free unknowns, and its eigenvector (3n, body 0 zero). */
int somac__push_min_eig(const somac__push_sys *sys, const double *q, double mu_dead,
                        double *lambda, double *mode);

#endif
