/* somac/push.h -- propulsion transmission: a catheter pushed along a
 * frictional substrate (the paper's Discussion, "Comparison of Propulsion
 * Transmission").
 *
 * The catheter lies straight on a horizontal substrate (the x-y plane); a rod
 * in a guide slot drives its proximal body along +x (position driven,
 * direction fixed) by `distance` in `steps` increments, without magnetic
 * actuation.  Every increment is a quasi-static equilibrium with Coulomb
 * friction: the new configuration minimises
 *     E(q) + sum_j mu_j N_j |u_j(q) - u_j(q_prev)|
 * (elastic + magnetic energy plus the dissipation of each friction point j
 * since the previous increment; the incremental, rate-independent form of
 * Coulomb's law).  |.| is regularised as sqrt(|du|^2 + eps^2) - eps with
 * eps = opts.eps (1 nm): a stuck point creeps by at most about eps per
 * increment (15 um over 150 increments at the default), and a test checks
 * that eps/10 gives the same transmission.  Static and kinetic friction:
 * a point that did not slip in the previous increment resists with mu_s;
 * when it slips, the increment is solved again with mu_k for it (it broke
 * loose); a point that stops again resists with mu_s from the next increment.
 *
 * Bodies (planar: centre x, y and axis angle about the vertical):
 *   - SOMAC_PUSH_DESIGN: the design's N+1 cylindrical magnets (rigid, l_m,
 *     d_m) joined by N springs, each a corotational planar beam of free
 *     length l_s: bending 2 k_b (a^2 + a b + b^2) for end rotations a, b
 *     against the chord (so a uniform moment M bends it by M / k_b, the
 *     paper's k_b) and axial (1/2) k_c (L - l_s)^2.
 *   - SOMAC_PUSH_BALL: spheres of ball_diameter touching in a row, each a
 *     point dipole along its axis; Hertz contacts (E = contact_modulus)
 *     between every pair of spheres, frictionless between spheres.
 * A sphere whose moment lies along the chain can also roll sideways about
 * that moment, which leaves the dipoles as they are: ball_roll >= 0 sets
 * that rolling resistance as a friction coefficient across the sphere's axis
 * (an elliptic Coulomb law: mu N along the axis, min(mu, ball_roll) N
 * across).  A SO-MAC magnet cannot roll (its springs are fixed to it).
 * Both: point dipoles interact in all pairs, |m| = B_r V / mu0; weight
 * (density, g; spring_mass per spring shared by its two magnets) is the
 * normal load.  A magnet carries its load on two friction points at
 * +-l_m / (2 sqrt 3) along its axis, a sphere on one at its centre.  The
 * driven body's own friction is taken by the slot and not counted.
 *
 * Index 0 is the proximal (driven) body and nbodies-1 the distal tip, the
 * reverse of the paper's numbering (magnet 1 = tip): spring j of the
 * simulation, between bodies j and j+1, is the paper's spring N - j.
 *
 * Buckling can happen: the initial straight row is offset laterally by a
 * seeded Gaussian imperfection (rms `imperfection`, 1 um), and the
 * stiffness of the straight state under the full sliding friction load is
 * checked (somac_push_stability()).
 *
 * Ownership: somac_push_run() allocates the arrays of its result; free them
 * with somac_push_free().  No global state: calls on distinct results are
 * safe from any thread.
 */
#ifndef SOMAC_PUSH_H
#define SOMAC_PUSH_H

#include <stddef.h>
#include "core.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum { SOMAC_PUSH_DESIGN = 0, SOMAC_PUSH_BALL = 1 } somac_push_kind;

#define SOMAC_PUSH_MAX_BODIES 128

typedef struct somac_push_opts {
    int kind;               /* somac_push_kind [DESIGN] */
    double distance;        /* proximal push [m] [15 mm] */
    int steps;              /* increments [150] */
    double mu_s, mu_k;      /* static and kinetic friction coefficients [0.6, 0.5] */
    double density;         /* magnet / sphere density [kg/m^3] [7500, NdFeB] */
    double gravity;         /* [m/s^2] [9.81] */
    double spring_mass;     /* mass of one spring [kg] [0] */
    /* SOMAC_PUSH_DESIGN: axial stiffness k_c of spring n (paper numbering,
     * n = 1 distal) if n_kc == N; else from k_b by Wahl's ratio with the mean
     * coil diameter coil_diameter */
    int n_kc;
    double kc[SOMAC_MAX_SEGMENTS]; /* [N/m] */
    double coil_diameter;   /* [m] [1.25 mm, the middle of Table II's 1.20-1.35] */
    /* SOMAC_PUSH_BALL */
    double ball_diameter;   /* [m] [1 mm] */
    double ball_remanence;  /* [T] [1.42, N52-like] */
    int nballs;             /* 0: the design's total length / ball_diameter, rounded */
    double contact_modulus; /* Young's modulus of the spheres [Pa] [160 GPa, NdFeB] */
    double contact_poisson; /* [0.24] */
    double ball_roll;       /* friction across a sphere's moment, i.e. rolling
                               about the chain axis, which leaves its dipole in
                               place: coefficient, or -1 for none (sliding,
                               isotropic Coulomb) [-1] */
    /* numerics */
    double imperfection;    /* rms lateral offset of the initial row [m] [1 um] */
    unsigned seed;          /* of the imperfection [1] */
    double eps;             /* friction regularisation [m] [1e-9] */
    double buckle_offset;   /* buckled when a centre leaves the push axis by this
                               fraction of the body diameter [0.25] */
} somac_push_opts;

