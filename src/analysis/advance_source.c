/* advance_source.c -- advancement in a field source against the uniform
 * model (MODEL.md, "Non-uniform fields"), and the study of the paper's claim
 * that the gradient effects are negligible (issue 10, item 7).
 *
 * Compensated: the advancement of advance.c solved in the source (p_t from
 * its own t = 2 state).  Open loop: the uniform model's theta schedule
 * applied in the source, each state a forward solve warm-started from the
 * uniform state of the same t.
 */
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis_impl.h"
#include "field/field_jac.h"

/* Whether the unknowns x of p put a magnet against a wire, into a winding
 * or into a magnet of p's source (why gets the contact; len 0: no text). */
static int contact_at(const somac__problem *p, const somac_source *src, const double *x,
                      char *why, size_t len)
{
    double theta, alpha[SOMAC__NMAX], phi[SOMAC__NMAX], pos[SOMAC__NMAX][2];
    somac__unpack(p, x, &theta, alpha);
    for (int i = 0; i < p->t; i++)
        if (!isfinite(alpha[i]))
            return 0;
    somac__chain(p->s, p->t, alpha, phi, pos, NULL);
    return somac__magnet_contact(p->s, src, theta, p->t, (const double(*)[2])pos, 1.0, why, len);
}

int somac__walk_reference = 0;

/* The last walk of this thread that found no contact.  A walk is a function
 * of its problem, its start and its context's design, options and source
 * (somac__solve_key), so the same walk again (somac__source_fail() at the
 * failed solve's end point when a fallback left it at the start) finds none
 * either: it is not run twice. */
static _Thread_local struct {
    int valid;
    somac__solve_key key;
} last_ok;

/* A walk with key k found no contact: SOMAC_OK, remembered. */
static int walked(const somac *s, const somac__solve_key *k)
{
    if (k->s == s) {
        last_ok.key = *k;
        last_ok.valid = 1;
    }
    return SOMAC_OK;
}

/* The walk's trial point x + lam dx, into [lo, hi]. */
static void walk_point(int n, const double *x, const double *dx, double lam, const double *lo,
                       const double *hi, double *xt)
{
    for (int i = 0; i < n; i++)
        xt[i] = fmin(fmax(x[i] + lam * dx[i], lo[i]), hi[i]);
}

/* Whether Newton's trial point (solve.c: x + lam dx, then its clamp()) is
 * the walk's xt bit for bit. */
static int newton_point_is(int n, const double *x, const double *dx, double lam,
                           const double *lo, const double *hi, const double *xt)
{
    for (int i = 0; i < n; i++) {
        double v = somac__clamp(x[i] + lam * dx[i], lo[i], hi[i]);
        if (memcmp(&v, &xt[i], sizeof v) != 0)
            return 0;
    }
    return 1;
}

/* The step from x along dx met the source at lam: the first contact on it
 * (bisection; no message until the last), SOMAC_EDESIGN. */
static int driven(somac *s, const somac__problem *p, const somac_source *src, const double *x,
                  const double *dx, double lam, const double *lo, const double *hi,
                  const char *what)
{
    int n = somac__problem_size(p);
    double xt[SOMAC__NMAX], a = 0.0, b = lam;
    char why[200];
    for (int k = 0; k < 40; k++) {
        double c = 0.5 * (a + b);
        walk_point(n, x, dx, c, lo, hi, xt);
        if (contact_at(p, src, xt, NULL, 0))
            b = c;
        else
            a = c;
    }
    walk_point(n, x, dx, b, lo, hi, xt);
    contact_at(p, src, xt, why, sizeof why);
    return somac__fail(s, SOMAC_EDESIGN, "%s: the solve is driven into the source: %s", what, why);
}

