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
#include <stdio.h>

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
    SOMAC_Q_SPRING_RATE, /* N/m; also N/mm */
    SOMAC_Q_PIXEL        /* px (image coordinates) */
} somac_quantity;

const char *somac_quantity_name(somac_quantity q);

/* Parse "40 mT", "2mm", "90 deg", "1.5708" (bare: SI) as quantity q into
 * *value [SI].  On failure returns SOMAC_EINVAL with a one-line message. */
int somac_parse_quantity(const char *text, somac_quantity q, double *value,
                         char *msg, size_t msglen);
/* Every parsed value passes one range check after scaling to SI: |value| at
 * most a plausible limit per quantity (lengths 1e6 m, angles 1e6 rad, moduli
 * 1e15 Pa, spring rates 1e12 N/m, masses 1e9 kg, plain numbers 1e15: "out of
 * range", naming value and limit) and a nonzero |value| at least the
 * smallest normal double ("too small"; an underflow is never "not finite"). */

/* Input echoed into a message: at most SOMAC_SANITIZE_CHARS characters, each
 * non-printable byte (and every byte >= 0x80) as \xNN, a backslash as \\,
 * and "..." when cut.  buf needs SOMAC_SANITIZE_MAX bytes; returns buf. */
#define SOMAC_SANITIZE_CHARS 40
#define SOMAC_SANITIZE_MAX (4 * SOMAC_SANITIZE_CHARS + 4)
const char *somac_sanitize(const char *text, char *buf, size_t n);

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
    double alpha_min;  /* lower bound in design and advancement [rad] [0, the
                          paper's]; forward shapes use -alpha_max */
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

/* Points (y, z) [m] along the catheter's centreline, tip to base: each
 * magnet a straight piece, each spring an arc of per_spring (>= 1) pieces.
 * Returns the number of points (2 (t+1) + t (per_spring - 1)), or -1 if it
 * exceeds max. */
int somac_centerline(const somac *s, const somac_state *st, int per_spring,
                     double (*pts)[2], int max);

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

/* ------------------------------------------------------------------------ */
/* Sensitivity sweeps and efficiency (Section IV-B, IV-C)                    */

/* Shape error of advancement a against the standard shape ref (same N):
 * per length t = 2..N the RMSE over the t+1 magnet positions, then the mean
 * over the lengths [m]. */
double somac_shape_error(const somac_advance *a, const somac_advance *ref);

/* One swept quantity: a real-valued design key (or gamma when key < 0). */
typedef struct somac_axis {
    int key;            /* design key index; -1 for gamma */
    char name[40];      /* "field.strength" or "gamma" */
    double from, to, step; /* [SI] */
    int n;              /* number of values */
} somac_axis;

/* Parse "section.key=FROM:TO:STEP" (units allowed on each number).  FROM must
 * not exceed TO, STEP must be positive, both ends valid for the key. */
int somac_axis_parse(const char *text, somac_axis *ax, char *msg, size_t msglen);
/* Parse a gamma range "FROM:TO:STEP" within 0..180 deg. */
int somac_gamma_axis_parse(const char *text, somac_axis *ax, char *msg, size_t msglen);
double somac_axis_value(const somac_axis *ax, int i);

typedef struct somac_sweep_case {
    double value[2];     /* swept values [SI] */
    double gamma;        /* [rad] */
    double sigma, dmax;  /* pivot errors [m] */
    double shape_error;  /* against the standard shape at the same gamma [m] */
    int status;          /* SOMAC_OK, or why this case has no numbers */
} somac_sweep_case;

typedef struct somac_sweep {
    int naxes;
    somac_axis axis[2];
    somac_axis gamma;
    int segments;
    double kb[SOMAC_MAX_SEGMENTS]; /* held fixed: the base design's */
    int ncases;          /* axis[0].n * axis[1].n * gamma.n, gamma fastest */
    somac_sweep_case *cases;
} somac_sweep;

/* Progress callback: done of total cases (called from one thread at a time). */
typedef void (*somac_progress_fn)(int done, int total, void *user);

/* Sweep naxes (1 or 2) design keys over gamma with the base design's
 * stiffnesses held fixed.  nthreads <= 0: all cores for 1000 cases or more,
 * one thread below (where threads cost more than they save).  The results do
 * not depend on the thread count.  On success *out is allocated; free it with
 * somac_sweep_free().  Cases that fail keep their status; the call fails only
 * when the base design or the standard shapes cannot be computed. */
int somac_sweep_run(somac *base, const somac_axis *axes, int naxes,
                    const somac_axis *gamma, int nthreads, somac_progress_fn progress,
                    void *user, somac_sweep **out);
void somac_sweep_free(somac_sweep *sw);

