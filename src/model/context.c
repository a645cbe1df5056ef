/* context.c -- the context that carries a design, its derived model
 * constants, the solver options and the last error. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>

#include "model_impl.h"

void somac_solver_default(somac_solver_opts *o)
{
    o->ftol = 1e-12;
    o->max_iter = 60;
    o->alpha_max = M_PI;
    o->alpha_min = 0.0;
    o->fallback = 1;
}

int somac__fail(somac *s, int status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(s->err, sizeof s->err, fmt, ap);
    va_end(ap);
    return s->status = status;
}

int somac__ok(somac *s)
{
    s->err[0] = '\0';
    return s->status = SOMAC_OK;
}

void somac__init(somac *s, const somac_design *d)
{
    memset(s, 0, sizeof *s);
    s->d = *d;
    somac_solver_default(&s->opts);
    if (somac_design_check(d, s->err, sizeof s->err) != SOMAC_OK) {
        s->status = SOMAC_EINVAL;
        return;
    }
    s->valid = 1;
    s->lm = d->magnet_length;
    s->h = 0.5 * d->magnet_length;
    s->ls = somac_design_spring_length(d);
    s->m = somac_design_dipole_moment(d);
    s->Bu = d->field;
    s->kdip = SOMAC__MU0 / (4.0 * M_PI) * s->m * s->m;
    if (d->n_stiffness) {
        memcpy(s->kb, d->stiffness, sizeof(double) * (size_t)d->segments);
        s->have_kb = 1;
    }
}

somac *somac_create(const somac_design *d)
{
    somac *s = malloc(sizeof *s);
    if (!s)
        return NULL;
    gsl_set_error_handler_off();
    somac__init(s, d);
    if (s->valid && d->source.kind != SOMAC_SOURCE_UNIFORM) {
        somac_source *src;
        char why[200];
        if (somac_source_from_spec(&d->source, d->field, &src, why, sizeof why)) {
            s->valid = 0;
            somac__fail(s, SOMAC_EINVAL, "source: %s", why);
        } else {
            somac_set_source(s, src);
        }
    }
    return s;
}

void somac_free(somac *s)
{
    if (s)
        somac_source_free(s->src);
    free(s);
}

somac__field somac__field_ctx(const somac *s)
{
    const somac_design *d = &s->d;
    double r = 0.5 * d->magnet_diameter;
    /* gravity on each magnet: rho V g along the in-plane direction */
    double w = d->magnet_density * M_PI * r * r * d->magnet_length * d->gravity;
    somac__field f = {s->general || w != 0.0, s->general ? s->src : NULL, s->m * s->Bu,
                      s->Bu, {0.0, -w * sin(d->gravity_direction), w * cos(d->gravity_direction)}};
    return f;
}

somac__field somac__field_design(const somac *s)
{
    return (somac__field){0, NULL, s->m * s->d.field, s->d.field, {0.0, 0.0, 0.0}};
}

void somac_set_source(somac *s, somac_source *src)
{
    double strength;
    somac_source_free(s->src);
    s->src = src;
    s->general = src && !somac_source_uniform_strength(src, &strength);
    s->Bu = src && !s->general ? strength : s->d.field;
}

const somac_source *somac_get_source(const somac *s)
{
    return s->src;
}

int somac_status_of(const somac *s)
{
    return s->status;
}

const char *somac_errmsg(const somac *s)
{
    return s->err[0] ? s->err : somac_strerror(s->status);
}

const somac_design *somac_get_design(const somac *s)
{
    return &s->d;
}

void somac_set_solver(somac *s, const somac_solver_opts *o)
{
    s->opts = *o;
}
