/* somac.h -- public API of libsomac.
 *
 * A planar kinetostatic model of a magnet-spring catheter (Tan et al.,
 * "Stiffness Optimization for Concentrated Bending in Magnetically Actuated
 * Catheters"), its equilibrium solver, the recursive gradient-stiffness design
 * (Section III-C) and steering-pivot advancement (Section IV-A).
 *
 * Conventions (see docs/MODEL.md in the shared specification):
 *   - SI units everywhere: m, T, rad, N m, N m/rad.
 *   - Magnet 1 is the distal tip; spring n joins magnet n and magnet n+1.
 *   - In a state with t free segments, magnets 1..t are free and magnet t+1 is
 *     clamped at the world origin with its axis along +z.
 *   - Motion is in the y-z plane; a direction at angle phi is
 *     (0, -sin phi, cos phi); the field is |B| (0, -sin theta, cos theta).
 *
 * Memory: every result is a plain struct owned by the caller; the library
 * allocates only inside somac_create() and in the fallback solver.  The library
 * never prints, never exits, and keeps the text of its last error on the
 * context (somac_errmsg()).
 */
#ifndef SOMAC_H
#define SOMAC_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define SOMAC_VERSION "0.1.0"

/* Largest number of segments N a design may have.  Results are fixed-size
 * structs so that solves never allocate. */
#define SOMAC_MAX_SEGMENTS 32

/* Status codes: 0 success, negative failure. */
typedef enum {
    SOMAC_OK = 0,
    SOMAC_EINVAL = -1,   /* an argument or design value is invalid */
    SOMAC_ENOCONV = -2,  /* the solver did not reach the tolerance */
    SOMAC_EDESIGN = -3,  /* the design is physically impossible */
    SOMAC_ENOMEM = -4    /* out of memory */
} somac_status;

/* Short name of a status code ("ok", "invalid argument", ...). */
const char *somac_strerror(int status);

/* ------------------------------------------------------------------------ */
/* Design                                                                    */

typedef struct somac_design {
    double remanence;       /* magnet remanence B_r [T] */
    double magnet_diameter; /* magnet diameter d_m [m] */
    double magnet_length;   /* magnet length l_m [m] */
    double bend_radius;     /* spring design bend radius r_d [m] */
    double design_angle;    /* spring design angle alpha_d [rad]; l_s = r_d alpha_d */
    int segments;           /* number of spring segments N (N+1 magnets) */
    double field;           /* field strength |B| [T] */
    double beta;            /* field lead angle beta [rad], in (0, pi/2) */
    double lumen_distance;  /* lumen-centre distance d_p [m] */
    int n_stiffness;        /* 0: k_b from the recursive design; else == segments */
    double stiffness[SOMAC_MAX_SEGMENTS]; /* explicit k_b,n [N m/rad] */
} somac_design;

/* Fill d with the paper's SO-MAC: 1.42 T, 1.5 mm x 2 mm magnets, r_d = 2 mm,
 * alpha_d = 90 deg, N = 6, 40 mT, beta = 20 deg, d_p = 80 mm. */
void somac_design_default(somac_design *d);

/* Check every value of d; on failure returns SOMAC_EINVAL and writes a
 * one-line message naming the offending field into msg (if msg != NULL). */
int somac_design_check(const somac_design *d, char *msg, size_t msglen);

/* Derived quantities. */
double somac_spring_length(const somac_design *d);   /* l_s = r_d alpha_d [m] */
double somac_dipole_moment(const somac_design *d);   /* |m| = B_r V / mu0 [A m^2] */
double somac_total_length(const somac_design *d);    /* N l_s + (N+1) l_m [m] */

/* ------------------------------------------------------------------------ */
/* Units and design files (units only at the edges)                          */