/* Bending and propulsion efficiency of one advancement (Section IV-C). */
typedef struct somac_efficiency {
    double gamma;                          /* [rad] */
    int lengths;                           /* N - 1 (t = 2..N) */
    double bending[SOMAC_MAX_SEGMENTS];    /* (alpha_t + alpha_t-1) / sum alpha, per t */
    double propulsion[SOMAC_MAX_SEGMENTS]; /* per push t -> t+1 (N - 2 values) */
    double bending_mean, bending_sd;       /* sd with 1/(n-1) */
    double propulsion_mean, propulsion_sd;
    int bending_defined;                   /* 0 when the chain is straight (0/0) */
} somac_efficiency;

int somac_efficiency_of(const somac *s, const somac_advance *a, somac_efficiency *out);

/* The paper's non-optimised comparison [k1, k2, 2 kN, 2 kN, 4 kN, 4 kN]; for
 * other N, springs 3..N take 2 kN for the first half (rounded up), 4 kN after. */
void somac_nonoptimized_stiffness(int N, const double *kb, double *out);

/* ------------------------------------------------------------------------ */
/* CSV tables (units in the header: "gamma [deg]")                            */

typedef struct somac_csv somac_csv; /* opaque; free with somac_csv_free() */

/* Read a comma-separated file: one header row, then data rows; blank lines
 * and lines starting with '#' are skipped; cells are trimmed.  A row with the
 * wrong number of cells is an error naming the line.  Every reader (CSV,
 * measurements, pixels, cameras, catalogue, INI design files) accepts a
 * UTF-8 byte-order mark at the start and refuses a directory, NUL bytes
 * (naming the line) and files larger than its limit: */
#define SOMAC_CSV_MAX_BYTES (256u << 20)  /* CSV tables: 256 MiB */
#define SOMAC_INI_MAX_BYTES (1u << 20)    /* design files and cameras: 1 MiB */
int somac_csv_read(const char *path, somac_csv **out, char *msg, size_t msglen);
void somac_csv_free(somac_csv *c);
int somac_csv_rows(const somac_csv *c);
int somac_csv_cols(const somac_csv *c);
const char *somac_csv_header(const somac_csv *c, int col); /* name without unit */
const char *somac_csv_unit(const somac_csv *c, int col);   /* "" if none */
const char *somac_csv_cell(const somac_csv *c, int row, int col);
int somac_csv_line(const somac_csv *c, int row);           /* file line of a row */
/* Column whose name is name (case-sensitive), or -1. */
int somac_csv_find(const somac_csv *c, const char *name);
/* Cell as quantity q in SI, using the column's header unit; a failure
 * message reads "path:line: column 'name': problem". */
int somac_csv_number(const somac_csv *c, int row, int col, somac_quantity q,
                     double *v, char *msg, size_t msglen);

/* Write the sweep as CSV (one row per case, display units in the header). */
int somac_sweep_write_csv(const somac_sweep *sw, FILE *f);

/* ------------------------------------------------------------------------ */
/* The paper's whole simulation section for one design                       */

typedef struct somac_reproduction {
    somac_stiffness_design design;          /* Table I */
    double kb_nonopt[SOMAC_MAX_SEGMENTS];   /* the non-optimised comparison */
    int ngamma;                             /* gamma = 0, 10, .. deg up to 2 alpha_d */
    somac_advance *advance;                 /* design, per gamma (Fig. 5, 9) */
    somac_advance *advance_nonopt;          /* comparison, per gamma (Fig. 6 g) */
    int *nonopt_status;                     /* per gamma */
    somac_efficiency *eff, *eff_nonopt;     /* per gamma (Fig. 6 h, i) */
    somac_sweep *field_sweep;               /* |B| from 0.875 to 1.125 x design, 11 */
    somac_sweep *distance_sweep;            /* d_p from 0.5 to 1.75 x design, 11 */
    int nshape_t, nshape_theta;             /* Fig. 7: t = 2..N x theta = 30..180 deg */
    double shape_theta[6];
    somac_state *shapes;                    /* [t - 2][theta] */
    int *shape_status;
    double sigma_max, dmax_max;             /* over gamma (Fig. 5) [m] */
    double gamma_sigma_max, gamma_dmax_max; /* where [rad] */
} somac_reproduction;

/* Compute everything (nthreads <= 0: all cores); *out allocated on success,
 * free with somac_reproduction_free(). */
int somac_reproduce(somac *s, int nthreads, somac_progress_fn progress, void *user,
                    somac_reproduction **out);
void somac_reproduction_free(somac_reproduction *r);

/* ------------------------------------------------------------------------ */
/* Helical springs (Section V): Wahl's formulas, checks, search, selection     */

typedef struct somac_spring {
    double wire;   /* wire diameter d [m] */
    double outer;  /* outer diameter D + d [m] */
    double coils;  /* active coils c */
    double E;      /* elastic modulus [Pa] (200 GPa) */
    double nu;     /* Poisson's ratio (0.3); G = E / (2 + 2 nu) */
} somac_spring;

