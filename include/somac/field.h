/* somac/field.h -- field sources: B and its gradient at any point, for a
 * commanded field direction theta (the "field seam" of the model).
 *
 * World frame (as in the model): x points out of the bending plane, the
 * catheter bends in the y-z plane, every angle is a rotation about +x and a
 * commanded direction is u(theta) = (0, -sin theta, cos theta).  SI units:
 * m, T, T/m, A, rad.
 *
 * A source is an opaque object made by one of the constructors below and
 * freed by somac_source_free().  Sources are an extension point: each kind
 * is a small table of functions (name, eval, free; src/field/field_impl.h),
 * so a new kind is a new file that fills the table.
 *
 * Every gradient is analytic (loops: complete elliptic integrals through
 * Bulirsch's cel; cylinders: Derby & Olbert's field and the end loops'
 * fields; dipoles: closed form); tests/test_field.c checks each against
 * central differences of B.
 *
 * Evaluation never allocates and never writes to the source: any number of
 * threads may evaluate the same const source at once.  Constructors copy
 * every array they are given (the caller keeps ownership of its inputs),
 * except somac_source_sum(), which takes ownership of its parts.
 *
 * Errors: every call returns a status, 0 (SOMAC_FIELD_OK) or negative.  The
 * values equal those of somac_status in <somac.h> (so somac_strerror() names
 * them); this header keeps its own enum so that it depends on standard
 * headers only and <somac.h> can include it as an umbrella without a loop.
 * Calls that can reject input take (char *msg, size_t msglen): on failure a
 * one-line message naming the problem is written there (msg may be NULL).
 * The message is never kept on the source, because evaluation must not
 * write to a shared object.
 */
#ifndef SOMAC_FIELD_H
#define SOMAC_FIELD_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    SOMAC_FIELD_OK = 0,
    SOMAC_FIELD_EINVAL = -1, /* an argument, or the evaluation point, is invalid */
    SOMAC_FIELD_ENOCONV = -2,/* an iteration (fit, root) did not converge */
    SOMAC_FIELD_ENOMEM = -4  /* out of memory */
} somac_field_status;

/* Vacuum permeability used throughout [T m/A] (the classical 4 pi 1e-7). */
#define SOMAC_MU0 (4e-7 * 3.14159265358979323846)

/* Most coils a coil system may have (evaluation uses fixed-size buffers). */
#define SOMAC_FIELD_MAX_COILS 32

typedef struct somac_source somac_source; /* opaque */

/* Everything one evaluation gives. */
typedef struct somac_field_value {
    double B[3];          /* field [T] */
    double G[3][3];       /* gradient, G[i][j] = dB_i/dp_j [T/m] */
    double dB_dtheta[3];  /* dB/dtheta at fixed p and tip [T/rad] */
    double dB_dtip[3][3]; /* dB_i/dtip_j at fixed p and theta [T/m] */
} somac_field_value;

/* How a source depends on the tip position passed to the evaluation. */
typedef enum {
    SOMAC_TIP_NONE = 0,       /* not at all (tip may be NULL) */
    SOMAC_TIP_TRANSLATES = 1, /* it moves rigidly with the tip: dB/dtip = -G */
    SOMAC_TIP_PARTLY = 2      /* a sum with parts that follow the tip: use
                                 somac_field_value.dB_dtip */
} somac_tip_dependence;

/* Field and gradient of source s at point p [m] for the commanded direction
 * theta [rad]; tip [m] is the position of magnet 1 (needed only by sources
 * that follow it, else may be NULL).  B [T] is required; G [T/m] and
 * dB_dtheta [T/rad] may be NULL.  Returns SOMAC_FIELD_EINVAL for a
 * non-finite input or a point where the field is not defined (on a wire,
 * inside a coil winding or a magnet); B is then left unchanged. */
int somac_source_eval(const somac_source *s, double theta, const double tip[3],
                      const double p[3], double B[3], double G[3][3],
                      double dB_dtheta[3]);

/* As somac_source_eval, giving everything at once, and the reason for a
 * failure in msg. */
int somac_source_eval_full(const somac_source *s, double theta, const double tip[3],
                           const double p[3], somac_field_value *v, char *msg,
                           size_t msglen);

/* The kind's name ("uniform", "coil", "coil pair", "coil system",
 * "cylinder", "dipole", "epm", "sum"). */