typedef enum {
    SOMAC_Q_NUMBER = 0,  /* dimensionless */
    SOMAC_Q_LENGTH,      /* m; also cm, mm, um */
    SOMAC_Q_FIELD,       /* T; also mT, uT, G */
    SOMAC_Q_ANGLE,       /* rad; also mrad, deg */
    SOMAC_Q_STIFFNESS,   /* N m/rad; also mN m/rad, uN m/rad, N mm/rad */
    SOMAC_Q_MASS,        /* kg; also g, mg */
    SOMAC_Q_MODULUS,     /* Pa; also kPa, MPa, GPa */
    SOMAC_Q_SPRING_RATE  /* N/m; also N/mm */
} somac_quantity;

const char *somac_quantity_name(somac_quantity q);

/* Parse "40 mT", "2mm", "90 deg", "1.5708" (bare: SI) as quantity q into
 * *value [SI].  On failure returns SOMAC_EINVAL with a one-line message. */
int somac_parse_quantity(const char *text, somac_quantity q, double *value,
                         char *msg, size_t msglen);

/* Apply the INI design file at path onto d (sections [magnet], [spring],
 * [field], [lumen]).  Either every key is applied or d is left unchanged; a
 * failure message reads "path:line: section.key: problem". */
int somac_design_load(somac_design *d, const char *path, char *msg, size_t msglen);

/* Apply one "section.key=value" assignment onto d (all or nothing). */
int somac_design_set(somac_design *d, const char *assignment, char *msg,
                     size_t msglen);

/* ------------------------------------------------------------------------ */
/* Context                                                                   */

typedef struct somac somac;  /* opaque */

/* Solver options, with defaults from somac_solver_default(). */
typedef struct somac_solver_opts {
    double ftol;       /* converged when max |F_i| <= ftol (F in rad) [1e-12] */
    int max_iter;      /* Newton iterations per solve [60] */
    double alpha_max;  /* upper bound on every spring angle [rad] [pi] */
    int fallback;      /* 1: GSL hybridsj / continuation after a failed Newton [1] */
} somac_solver_opts;

void somac_solver_default(somac_solver_opts *o);

/* Create a context for design d (copied).  Returns NULL only when out of
 * memory; check somac_status_of() for a rejected design.  Free with
 * somac_free(). */
somac *somac_create(const somac_design *d);
void somac_free(somac *s);

/* Status of the last operation and its one-line explanation. */
int somac_status_of(const somac *s);
const char *somac_errmsg(const somac *s);

const somac_design *somac_get_design(const somac *s);
void somac_set_solver(somac *s, const somac_solver_opts *o);

/* The bending stiffnesses used by analyses: the explicit list of the design
 * if it has one, otherwise those of the recursive design (computed on first
 * use).  Writes N values into kb. */
int somac_stiffness(somac *s, double kb[SOMAC_MAX_SEGMENTS]);

/* ------------------------------------------------------------------------ */
/* Results                                                                   */

/* How a solve was reached. */
typedef enum {
    SOMAC_METHOD_NONE = 0,
    SOMAC_METHOD_DIRECT,       /* closed form, no iteration */
    SOMAC_METHOD_NEWTON,       /* damped Newton with analytic Jacobian */
    SOMAC_METHOD_HYBRID,       /* GSL hybridsj fallback */
    SOMAC_METHOD_CONTINUATION  /* continuation from a solved neighbour */
} somac_method;

const char *somac_method_name(int method);

typedef struct somac_stats {
    int status;        /* SOMAC_OK or SOMAC_ENOCONV */
    int method;        /* somac_method */
    int iterations;    /* Newton (or hybrid) iterations */
    int evaluations;   /* residual evaluations */
    double residual;   /* max |F_i| re-evaluated at the returned point [rad] */
} somac_stats;

