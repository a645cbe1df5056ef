/* somac/spring.h -- helical springs (Section V): Wahl's formulas, a spring maker's
 * checks, measured k_c, catalogues and the selection of stock springs.
 *
 * Ownership: somac_catalogue_read() allocates its items (free with
 * somac_catalogue_free()); somac_spring_search() allocates its result array
 * (free with somac_spring_candidates_free()).  somac_select_springs(),
 * somac_spring_measure() and somac_selection_cost_of() allocate working
 * memory (the last a context) and free it before returning.  Everything else is pure and
 * allocates nothing.  No shared context: all calls are safe from any thread
 * on distinct outputs.
 */
#ifndef SOMAC_SPRING_H
#define SOMAC_SPRING_H

#include <stddef.h>
#include "core.h"

#ifdef __cplusplus
extern "C" {
#endif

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
 * the sample standard deviation of m g / dl_i (SOMAC_ENOMEM if n values
 * cannot be held). */
int somac_spring_measure(double mass, double g, const double *dl, int n, double *kc,
                         double *kc_sd, char *msg, size_t msglen);

/* The grid a spring search walks: every wire x outer x coils combination. */
#define SOMAC_SPRING_MAX_WIRES 16
typedef struct somac_spring_grid {
    double wire[SOMAC_SPRING_MAX_WIRES]; /* wire diameters [m] */
    int nwire;                           /* 1..SOMAC_SPRING_MAX_WIRES */
    double outer[3];                     /* outer diameter FROM, TO, STEP [m] */
    double coils[3];                     /* active coils FROM, TO, STEP */
} somac_spring_grid;

/* The paper's grid: wire 0.1, 0.15 mm; outer 1..1.5 mm in 0.05 mm; 3..7 coils. */
void somac_spring_grid_default(somac_spring_grid *g);
/* The paper's grid scaled to design d's magnets (d_m / 1.5 mm): wires d_m/15 and
 * d_m/10 (to 0.01 mm), outer 2/3 d_m .. d_m in d_m/30 steps, 3..7 coils; the
 * paper's grid for the paper's 1.5 mm magnets. */
void somac_spring_grid_for(const somac_design *d, somac_spring_grid *g);

typedef struct somac_spring_candidate {
    somac_spring spring;
    somac_spring_props props;
    double error;  /* |k_b - target| / target; k_b [N m/rad] itself when target is 0 */
} somac_spring_candidate;

/* The feasible springs of grid g for design d (outer diameter within the
 * magnets, solid height below l_s), with E and nu of base, sorted by error:
 * nearest the target k_b [N m/rad] first, or, with target 0, by k_b (so
 * (*out)[0] and (*out)[*n - 1] bound the reachable range).  *out is
 * allocated: free it with somac_spring_candidates_free() (on failure *out is
 * NULL).  SOMAC_EINVAL for a bad grid or more than a million
 * combinations, SOMAC_EDESIGN when no spring is feasible. */
int somac_spring_search(const somac_spring *base, const somac_design *d,
                        const somac_spring_grid *g, double target,
                        somac_spring_candidate **out, int *n, char *msg, size_t msglen);
/* Free the array of somac_spring_search() (NULL is allowed). */
void somac_spring_candidates_free(somac_spring_candidate *c);

/* A catalogue of springs (CSV with columns id, wire [mm], outer [mm], coils,
 * and optional stock (default 1) and kc [N/m] (measured; empty = from
 * Wahl's formula); see data/springs_catalog.csv). */
typedef struct somac_catalogue_item {
    const char *id;      /* any length, not empty; stored in the items' block */
    somac_spring spring;
    int stock;
    double kc_measured;  /* [N/m], 0 if none */
    double kb;           /* from kc_measured if given, else Wahl [N m/rad] */
    double kc;           /* kc_measured if given, else Wahl [N/m] */
    int line;            /* file line */
} somac_catalogue_item;

int somac_catalogue_read(const char *path, somac_catalogue_item **items, int *n, char *msg,
                         size_t msglen);
/* Free what somac_catalogue_read() allocated (items and their ids; NULL is fine). */
void somac_catalogue_free(somac_catalogue_item *items);

/* For each spring position n, the catalogue unit whose k_b is closest to
 * kb[n] in relative error; every stock unit is used at most once, and the
 * total relative error is the least possible (assignment by the Hungarian
 * method).  Units that do not fit design d (outer diameter, solid height) are
 * skipped.  choice[n] is an index into items.  SOMAC_EDESIGN if the
 * catalogue has too few usable units. */
int somac_select_springs(const somac_design *d, const double *kb, int N,
                         const somac_catalogue_item *items, int nitems, int *choice,
                         char *msg, size_t msglen);

/* What a set of bending stiffnesses costs against another (Table II's
 * selection against the ideal design): design d with kb[0..N-1] advanced
 * toward the design's range gamma = 0..2 alpha_d (somac_gamma_axis_default(),
 * 0, 10, .., 180 deg for the paper); efficiencies from 30 deg. */
typedef struct somac_selection_cost {
    double sigma_max, dmax_max;         /* largest pivot errors over the gammas that
                                           advanced [m] (valid when advanced > 0) */
    double bending_min, propulsion_min; /* smallest mean efficiencies over gamma 30..180
                                           deg (valid when efficient > 0) */
    int advanced;                       /* gammas whose advancement converged */
    int efficient;                      /* of those (gamma >= 30 deg), with efficiencies */
    int failed;                         /* gammas that did not converge */
} somac_selection_cost;

/* SOMAC_ENOMEM, or SOMAC_OK (a gamma that fails is counted, not an error). */
int somac_selection_cost_of(const somac_design *d, const double *kb, somac_selection_cost *out);

#ifdef __cplusplus
}
#endif
#endif /* SOMAC_SPRING_H */