typedef struct somac_spring_props {
    double D;        /* mean coil diameter [m] */
    double G;        /* shear modulus [Pa] */
    double kb;       /* bending stiffness E d^4 / (32 c D) / (1 + E / 2G) [N m/rad] */
    double kc;       /* compression stiffness G d^4 / (8 c D^3) [N/m] */
    double index;    /* spring index D / d */
    double solid;    /* solid height c d [m] */
    int fits;        /* outer diameter <= magnet diameter */
    int solid_ok;    /* solid height < spring length l_s */
    int index_ok;    /* 4 <= D/d <= 16 (a warning only) */
} somac_spring_props;

/* Stainless defaults: E = 200 GPa, nu = 0.3. */
void somac_spring_default(somac_spring *sp);
/* Stiffnesses and checks against design d (may be NULL: no fit checks).
 * SOMAC_EINVAL with a message for a non-positive or non-finite value, or a
 * wire as thick as the coil. */
int somac_spring_eval(const somac_spring *sp, const somac_design *d,
                      somac_spring_props *out, char *msg, size_t msglen);
/* Relative error e_kb = |k_b* - k_b| / k_b of Table II. */
double somac_spring_ekb(double kb_star, double kb);
/* k_b = E D^2 / (2 (2G + E)) k_c and its inverse. */
double somac_spring_kb_from_kc(double kc, double D, double E, double nu);
double somac_spring_kc_from_kb(double kb, double D, double E, double nu);

/* Measured compression stiffness: k_c = m g / mean(dl) over n trials, with
 * the sample standard deviation of m g / dl_i. */
int somac_spring_measure(double mass, double g, const double *dl, int n, double *kc,
                         double *kc_sd, char *msg, size_t msglen);

/* A catalogue of springs (CSV with columns id, wire [mm], outer [mm], coils,
 * and optional stock (default 1) and kc [N/m] (measured; empty = from
 * Wahl's formula); see data/springs_catalog.csv). */
typedef struct somac_catalog_item {
    const char *id;      /* any length, not empty; stored in the items' block */
    somac_spring spring;
    int stock;
    double kc_measured;  /* [N/m], 0 if none */
    double kb;           /* from kc_measured if given, else Wahl [N m/rad] */
    double kc;           /* kc_measured if given, else Wahl [N/m] */
    int line;            /* file line */
} somac_catalog_item;

int somac_catalog_read(const char *path, somac_catalog_item **items, int *n, char *msg,
                       size_t msglen);

/* For each spring position n, the catalogue unit whose k_b is closest to
 * kb[n] in relative error; every stock unit is used at most once, and the
 * total relative error is the least possible (assignment by the Hungarian
 * method).  Units that do not fit design d (outer diameter, solid height) are
 * skipped.  choice[n] is an index into items.  SOMAC_EDESIGN if the
 * catalogue has too few usable units. */
int somac_select_springs(const somac_design *d, const double *kb, int N,
                         const somac_catalog_item *items, int nitems, int *choice,
                         char *msg, size_t msglen);

/* ------------------------------------------------------------------------ */
/* Validation against measured shapes (Section VI-B/C)                       */

enum { SOMAC_EXP_SHAPE = 0, SOMAC_EXP_PIVOT = 1 };

/* One stereo capture: the three base feature points and magnets 1..t+1. */
typedef struct somac_capture {
    int experiment;       /* SOMAC_EXP_SHAPE (angle = theta) or SOMAC_EXP_PIVOT (gamma) */
    double angle;         /* [rad] */
    int t;                /* free segments */
    int trial;
    int line;             /* first file line of the capture */
    double base[3][3];    /* base points 1..3 [m] (measurement frame) */
    double magnet[SOMAC_MAX_SEGMENTS + 1][3]; /* magnets 1..t+1 [m] */
    double reproj[3 + SOMAC_MAX_SEGMENTS + 1]; /* reprojection error [px] (triangulated) */
    /* registration (somac_register) */
    int reference;        /* 1 for its group's reference capture */
    double reg_rmse;      /* base-point RMSE after registration [m] */
    double yz[SOMAC_MAX_SEGMENTS + 1][2]; /* magnets in the model frame [m] */
} somac_capture;

typedef struct somac_measurements {
    int n;
    somac_capture *cap;
    int triangulated;     /* 1 if read from pixels */
} somac_measurements;

/* Read a measurement CSV (see data/example_measurements.csv): columns
 * experiment (theta | gamma), angle, t, trial, point (base1, base2, base3 or
 * the magnet index 1..t+1), and x, y, z with a length unit in the header.
 * With cameras != NULL the file has pixel columns u1, v1, u2, v2 instead and
 * each point is triangulated (cameras: P1 then P2, 3x4 row-major each, in
 * world units of unit metres).  Missing or duplicate points, bad cells:
 * SOMAC_EINVAL with "path:line: ...". */
