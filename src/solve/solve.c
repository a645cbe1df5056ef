/* solve.c -- the equilibrium solver: damped Newton with the analytic Jacobian,
 * kept inside the bounds by projection, with GSL's hybridsj as fallback
 * (hybrid.c) and the final check of check.c; relax.c holds the
 * pseudo-transient continuation used where a forward branch ends.
 *
 * Newton allocates nothing: the residual and Jacobian live in stack arrays.
 * By default each step is solved in O(t) from the Jacobian's terms
 * (structured.c); a problem with dense = 1, one without that structure, or a
 * step meeting a small pivot uses the dense Jacobian and somac__dense_solve()
 * (Gaussian elimination with partial pivoting), the tested reference; GSL is used only by the hybridsj fallback, which
 * allocates its workspace per call.  Success is declared only after the
 * residual is re-evaluated at the returned point and found below ftol with
 * every unknown inside its bounds.
 */
#include <string.h>

#include "field/field_jac.h"
#include "solve_impl.h"
#include "util/lu.h"

/* x into [lo, hi] (somac__clamp()) */
static void clamp(int n, double *x, const double *lo, const double *hi)
{
    for (int i = 0; i < n; i++)
        x[i] = somac__clamp(x[i], lo[i], hi[i]);
}

int somac__newton_dense = 0;

/* Below this max |F| [rad] Newton's next full step converges (quadratically:
 * the residual of a step from r is of order r^2; on the test designs every
 * step from below 1e-6 reached ftol = 1e-12), so its point is evaluated
 * without the Jacobian first.  Only work depends on it, not the result: a
 * point that did not converge is evaluated again with its Jacobian. */
#define SOMAC__FONLY_TOL 1e-6

/* One evaluation and its Jacobian: the parts (structured, with the chain for
 * the state) or dense J. */
typedef struct jac {
    somac__jparts jp;
    somac__chainout ch;
    double J[SOMAC__NMAX * SOMAC__NMAX];
} jac;

static int eval(const somac__problem *p, int structured, const double *x, double *F,
                jac *j, int want_ch)
{
    if (structured)
        return somac__residual_chain(p, x, F, &j->jp, want_ch ? &j->ch : NULL, NULL);
    j->ch.t = 0;
    return somac__residual(p, x, F, j->J);
}

/* The used part of a chain evaluation. */
static void copy_chain(somac__chainout *dst, const somac__chainout *src)
{
    int t = src->t;
    dst->t = t;
    dst->ntq = src->ntq;
    for (int i = 0; i <= t && t > 0; i++) {
        dst->phi[i] = src->phi[i];
        dst->pos[i][0] = src->pos[i][0];
        dst->pos[i][1] = src->pos[i][1];
    }
    for (int i = 0; i < src->ntq && t > 0; i++) {
        dst->tin[i] = src->tin[i];
        dst->teq[i] = src->teq[i];
    }
    for (int i = 0; i < t; i++)
        dst->arc[i] = src->arc[i];
}

/* max |F_i| (returned, NaN ignored as somac__maxabs()) and sum F_i^2 in
 * *f2, in one pass */
static inline double maxabs_sumsq(int n, const double *F, double *f2)
{
    double m = 0.0, q = 0.0;
    for (int i = 0; i < n; i++) {
        double a = fabs(F[i]);
        m = a > m ? a : m;
        q += F[i] * F[i];
    }
    *f2 = q;
    return m;
}

/* The step dx at x: the O(t) solve, or the dense LU (also where the structured
 * solve meets a small pivot; the dense Jacobian is then evaluated at x). */
static int step(const somac__problem *p, int structured, const double *x, const double *F,
                jac *j, double *dx)
{
    int n = somac__problem_size(p);
    if (structured) {
        if (somac__structured_step(&j->jp, F, dx) == 0)
            return 0;
        double Fd[SOMAC__NMAX];
        if (somac__residual(p, x, Fd, j->J) != 0)
            return -1;
    }
    return somac__dense_solve(n, j->J, F, dx);
}

