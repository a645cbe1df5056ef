/* design.c -- the catheter design: the paper's defaults and the derived
 * quantities (spring length, dipole moment, total length). */
#include <string.h>

#include "model_impl.h"

void somac_design_default(somac_design *d)
{
    memset(d, 0, sizeof *d);
    d->remanence = 1.42;
    d->magnet_diameter = 1.5e-3;
    d->magnet_length = 2e-3;
    d->bend_radius = 2e-3;
    d->design_angle = M_PI / 2;
    d->segments = 6;
    d->field = 0.040;
    d->beta = 20.0 * M_PI / 180.0;
    d->lumen_distance = 0.080;
    d->n_stiffness = 0;
}

double somac_design_spring_length(const somac_design *d)
{
    return d->bend_radius * d->design_angle;
}

double somac_design_dipole_moment(const somac_design *d)
{
    double r = 0.5 * d->magnet_diameter;
    return d->remanence * M_PI * r * r * d->magnet_length / SOMAC__MU0;
}

double somac_design_total_length(const somac_design *d)
{
    return d->segments * somac_design_spring_length(d) + (d->segments + 1) * d->magnet_length;
}

double somac_design_gamma_max(const somac_design *d)
{
    return fmin(M_PI, 2.0 * d->design_angle);
}

int somac_design_is_paper(const somac_design *d)
{
    somac_design p;
    somac_design_default(&p);
    return d->remanence == p.remanence && d->magnet_diameter == p.magnet_diameter
           && d->magnet_length == p.magnet_length && d->bend_radius == p.bend_radius
           && d->design_angle == p.design_angle && d->segments == p.segments
           && d->field == p.field && d->beta == p.beta
           && d->lumen_distance == p.lumen_distance && d->n_stiffness == 0
           && d->source.kind == SOMAC_SOURCE_UNIFORM && d->gravity == 0.0;
}
