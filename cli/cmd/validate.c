/* cmd_validate.c -- somac validate: measured shapes against the model
 * (registration, shape and pivot errors, triangulation, calibration). */
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "write/figure.h"
#include "write/plots.h"

static const char help[] =
    "Usage: somac validate MEASURED.csv [DESIGN] [--set S.K=VALUE]... [--out DIR]\n"
    "                      [--cameras FILE] [--calibrate] [--fit-offset] [--no-figures]\n"
    "                      [--json]\n"
    "\n"
    "The model against measured magnet centres (paper Section VI-B, C):\n"
    "registration onto the base feature points, the shape error of every shape\n"
    "trial (RMSE over the t+1 magnets against the forward model at the same theta\n"
    "and t), the steering-pivot errors sigma_gamma and d_gamma,max of every pivot\n"
    "trial and the tip error against the advancement, as mean +- sd.\n"
    "\n"
    "  MEASURED.csv         columns experiment (theta | gamma), angle [deg], t,\n"
    "                       trial, point (base1, base2, base3, 1..t+1), x, y, z [mm]\n"
    "  --cameras FILE       the file has pixel columns u1, v1, u2, v2 [px] instead;\n"
    "                       points are triangulated with the two 3x4 projection\n"
    "                       matrices of FILE ('P1: 12 numbers', 'P2: ...', 'unit: mm')\n"
    "  --calibrate          also fit scales on the remanence and the stiffnesses\n"
    "  --fit-offset         ... and a field-angle offset\n"
    "  --out DIR            report.md, validation.json, CSV tables and figures\n"
    "                       (default somac-validate)\n"
    "  --no-figures         tables and report only\n"
    "  --json               print validation.json on stdout\n"
    "\n"
    "Frame: origin at the midpoint of base points 2 and 3 (the base magnet), z from\n"
    "base point 1 toward it (distal), y toward base point 2; the catheter bends\n"
    "toward -y for a positive field angle.\n";

#define MM(x) ((x) * 1e3)

static json_t *stat_json(const somac_stat *s, double scale)
{
    return cli_jpack("{s:f, s:f, s:i}", "mean", s->mean * scale, "sd", s->sd * scale, "n", s->n);
}

static json_t *to_json(const somac_measurements *m, const somac_validation *v,
                       const somac_calibration *cal)
{
    json_t *groups = json_array(), *pivot = json_array(), *samples = json_array();
    for (int g = 0; g < v->ngroups; g++)
        json_array_append_new(groups, cli_jpack("{s:f, s:i, s:o}", "theta", v->groups[g].theta,
                                                "t", v->groups[g].t, "error",
                                                stat_json(&v->groups[g].error, 1)));
    for (int g = 0; g < v->npivot; g++) {
        const somac_pivot_group *p = &v->pivot[g];
        json_array_append_new(pivot, cli_jpack("{s:f, s:o, s:o, s:o}", "gamma", p->gamma, "sigma",
                                               stat_json(&p->sigma, 1), "dmax",
                                               stat_json(&p->dmax, 1), "tip",
                                               stat_json(&p->tip, 1)));
    }
    for (int j = 0; j < m->n; j++)
        if (v->sample_error[j] >= 0)
            json_array_append_new(samples, cli_jpack("{s:f, s:i, s:i, s:f, s:f}", "theta",
                                                     m->cap[j].angle, "t", m->cap[j].t, "trial",
                                                     m->cap[j].trial, "error", v->sample_error[j],
                                                     "registration_rmse", m->cap[j].reg_rmse));
    json_t *root = cli_jpack("{s:s, s:f, s:o, s:o, s:o, s:o, s:o, s:o, s:i}", "status", "ok",
                             "registration_rmse", v->registration_rmse, "shape",
                             stat_json(&v->shape, 1), "shape_groups", groups, "shape_samples",
                             samples, "pivot", pivot, "sigma", stat_json(&v->sigma, 1), "dmax",
                             stat_json(&v->dmax, 1), "failed", v->failed);
    if (root)
        json_object_set_new(root, "tip", stat_json(&v->tip, 1));
    if (root && cal)
        json_object_set_new(
            root, "calibration",
            cli_jpack("{s:f, s:f, s:f, s:f, s:f, s:f, s:f, s:f, s:f, s:f, s:f, s:i}", "ratio",
                      cal->ratio, "ratio_se", cal->ratio_se, "remanence_scale",
                      cal->remanence_scale, "remanence_se", cal->remanence_se, "stiffness_scale",
                      cal->stiffness_scale, "stiffness_se", cal->stiffness_se, "theta_offset",
                      cal->theta_offset, "theta_offset_se", cal->theta_offset_se, "correlation",
                      cal->correlation, "error_before", cal->error_before, "error_after",
                      cal->error_after, "iterations", cal->iterations));
    if (root && cal)
        json_object_set_new(json_object_get(root, "calibration"), "remanence_fixed",
                            json_boolean(cal->remanence_fixed));
    return root;
}

