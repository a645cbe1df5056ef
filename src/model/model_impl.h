/* model_impl.h -- private to libsomac: the context and the planar model
 * (magnets, chain kinematics, equilibrium residuals, state filling).
 * Folders above model/ may include it, as may tests/ and bench/. */
#ifndef SOMAC_MODEL_IMPL_H
#define SOMAC_MODEL_IMPL_H

#include <math.h>

#include "somac/core.h"
#include "somac/field.h"
#include "somac/model.h"
#include "util/util_impl.h"

#define SOMAC__MU0 (4e-7 * M_PI) /* vacuum permeability [N/A^2] */

/* context.c: the context behind the opaque somac.  Functions that take a
 * const somac * only read it; those that take somac * may write the status,
 * the error text and the cached kb. */
struct somac {
    somac_design d;
    somac_solver_opts opts;
    /* derived model constants */
    double lm;    /* magnet length [m] */
    double h;     /* lm / 2 [m] */
    double ls;    /* spring length [m] */
    double m;     /* |m| [A m^2] */
    somac_source *src; /* the field source, owned (somac_set_source()); NULL:
                          the uniform field d.field u(theta) of the paper */
    int general;  /* src is set and not uniform: the equilibrium asks it for
                     B and G at every magnet */
    int exact_jac; /* tests: add the dG terms of the gradient-force moments
                      to the Jacobian by central differences (field_eq.c) */
    double Bu;    /* uniform fast path: |B| [T] (d.field, or the strength of
                     a uniform src) */
    double kdip;  /* mu0 |m|^2 / (4 pi) [N m^4] */
    int valid;    /* the design passed somac_design_check() */
    int have_kb;  /* kb[] valid */
    double kb[SOMAC_MAX_SEGMENTS];
    int status;
    char err[256];
};

/* The field a problem or a state sees: a general source, or the uniform
 * fast path (G = 0, B = |B| u(theta)) with |m||B|. */
typedef struct somac__field {
    int general;             /* 0: the uniform fast path; 1: field_eq.c */
    const somac_source *src; /* general: the source, or NULL for the uniform
                                field Bu u(theta) (with gravity) */
    double mB;               /* uniform: |m||B| [N m] */
    double Bu;               /* uniform: |B| [T] */
    double fg[3];            /* constant force on every magnet (gravity) [N] */
} somac__field;
/* The context's field (advancement, shapes, states). */
somac__field somac__field_ctx(const somac *s);
/* The uniform field at d.field: the stiffness design always uses it. */
somac__field somac__field_design(const somac *s);

/* Record an error on the context and return status. */
int somac__fail(somac *s, int status, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
int somac__ok(somac *s);
/* Initialise a context in place (as somac_create(), for stack contexts). */
void somac__init(somac *s, const somac_design *d);

/* magnet.c: point dipoles in 3-D (m, r, B, F in SI). */
void somac__dipole_field(const double m[3], const double r[3], double B[3]);
void somac__dipole_force(const double m1[3], const double m2[3],
                         const double r[3], double F[3]);
/* One spring's trigonometry, computed once per angle and shared by the
 * kinematics and the interaction (one sincos per spring per evaluation). */
typedef struct somac__arc {
    double a, sa, ca;   /* angle, sin, cos */
    double r[2], dr[2]; /* r_d(a) of eq. (1) in (y, z) and d r_d / da [m] */
} somac__arc;
void somac__arc_eval(const somac *s, double a, somac__arc *arc);
void somac__arcs_eval(const somac *s, int n, const double *alpha, somac__arc *arc);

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
    int dense;         /* 1: Newton uses the dense Jacobian (the reference path) */
} somac__problem;

int somac__problem_size(const somac__problem *p);
/* Unpack x into theta and alpha_1..t. */
void somac__unpack(const somac__problem *p, const double *x, double *theta,
                   double *alpha);
/* F (and J row-major n x n if J != NULL); returns 0, or -1 if non-finite. */
int somac__residual(const somac__problem *p, const double *x, double *F, double *J);
/* The Newton matrix of somac__residual() by its terms, for the O(t) step of
 * solve/structured.c.  With m angle unknowns in the torque rows (t, DESIGN
 * t-1), c_i = |m||B| cos(theta - phi_i), e_i = dg_i/dalpha_i - k_b,i and L the
 * all-ones lower triangle, the torque rows times k_b read
 *   (L c) dtheta + (diag(e) - L diag(c) L^T) dalpha = -k_b F,
 * and the extra row (alignment or alpha_1 + alpha_2 = gamma) is
 *   a . dalpha = -F_extra (no theta term).  FORWARD has neither theta nor the
 * extra row. */
