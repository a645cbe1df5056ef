/* optimize.c -- the best buildable design over free parameters (issue 12).
 *
 * Each evaluation re-runs the recursive stiffness design (Section III-C) of
 * the candidate, advances it toward gamma = 0..2 alpha_d (Section IV-A) and
 * takes the worst sigma_gamma (eq. 14) or the worst mean bending efficiency
 * (Section IV-C); the buildability constraint is the largest relative error
 * e_kb = |k_b* - k_b| / k_b from each designed k_b to the nearest spring of
 * the design's grid (Wahl, Section V) or of a catalogue.  NLopt's COBYLA
 * minimises over the unit cube of the free parameters; N is an outer loop.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <nlopt.h>

#include "somac.h"
#include "util/util_impl.h"

#define PENALTY 1e3 /* objective of a design that failed (sigma in mm is << 1) */

typedef struct {
    somac_design base;
    const somac_optimize_opts *o;
    int nfree, which[3];       /* free parameter indices (0 beta, 1 |B|, 2 r_d) */
    double lo[3], hi[3];
    somac_optimize_result *r;
    int cap, oom;
    somac_optimize_point last; /* the point of the last evaluation */
    double last_x[3];
    int have_last;
} opt_ctx;

static double *param(somac_design *d, int i)
{
    return i == 0 ? &d->beta : i == 1 ? &d->field : &d->bend_radius;
}

/* the nearest buildable k_b* to kb: e_kb */
static double nearest_ekb(const opt_ctx *c, const somac_design *d, double kb)
{
    double best = HUGE_VAL;
    if (c->o->catalogue) {
        for (int i = 0; i < c->o->ncatalogue; i++) {
            somac_spring_props pr;
            const somac_catalogue_item *it = &c->o->catalogue[i];
            if (somac_spring_eval(&it->spring, d, &pr, NULL, 0) || !pr.fits || !pr.solid_ok)
                continue;
            best = fmin(best, somac_spring_ekb(it->kb, kb));
        }
        return best;
    }
    somac_spring sp;
    somac_spring_default(&sp);
    somac_spring_grid g;
    somac_spring_grid_for(d, &g);
    somac_spring_candidate *cs = NULL;
    int n = 0;
    if (somac_spring_search(&sp, d, &g, kb, &cs, &n, NULL, 0) == SOMAC_OK && n > 0)
        best = cs[0].error;
    somac_spring_candidates_free(cs);
    return best;
}

static void evaluate(opt_ctx *c, const somac_design *d, somac_optimize_point *p)
{
    memset(p, 0, sizeof *p);
    p->segments = d->segments;
    p->beta = d->beta;
    p->field = d->field;
    p->bend_radius = d->bend_radius;
    p->sigma_worst = HUGE_VAL;
    p->ekb_worst = HUGE_VAL;
    somac *s = somac_create(d);
    somac_advance *a = malloc(sizeof *a);
    double kb[SOMAC_MAX_SEGMENTS];
    if (!s || !a) {
        p->status = SOMAC_ENOMEM;
        c->oom = 1;
        goto done;
    }
    if ((p->status = somac_status_of(s)) != SOMAC_OK || (p->status = somac_kb(s, kb)) != SOMAC_OK)
        goto done;
    somac_axis gam;
    somac_gamma_axis_default(d, &gam);
    double sig = 0.0, bend = HUGE_VAL;
    for (int g = 0; g < gam.n; g++) {
        double gv = somac_axis_value(&gam, g);
        if ((p->status = somac_advance_gamma(s, gv, a)) != SOMAC_OK)
            goto done;
        sig = fmax(sig, a->sigma);
        somac_efficiency e;
        if (gv >= M_PI / 6 * (1 - 1e-12) && somac_efficiency_of(s, a, &e) == SOMAC_OK
            && e.bending_defined)
            bend = fmin(bend, e.bending_mean);
    }
    p->sigma_worst = sig;
    p->bending_worst = isfinite(bend) ? bend : 0.0;
    double ek = 0.0;
    for (int n = 0; n < d->segments; n++)
        ek = fmax(ek, nearest_ekb(c, d, kb[n]));
    p->ekb_worst = ek;
    p->buildable = ek <= c->o->ekb_max;
done:
    free(a);
    somac_free(s);
}

static double objective_of(const opt_ctx *c, const somac_optimize_point *p)
{
    if (p->status != SOMAC_OK)
        return PENALTY;
    return c->o->objective == SOMAC_OPT_EFFICIENCY ? -p->bending_worst : p->sigma_worst * 1e3;
}