/* The two with n a constant for the sizes of t = 3..8 (the loops unrolled). */
static int lu_factor(int n, double *A, int *piv)
{
    switch (n) {
    case 4: return somac__lu_factor_n(4, A, piv);
    case 5: return somac__lu_factor_n(5, A, piv);
    case 6: return somac__lu_factor_n(6, A, piv);
    case 7: return somac__lu_factor_n(7, A, piv);
    case 8: return somac__lu_factor_n(8, A, piv);
    case 9: return somac__lu_factor_n(9, A, piv);
    default: return somac__lu_factor_n(n, A, piv);
    }
}

static int lu_solve(int n, const double *A, const int *piv, const double *F, double *dx)
{
    switch (n) {
    case 4: return somac__lu_solve_n(4, A, piv, F, dx);
    case 5: return somac__lu_solve_n(5, A, piv, F, dx);
    case 6: return somac__lu_solve_n(6, A, piv, F, dx);
    case 7: return somac__lu_solve_n(7, A, piv, F, dx);
    case 8: return somac__lu_solve_n(8, A, piv, F, dx);
    case 9: return somac__lu_solve_n(9, A, piv, F, dx);
    default: return somac__lu_solve_n(n, A, piv, F, dx);
    }
}

void somac__solve_key_of(const somac__problem *p, const double *x0, int n,
                         somac__solve_key *k)
{
    const somac *s = p->s;
    memset(k, 0, sizeof *k);
    k->s = s;
    k->src = somac__source_serial(s->src);
    memcpy(&k->d, &s->d, sizeof k->d);
    memcpy(&k->o, &s->opts, sizeof k->o);
    k->exact_jac = s->exact_jac;
    k->kind = p->kind;
    k->t = p->t;
    k->dense = p->dense;
    k->n = n;
    k->theta = p->theta;
    k->alpha_fix = p->alpha_fix;
    k->gamma = p->gamma;
    k->target[0] = p->target[0];
    k->target[1] = p->target[1];
    for (int i = 0; i < p->t; i++)
        k->kb[i] = p->kb[i];
    memcpy(k->x0, x0, sizeof(double) * (size_t)n);
}

/* this thread's last failed newton_general() (valid 0 while one runs) */
static _Thread_local somac__newton_path npath;

const somac__newton_path *somac__newton_path_of(const somac__solve_key *k)
{
    return npath.valid && memcmp(k, &npath.key, sizeof *k) == 0 ? &npath : NULL;
}

/* newton_general() from xs failed: its path, recorded so far, is valid */
static int path_failed(const somac__problem *p, const double *xs, int n)
{
    somac__solve_key_of(p, xs, n, &npath.key);
    npath.valid = 1;
    return SOMAC_ENOCONV;
}

/* Every F_i finite. */
static int finite_all(int n, const double *F)
{
    for (int i = 0; i < n; i++)
        if (!isfinite(F[i]))
            return 0;
    return 1;
}

/* Below this max |F| [rad] a general source's step may be planned to end
 * without a Jacobian at its point (see newton_general()). */
#define SOMAC__CHORD_TOL 1e-4

/* Damped Newton in a general source (the dense step; F and J at x in F, J,
 * evaluated by the caller).  The Jacobian costs the source's third
 * derivatives and its assembly (field_eq.c), so it is evaluated only where a
 * step needs it.  With r_k = max |F| at the k-th point, C = r_k / r_(k-1)^2
 * the last full step's quadratic constant:
 *   - a trial point whose own step would land within ftol/2 by the chord
 *     rule, r_(k+1)^2 / r_k ~ C^2 r_k^3, is evaluated without its Jacobian;
 *   - at such a point, if it did not converge and r_(k+1)^2 / r_k <= ftol/2,
 *     the step reuses the previous point's LU (a chord step: its residual is
 *     of order C r_k r_(k+1) instead of C r_(k+1)^2, both below ftol there);
 *   - otherwise (or if the chord step's trial is not accepted, or does not
 *     converge) the point's Jacobian is evaluated and the step is Newton's.
 * Only work and the last digits depend on it: every accepted point passes
 * the same line search, and success is the same max |F| <= ftol at the
 * returned point.  From a step's third trial on (backtracked that far, a
 * step is rarely accepted: in the paper's studies only in solves that fail)
 * a trial point is evaluated without its Jacobian, and with it only if
 * accepted (the same points, the same decisions).  The path is recorded
 * (npath) for the contact walk, should the solve fail. */