int somac_measurements_read(const char *path, const double *cameras, double unit,
                            somac_measurements **out, char *msg, size_t msglen);
void somac_measurements_free(somac_measurements *m);
/* Write in the same format (x, y, z in mm). */
int somac_measurements_write(const somac_measurements *m, FILE *f, const char *comment);

/* Read "P1: 12 numbers", "P2: 12 numbers" and "unit: mm" lines. */
int somac_cameras_read(const char *path, double P[24], double *unit, char *msg,
                       size_t msglen);

/* Triangulation of one point seen at uv1 by P1 and uv2 by P2 (3x4
 * row-major): linear (DLT, SVD), then refined by Gauss-Newton on the
 * reprojection error; writes X and the RMS reprojection error [px].
 * SOMAC_EINVAL if X lies behind a camera or the rays meet at under 0.01 deg. */
int somac_triangulate(const double P1[12], const double P2[12], const double uv1[2],
                      const double uv2[2], double X[3], double *reproj);

/* Project every capture onto the plane of its base points, register it
 * rigidly (SVD) onto the base points of its group's reference capture (the
 * shortest length of the same experiment, angle and trial), and express the
 * magnets in the model frame of the reference: origin at the midpoint of base
 * points 2 and 3 (the base magnet), z from base point 1 toward it, y toward
 * base point 2, x normal to the plane (dropped).  rmse: mean registration
 * RMSE over the registered (non-reference) captures [m]. */
int somac_register(somac_measurements *m, double *rmse, char *msg, size_t msglen);

typedef struct somac_stat {
    double mean, sd;      /* sd with 1/(n-1) */
    int n;
} somac_stat;

typedef struct somac_shape_group {
    double theta;
    int t;
    somac_stat error;     /* shape error over trials [m] */
} somac_shape_group;

typedef struct somac_pivot_group {
    double gamma;
    somac_stat sigma, dmax, tip; /* over trials [m] */
} somac_pivot_group;

typedef struct somac_validation {
    double registration_rmse;       /* [m] */
    int nsamples;                   /* shape captures */
    double *sample_error;           /* per shape capture [m] (index into cap, -1 if pivot) */
    somac_stat shape;               /* over all shape samples */
    int ngroups;
    somac_shape_group *groups;
    int npivot;
    somac_pivot_group *pivot;       /* per gamma */
    somac_stat sigma, dmax, tip;    /* over every (gamma, trial) */
    int failed;                     /* captures whose model did not converge */
} somac_validation;

/* Shape errors (RMSE over the t+1 magnets against the forward model at the
 * same theta and t), steering-pivot errors per gamma over trials (eqs. 14,
 * 15 on the measured pivots) and tip errors against the advancement. */
int somac_validate(somac *s, const somac_measurements *m, somac_validation **out);
void somac_validation_free(somac_validation *v);

typedef struct somac_calibration {
    double remanence_scale, remanence_se;
    double stiffness_scale, stiffness_se;
    double theta_offset, theta_offset_se; /* [rad] (0 if not fitted) */
    double correlation;   /* between the two scales: near +-1 means only their
                             ratio is determined by the data */
    double ratio, ratio_se; /* remanence_scale / stiffness_scale (delta method) */
    int remanence_fixed;  /* 1: the data did not determine the two scales apart
                             (the free fit ran to a bound), so the remanence
                             scale was held at 1 and only the ratio fitted */
    int fit_offset;
    double error_before, error_after;     /* mean shape error [m] */
    int iterations;
    int status;
} somac_calibration;

/* Fit a scale on the magnet remanence and one on all spring stiffnesses (and,
 * if fit_offset, a field-angle offset) to the registered shape captures by
 * nonlinear least squares (GSL multifit_nlinear, trust region), with standard
 * errors from the covariance. */
int somac_calibrate(somac *s, const somac_measurements *m, int fit_offset,
                    somac_calibration *out);

/* Synthetic measurements from the model, for tests and examples. */
typedef struct somac_synth_opts {
    int ntheta;  double theta[16];  /* shape trials */
    int ngamma;  double gamma[16];  /* pivot trials */
    int trials;
    double noise;            /* Gaussian noise per coordinate of the magnets [m] */
    double noise_base;       /* ... of the base points [m] */
    double remanence_scale;  /* truth relative to the design */
    double stiffness_scale;
    double theta_offset;     /* [rad] */
    double jitter;           /* per-capture rigid perturbation: rad and m */
    unsigned long seed;
} somac_synth_opts;

void somac_synth_default(somac_synth_opts *o);
int somac_synthesize(somac *s, const somac_synth_opts *o, somac_measurements **out);

#ifdef __cplusplus
}
#endif
#endif /* SOMAC_H */