/* After a failed stage (MODEL.md: the residual has no root through a wire,
 * a winding or a magnet; field_eq.c treats such points as undefined): the
 * damped Newton of solve.c again from x, and if a step drives a magnet into
 * the source, the first such point along it (bisection) named as the
 * failure, SOMAC_EDESIGN.  Else SOMAC_OK, nothing recorded.
 *
 * Where that Newton is the failed solve's own (its path recorded by solve.c,
 * somac__newton_path_of(): the same problem and start), its iterates, steps
 * and line-search decisions are read, not evaluated again: the walk's own
 * would be the same numbers (the same residual at the same points, F alike
 * with or without the Jacobian, and the same LU), and every trial point is
 * checked to be Newton's bit for bit.  The walk evaluates for itself from
 * where the path ends.
 *
 * A point whose residual is finite is in no contact: field_eq.c's residual
 * is NaN wherever somac__source_contact_n() finds one with the magnets'
 * ball radius, at the centres of the same arcs (somac__chain() gives them
 * bit for bit), which is contact_at()'s test; so the contact is tested only
 * where the residual is not finite.  (somac__walk_reference: neither
 * shortcut.) */
int somac__contact_walk(somac *s, const somac__problem *p, const double *x0, const char *what)
{
    somac__field f = somac__problem_field(p);
    if (!f.src)
        return SOMAC_OK;
    int n = somac__problem_size(p);
    double x[SOMAC__NMAX], xt[SOMAC__NMAX], F[SOMAC__NMAX], Ft[SOMAC__NMAX], dx[SOMAC__NMAX];
    double J[SOMAC__NMAX * SOMAC__NMAX], lo[SOMAC__NMAX], hi[SOMAC__NMAX];
    char why[200];
    somac__bounds(p, lo, hi);
    somac__solve_key key;
    somac__solve_key_of(p, x0, n, &key);
    if (p->s == s && last_ok.valid && memcmp(&key, &last_ok.key, sizeof key) == 0)
        return SOMAC_OK; /* walked already: no contact */
    last_ok.valid = 0;
    memcpy(x, x0, sizeof(double) * (size_t)n);
    /* every iterate after the first is a trial point the walk tested already */
    if (contact_at(p, f.src, x, why, sizeof why))
        return somac__fail(s, SOMAC_EDESIGN, "%s: %s", what, why);
    int it = 0;
    int ref = somac__walk_reference;
    const somac__newton_path *np = ref ? NULL : somac__newton_path_of(&key);
    for (; np && it < np->iters && it < s->opts.max_iter; it++) { /* Newton's path */
        if (!np->lu_ok[it])
            return walked(s, &key);
        const double *d = np->dx + (size_t)it * n;
        double lam = 1.0;
        int seen = 1; /* the trial points are Newton's */
        for (int j = 0;; lam *= 0.5, j++) {
            if (lam < 1e-10)
                return walked(s, &key);
            walk_point(n, x, d, lam, lo, hi, xt);
            if (j >= np->trials[it] || !newton_point_is(n, x, d, lam, lo, hi, xt)) {
                seen = 0;
                break;
            }
            if (!(np->finite[it] >> j & 1) && contact_at(p, f.src, xt, why, sizeof why))
                return driven(s, p, f.src, x, d, lam, lo, hi, what);
            if (j == np->walk[it])
                break; /* accepted */
        }
        if (!seen)
            break; /* not a point Newton saw: the walk's own iteration from x */
        memcpy(x, xt, sizeof(double) * (size_t)n);
    }
    for (; it < s->opts.max_iter; it++) {
        if (somac__residual(p, x, F, J) != 0 || somac__dense_solve(n, J, F, dx) != 0)
            return walked(s, &key);
        double f2 = 0.0, fm = 0.0;
        for (int i = 0; i < n; i++) {
            f2 += F[i] * F[i];
            fm = fmax(fm, fabs(F[i]));
        }
        if (fm <= s->opts.ftol)
            return walked(s, &key);
        double lam = 1.0;
        for (;; lam *= 0.5) {
            if (lam < 1e-10)
                return walked(s, &key);
            walk_point(n, x, dx, lam, lo, hi, xt);
            int rt = somac__residual(p, xt, Ft, NULL);
            if ((rt != 0 || ref) && contact_at(p, f.src, xt, why, sizeof why)) /* the first */
                return driven(s, p, f.src, x, dx, lam, lo, hi, what);       /* on the step */
            double g2 = 0.0;
            if (rt == 0) {
                for (int i = 0; i < n; i++)
                    g2 += Ft[i] * Ft[i];
                if (g2 <= (1.0 - 1e-4 * lam) * f2)
                    break;
            }
        }
        memcpy(x, xt, sizeof(double) * (size_t)n);
    }
    return walked(s, &key);
}