static void report(FILE *f, const char *path, const somac_measurements *m,
                   const somac_validation *v, const somac_calibration *cal)
{
    fprintf(f, "# somac validate: %s\n\n", path);
    fprintf(f, "%d captures%s; mean registration RMSE of the base points %.4f mm "
               "(paper: 0.039 mm shape trials, 0.049 mm pivot trials).\n\n",
            m->n, m->triangulated ? " (triangulated)" : "", MM(v->registration_rmse));
    if (v->nsamples) {
        fprintf(f, "## Shape error (RMSE over the t+1 magnets against the model)\n\n");
        fprintf(f, "| theta [deg] | t | trials | mean [mm] | sd [mm] |\n|---|---|---|---|---|\n");
        for (int g = 0; g < v->ngroups; g++)
            fprintf(f, "| %g | %d | %d | %.4f | %.4f |\n", v->groups[g].theta * RAD2DEG,
                    v->groups[g].t, v->groups[g].error.n, MM(v->groups[g].error.mean),
                    MM(v->groups[g].error.sd));
        fprintf(f, "\nOverall: %.4f +- %.4f mm over %d samples (paper: 1.39 +- 0.56 mm over 150).\n\n",
                MM(v->shape.mean), MM(v->shape.sd), v->shape.n);
    }
    if (v->npivot) {
        fprintf(f, "## Steering pivot and tip (mean +- sd over trials)\n\n");
        fprintf(f, "| gamma [deg] | trials | sigma_gamma [mm] | d_gamma,max [mm] | tip [mm] |\n"
                   "|---|---|---|---|---|\n");
        for (int g = 0; g < v->npivot; g++) {
            const somac_pivot_group *p = &v->pivot[g];
            fprintf(f, "| %g | %d | %.4f +- %.4f | %.4f +- %.4f | ", p->gamma * RAD2DEG,
                    p->sigma.n, MM(p->sigma.mean), MM(p->sigma.sd), MM(p->dmax.mean),
                    MM(p->dmax.sd));
            if (p->tip.n) /* no model at this gamma: no tip error */
                fprintf(f, "%.4f +- %.4f |\n", MM(p->tip.mean), MM(p->tip.sd));
            else
                fprintf(f, "- |\n");
        }
        fprintf(f, "\nOverall: sigma %.4f +- %.4f mm, d_max %.4f +- %.4f mm, tip %.4f +- %.4f mm "
                   "(paper: 0.35 +- 0.10, 0.89 +- 0.25, 1.26 +- 0.17 mm).\n\n",
                MM(v->sigma.mean), MM(v->sigma.sd), MM(v->dmax.mean), MM(v->dmax.sd),
                MM(v->tip.mean), MM(v->tip.sd));
    }
    if (v->failed)
        fprintf(f, "%d captures have no model (the solver did not converge) and are left out.\n\n",
                v->failed);
    if (cal) {
        fprintf(f, "## Calibration (nonlinear least squares on the shape trials)\n\n");
        fprintf(f, "| parameter | fitted | standard error |\n|---|---|---|\n");
        if (cal->remanence_fixed)
            fprintf(f, "| remanence scale | 1 (held: see below) | - |\n");
        else
            fprintf(f, "| remanence scale | %.5f | %.5f |\n", cal->remanence_scale,
                    cal->remanence_se);
        fprintf(f, "| stiffness scale | %.5f | %.5f |\n", cal->stiffness_scale, cal->stiffness_se);
        fprintf(f, "| remanence / stiffness | %.5f | %.5f |\n", cal->ratio, cal->ratio_se);
        if (cal->fit_offset)
            fprintf(f, "| field-angle offset [deg] | %.4f | %.4f |\n", cal->theta_offset * RAD2DEG,
                    cal->theta_offset_se * RAD2DEG);
        if (cal->remanence_fixed)
            fprintf(f, "\nThe free fit drove the two scales apart to the edge of their range: "
                       "these shapes do not determine them separately (the field torque sees "
                       "only remanence / stiffness; the small dipole interaction the rest), so "
                       "the remanence scale was held at 1 and the ratio fitted.");
        else
            fprintf(f, "\nCorrelation of the two scales: %.4f%s.", cal->correlation,
                    fabs(cal->correlation) > 0.95 ? " (the data fix mainly their ratio: the "
                                                    "field torque sees remanence / stiffness "
                                                    "only, the small dipole interaction the rest)"
                                                  : "");
        fprintf(f, " Mean shape error %.4f mm before, %.4f mm after (%d iterations).\n",
                MM(cal->error_before), MM(cal->error_after), cal->iterations);
        fprintf(f, "Standard errors assume independent residuals; registration errors are shared "
                   "by all magnets of a capture, so they understate the uncertainty when the "
                   "registration RMSE is not small.\n");
    }
}