typedef struct somac__jparts {
    int m;                    /* angle unknowns of the torque block */
    int bordered;             /* 1: theta column and extra row (DESIGN, ADVANCE) */
    double c[SOMAC__NMAX];    /* |m||B| cos(theta - phi_i) [N m] */
    double e[SOMAC__NMAX];    /* d(t_in + t_eq)/dalpha_i - k_b,i [N m/rad] */
    double kb[SOMAC__NMAX];   /* k_b,i [N m/rad] */
    double a[SOMAC__NMAX];    /* extra row, d/dalpha_1..m [1/rad] */
} somac__jparts;
/* F as somac__residual() (same rounding) and, if jp != NULL, the parts of J.
 * Returns 0, -1 if non-finite, 1 if the problem has no such structure (then
 * use somac__residual()). */
int somac__residual_parts(const somac__problem *p, const double *x, double *F,
                          somac__jparts *jp);
/* What an evaluation of somac__residual_chain() leaves for the state at x
 * (somac__fill_state_chain()), so that a converged solve is not evaluated
 * again: the poses and the interaction torques, with the rounding of
 * somac__chain() and somac__interaction(). */
typedef struct somac__chainout {
    int t;                       /* springs; 0: not filled */
    int ntq;                     /* springs 1..ntq have tin, teq */
    double phi[SOMAC__NMAX];     /* magnet 1..t+1 orientation [rad] */
    double pos[SOMAC__NMAX][2];  /* magnet 1..t+1 centre (y, z) [m] */
    double tin[SOMAC__NMAX];     /* t_in of spring n [N m] */
    double teq[SOMAC__NMAX];     /* t_eq of spring n [N m] */
    somac__arc arc[SOMAC__NMAX]; /* each spring's arc (somac__arc_eval()) */
} somac__chainout;
/* somac__residual_parts() that also fills ch (if not NULL; ch->t = 0 when
 * the problem has no structure).  seed (may be NULL or have t = 0): the
 * evaluation of the stage before (one spring fewer, added at the tip), whose
 * spring k is spring k + 1 here: a spring whose angle is the seed's, bit for
 * bit, takes its arc from there instead of computing the same numbers again
 * (the staged analyses start each stage from the last one's angles). */
int somac__residual_chain(const somac__problem *p, const double *x, double *F,
                          somac__jparts *jp, somac__chainout *ch,
                          const somac__chainout *seed);
/* Bounds of the unknowns. */
void somac__bounds(const somac__problem *p, double *lo, double *hi);
/* Largest |F_i| at x, or +inf when non-finite. */
double somac__residual_norm(const somac__problem *p, const double *x);
/* The field problem p sees (DESIGN: the uniform design field). */
somac__field somac__problem_field(const somac__problem *p);

/* field_eq.c: the torque rows F[0..neq-1] (and J, neq x (t+1), if not NULL)
 * in the general source f->src, from the chain (arc, pos[0..t] and, if not
 * NULL, cos and sin of phi[0..t] as somac__chain_arcs() gives them);
 * loads (may be NULL) gets the per-magnet B, G, forces, torques.  Returns
 * -1 (F set to NaN) when the source rejects a magnet centre. */
int somac__source_rows(const somac *s, const somac__field *f, int t, double theta,
                       const somac__arc *arc, const double *cphi, const double *sphi,
                       const double (*pos)[2], const double *alpha, const double *kb, int neq,
                       double *F, double *J, somac_loads *loads);

/* field_eq.c: whether magnet i (0-based, of magnets 1..t+1 at pos) of a
 * chain in the general source src meets a wire, a winding or a magnet's
 * volume (its bounding ball, radius (d_m/2, l_m/2) scaled by grow); 1 with
 * "magnet N against coil 1's wire at (y, z) mm" in what, else 0.  The
 * residual treats a contact as undefined (grow = 1); a failed solve that
 * stalls against one is named with grow slightly above 1. */
int somac__magnet_contact(const somac *s, const somac_source *src, double theta, int t,
                          const double (*pos)[2], double grow, char *what, size_t len);

/* field_eq.c: st->torque[] of a state in the general source f->src (NaN
 * where the source is undefined). */
void somac__fill_torque_src(const somac *s, const somac__field *f, somac_state *st);

/* state.c: fill a state from theta and alpha (phi, pos, torque, contact). */
void somac__fill_state(const somac *s, const somac__field *f, int t, double theta,
                       const double *alpha, somac_state *st);
/* The same state from the evaluation ch at alpha (ch->t == t; uniform fast
 * path): bit for bit what somac__fill_state() gives, without evaluating the
 * chain again. */
void somac__fill_state_chain(const somac *s, const somac__field *f, int t, double theta,
                             const double *alpha, const somac__chainout *ch,
                             somac_state *st);

#endif