/* One equilibrium state with t free segments. */
typedef struct somac_state {
    int t;                                 /* free segments */
    double theta;                          /* field direction [rad] */
    double alpha[SOMAC_MAX_SEGMENTS];      /* alpha_1..alpha_t [rad] */
    double phi[SOMAC_MAX_SEGMENTS + 1];    /* magnet 1..t+1 orientation [rad] */
    double pos[SOMAC_MAX_SEGMENTS + 1][2]; /* magnet 1..t+1 centre (y, z) [m] */
    double torque[SOMAC_MAX_SEGMENTS];     /* spring torques T_n (x) [N m] */
    int snaps;                             /* forward solve: snap-through jumps
                                              on the way from theta = 0 */
    somac_stats stats;
} somac_state;

/* Recursive stiffness design (Section III-C). */
typedef struct somac_stiffness_design {
    int segments;                          /* N */
    double kb[SOMAC_MAX_SEGMENTS];         /* k_b,1..k_b,N [N m/rad] */
    double target[2];                      /* lumen centre p_t (y, z) [m] */
    somac_state step[SOMAC_MAX_SEGMENTS];  /* step n = 2..N at index n-2 */
    int status;
} somac_stiffness_design;

/* Steering-pivot advancement toward gamma (Section IV-A). */
typedef struct somac_advance {
    double gamma;                          /* target direction [rad] */
    int segments;                          /* N; states t = 2..N */
    double target[2];                      /* lumen centre p_t (y, z) [m] */
    somac_state state[SOMAC_MAX_SEGMENTS]; /* t = 2..N at index t-2 */
    double pivot[SOMAC_MAX_SEGMENTS][2];   /* magnet t in state t [m] */
    double sigma;                          /* RMS pivot deviation, eq. (14) [m] */
    double dmax;                           /* max pivot distance, eq. (15) [m] */
    int status;
} somac_advance;

/* ------------------------------------------------------------------------ */
/* Model (eqs. 1-8)                                                          */

/* Pose of magnet n in the frame of magnet n+1 for bending angle a (eq. 1):
 * writes (y, z) [m].  Straight limit (0, l_m + l_s) at a = 0. */
void somac_segment_offset(const somac *s, double a, double yz[2]);

/* Neighbour interaction on magnet n at bending angle a: x-components of the
 * dipole torque t_in,n and the equivalent torque t_eq,n of the dipole force
 * (eq. 7) [N m]. */
void somac_interaction(const somac *s, double a, double *t_in, double *t_eq);

/* Fill st->phi, st->pos and st->torque for t free segments, field direction
 * theta and angles alpha[0..t-1] (magnet t+1 clamped at the origin). */
int somac_state_eval(somac *s, int t, double theta, const double *alpha,
                     somac_state *st);

/* Equilibrium residuals F_n = T_n / k_b,n - alpha_n (eq. 8 with the sign of
 * Hooke's law, scaled by 1/k_b,n so that F is in rad) and the analytic Jacobian dF_n/d(theta,
 * alpha_1..alpha_t), row-major t x (t+1).  kb has t entries.  J may be NULL. */
int somac_equilibrium(const somac *s, int t, double theta, const double *alpha,
                      const double *kb, double *F, double *J);

/* ------------------------------------------------------------------------ */
/* Analyses                                                                  */

/* Forward solve: the spring angles for field direction theta with t free
 * segments (1..N), reached by rotating the field from 0 to theta
 * (continuation).  A negative theta bends the other way. */
int somac_shape(somac *s, double theta, int t, somac_state *out);

/* Recursive stiffness design for the context's design. */
int somac_design_stiffness(somac *s, somac_stiffness_design *out);

/* Steering-pivot advancement toward gamma in [0, pi] with the context's
 * stiffnesses (somac_stiffness()). */
int somac_advance_gamma(somac *s, double gamma, somac_advance *out);

/* Pivot statistics of eqs. (14)-(15) over n positions (n >= 2). */
void somac_pivot_errors(int n, const double (*p)[2], double *sigma, double *dmax);

#ifdef __cplusplus
}
#endif
#endif /* SOMAC_H */