const char *somac_source_name(const somac_source *s);
somac_tip_dependence somac_source_tip_dependence(const somac_source *s);
void somac_source_free(somac_source *s); /* NULL is fine */

/* ------------------------------------------------------------------------ */
/* Constructors.  Each returns a status and sets *out (NULL on failure).     */

/* Uniform field B = strength u(theta), G = 0 (the paper's model). */
int somac_source_uniform(double strength, somac_source **out, char *msg, size_t msglen);

/* 1 and *strength [T] if s is a uniform source (made by
 * somac_source_uniform()), else 0 (strength untouched). */
int somac_source_uniform_strength(const somac_source *s, double *strength);

/* A coil: filament loop (r_inner == r_outer, length == 0) or a thick coil
 * with a rectangular winding cross-section and uniform current density. */
typedef struct somac_coil {
    double centre[3];  /* centre [m] */
    double axis[3];    /* axis (any length > 0; normalised); positive current
                          circulates right-handed about it [-] */
    double r_inner;    /* inner winding radius [m] */
    double r_outer;    /* outer winding radius [m] (== r_inner: one layer) */
    double length;     /* winding length along the axis [m] (0: flat) */
    double turns;      /* number of turns [-] */
    double current;    /* current per turn [A] (coil systems: its bound) */
    int n_radial;      /* Gauss-Legendre nodes across the radius [0: 6] */
    int n_axial;       /* Gauss-Legendre nodes along the axis [0: 6] */
} somac_coil;

/* A filament loop of the given radius, turns = 1 and current [A]. */
void somac_coil_loop(somac_coil *c, const double centre[3], const double axis[3],
                     double radius, double current);

/* A fixed coil (does not turn with theta).  A thick coil is the
 * n_radial x n_axial Gauss-Legendre quadrature of filament loops over its
 * winding (B and G of the quadrature are exact for it).  The quadrature
 * error falls fast with the distance from the winding in units of the node
 * spacing: 6 x 6 nodes give 1e-9 relative at the centre of a coil with
 * r_outer = 1.5 r_inner, length = 0.75 r_inner, 8 x 8 give 1e-12; points
 * closer to the winding than the node spacing need more nodes.  Points in
 * the winding (or within 1e-9 r_outer of a filament) are rejected. */
int somac_source_coil(const somac_coil *c, somac_source **out, char *msg, size_t msglen);

/* The coil pair of the model: two coaxial filament loops of the given radius
 * [m], centres centre +- (separation/2) u(theta), axis u(theta), the same
 * current, scaled so that |B(centre)| = strength [T]; turning theta turns
 * the pair about centre (x must be 0: the centre lies in the bending plane).
 * A turn count only rescales the current; the pair's current (A per
 * one-turn loop) is somac_coil_pair_current(). */
int somac_source_coil_pair(double radius, double separation, const double centre[3],
                           double strength, somac_source **out, char *msg, size_t msglen);
double somac_coil_pair_current(double radius, double separation, double strength);

/* Fit a coil pair of the given radius to an on-axis profile: the points
 * z[i] [m] along the axis from the centre, the measured |B| b[i] [T],
 * n >= 2.  Gives the separation [m] and the current [A] minimising the sum
 * of squared differences (the current optimal for each separation; the
 * separation by a scan over (0, 20 radius] and golden-section refinement of
 * every local minimum; among equally good fits, a symmetric profile has a
 * near and a far one, the smallest current wins), and the rms residual [T]. */
int somac_coil_pair_fit(double radius, const double *z, const double *b, int n,
                        double *separation, double *current, double *rms,
                        char *msg, size_t msglen);

/* A general coil system: n coils (each coil's current field is its bound:
 * |I_k| <= current), B linear in the currents.  For a commanded theta the
 * currents are the box-constrained least-squares solution of
 * B(aim) = strength u(theta) (and, if gradient_weight > 0, also
 * G(aim) = gradient, weighted by gradient_weight [m]), with a tiny
 * Tikhonov term (1e-12 relative) so that the currents are unique (the
 * minimum-norm currents when there are more coils than conditions), by an
 * active-set method.  Each coil's `current` is its bound [A] and `turns`
 * multiplies its field.  Every evaluation solves for the currents of its
 * theta (a few microseconds for 8 coils); dB/dtheta holds the active set
 * fixed (exact wherever no current reaches or leaves a bound). */