static void point_at(opt_ctx *c, const double *x)
{
    if (c->have_last && !memcmp(x, c->last_x, sizeof(double) * (size_t)c->nfree))
        return;
    somac_design d = c->base;
    for (int i = 0; i < c->nfree; i++) {
        int k = c->which[i];
        *param(&d, k) = c->lo[k] + fmin(1.0, fmax(0.0, x[i])) * (c->hi[k] - c->lo[k]);
    }
    evaluate(c, &d, &c->last);
    memcpy(c->last_x, x, sizeof(double) * (size_t)c->nfree);
    c->have_last = 1;
    somac_optimize_result *r = c->r;
    if (r->ntrace == c->cap) {
        int cap = c->cap ? 2 * c->cap : 64;
        somac_optimize_point *t = realloc(r->trace, sizeof *t * (size_t)cap);
        if (!t) {
            c->oom = 1;
            return;
        }
        r->trace = t;
        c->cap = cap;
    }
    r->trace[r->ntrace++] = c->last;
    if (c->last.status == SOMAC_OK && c->last.buildable
        && (!r->found || objective_of(c, &c->last) < objective_of(c, &r->best_point))) {
        r->found = 1;
        r->best_point = c->last;
        r->best = d;
    }
}

static double f_obj(unsigned n, const double *x, double *grad, void *data)
{
    (void)n;
    (void)grad; /* derivative-free */
    opt_ctx *c = data;
    point_at(c, x);
    if (c->oom)
        return HUGE_VAL;
    return objective_of(c, &c->last);
}

static double f_ekb(unsigned n, const double *x, double *grad, void *data)
{
    (void)n;
    (void)grad;
    opt_ctx *c = data;
    point_at(c, x);
    /* e_kb - e_max <= 0; a failed design counts as far from buildable */
    return c->last.status == SOMAC_OK ? fmin(c->last.ekb_worst, 10.0) - c->o->ekb_max : 10.0;
}

void somac_optimize_free(somac_optimize_result *r)
{
    if (r) {
        free(r->trace);
        r->trace = NULL;
        r->ntrace = 0;
    }
}

int somac_optimize(const somac_design *d, const somac_optimize_opts *o0,
                   somac_optimize_result *out, char *msg, size_t msglen)
{
    memset(out, 0, sizeof *out);
    out->best = *d;
    somac_optimize_opts o = *o0;
    if (!o.free)
        o.free = SOMAC_OPT_BETA | SOMAC_OPT_FIELD;
    if (o.free & ~7)
        return somac__msg(msg, msglen, "unknown free parameter mask %d", o.free);
    if (!o.ekb_max)
        o.ekb_max = 0.05;
    if (!(o.ekb_max > 0.0))
        return somac__msg(msg, msglen, "e_kb bound must be positive");
    if (!o.maxeval)
        o.maxeval = 80;
    if (o.maxeval < 1 || o.maxeval > 100000)
        return somac__msg(msg, msglen, "evaluations per N must be in 1..100000");
    if (!o.seg_min)
        o.seg_min = o.seg_max = d->segments;
    if (o.seg_min < 2 || o.seg_max > SOMAC_MAX_SEGMENTS || o.seg_min > o.seg_max)
        return somac__msg(msg, msglen, "segments range must lie in 2..%d, FROM <= TO",
                          SOMAC_MAX_SEGMENTS);
    opt_ctx c = {.base = *d, .o = &o, .r = out};
    c.base.n_stiffness = 0; /* the stiffness design is re-run */
    double dl[3] = {5.0 * M_PI / 180, 0.5 * d->field, fmax(0.55 * d->magnet_diameter, 0.5 * d->bend_radius)};
    double dh[3] = {45.0 * M_PI / 180, 1.5 * d->field, 2.0 * d->bend_radius};
    for (int k = 0; k < 3; k++) {
        c.lo[k] = o.lo[k] ? o.lo[k] : dl[k];
        c.hi[k] = o.hi[k] ? o.hi[k] : dh[k];
        if ((o.free >> k & 1) && !(c.lo[k] < c.hi[k]))
            return somac__msg(msg, msglen, "bound %d: FROM must be below TO", k + 1);
        if (o.free >> k & 1)
            c.which[c.nfree++] = k;
    }
    for (int N = o.seg_min; N <= o.seg_max; N++) {
        c.base.segments = N;
        c.have_last = 0;
        nlopt_opt opt = nlopt_create(NLOPT_LN_COBYLA, (unsigned)c.nfree);
        if (!opt)
            goto oom;
        double lb[3] = {0, 0, 0}, ub[3] = {1, 1, 1}, x[3], step[3] = {0.25, 0.25, 0.25}, fx;
        for (int i = 0; i < c.nfree; i++) {
            int k = c.which[i];
            x[i] = fmin(1.0, fmax(0.0, (*param(&c.base, k) - c.lo[k]) / (c.hi[k] - c.lo[k])));
        }
        nlopt_set_lower_bounds(opt, lb);
        nlopt_set_upper_bounds(opt, ub);
        nlopt_set_initial_step(opt, step);
        nlopt_set_min_objective(opt, f_obj, &c);
        nlopt_add_inequality_constraint(opt, f_ekb, &c, 1e-4);
        nlopt_set_maxeval(opt, o.maxeval);
        nlopt_set_xtol_rel(opt, 1e-4);
        nlopt_optimize(opt, x, &fx); /* the best buildable point is kept by point_at */
        nlopt_destroy(opt);
        if (c.oom)
            goto oom;
    }
    return SOMAC_OK;
oom:
    somac_optimize_free(out);
    somac__msg(msg, msglen, "out of memory in the optimisation");
    return SOMAC_ENOMEM;
}