static int figures(outdir *o, const somac *s, const somac_measurements *m,
                   const somac_validation *v)
{
    int N = somac_get_design(s)->segments, rc = 0;
    /* Fig. 7: per length, model curves per theta and the measured magnets */
    double thetas[32];
    int nth = 0;
    for (int g = 0; g < v->ngroups; g++) {
        int k;
        for (k = 0; k < nth; k++)
            if (thetas[k] == v->groups[g].theta)
                break;
        if (k == nth && nth < 32)
            thetas[nth++] = v->groups[g].theta;
    }
    if (nth) {
        int np = N, nk = np * nth;
        somac_state *st = calloc((size_t)nk, sizeof *st);
        const somac_state **sp = calloc((size_t)nk, sizeof *sp);
        double (**pts)[2] = calloc((size_t)nk, sizeof *pts);
        int *npts = calloc((size_t)nk, sizeof *npts);
        if (!st || !sp || !pts || !npts) {
            free(st);
            free(sp);
            free(pts);
            free(npts);
            return -1;
        }
        somac *sc = somac_create(somac_get_design(s));
        char pt[SOMAC_MAX_SEGMENTS][48], ct[32][48];
        const char *ptp[SOMAC_MAX_SEGMENTS], *ctp[32];
        int used = 0;
        for (int t = 1; t <= N; t++) {
            snprintf(pt[t - 1], sizeof pt[0], "length %d (t = %d)", t - 1, t);
            ptp[t - 1] = pt[t - 1];
            for (int a = 0; a < nth; a++) {
                int k = (t - 1) * nth + a, have = 0;
                for (int j = 0; j < m->n; j++)
                    if (m->cap[j].experiment == SOMAC_EXP_SHAPE && m->cap[j].t == t
                        && m->cap[j].angle == thetas[a])
                        npts[k] += t + 1, have = 1;
                if (!have)
                    continue;
                used |= 1 << (t - 1);
                pts[k] = malloc(sizeof(double[2]) * (size_t)npts[k]);
                int q = 0;
                for (int j = 0; j < m->n && pts[k]; j++)
                    if (m->cap[j].experiment == SOMAC_EXP_SHAPE && m->cap[j].t == t
                        && m->cap[j].angle == thetas[a])
                        for (int i = 0; i <= t; i++, q++)
                            memcpy(pts[k][q], m->cap[j].yz[i], sizeof(double[2]));
                if (sc && somac_shape_state(sc, thetas[a], t, &st[k]) == SOMAC_OK)
                    sp[k] = &st[k];
            }
        }
        for (int a = 0; a < nth; a++) {
            snprintf(ct[a], sizeof ct[0], "{/Symbol q} = %g\xc2\xb0", thetas[a] * RAD2DEG);
            ctp[a] = ct[a];
        }
        /* only the lengths that were measured, in order */
        int lo = 0, hi = N - 1;
        while (lo < N && !(used & (1 << lo)))
            lo++;
        while (hi > lo && !(used & (1 << hi)))
            hi--;
        if (lo < N)
            rc |= plot_shapes_measured(o, "validate_shapes", sc, hi - lo + 1, nth, sp + lo * nth,
                                       ptp + lo, ctp, (const double (*const *)[2])(pts + lo * nth),
                                       npts + lo * nth, 380 * (hi - lo + 1), 560);
        for (int k = 0; k < nk; k++)
            free(pts[k]);
        free(st);
        free(sp);
        free(pts);
        free(npts);
        somac_free(sc);
    }
    if (v->npivot)
        rc |= plot_validation_pivot(o, "validate_pivot", v);
    return rc ? -1 : 0;
}