void somac_push_default(somac_push_opts *o);
/* SOMAC_EINVAL with a one-line message for a negative friction, mu_k > mu_s,
 * a distance <= 0, steps < 1, an increment distance / steps above 1 mm, or
 * a non-positive or non-finite value. */
int somac_push_check(const somac_push_opts *o, char *msg, size_t msglen);

/* The paper's prototype: Table II's k_b* into d (explicit stiffness) and its
 * measured k_c* into o. */
void somac_push_table2(somac_design *d, somac_push_opts *o);

typedef struct somac_push_result {
    int status;          /* SOMAC_OK, or SOMAC_ENOCONV (steps_done < steps) */
    char msg[256];       /* why it stopped */
    int kind;
    int nbodies, steps, steps_done;
    double body_length;  /* l_m or ball diameter [m] */
    double body_diameter; /* d_m or ball diameter [m] */
    double total_length; /* proximal end to distal end, initial [m] */
    double weight;       /* total normal load carried by friction [N] */
    double *proximal;    /* [steps + 1] proximal (driven) displacement [m] */
    double *distal;      /* [steps + 1] distal tip displacement along x [m] */
    double *shape;       /* [(steps + 1) * nbodies * 3] x, y [m], angle [rad] */
    double *force;       /* [steps + 1] rod force along x [N] */
    double *energy;      /* [steps + 1] elastic + magnetic energy [J] */
    double *dissipated;  /* [steps + 1] friction dissipation in increment k [J] */
    double transmission; /* distal / proximal displacement at the end */
    int buckled;         /* a centre left the axis by buckle_offset diameters */
    int buckle_step;     /* first such increment, -1 if none */
    double buckle_push;  /* proximal displacement there [m] */
    double max_contact;  /* largest sphere contact force [N] */
    double max_friction; /* largest friction force on one body [N] */
    double max_penetration; /* largest sphere overlap [m] */
    double energy_error; /* max over increments of |W - dE - D| / max(|W|, |dE|, D):
                            W = F_k ds - (1/2) dq^T K_k dq the rod's work (F_k the
                            rod force at the increment's end, K_k the stiffness of
                            E there), dE the change of E, D = sum mu_j N_j |du_j|
                            the Coulomb dissipation */
    double lambda0;      /* smallest eigenvalue of the straight state's
                            constrained stiffness under the sliding friction
                            load (mu_k), angles scaled by the body radius [N/m] */
    int iterations;      /* Newton iterations, all increments */
    int resolves;        /* increments solved again after a stick-slip switch */
} somac_push_result;

/* Push a catheter of design d (kb: N bending stiffnesses, paper numbering;
 * used for SOMAC_PUSH_DESIGN only, may be NULL for balls).  Fills r and
 * allocates its arrays (free with somac_push_free(), also after a failure).
 * Returns SOMAC_OK, SOMAC_EINVAL (bad options, message in r->msg),
 * SOMAC_ENOMEM, or SOMAC_ENOCONV when an increment did not converge (the
 * increments before it are valid). */
int somac_push_run(const somac_design *d, const double *kb, const somac_push_opts *o,
                   somac_push_result *r);
void somac_push_free(somac_push_result *r);

/* The straight state under the full sliding friction load mu_k (as dead axial
 * loads): smallest eigenvalue of its constrained stiffness [N/m] (angles
 * scaled by the body radius), and if mode != NULL its eigenvector (nbodies *
 * 3, the driven body 0).  Negative: the straight state is unstable, the
 * catheter buckles under friction. */
int somac_push_stability(const somac_design *d, const double *kb, const somac_push_opts *o,
                         double *lambda, double *mode, int *nbodies);
/* The kinetic friction coefficient above which the straight state is
 * unstable (bisection on somac_push_stability(), relative 1e-4), or +inf if
 * it is stable up to mu_max. */
int somac_push_critical_mu(const somac_design *d, const double *kb, const somac_push_opts *o,
                           double mu_max, double *mu_cr);

#ifdef __cplusplus
}
#endif
#endif /* SOMAC_PUSH_H */