/* The uniform model of s's design on the stack (same k_b). */
static void uniform_twin(const somac *s, somac *u)
{
    somac__init(u, &s->d);
    u->d.gravity = 0.0; /* the paper's model: no weight */
    u->opts = s->opts;
    if (s->have_kb) {
        memcpy(u->kb, s->kb, sizeof u->kb);
        u->have_kb = 1;
    }
}

static double dist2(const double a[2], const double b[2])
{
    return hypot(a[0] - b[0], a[1] - b[1]);
}

/* What source_advance() fills beyond the advancement out->adv: */
#define SA_SHIFTS 1 /* tip_shift, shape_shift, shape_error (against the uniform model) */
#define SA_LOADS 2  /* loads, gradient_ratio, out_of_plane */

/* somac_advance_source() with the uniform model's advancement uni given
 * (NULL: solved into out->uniform, as the public call does; else
 * out->uniform is not written) and only the parts `fill` asks for (the
 * others' scalars 0, their loads unset).  A part left out only drops
 * numbers: state t's loads evaluate the source where the converged solve of
 * state t already did (the same alpha and theta), so they cannot fail
 * where the solve did not. */
static int source_advance(somac *s, double gamma, int open_loop, const somac_advance *uni,
                          int fill, somac_source_advance *out)
{
    if (!s->valid)
        return SOMAC_EINVAL;
    /* the scalars only: the advancements' headers are set by their solves and
     * the states and loads t = 2..N written below (the whole struct is 250 kB) */
    out->open_loop = open_loop;
    out->tip_shift = out->shape_shift = out->shape_error = 0.0;
    out->gradient_ratio = out->out_of_plane = 0.0;
    double kb[SOMAC_MAX_SEGMENTS];
    int rc = somac_kb(s, kb);
    if (rc)
        return rc;
    if (!uni) {
        somac u;
        uniform_twin(s, &u);
        if ((rc = somac_advance_gamma(&u, gamma, &out->uniform)) != SOMAC_OK)
            return somac__fail(s, rc, "uniform model: %s", somac_errmsg(&u));
        uni = &out->uniform;
    }
    somac_advance *a = &out->adv;
    int N = s->d.segments;
    if (!open_loop) {
        if ((rc = somac_advance_gamma(s, gamma, a)) != SOMAC_OK)
            return rc;
    } else {
        memcpy(a, uni, offsetof(somac_advance, state)); /* the header */
        for (int t = 2; t <= N; t++) {
            const somac_state *us = &uni->state[t - 2];
            somac__problem p = {.s = s, .kind = SOMAC__FORWARD, .t = t, .kb = kb,
                                .theta = us->theta};
            double x[SOMAC__NMAX];
            memcpy(x, us->alpha, sizeof(double) * (size_t)t);
            somac_state *st = &a->state[t - 2];
            double x0[SOMAC__NMAX];
            memcpy(x0, x, sizeof x0);
            if (somac__solve_state(&p, x, st) != SOMAC_OK) {
                char what[96];
                snprintf(what, sizeof what, "open loop toward gamma = %.4g deg: state t = %d",
                         gamma * 180.0 / M_PI, t);
                if ((rc = somac__source_fail(s, &p, x0, what))
                    || (rc = somac__source_fail(s, &p, x, what)))
                    return rc;
                return somac__stage_fail(s, &p, &st->stats, what);
            }
            a->pivot[t - 2][0] = st->pos[t - 1][0];
            a->pivot[t - 2][1] = st->pos[t - 1][1];
        }
        somac_pivot_errors(N - 1, (const double(*)[2])a->pivot, &a->sigma, &a->dmax);
    }
    for (int t = 2; t <= N; t++) {
        const somac_state *st = &a->state[t - 2], *us = &uni->state[t - 2];
        if (fill & SA_SHIFTS) {
            out->tip_shift = fmax(out->tip_shift, dist2(st->pos[0], us->pos[0]));
            for (int i = 0; i <= t; i++)
                out->shape_shift = fmax(out->shape_shift, dist2(st->pos[i], us->pos[i]));
        }
        if (!(fill & SA_LOADS))
            continue;
        if ((rc = somac_state_loads(s, st, &out->loads[t - 2])) != SOMAC_OK)
            return rc;
        const somac_loads *L = &out->loads[t - 2];
        /* the pivot spring of state t is spring t (distal end at magnet t) */
        double r = fabs(L->force_torque[t - 1]) / fabs(L->field_torque[t - 1]);
        out->gradient_ratio = fmax(out->gradient_ratio, r);
        for (int i = 0; i < t; i++)
            out->out_of_plane = fmax(out->out_of_plane, fabs(L->force[i][0]));
    }
    if (fill & SA_SHIFTS)
        out->shape_error = somac_shape_error(a, uni);
    a->status = SOMAC_OK;
    return somac__ok(s);
}