static int newton_general(const somac__problem *p, double *x, double *F, double *Ft,
                          double *J, somac_stats *st, const double *lo, const double *hi)
{
    const somac_solver_opts *o = &p->s->opts;
    int n = somac__problem_size(p);
    double dxb[SOMAC__NMAX], xt[SOMAC__NMAX], Jb[SOMAC__NMAX * SOMAC__NMAX], *Jt = Jb;
    double LU[SOMAC__NMAX * SOMAC__NMAX], xs[SOMAC__NMAX];
    int piv[SOMAC__NMAX];
    int have_j = 1;  /* J is the Jacobian at x */
    int have_lu = 0; /* LU, piv: the previous point's, usable for one chord step */
    double rprev = 0.0; /* max |F| at the point the last full step started from */
    somac__newton_path *rec = &npath; /* the path, for the contact walk if this fails */
    int recording = 1;
    rec->valid = 0;
    rec->iters = 0;
    memcpy(xs, x, sizeof(double) * (size_t)n);
    for (int it = 0; it < o->max_iter; it++) {
        double f2;
        double r = st->residual = maxabs_sumsq(n, F, &f2);
        if (r <= o->ftol)
            return SOMAC_OK;
        /* recorded: the iterates evaluated with their Jacobian, before any chord step */
        recording = recording && have_j && it < SOMAC__PATH_ITER && (it + 1) * n <= SOMAC__PATH_DX;
        double *dx = recording ? rec->dx + (size_t)it * n : dxb;
        int chord = !have_j && have_lu && r * r <= 0.5 * o->ftol * rprev;
        if (!have_j && !chord) { /* the Jacobian at x after all (the same F) */
            st->evaluations++;
            if (somac__residual(p, x, F, J) != 0)
                return path_failed(p, xs, n);
            have_j = 1;
            r = st->residual = maxabs_sumsq(n, F, &f2);
        }
        if (recording) {
            rec->iters = it + 1;
            rec->lu_ok[it] = 0;
            rec->trials[it] = 0;
            rec->walk[it] = -1;
            rec->finite[it] = 0;
        }
        if (!chord) {
            memcpy(LU, J, sizeof(double) * (size_t)(n * n));
            if (lu_factor(n, LU, piv) != 0)
                return path_failed(p, xs, n);
        }
        if (lu_solve(n, LU, piv, F, dx) != 0)
            return path_failed(p, xs, n);
        have_lu = !chord; /* one chord step per factorisation */
        if (recording)
            rec->lu_ok[it] = 1;
        st->iterations++;
        /* the trial point without its Jacobian where its own step is
         * predicted to end within ftol/2 (C^2 r^3), C from the last full
         * step (none yet: only below the structured path's 1e-6) */
        double c = rprev > 0.0 ? r / (rprev * rprev) : 0.0;
        int fonly = chord || (r <= SOMAC__CHORD_TOL
                              && (c > 0.0 ? c * c * r * r * r <= 0.5 * o->ftol
                                          : r <= SOMAC__FONLY_TOL));
        double lambda = 1.0;
        int redo = 0, tr = 0, wa = -1; /* trials; the walk's first decrease */
        for (;; tr++) {
            for (int i = 0; i < n; i++)
                xt[i] = x[i] + lambda * dx[i];
            clamp(n, xt, lo, hi);
            st->evaluations++;
            /* from the third trial on, F alone: its Jacobian only if accepted */
            int lean = fonly || tr >= 2;
            int rt = somac__residual(p, xt, Ft, lean ? NULL : Jt);
            int ffin = rt == 0 || (!lean && finite_all(n, Ft)); /* F itself finite */
            int dec = ffin && somac__sumsq(n, Ft) <= (1.0 - 1e-4 * lambda) * f2;
            if (dec && wa < 0)
                wa = tr;
            if (recording && ffin && tr < 64)
                rec->finite[it] |= 1ULL << tr;
            if (rt == 0 && dec && (!chord || somac__maxabs(n, Ft) <= o->ftol)) {
                if (!lean || fonly)
                    break;
                /* the same point with its Jacobian (the same F), accepted
                 * unless that is not finite, as a trial with it would be */
                st->evaluations++;
                if (somac__residual(p, xt, Ft, Jt) == 0)
                    break;
            }
            if (chord) { /* back to x, with its Jacobian */
                redo = 1;
                break;
            }
            fonly = 0;
            lambda *= 0.5;
            if (lambda < 1e-10) {
                if (recording) {
                    rec->trials[it] = (signed char)(tr + 1);
                    rec->walk[it] = (signed char)wa;
                }
                return path_failed(p, xs, n);
            }
        }
        if (redo) {
            have_lu = 0;
            continue;
        }
        if (recording) {
            rec->trials[it] = (signed char)(tr + 1);
            rec->walk[it] = (signed char)wa;
            recording = wa == tr; /* else the walk leaves Newton's path here */
        }
        rprev = lambda == 1.0 && !chord ? r : 0.0;
        for (int i = 0; i < n; i++)
            x[i] = xt[i];
        double *tf = F;
        F = Ft;
        Ft = tf;
        have_j = !fonly;
        if (have_j) {
            double *tj = J;
            J = Jt;
            Jt = tj;
        }
    }
    st->residual = somac__maxabs(n, F);
    return st->residual <= o->ftol ? SOMAC_OK : path_failed(p, xs, n);
}

