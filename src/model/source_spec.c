/* source_spec.c -- the field source a design names ([source] in design
 * files, somac_source_spec) built as a field object. */
#include "model_impl.h"

int somac_source_from_spec(const somac_source_spec *sp, double strength, somac_source **out,
                           char *msg, size_t msglen)
{
    *out = NULL;
    if (sp->kind == SOMAC_SOURCE_COILS) {
        double c[3] = {0.0, sp->centre[0], sp->centre[1]};
        return somac_source_coil_pair(sp->radius, sp->separation, c, strength, out, msg,
                                      msglen);
    }
    if (sp->kind == SOMAC_SOURCE_MAGNET) {
        somac_magnet m = {sp->remanence, sp->diameter, sp->length,
                          sp->dipole ? SOMAC_MAGNET_DIPOLE : SOMAC_MAGNET_CYLINDER};
        double aim[3] = {0.0, sp->aim[0], sp->aim[1]};
        return somac_source_epm(&m, sp->height, sp->aim_tip ? NULL : aim, out, msg, msglen);
    }
    if (sp->kind == SOMAC_SOURCE_SYSTEM) {
        somac_coil coils[SOMAC_SPEC_MAX_COILS];
        int n = 0;
        for (; n < SOMAC_SPEC_MAX_COILS && sp->coil[n].radius > 0.0; n++) {
            const somac_coil_spec *c = &sp->coil[n];
            somac_coil_loop(&coils[n], c->centre, c->axis, c->radius, c->current);
            coils[n].turns = c->turns > 0.0 ? c->turns : 1.0;
        }
        somac_coil_system_spec sys = {.n = n, .coils = coils,
                                      .aim = {0.0, sp->aim[0], sp->aim[1]},
                                      .strength = strength,
                                      .gradient_weight = sp->gradient_weight};
        return somac_source_coil_system(&sys, out, msg, msglen);
    }
    return somac_source_uniform(strength, out, msg, msglen);
}