int somac_advance_source(somac *s, double gamma, int open_loop, somac_source_advance *out)
{
    return source_advance(s, gamma, open_loop, NULL, SA_SHIFTS | SA_LOADS, out);
}

/* The two setups of the paper's experiments (data/coils_paper.ini,
 * data/epm_ur5e.ini; tests/test_source_eq.c checks the files against
 * these). */
void somac_setup_coils_paper(somac_source_spec *sp)
{
    memset(sp, 0, sizeof *sp);
    sp->kind = SOMAC_SOURCE_COILS;
    sp->radius = 30e-3;     /* fitted to 42/38/42 mT at -15/0/+15 mm: */
    sp->separation = 42.80e-3; /* somac_coil_pair_fit() gives 42.80 mm */
    sp->centre[0] = 0.0;
    sp->centre[1] = 15e-3;
}

void somac_setup_epm_ur5e(somac_source_spec *sp)
{
    memset(sp, 0, sizeof *sp);
    sp->kind = SOMAC_SOURCE_MAGNET;
    sp->remanence = 1.44; /* N52-like */
    sp->diameter = 50e-3;
    sp->length = 50e-3;
    sp->height = 63.437e-3; /* somac_epm_height() for 40 mT: 63.4366 mm */
    sp->aim_tip = 1;
}

static double max_shift(const somac_advance *a, const somac_advance *b)
{
    double m = 0.0;
    for (int t = 2; t <= a->segments; t++)
        for (int i = 0; i <= t; i++)
            m = fmax(m, dist2(a->state[t - 2].pos[i], b->state[t - 2].pos[i]));
    return m;
}

int somac__study_open(const somac_design *d, const double *kb, somac__study *st, char *msg,
                      size_t msglen)
{
    st->sd = NULL;
    if (!(st->s = somac_create(d))) {
        if (msg && msglen)
            snprintf(msg, msglen, "out of memory");
        return SOMAC_ENOMEM;
    }
    int rc = somac_status_of(st->s);
    if (rc == SOMAC_OK && d->source.kind == SOMAC_SOURCE_MAGNET && !d->source.dipole) {
        somac_design dd = *d;
        dd.source.dipole = 1;
        if (!(st->sd = somac_create(&dd)))
            rc = SOMAC_ENOMEM;
        else
            rc = somac_status_of(st->sd);
    }
    if (rc != SOMAC_OK) {
        if (msg && msglen)
            snprintf(msg, msglen, "%s",
                     rc == SOMAC_ENOMEM ? "out of memory" : somac_errmsg(st->s));
        somac__study_close(st);
        return rc;
    }
    for (int k = 0; kb && k < 2; k++) {
        somac *x = k ? st->sd : st->s;
        if (x) {
            memcpy(x->kb, kb, sizeof(double) * (size_t)d->segments);
            x->have_kb = 1;
        }
    }
    return SOMAC_OK;
}

void somac__study_close(somac__study *st)
{
    somac_free(st->s);
    somac_free(st->sd);
    st->s = st->sd = NULL;
}