/* x = y unless they are the same array (the end of newton()) */
static inline void set_x(int n, double *x, const double *y)
{
    if (x != y)
        for (int i = 0; i < n; i++)
            x[i] = y[i];
}

/* Damped Newton from x; on SOMAC_OK with ch != NULL, ch gets the chain of
 * the last evaluation (at the returned x; ch->t = 0 on the dense path). */
static int newton(const somac__problem *p, double *x, somac_stats *st, somac__chainout *ch,
                  const somac__chainout *seed, const double *lo, const double *hi)
{
    const somac_solver_opts *o = &p->s->opts;
    int n = somac__problem_size(p);
    double Fbuf[2][SOMAC__NMAX], dx[SOMAC__NMAX], xb[SOMAC__NMAX];
    double *const xout = x, *xt = xb; /* the point and the trial point, swapped
                                         on acceptance; x is xout at return */
    jac jbuf[2];
    double *F = Fbuf[0], *Ft = Fbuf[1];
    jac *J = &jbuf[0], *Jt = &jbuf[1];
    int structured = !p->dense && !somac__newton_dense;

    clamp(n, x, lo, hi);
    st->evaluations++;
    /* the start: the arcs the stage before left, where the angles are its */
    int wc = ch != NULL; /* the chain is kept only when asked for */
    int rc = structured ? somac__residual_chain(p, x, F, &J->jp, wc ? &J->ch : NULL, seed)
                        : eval(p, structured, x, F, J, wc);
    if (rc == 1) { /* no structure (a field with a gradient): dense from here on */
        if (ch)
            ch->t = ch->ntq = 0;
        if (somac__residual(p, x, F, J->J) != 0)
            return SOMAC_ENOCONV;
        return newton_general(p, x, F, Ft, J->J, st, lo, hi);
    }
    if (rc != 0)
        return SOMAC_ENOCONV;
    for (int it = 0; it < o->max_iter; it++) {
        double f2;
        st->residual = maxabs_sumsq(n, F, &f2); /* F is evaluated at the current x */
        if (st->residual <= o->ftol) {
            if (ch)
                copy_chain(ch, &J->ch);
            set_x(n, xout, x);
            return SOMAC_OK;
        }
        if (step(p, structured, x, F, J, dx) != 0) {
            set_x(n, xout, x);
            return SOMAC_ENOCONV;
        }
        st->iterations++;
        double lambda = 1.0;
        /* a full step from below SOMAC__FONLY_TOL lands within ftol: evaluate
         * F alone there, and the Jacobian only if it did not */
        int fonly = structured && st->residual <= SOMAC__FONLY_TOL;
        for (;;) {
            for (int i = 0; i < n; i++)
                xt[i] = x[i] + lambda * dx[i];
            clamp(n, xt, lo, hi);
            st->evaluations++;
            int rt = fonly ? somac__residual_chain(p, xt, Ft, NULL, wc ? &Jt->ch : NULL, NULL)
                           : eval(p, structured, xt, Ft, Jt, wc);
            if (rt == 0 && somac__sumsq(n, Ft) <= (1.0 - 1e-4 * lambda) * f2) {
                if (!fonly || somac__maxabs(n, Ft) <= o->ftol)
                    break;
                /* not converged after all: the same point with its Jacobian
                 * (the same F), accepted unless that is not finite */
                st->evaluations++;
                if (eval(p, structured, xt, Ft, Jt, wc) == 0)
                    break;
            }
            fonly = 0;
            lambda *= 0.5;
            if (lambda < 1e-10) {
                set_x(n, xout, x);
                return SOMAC_ENOCONV;
            }
        }
        double *tx = x, *tf = F;
        x = xt;
        xt = tx;
        F = Ft;
        Ft = tf;
        jac *tj = J;
        J = Jt;
        Jt = tj;
    }
    set_x(n, xout, x);
    st->residual = somac__maxabs(n, F);
    if (st->residual > o->ftol)
        return SOMAC_ENOCONV;
    if (ch)
        copy_chain(ch, &J->ch);
    return SOMAC_OK;
}

