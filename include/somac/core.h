/* somac/core.h -- status codes, the design, the context, solver options and the
 * results every analysis returns (stats, state).
 *
 * Ownership: somac_create() allocates a context; the caller frees it with
 * somac_free().  Every other type here is a plain fixed-size struct owned by
 * the caller and filled in place.
 *
 * Threads: a context records the status and the error text of the last call
 * that takes `somac *`, and somac_kb() caches k_b on it, so such calls
 * on one context must not overlap.  Calls that take `const somac *` only read
 * the context: several threads may make them on one context as long as no
 * thread makes a `somac *` call on it at the same time.  Different contexts
 * are independent.  somac_create() switches GSL's error handler off, a
 * process-wide GSL setting: create the first context before starting threads.
 *
 * Errors: one convention for the whole API (every somac/ header).
 *   1. Every call that can fail returns an int from somac_status: SOMAC_OK (0)
 *      or a negative code.  The field layer's SOMAC_FIELD_* (somac/field.h,
 *      which is usable without this header) are the same numbers.  A call
 *      that returns a count returns it (>= 0) or a negative code
 *      (somac_centreline(), somac_lumen_detect(), somac_field_line()).
 *   2. The one-line reason goes to the object the call is about:
 *      - a call on a context (`somac *s`) records the status and the reason
 *        on s: somac_status_of(s), somac_errmsg(s), valid until the next
 *        call that takes `somac *`; a success sets SOMAC_OK;
 *      - a call on a tolerance study records them on the study
 *        (somac_tol_status(), somac_tol_errmsg()); a push on its result
 *        (somac_push_result.msg);
 *      - every other call that can fail takes `char *msg, size_t msglen` as
 *        its last two parameters and writes the reason there on failure,
 *        NUL-terminated and cut to msglen; msg may be NULL (or msglen 0).
 *      The few numerical calls with neither (somac_source_eval(),
 *      somac_triangulate(), somac_efficiency_of(), somac_push_stability(),
 *      the writers to a FILE *) fail only as their comment says: an
 *      argument outside its domain (SOMAC_EINVAL) or a failed write.
 *   3. Calls that cannot fail return their value: names, counts, derived
 *      quantities, a lookup's index or -1 when not found (somac_key_index(),
 *      somac_csv_find()), a test's 1 or 0.
 *   4. Every call that allocates names its free function in its header
 *      (somac_free(), somac_source_free(), somac_csv_free(),
 *      somac_catalogue_free(), somac_spring_candidates_free(), ...); each
 *      free accepts NULL.  Nothing the library returns is freed with free().
 * The library never prints and never exits.
 */
#ifndef SOMAC_CORE_H
#define SOMAC_CORE_H

#include <stddef.h>

#include "field.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SOMAC_VERSION "0.1.0"

/* Largest number of segments N a design may have.  Results are fixed-size
 * structs so that the caller owns them and a solve needs no allocation. */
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

/* The field source of a design ([source] in design files; MODEL.md,
 * "Non-uniform fields").  kind 0 (uniform, every other member unused) is
 * the paper's field; lengths [m], remanence [T]. */
typedef enum {
    SOMAC_SOURCE_UNIFORM = 0, /* design.field u(theta) */
    SOMAC_SOURCE_COILS = 1,   /* a coil pair turned about centre by theta */
    SOMAC_SOURCE_MAGNET = 2,  /* an EPM above the plane, axis -u(theta) */
    SOMAC_SOURCE_SYSTEM = 3   /* fixed coils [coil1].. whose currents make
                                 field.strength u(theta) at the aim */
} somac_source_kind;

#define SOMAC_SPEC_MAX_COILS 8 /* [coil1] .. [coil8] */
typedef struct somac_coil_spec {
    double centre[3];  /* [m] */
    double axis[3];    /* any length > 0 [-] */
    double radius;     /* one-layer loop radius [m]; 0: no such coil */
    double turns;      /* [-] (0: 1) */
    double current;    /* bound |I| <= current [A] */
} somac_coil_spec;

typedef struct somac_source_spec {
    int kind;            /* somac_source_kind */
    double radius;       /* coils: loop radius [m] */
    double separation;   /* coils: centre to centre [m] */
    double centre[2];    /* coils: the pair's centre (y, z) [m] */
    double remanence;    /* magnet: B_r [T] */
    double diameter;     /* magnet [m] */
    double length;       /* magnet [m] */
    double height;       /* magnet: centre above the bending plane [m] */
    int aim_tip;         /* magnet: 1 the magnet follows magnet 1 (the tip) */
    double aim[2];       /* magnet, aim_tip = 0: fixed aim (y, z) [m] */
    int dipole;          /* magnet: 1 point dipole, 0 exact cylinder */
    /* system: the coils (radius 0 ends the list), the aim (aim[]) and the
       weight [m] of a commanded zero gradient at the aim (0: field only) */
    somac_coil_spec coil[SOMAC_SPEC_MAX_COILS];
    double gradient_weight;
} somac_source_spec;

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
    double magnet_density;    /* magnet density [kg/m^3] (gravity); 0: none */
    double gravity;           /* |g| [m/s^2]; 0: no gravity */
    double gravity_direction; /* in-plane direction of g, an angle about +x
                                 as every angle (0: +z; the model's world
                                 frame is the clamp's) [rad] */
    somac_source_spec source; /* the field source (zero: the uniform field);
                                 somac_create() builds it on the context */
} somac_design;

/* Fill d with the paper's SO-MAC: 1.42 T, 1.5 mm x 2 mm magnets, r_d = 2 mm,
 * alpha_d = 90 deg, N = 6, 40 mT, beta = 20 deg, d_p = 80 mm. */
