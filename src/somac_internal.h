/* somac_internal.h -- private declarations shared by the library sources. */
#ifndef SOMAC_INTERNAL_H
#define SOMAC_INTERNAL_H

#include <math.h>

#include "somac.h"

#define SOMAC__MU0 (4e-7 * M_PI) /* vacuum permeability [N/A^2] */
#define SOMAC__NMAX (SOMAC_MAX_SEGMENTS + 1) /* largest unknown count */
#define SOMAC__DELTA 1e-4 /* paper's delta: small start angle [rad] */

struct somac {
    somac_design d;
    somac_solver_opts opts;
    /* derived model constants */
    double lm;    /* magnet length [m] */
    double h;     /* lm / 2 [m] */
    double ls;    /* spring length [m] */
    double m;     /* |m| [A m^2] */
    double mB;    /* |m| |B| [N m] */
    double kdip;  /* mu0 |m|^2 / (4 pi) [N m^4] */
    int valid;    /* the design passed somac_design_check() */
    int have_kb;  /* kb[] valid */
    double kb[SOMAC_MAX_SEGMENTS];
    int status;
    char err[256];
};

/* Record an error on the context and return status. */
int somac__fail(somac *s, int status, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
int somac__ok(somac *s);
/* Initialise a context in place (as somac_create(), for stack contexts). */
void somac__init(somac *s, const somac_design *d);

/* units.c: the range check of somac_parse_quantity() on an SI value v
 * (text, sanitised, names it in the message). */
int somac__check_magnitude(double v, somac_quantity q, const char *text, char *msg, size_t n);

/* csv.c: a whole text file into *buf (NUL-terminated, free()), for every
 * reader: refuses a directory ("is a directory"), a file over max bytes and
 * any NUL byte (naming path:line), and skips a UTF-8 byte-order mark.  what
 * names the file in messages ("design file"), or NULL. */
int somac__text_read(const char *path, const char *what, size_t max, char **buf,
                     size_t *len, char *msg, size_t n);
/* The next line of a buffer from somac__text_read() (its '\n' removed), or
 * NULL at the end; *cursor advances. */
char *somac__text_line(char **cursor);

/* measure.c: captures (or groups of them) by key, in O(1): open addressing.
 * Fields a use does not key on are set to 0. */
typedef struct somac__ckey {
    int experiment;
    double angle; /* [rad] */
    int t, trial;
} somac__ckey;
typedef struct somac__index {
    size_t mask;
    somac__ckey *key;
    int *val; /* -1: empty slot */
} somac__index;
/* Room for n keys; SOMAC_ENOMEM (and *ix freed) on failure. */
int somac__index_init(somac__index *ix, int n);
void somac__index_free(somac__index *ix);
/* The value stored for k, or: if absent, -1 when insert < 0, else insert
 * (stored for k).  At most n distinct keys. */
int somac__index_get(somac__index *ix, const somac__ckey *k, int insert);

/* design.c: the design keys, shared by validation and the file reader. */
typedef enum { SOMAC__KEY_REAL, SOMAC__KEY_COUNT, SOMAC__KEY_LIST } somac__keytype;
typedef struct somac__key {
    const char *section, *name;
    somac__keytype type;
    somac_quantity q;
    size_t offset;      /* in somac_design */
    double lo, hi;      /* valid range (lo, hi], or (lo, hi) if hi_open [SI] */
    int hi_open;
    const char *unit;   /* unit for messages */
    double scale;       /* SI -> unit */
} somac__key;
extern const somac__key somac__keys[];
extern const int somac__nkeys;
/* Index of the key section.name, or -1. */
int somac__key_find(const char *section, const char *name);
/* Parse text into d for key k (range-checked, d changed only on success). */
int somac__key_set(somac_design *d, int k, const char *text, char *msg, size_t n);
/* As somac_design_check(), also giving the index of the offending key. */
int somac__design_check(const somac_design *d, int *key, char *msg, size_t n);

/* magnet.c: point dipoles in 3-D (m, r, B, F in SI). */
void somac__dipole_field(const double m[3], const double r[3], double B[3]);
void somac__dipole_force(const double m1[3], const double m2[3],
                         const double r[3], double F[3]);
void somac__cross(const double a[3], const double b[3], double c[3]);
/* One spring's trigonometry, computed once per angle and shared by the
 * kinematics and the interaction (one sincos per spring per evaluation). */
typedef struct somac__arc {
    double a, sa, ca;   /* angle, sin, cos */
    double r[2], dr[2]; /* r_d(a) of eq. (1) in (y, z) and d r_d / da [m] */
} somac__arc;
void somac__arc_eval(const somac *s, double a, somac__arc *arc);

/* Interaction torque g(a) = t_in + t_eq (x) on magnet n and dg/da. */
void somac__interaction(const somac *s, double a, double *t_in, double *t_eq,
                        double *dg);
void somac__interaction_arc(const somac *s, const somac__arc *arc, double *t_in,
                            double *t_eq, double *dg);

/* chain.c */
/* r_d(a) of eq. (1) in the y-z plane and its derivative. */
void somac__offset(const somac *s, double a, double r[2], double dr[2]);
/* Orientation phi[0..t] (with cos and sin if cphi != NULL) and centres
 * pos[0..t] of magnets 1..t+1 from the arcs of springs 1..t; if dp1 is not
 * NULL, dp1[k] = d p_1 / d alpha_{k+1}. */
void somac__chain_arcs(int t, const somac__arc *arc, double *phi, double *cphi,
                       double *sphi, double (*pos)[2], double (*dp1)[2]);
void somac__chain(const somac *s, int t, const double *alpha, double *phi,
                  double (*pos)[2], double (*dp1)[2]);

/* equilibrium.c: the square systems solved by the analyses. */
typedef enum {
    SOMAC__FORWARD, /* x = alpha_1..t; F = R_1..R_t (theta fixed) */
    SOMAC__DESIGN,  /* x = theta, alpha_1..t-1 (alpha_t fixed); F = R_1..R_t-1, R_align */
    SOMAC__ADVANCE  /* x = theta, alpha_1..t; F = R_1..R_t, then alpha_1+alpha_2-gamma
                       (t = 2) or R_align (t >= 3) */
} somac__kind;

typedef struct somac__problem {
    const somac *s;
    somac__kind kind;
    int t;
    const double *kb;  /* k_b,1..k_b,t (DESIGN: first t-1 used) */
    double theta;      /* FORWARD */
    double alpha_fix;  /* DESIGN: alpha_t */
    double gamma;      /* ADVANCE, t = 2 */
    double target[2];  /* DESIGN, ADVANCE t >= 3: lumen centre p_t */
} somac__problem;

int somac__problem_size(const somac__problem *p);
/* Unpack x into theta and alpha_1..t. */
void somac__unpack(const somac__problem *p, const double *x, double *theta,
                   double *alpha);
/* F (and J row-major n x n if J != NULL); returns 0, or -1 if non-finite. */
int somac__residual(const somac__problem *p, const double *x, double *F, double *J);
/* Bounds of the unknowns. */
void somac__bounds(const somac__problem *p, double *lo, double *hi);

/* solve.c: damped, bounded Newton with fallback; x in/out. */
int somac__solve(const somac__problem *p, double *x, somac_stats *st);
/* A dx = -F by partial pivoting (A overwritten); -1 if singular. */
int somac__dense_solve(int n, double *A, const double *F, double *dx);
/* Newton only (no fallback), verified. */
int somac__solve_local(const somac__problem *p, double *x, somac_stats *st);
/* Pseudo-transient continuation to a stable equilibrium (FORWARD), verified. */
int somac__relax(const somac__problem *p, double *x, somac_stats *st);
/* Largest |F_i| at x, or +inf when non-finite. */
double somac__residual_norm(const somac__problem *p, const double *x);

/* Solve p from x (somac__solve) and, on success, fill st with the state. */
int somac__solve_state(const somac__problem *p, double *x, somac_state *st);
/* Record why stage `what` of problem p failed: no convergence, or a root
 * whose angle lies outside the bounds.  Returns the status. */
int somac__stage_fail(somac *s, const somac__problem *p, const somac_stats *st,
                      const char *what);
/* SOMAC_EDESIGN if the field is too weak to steer (the field torque |m||B|
 * under 1 % of the neighbouring magnets' mutual torque; see equilibrium.c). */
int somac__check_field(somac *s);
/* SOMAC_EDESIGN (after somac__check_field()) if the lumen centre lies within the catheter's advance, where
 * the tip would reach it before the last state. */
int somac__check_reach(somac *s);
/* The lumen centre d_p ahead of magnet 1 along z_1 (eq. 12). */
void somac__lumen_target(const somac *s, const somac_state *st, double target[2]);

/* Fill a state from theta and alpha (phi, pos, torque). */
void somac__fill_state(const somac *s, int t, double theta, const double *alpha,
                       somac_state *st);

#endif