int cmd_validate(int argc, char **argv)
{
    cli_common c;
    const char *data, *out_s = "somac-validate", *cam_s = NULL;
    int calibrate = 0, fit_offset = 0, nofig = 0;
    cli_opt ex[] = {{.name = "out", .dest = &out_s},
                    {.name = "cameras", .dest = &cam_s},
                    {.name = "calibrate", .flag = &calibrate},
                    {.name = "fit-offset", .flag = &fit_offset},
                    {.name = "no-figures", .flag = &nofig}};
    int rc = cli_parse_data(argc, argv, "validate", help, ex, 5, &c, &data);
    if (rc != CLI_CONTINUE)
        return rc;
    if (fit_offset)
        calibrate = 1;
    if (!nofig && !fig_available()) {
        cli_error("validate: gnuplot not found on PATH (install gnuplot-nox, or use --no-figures)");
        return EXIT_IO;
    }
    char msg[512];
    double P[24], unit = 1e-3;
    if (cam_s && somac_cameras_read(cam_s, P, &unit, msg, sizeof msg)) {
        cli_error("validate: %s", msg);
        return EXIT_INPUT;
    }
    somac_measurements *m;
    int st = somac_measurements_read(data, cam_s ? P : NULL, unit, &m, msg, sizeof msg);
    if (st) {
        cli_error("validate: %s", msg);
        return cli_exit_for(st);
    }
    double rmse;
    if ((st = somac_register(m, &rmse, msg, sizeof msg))) {
        cli_error("validate: %s: %s", data, msg);
        somac_measurements_free(m);
        return cli_exit_for(st);
    }
    somac *s = somac_create(&c.design);
    somac_validation *v = NULL;
    somac_calibration cal;
    json_t *root = NULL;
    if (!s) {
        cli_error("out of memory");
        somac_measurements_free(m);
        return EXIT_IO;
    }
    if ((st = somac_validate(s, m, &v))) {
        cli_error("validate: %s: %s", data, somac_errmsg(s));
        rc = cli_exit_for(st);
        goto done;
    }
    if (calibrate && (st = somac_calibrate(s, m, fit_offset, &cal))) {
        cli_error("validate: %s", somac_errmsg(s));
        rc = cli_exit_for(st);
        goto done;
    }
    outdir o;
    if ((rc = outdir_begin(&o, out_s)))
        goto done;
    root = to_json(m, v, calibrate ? &cal : NULL);
    cli_write_json(&o, "validation.json", json_incref(root));
    FILE *f;
    if ((f = outdir_open(&o, "report.md"))) {
        report(f, data, m, v, calibrate ? &cal : NULL);
        outdir_close(&o, f, "report.md");
    }
    if ((f = outdir_open(&o, "shape_errors.csv"))) {
        fprintf(f, "theta [deg],t,trial,error [mm],registration_rmse [mm]\n");
        for (int j = 0; j < m->n; j++)
            if (v->sample_error[j] >= 0)
                fprintf(f, "%.10g,%d,%d,%.10g,%.10g\n", m->cap[j].angle * RAD2DEG, m->cap[j].t,
                        m->cap[j].trial, MM(v->sample_error[j]), MM(m->cap[j].reg_rmse));
        outdir_close(&o, f, "shape_errors.csv");
    }
    if ((f = outdir_open(&o, "pivot_errors.csv"))) {
        fprintf(f, "gamma [deg],trials,sigma_mean [mm],sigma_sd [mm],dmax_mean [mm],dmax_sd [mm],"
                   "tip_mean [mm],tip_sd [mm]\n");
        for (int g = 0; g < v->npivot; g++) {
            const somac_pivot_group *p = &v->pivot[g];
            fprintf(f, "%.10g,%d,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g\n", p->gamma * RAD2DEG,
                    p->sigma.n, MM(p->sigma.mean), MM(p->sigma.sd), MM(p->dmax.mean),
                    MM(p->dmax.sd), MM(p->tip.mean), MM(p->tip.sd));
        }
        outdir_close(&o, f, "pivot_errors.csv");
    }
    if (!nofig && figures(&o, s, m, v))
        outdir_error(&o, "validation figures failed");
    if ((rc = outdir_commit(&o)))
        goto done;
    if (c.json) {
        rc = cli_emit_json(json_incref(root));
    } else {
        cli_out co;
        if (!(rc = cli_out_open(&co))) {
            report(co.f, data, m, v, calibrate ? &cal : NULL);
            fprintf(co.f, "\nWritten to %s/.\n", out_s);
            rc = cli_out_emit(&co);
        }
    }
done:
    json_decref(root);
    somac_validation_free(v);
    somac_measurements_free(m);
    somac_free(s);
    return rc;
}