void somac_design_default(somac_design *d);

/* Check every value of d; on failure returns SOMAC_EINVAL and writes a
 * one-line message naming the offending field into msg (if msg != NULL). */
int somac_design_check(const somac_design *d, char *msg, size_t msglen);

/* Derived quantities. */
double somac_design_spring_length(const somac_design *d); /* l_s = r_d alpha_d [m] */
double somac_design_dipole_moment(const somac_design *d); /* |m| = B_r V / mu0 [A m^2] */
double somac_design_total_length(const somac_design *d);  /* N l_s + (N+1) l_m [m] */
/* The design's largest steering angle gamma_max = 2 alpha_d (the tip's two
 * springs each at alpha_d, Section III-C), capped at pi [rad].  Analyses
 * default to gamma = 0..gamma_max. */
double somac_design_gamma_max(const somac_design *d);
/* 1 if d is the paper's design (somac_design_default(), field and springs
 * unchanged), so reports may set the paper's numbers beside it. */
int somac_design_is_paper(const somac_design *d);

/* ------------------------------------------------------------------------ */
/* Context                                                                   */

typedef struct somac somac;  /* opaque */

/* Solver options, with defaults from somac_solver_default(). */
typedef struct somac_solver_opts {
    double ftol;       /* converged when max |F_i| <= ftol (F in rad) [1e-12] */
    int max_iter;      /* Newton iterations per solve [60] */
    double alpha_max;  /* upper bound on every spring angle [rad] [pi] */
    double alpha_min;  /* lower bound in design and advancement [rad] [0, the
                          paper's]; forward shapes use -alpha_max */
    int fallback;      /* 1: GSL hybridsj / continuation after a failed Newton [1] */
} somac_solver_opts;

void somac_solver_default(somac_solver_opts *o);

/* Create a context for design d (copied).  Allocates; returns NULL only
 * when out of memory; check somac_status_of() for a rejected design.  Free
 * with somac_free() (NULL is allowed). */
somac *somac_create(const somac_design *d);
void somac_free(somac *s);

/* Status of the last operation on s and its one-line explanation (a string
 * owned by s, valid until the next call that takes `somac *`). */
int somac_status_of(const somac *s);
const char *somac_errmsg(const somac *s);

const somac_design *somac_get_design(const somac *s);
void somac_set_solver(somac *s, const somac_solver_opts *o);

/* The field source of the context.  By default (src NULL) the context uses
 * the paper's uniform field design.field u(theta).  somac_set_source() takes
 * ownership of src (freed by the next somac_set_source() or by somac_free();
 * NULL returns to the default).  The source steers advancement, forward
 * shapes and states (the equilibrium asks it for B and G at every magnet
 * centre); the stiffness design (k_b, Table I) always stays the uniform
 * design at design.field.  A uniform source takes the same fast path as
 * the default, bit for bit.  somac_get_source() gives the context's source
 * (NULL: the default), still owned by the context. */
void somac_set_source(somac *s, somac_source *src);
/* Build the source a design names (a coil pair whose |B(centre)| is
 * strength [T], an EPM, or the uniform field strength u(theta)).
 * somac_create() does this for design.source; the caller owns *out. */
int somac_source_from_spec(const somac_source_spec *sp, double strength, somac_source **out,
                           char *msg, size_t msglen);
const somac_source *somac_get_source(const somac *s);

/* Cached accessor: k_b [N m/rad], the bending stiffnesses used by analyses:
 * the explicit list of the design if it has one, otherwise those of the
 * recursive design (somac_stiffness_design_of(), run on first use and cached
 * on s).  Writes N values into kb. */
int somac_kb(somac *s, double kb[SOMAC_MAX_SEGMENTS]);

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
    int bound;         /* > 0: a root was found with unknown bound-1 outside its
                          bounds (the fallback is unbounded); 0 otherwise */
    double bound_value; /* that unknown's value [rad] */
} somac_stats;

/* One equilibrium state with t free segments. */
typedef struct somac_state {
    int t;                                 /* free segments */
    double theta;                          /* field direction [rad]; a solved
                                              theta (design, advancement) lies
                                              in [-pi/2, 3pi/2), i.e. [-90, 270)
                                              deg: see somac_wrap_theta() */
    double alpha[SOMAC_MAX_SEGMENTS];      /* alpha_1..alpha_t [rad] */
    double phi[SOMAC_MAX_SEGMENTS + 1];    /* magnet 1..t+1 orientation [rad] */
    double pos[SOMAC_MAX_SEGMENTS + 1][2]; /* magnet 1..t+1 centre (y, z) [m] */
    double torque[SOMAC_MAX_SEGMENTS];     /* spring torques T_n (x) [N m] */
    int snaps;                             /* forward solve: snap-through jumps
                                              on the way from theta = 0 */
    int contact[2];                        /* magnets (1-based) that overlap --
                                              two non-adjacent centres closer than
                                              min(d_m, l_m) -- or {0, 0}; the model
                                              has no contact, so such a state is
                                              not physical */
    somac_stats stats;
} somac_state;

/* theta moved by whole turns into [-pi/2, 3pi/2) ([-90, 270) deg), the one
 * range of every theta the library solves for: it holds the paper's design
 * theta* = 200 deg and the small advancement angles as printed, and the
 * model sees theta only through sin and cos.  Steep leads (beta near 90 deg)
 * can turn the field past 270 deg in later steps: those are reported a turn
 * lower (322 deg as -38 deg). */
double somac_wrap_theta(double theta);

#ifdef __cplusplus
}
#endif
#endif /* SOMAC_CORE_H */