void somac__study_row(somac__study *st, double gamma, const somac_advance *uni,
                      somac_source_advance *buf, somac_gradient_row *r)
{
    somac *s = st->s, *sd = st->sd;
    somac_source_advance *c = &buf[0], *o = &buf[1], *dp = &buf[2];
    memset(r, 0, sizeof *r);
    r->gamma = gamma;
    if ((r->status = source_advance(s, gamma, 0, uni, SA_SHIFTS | SA_LOADS, c)) != SOMAC_OK) {
        snprintf(r->reason, sizeof r->reason, "%s", somac_errmsg(s));
        return;
    }
    if (!uni) /* the compensated, open-loop and dipole advancements' uniform
               * models are the same: solved once */
        uni = &c->uniform;
    if ((r->status = source_advance(s, gamma, 1, uni, SA_SHIFTS, o)) != SOMAC_OK) {
        snprintf(r->reason, sizeof r->reason, "%s", somac_errmsg(s));
        return;
    }
    r->ratio = c->gradient_ratio;
    r->sigma = c->adv.sigma;
    r->dmax = c->adv.dmax;
    r->sigma_open = o->adv.sigma;
    r->dmax_open = o->adv.dmax;
    r->sigma_uniform = uni->sigma;
    r->shape_comp = c->shape_error;
    r->shape_open = o->shape_error;
    r->tip_comp = c->tip_shift;
    r->tip_open = o->tip_shift;
    r->out_of_plane = c->out_of_plane;
    if (sd) {
        if ((r->status = source_advance(sd, gamma, 0, uni, 0, dp)) != SOMAC_OK) {
            snprintf(r->reason, sizeof r->reason, "dipole model: %s", somac_errmsg(sd));
            return;
        }
        r->dipole_diff = max_shift(&dp->adv, &c->adv);
    }
}

int somac_gradient_study(const somac_design *d, int n, const double *gamma,
                         somac_gradient_row *rows, char *msg, size_t msglen)
{
    somac__study st;
    int rc = somac__study_open(d, NULL, &st, msg, msglen);
    if (rc != SOMAC_OK)
        return rc;
    somac_source_advance *buf = malloc(3 * sizeof *buf);
    if (!buf) {
        somac__study_close(&st);
        return SOMAC_ENOMEM;
    }
    for (int g = 0; g < n; g++)
        somac__study_row(&st, gamma[g], NULL, buf, &rows[g]);
    free(buf);
    somac__study_close(&st);
    return SOMAC_OK;
}

int somac_actuation_of(somac *s, const somac_state *st, somac_actuation *out)
{
    memset(out, 0, sizeof *out);
    const somac_source_spec *sp = &s->d.source;
    out->kind = sp->kind;
    out->theta = st->theta;
    double u[3] = {0.0, -sin(st->theta), cos(st->theta)};
    if (sp->kind == SOMAC_SOURCE_MAGNET) {
        double a[2] = {sp->aim_tip ? st->pos[0][0] : sp->aim[0],
                       sp->aim_tip ? st->pos[0][1] : sp->aim[1]};
        out->centre[0] = sp->height;
        out->centre[1] = a[0];
        out->centre[2] = a[1];
        for (int i = 0; i < 3; i++)
            out->axis[i] = -u[i];
        /* the rotation about +x by theta + pi takes +z to -u(theta) */
        double half = 0.5 * (st->theta + M_PI);
        double sg = cos(half) < 0.0 ? -1.0 : 1.0; /* w >= 0 */
        out->quat[0] = sg * cos(half);
        out->quat[1] = sg * sin(half);
    } else if (sp->kind == SOMAC_SOURCE_SYSTEM && s->src) {
        while (out->n_coils < SOMAC_SPEC_MAX_COILS && sp->coil[out->n_coils].radius > 0.0)
            out->n_coils++;
        out->centre[1] = sp->aim[0];
        out->centre[2] = sp->aim[1];
        for (int i = 0; i < 3; i++)
            out->axis[i] = u[i];
        if (somac_coil_system_currents(s->src, st->theta, out->currents, &out->residual,
                                       &out->n_bound))
            return somac__fail(s, SOMAC_EINVAL, "coil system: no currents for theta = %g deg",
                               st->theta * 180.0 / M_PI);
    } else if (sp->kind == SOMAC_SOURCE_COILS) {
        out->current = somac_coil_pair_current(sp->radius, sp->separation, s->d.field);
        out->centre[1] = sp->centre[0];
        out->centre[2] = sp->centre[1];
        for (int i = 0; i < 3; i++)
            out->axis[i] = u[i];
    } else {
        for (int i = 0; i < 3; i++)
            out->axis[i] = u[i];
    }
    return somac_state_loads(s, st, &out->loads);
}