int somac__solve_local(const somac__problem *p, double *x, somac_stats *st)
{
    double lo[SOMAC__NMAX], hi[SOMAC__NMAX];
    somac__bounds(p, lo, hi);
    *st = (somac_stats){SOMAC_ENOCONV, SOMAC_METHOD_NEWTON, 0, 0, HUGE_VAL, 0, 0.0};
    if (newton(p, x, st, NULL, NULL, lo, hi) == SOMAC_OK
        && somac__check_in(p, x, st, 0, lo, hi) == SOMAC_OK)
        return st->status = SOMAC_OK;
    return st->status = SOMAC_ENOCONV;
}

int somac__solve(const somac__problem *p, double *x, somac_stats *st)
{
    return somac__solve_chain(p, x, st, NULL, NULL);
}

int somac__solve_chain(const somac__problem *p, double *x, somac_stats *st,
                       somac__chainout *ch, const somac__chainout *seed)
{
    int n = somac__problem_size(p);
    double x0[SOMAC__NMAX];
    for (int i = 0; i < n; i++)
        x0[i] = x[i];
    double lo[SOMAC__NMAX], hi[SOMAC__NMAX];
    somac__bounds(p, lo, hi);
    *st = (somac_stats){SOMAC_ENOCONV, SOMAC_METHOD_NEWTON, 0, 0, HUGE_VAL, 0, 0.0};

    if (newton(p, x, st, ch, seed, lo, hi) == SOMAC_OK
        && somac__check_in(p, x, st, 0, lo, hi) == SOMAC_OK)
        return st->status = SOMAC_OK;
    if (ch)
        ch->t = 0; /* the fallback leaves no evaluation */
    if (p->s->opts.fallback) {
        memcpy(x, x0, sizeof(double) * (size_t)n);
        st->method = SOMAC_METHOD_HYBRID;
        int rc = somac__hybrid(p, x, st);
        if (rc == SOMAC_ENOMEM)
            return st->status = rc;
        if (rc == SOMAC_OK && somac__check(p, x, st, 1) == SOMAC_OK)
            return st->status = SOMAC_OK;
    }
    somac__check(p, x, st, 1);
    return st->status = SOMAC_ENOCONV;
}
