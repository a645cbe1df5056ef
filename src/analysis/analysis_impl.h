/* analysis_impl.h -- private to libsomac: the stage solves shared by the
 * staged analyses (stiffness design, advancement) and the synthesis, and
 * the comparison contexts of efficiency, reproduction and selection.
 * Folders above analysis/ may include it, as may tests/ and bench/. */
#ifndef SOMAC_ANALYSIS_IMPL_H
#define SOMAC_ANALYSIS_IMPL_H

#include "somac/analysis.h"
#include "somac/reproduce.h"
#include "somac/sweep.h"
#include "solve/solve_impl.h"

#define SOMAC__DELTA 1e-4 /* paper's delta: small start angle [rad] */

/* stage.c */
/* Solve p from x (somac__solve) and, on success, fill st with the state. */
int somac__solve_state(const somac__problem *p, double *x, somac_state *st);
/* somac__solve_state() in a sequence of stages: chain holds the stage
 * before's evaluation (or chain->t = 0) and gets this one's (chain->t = 0 if
 * there is none); the same state as somac__solve_state(), with less work. */
int somac__solve_state_seeded(const somac__problem *p, double *x, somac_state *st,
                              somac__chainout *chain);
/* Record why stage `what` of problem p failed: no convergence, or a root
 * whose angle lies outside the bounds.  Returns the status. */
int somac__stage_fail(somac *s, const somac__problem *p, const somac_stats *st,
                      const char *what);
/* After a failed stage in a general source: SOMAC_EDESIGN with a message
 * when the iterate x put a magnet where the source is undefined (in a
 * magnet, on a wire) or where |B| exceeds SOMAC__NEAR_SOURCE x the design
 * field (next to a wire); else SOMAC_OK (nothing recorded). */
#define SOMAC__NEAR_SOURCE 10.0
int somac__source_fail(somac *s, const somac__problem *p, const double *x, const char *what);
/* advance_source.c (called by somac__source_fail): SOMAC_EDESIGN with the
 * contact named when Newton from x drives a magnet against a wire, into a
 * winding or into a magnet of the source; else SOMAC_OK. */
int somac__contact_walk(somac *s, const somac__problem *p, const double *x, const char *what);
/* tests only: non-zero makes somac__contact_walk() the reference, which
 * evaluates every point itself and tests every point for contact (not
 * reading the failed Newton's path, nor inferring no contact from a finite
 * residual).  Set it only while no walk runs. */
extern int somac__walk_reference;
/* SOMAC_EDESIGN if the field is too weak to steer (the field torque |m||B|
 * under 1 % of the neighbouring magnets' mutual torque; see stage.c). */
int somac__check_field(somac *s);
/* SOMAC_EDESIGN (after somac__check_field()) if the lumen centre lies within
 * the catheter's advance, where the tip would reach it before the last state. */
int somac__check_reach(somac *s);
/* The lumen centre d_p ahead of magnet 1 along z_1 (eq. 12). */
void somac__lumen_target(const somac *s, const somac_state *st, double target[2]);

/* The start value x of advancement stage t >= 3 (eq. 13, with the tip
 * spring's start from the series of the tip angles before; stage.c) from
 * the solved states t = 2..t-1 in state[0..t-3]: the same in the scalar and
 * the batch advancement. */
void somac__advance_start(int t, const somac_state *state, double *x);
/* The same from state t-1 alone (prev) and a0, alpha_1 of state t-2 (read
 * only for t >= 4): for callers that keep the last state only. */
void somac__advance_start_from(int t, const somac_state *prev, double a0, double *x);

/* metrics.c: the shape error's term of length t (somac_shape_error()): the
 * RMSE over the t+1 magnet positions of states p and q [m]. */
double somac__shape_rmse(int t, const somac_state *p, const somac_state *q);

/* shape.c: somac_shape_state() for n field angles 0 < theta_0 < ... <
 * theta_{n-1} at once (status[k] its return value, out[k] its state), the
 * same bits for about the work of the largest alone: the continuations
 * share their common first steps (one by one where the angles are not so,
 * or without memory for the record). */
void somac__shape_states(somac *s, int t, int n, const double *theta, somac_state *out,
                         int *status);

/* batch_advance.c: somac_batch_advance_designs() with the results compact,
 * for the sweep, whose blocks would otherwise write 64 advancements of
 * 44.6 kB each (page faults: ~180 of reproduce --no-figures).  head[k]
 * gets direction k's header (the fields of somac_advance but its states;
 * its pivots go to head[k].pivot, set by the caller, N - 1 of them), its
 * states go to st[k]: state t at st[k][(t - 2) * stride] (stride 0: each
 * overwrites the one before, which the next stage's start reads first), and
 * each state t solved is passed to fn(user, k, t, state) (NULL: none) as it
 * is solved.  A direction in a general source is solved by
 * somac_advance_gamma() into gen[k] (gen_each) or gen[0], then given to fn
 * state by state.  work: the scratch arrays, kept from one call to the next
 * (NULL: allocated and freed here; else free work->p).  The same values and
 * return as somac_batch_advance_designs(). */
typedef struct somac__adv_head {
    double (*pivot)[2];  /* the caller's: magnet t in state t at [t - 2] [m] */
    double gamma;        /* [rad] */
    int segments;        /* N */
    double target[2];    /* lumen centre p_t (y, z) [m] */
    double sigma, dmax;  /* eqs. (14), (15), when status is SOMAC_OK [m] */
    int status;
} somac__adv_head;
typedef struct somac__adv_work {
    void *p;
    size_t size; /* [bytes] */
} somac__adv_work;
typedef void (*somac__state_fn)(void *user, int k, int t, const somac_state *st);
int somac__batch_advance(int K, somac *const *ctx, const double *gamma, somac__adv_head *head,
                         somac_state *const *st, int stride, somac_advance *gen, int gen_each,
                         somac__state_fn fn, void *user, somac__adv_work *work);

/* advance_source.c: somac_gradient_study() row by row, for callers that run
 * rows on several threads (one somac__study per thread, opened before them:
 * somac_create() is not for threads, as it sets GSL's handler).
 * somac__study_open(): the study's contexts for design d, in d's source and
 * for an exact magnet its dipole model, with kb installed (NULL: designed on
 * first use); SOMAC_OK, or the status somac_gradient_study() fails with for
 * d, with msg.  somac__study_row(): the row toward gamma as
 * somac_gradient_study() computes it, with uniform NULL or the advancement
 * toward gamma of d's uniform model (d without its source and gravity, the
 * study's k_b, the default solver options) as somac_advance_gamma() gives
 * it; buf: 3 scratch advancements. */
typedef struct somac__study {
    somac *s, *sd; /* in the source; in its dipole model or NULL */
} somac__study;
int somac__study_open(const somac_design *d, const double *kb, somac__study *st, char *msg,
                      size_t msglen);
void somac__study_close(somac__study *st);
void somac__study_row(somac__study *st, double gamma, const somac_advance *uniform,
                      somac_source_advance *buf, somac_gradient_row *row);

/* efficiency.c: a new context for design d with the explicit bending
 * stiffnesses kb[0..N-1] and solver options opts (NULL: defaults); NULL when
 * out of memory; check somac_status_of() (free with somac_free()). */
somac *somac__create_with_kb(const somac_design *d, const double *kb,
                             const somac_solver_opts *opts);

#endif