typedef struct somac_coil_system_spec {
    int n;                        /* number of coils, 1..SOMAC_FIELD_MAX_COILS */
    const somac_coil *coils;      /* n coils (copied) */
    double aim[3];                /* point where the field is commanded [m], x = 0 */
    double strength;              /* commanded |B| at aim [T] */
    double gradient_weight;       /* 0: field only; > 0: also the gradient [m] */
    double gradient[3][3];        /* commanded G at aim [T/m] (symmetric,
                                     trace-free; zero for none) */
} somac_coil_system_spec;

int somac_source_coil_system(const somac_coil_system_spec *spec, somac_source **out,
                             char *msg, size_t msglen);

/* The currents [A] of coil system s for theta, written to I[0..n-1];
 * *residual (may be NULL) is the weighted residual norm [T] of the least
 * squares, *n_bound (may be NULL) the number of currents at their bound. */
int somac_coil_system_currents(const somac_source *s, double theta, double *I,
                               double *residual, int *n_bound);

/* Axially magnetised cylinder permanent magnet. */
typedef enum {
    SOMAC_MAGNET_CYLINDER = 0, /* exact (Derby & Olbert 2010) */
    SOMAC_MAGNET_DIPOLE = 1    /* point dipole |m| = B_r V / mu0 */
} somac_magnet_model;

typedef struct somac_magnet {
    double remanence;  /* B_r (polarisation J) [T] */
    double diameter;   /* [m] */
    double length;     /* [m] */
    somac_magnet_model model;
} somac_magnet;

/* A fixed magnet at centre [m], magnetised along axis (normalised). */
int somac_source_magnet(const somac_magnet *m, const double centre[3], const double axis[3],
                        somac_source **out, char *msg, size_t msglen);

/* The EPM of the model: centre `height` [m] above the bending plane (+x)
 * over the aim point, axis (north) = -u(theta), parallel to the plane, so
 * that the field straight below (on the magnet's mid-plane, where a magnet's
 * field opposes its moment) points along u(theta).  aim == NULL: the aim is
 * the tip (the centre is tip + height x_hat; dB/dtip = -G); else aim [m] is
 * a fixed point with x = 0.  height must exceed the magnet's radius (the
 * magnet stays above the plane).  Turning theta turns the magnet about the
 * +x axis through its centre. */
int somac_source_epm(const somac_magnet *m, double height, const double aim[3],
                     somac_source **out, char *msg, size_t msglen);

/* |B| [T] on the magnet's axis at distance d [m] from its centre
 * (d > length/2), in the magnet's model. */
double somac_magnet_axial_field(const somac_magnet *m, double d);

/* |B| [T] on the magnet's mid-plane at distance d [m] from its axis
 * (d > diameter/2): the field straight below an EPM at height d. */
double somac_magnet_side_field(const somac_magnet *m, double d);

/* The EPM height [m] at which |B| straight below it equals strength [T]
 * (bisection of somac_magnet_side_field to 1e-12 relative;
 * SOMAC_FIELD_EINVAL if no height above the magnet's radius gives it). */
int somac_epm_height(const somac_magnet *m, double strength, double *height,
                     char *msg, size_t msglen);

/* A field line in the bending plane (x = 0), for drawing: from start
 * (y, z) [m] along the in-plane part of B (step [m] > 0, < 0 against it),
 * fixed-length RK4 steps, until max points, leaving the box lo..hi (y, z)
 * or a point where the source is undefined or B has no in-plane part.
 * Writes pts[0..n-1] (start first) and returns n >= 1, or
 * SOMAC_FIELD_EINVAL for a bad argument. */
int somac_field_line(const somac_source *s, double theta, const double tip[3],
                     const double start[2], double step, const double lo[2], const double hi[2],
                     int max, double (*pts)[2]);

/* Superposition of n >= 1 sources.  On success the sum owns parts[0..n-1]
 * (they are freed with it; the array itself stays the caller's); on failure
 * the caller keeps them. */
int somac_source_sum(somac_source *const *parts, int n, somac_source **out,
                     char *msg, size_t msglen);

#ifdef __cplusplus
}
#endif

#endif
