/* cmd/navigate.c -- somac navigate: the simulated bronchoscopic navigation
 * of the paper's Section VI-D through a phantom's path. */
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "write/figure.h"
#include "write/png.h"

static const char help[] =
    "Usage: somac navigate [FILE] --phantom PHANTOM.json --path NAME [--out DIR]\n"
    "                      [--model-based] [--size PX] [--fov ANGLE] [--step LENGTH]\n"
    "                      [--tol PX] [--budget N] [--theta0 ANGLE] [--reach LENGTH]\n"
    "                      [--frames-every N] [--no-figures] [--set S.K=VALUE]... [--json]\n"
    "\n"
    "Pushes the catheter of the design through the named path of the phantom: the\n"
    "base moves along the path's centreline, the free chain is the model in the EPM's\n"
    "field (the design's [source] if it is an EPM following the tip, else the\n"
    "paper's EPM) with contact against the lumen wall, the camera on magnet 1 sees\n"
    "the airway and a model-free controller (a Jacobian from probing moves, updated\n"
    "by Broyden's rule) turns the field until the detected lumen centre is within\n"
    "the tolerance of the image centre, then pushes.  At each bifurcation the\n"
    "lumen of the path is the operator's choice.\n"
    "\n"
    "  --phantom FILE     phantom JSON (nodes, branches, paths; see somac(1), FILES)\n"
    "  --path NAME        the path to follow\n"
    "  --out DIR          steps.csv, summary.json, endoscope frames frame_K.png (state K)\n"
    "                     every 10 pushes (--frames-every N; at most 200), overview.png/\n"
    "                     .svg/.pdf and animation.gif (the airway with the catheter, top view)\n"
    "  --model-based      steer with the model and the map instead (to compare)\n"
    "  --size PX          camera width = height [400]; --fov ANGLE [120deg]\n"
    "  --step LENGTH      insertion per push [1mm]; --tol PX push tolerance [4 % of size]\n"
    "  --budget N         controller iterations per push [40]\n"
    "  --theta0 ANGLE     start field direction from the base axis [0deg]\n"
    "  --reach LENGTH     the robot's reach from the phantom's robot base [phantom's]\n"
    "  --no-figures       no overview figure (gnuplot)\n"
    "  --json             the summary as JSON: reached, reason, path_length, steps,\n"
    "                     pushes, max_contact_force, max_penetration, min_clearance,\n"
    "                     max_image_error, max_control_error (SI units, px)\n"
    "\n"
    "Exit 0 when the run was simulated, whether the path was reached or not (see\n"
    "reached and reason).\n";

typedef struct {
    outdir *o;
    int written, rc;
} frames_ctx;

static void on_frame(const unsigned char *img, int w, int h, int k, void *user)
{
    frames_ctx *fc = user;
    if (!fc->o || fc->rc || fc->written >= 200)
        return;
    char name[64];
    snprintf(name, sizeof name, "frame_%05d.png", k);
    fc->rc = png_write_grey(fc->o, name, img, w, h);
    fc->written++;
}

static int parse_count(const char *opt, const char *text, int lo, int hi, int *v)
{
    char *end;
    long x = strtol(text, &end, 10);
    if (end == text || *end || x < lo || x > hi) {
        cli_error("--%s: %s is not a whole number in %d..%d", opt, cli_q(text), lo, hi);
        return EXIT_USAGE;
    }
    *v = (int)x;
    return EXIT_OK;
}

static int parse_q(const char *opt, const char *text, somac_quantity q, double *v)
{
    char msg[256];
    if (somac_parse_quantity(text, q, v, msg, sizeof msg)) {
        cli_error("--%s: %s", opt, msg);
        return EXIT_USAGE;
    }
    return EXIT_OK;
}

static void write_csv(FILE *f, const somac_nav_result *r)
{
    fprintf(f, "step,insertion [mm],theta [deg],theta_world [deg],epm_x [mm],epm_y [mm],"
               "epm_z [mm],axis_x,axis_y,axis_z,B_tip_x [mT],B_tip_y [mT],B_tip_z [mT],"
               "err_u [px],err_v [px],detection_error [px],contact_max [N],contact_sum [N],"
               "clearance [mm],blobs,status\n");
    for (int k = 0; k < r->n; k++) {
        const somac_nav_step *s = &r->steps[k];
        fprintf(f, "%d,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.6f,%.6f,%.6f,%.4f,%.4f,%.4f,", k,
                s->insertion * 1e3, s->theta * RAD2DEG, s->theta_world * RAD2DEG,
                s->epm[0] * 1e3, s->epm[1] * 1e3, s->epm[2] * 1e3, s->epm_axis[0],
                s->epm_axis[1], s->epm_axis[2], s->B_tip[0] * 1e3, s->B_tip[1] * 1e3,
                s->B_tip[2] * 1e3);
        if (isfinite(s->err[0]))
            fprintf(f, "%.3f,%.3f,", s->err[0], s->err[1]);
        else
            fprintf(f, ",,");
        if (isfinite(s->det_err))
            fprintf(f, "%.3f,", s->det_err);
        else
            fprintf(f, ",");
        fprintf(f, "%.6g,%.6g,%.5f,%d,%s\n", s->contact_max, s->contact_sum,
                s->clearance * 1e3, s->blobs, s->push ? "push" : "steer");
    }
}

static json_t *summary_json(const somac_nav_result *r, const char *path, int model_based)
{
    json_t *j = cli_jpack("{s:b, s:s, s:s, s:s, s:f, s:i, s:i, s:f, s:f, s:f, s:f, s:f}",
                          "reached", r->reached, "reason", r->reason, "path", path,
                          "controller", model_based ? "model-based" : "model-free",
                          "path_length", r->path_length, "steps", r->n, "pushes", r->pushes,
                          "max_contact_force", r->max_force, "max_penetration",
                          r->max_penetration, "min_clearance",
                          isfinite(r->min_clearance) ? r->min_clearance : 0.0,
                          "max_image_error", r->max_image_error, "max_control_error",
                          r->max_ctrl_error);
    json_object_set_new(j, "stalled_pushes", json_integer(r->stalled));
    if (!r->reached)
        return j;
    json_object_set_new(j, "reason", json_null());
    return j;
}

/* The airway outline (top view, x-y of the phantom) with the catheter
 * every 10 pushes. */
static int overview(outdir *o, const somac_phantom *ph, const somac_nav_result *r, int N,
                    const char *path)
{
    FILE *f = outdir_open(o, "overview.dat");
    if (!f)
        return EXIT_IO;
    for (int b = 0; b < somac_phantom_n_branches(ph); b++) {
        double a[3], c[3], ra, rb;
        somac_phantom_branch(ph, b, a, c, &ra, &rb);
        double d[2] = {c[0] - a[0], c[1] - a[1]}, L = hypot(d[0], d[1]);
        if (L <= 0.0)
            continue;
        double nx = -d[1] / L, ny = d[0] / L;
        for (int s = -1; s <= 1; s += 2)
            fprintf(f, "%.5f %.5f\n%.5f %.5f\n\n", (a[0] + s * ra * nx) * 1e3,
                    (a[1] + s * ra * ny) * 1e3, (c[0] + s * rb * nx) * 1e3,
                    (c[1] + s * rb * ny) * 1e3);
    }
    fprintf(f, "\n\n");
    int last = -1;
    for (int k = 0; k < r->n; k++) {
        const somac_nav_step *s = &r->steps[k];
        int push = (int)lrint(s->insertion * 1e3);
        if (!(k == 0 || k == r->n - 1 || (s->push && push % 10 == 0 && push != last)))
            continue;
        last = push;
        for (int i = 0; i <= N; i++)
            fprintf(f, "%.5f %.5f\n", s->magnets[i][0] * 1e3, s->magnets[i][1] * 1e3);
        fprintf(f, "\n");
    }
    int rc = outdir_close(o, f, "overview.dat");
    if (rc)
        return rc;
    char body[1024];
    snprintf(body, sizeof body,
             "set title \"path %s: %s (catheter every 10 mm of insertion; top view)\"\n"
             "set xlabel \"x [mm]\"\nset ylabel \"y [mm]\"\nset size ratio -1\nunset key\n"
             "plot 'overview.dat' index 0 u 1:2 w l lc rgb '#888888' lw 1, "
             "'' index 1 u 1:2 w lp lc rgb '#c03020' pt 7 ps 0.4 lw 1.5\n",
             path, r->reached ? "reached" : "not reached");
    if (fig_render(o, "overview", body, 900, 1100))
        return -1;
    /* the animation: the catheter every 5 mm of insertion (and the last
     * state) over the airway, the axes fixed to the phantom's extent */
    f = outdir_open(o, "animation.dat");
    if (!f)
        return EXIT_IO;
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (int b = 0; b < somac_phantom_n_branches(ph); b++) {
        double a[3], c2[3], ra, rb;
        somac_phantom_branch(ph, b, a, c2, &ra, &rb);
        for (int j = 0; j < 2; j++) {
            lo[j] = fmin(lo[j], fmin(a[j] - ra, c2[j] - rb) * 1e3);
            hi[j] = fmax(hi[j], fmax(a[j] + ra, c2[j] + rb) * 1e3);
        }
    }
    int nf = 0;
    last = -1;
    for (int k = 0; k < r->n; k++) {
        const somac_nav_step *s = &r->steps[k];
        int mm = (int)lrint(s->insertion * 1e3);
        if (!(k == r->n - 1 || (s->push && mm % 5 == 0 && mm != last)))
            continue;
        last = mm;
        for (int i = 0; i <= N; i++)
            fprintf(f, "%.5f %.5f\n", s->magnets[i][0] * 1e3, s->magnets[i][1] * 1e3);
        fprintf(f, "\n\n");
        nf++;
    }
    if ((rc = outdir_close(o, f, "animation.dat")))
        return rc;
    snprintf(body, sizeof body,
             "set xlabel \"x [mm]\"\nset ylabel \"y [mm]\"\nset size ratio -1\nunset key\n"
             "set xrange [%.3f:%.3f]\nset yrange [%.3f:%.3f]\n"
             "do for [i=0:%d] {\n  set title sprintf(\"path %s: frame %%d of %d\", i + 1)\n"
             "  plot 'overview.dat' index 0 u 1:2 w l lc rgb '#888888' lw 1, "
             "'animation.dat' index i u 1:2 w lp lc rgb '#c03020' pt 7 ps 0.6 lw 2\n}\n",
             lo[0] - 5, hi[0] + 5, lo[1] - 5, hi[1] + 5, nf - 1, path, nf);
    return fig_render_gif(o, "animation", body, 500, 700, 8);
}

int cmd_navigate(int argc, char **argv)
{
    cli_common c;
    const char *ph_s = NULL, *path_s = NULL, *out_s = NULL, *size_s = NULL, *fov_s = NULL,
               *step_s = NULL, *tol_s = NULL, *budget_s = NULL, *theta0_s = NULL,
               *reach_s = NULL, *every_s = NULL;
    int model_based = 0, nofig = 0;
    cli_opt ex[] = {{.name = "phantom", .dest = &ph_s}, {.name = "path", .dest = &path_s},
                    {.name = "out", .dest = &out_s},    {.name = "size", .dest = &size_s},
                    {.name = "fov", .dest = &fov_s},    {.name = "step", .dest = &step_s},
                    {.name = "tol", .dest = &tol_s},    {.name = "budget", .dest = &budget_s},
                    {.name = "theta0", .dest = &theta0_s}, {.name = "reach", .dest = &reach_s},
                    {.name = "frames-every", .dest = &every_s},
                    {.name = "model-based", .flag = &model_based},
                    {.name = "no-figures", .flag = &nofig}};
    int rc = cli_parse(argc, argv, "navigate", help, ex, (int)(sizeof ex / sizeof ex[0]), &c);
    if (rc != CLI_CONTINUE)
        return rc;
    if (!ph_s || !path_s) {
        cli_error("navigate: --phantom FILE and --path NAME are required");
        return EXIT_USAGE;
    }
    somac_nav_opts no;
    somac_nav_default(&no);
    no.model_based = model_based;
    if (size_s && (rc = parse_count("size", size_s, 16, 2048, &no.camera.width)))
        return rc;
    no.camera.height = no.camera.width;
    if (every_s && (rc = parse_count("frames-every", every_s, 1, 100000, &no.frames_every)))
        return rc;
    if (budget_s && (rc = parse_count("budget", budget_s, 1, 100000, &no.budget)))
        return rc;
    if (fov_s && (rc = cli_angle("fov", fov_s, &no.camera.fov)))
        return rc;
    if (fov_s && !(no.camera.fov >= 10.0 / RAD2DEG && no.camera.fov <= 170.0 / RAD2DEG)) {
        cli_error("--fov: %s is outside 10..170 deg", cli_q(fov_s));
        return EXIT_USAGE;
    }
    if (theta0_s && (rc = cli_angle("theta0", theta0_s, &no.theta0)))
        return rc;
    if (step_s && (rc = parse_q("step", step_s, SOMAC_Q_LENGTH, &no.step)))
        return rc;
    if (step_s && !(no.step >= 1e-5 && no.step <= 0.01)) {
        cli_error("--step: %s is outside 0.01..10 mm", cli_q(step_s));
        return EXIT_USAGE;
    }
    char tolbuf[64];
    if (tol_s) { /* pixels: a bare number or one with "px" */
        size_t n = strlen(tol_s);
        if (n > 2 && n < sizeof tolbuf && strcmp(tol_s + n - 2, "px") == 0) {
            memcpy(tolbuf, tol_s, n - 2);
            tolbuf[n - 2] = 0;
            tol_s = tolbuf;
        }
    }
    if (tol_s && (rc = parse_q("tol", tol_s, SOMAC_Q_NUMBER, &no.tol_px)))
        return rc;
    if (tol_s && !(no.tol_px > 0.0 && no.tol_px < no.camera.width)) {
        cli_error("--tol: %s px is outside (0, %d) px", cli_q(tol_s), no.camera.width);
        return EXIT_USAGE;
    }
    if (reach_s && (rc = parse_q("reach", reach_s, SOMAC_Q_LENGTH, &no.reach)))
        return rc;
    if (reach_s && !(no.reach > 0.0)) {
        cli_error("--reach: must be > 0");
        return EXIT_USAGE;
    }
    char msg[512];
    somac_phantom *ph = NULL;
    int st = somac_phantom_read(ph_s, &ph, msg, sizeof msg);
    if (st) {
        cli_error("%s", msg);
        return st == SOMAC_ENOMEM ? EXIT_IO : EXIT_INPUT;
    }
    int path = somac_phantom_path_find(ph, path_s);
    if (path < 0) {
        char names[256] = "";
        for (int k = 0; k < somac_phantom_n_paths(ph) && strlen(names) < 200; k++)
            snprintf(names + strlen(names), sizeof names - strlen(names), "%s%s", k ? ", " : "",
                     cli_q(somac_phantom_path_name(ph, k)));
        cli_error("navigate: the phantom has no path %s (its paths: %s)", cli_q(path_s), names);
        somac_phantom_free(ph);
        return EXIT_INPUT;
    }
    if (no.reach > 0.0) { /* --reach: from the phantom's robot base, else its first node */
        double a[3], b[3], ra, rb;
        somac_phantom_branch(ph, 0, a, b, &ra, &rb);
        memcpy(no.robot_base, a, sizeof a);
        somac_phantom_robot(ph, no.robot_base, NULL);
    }
    if (out_s && !nofig && !fig_available()) {
        cli_error("navigate: gnuplot not found on PATH (use --no-figures)");
        somac_phantom_free(ph);
        return EXIT_IO;
    }
    somac *s = somac_create(&c.design);
    if (!s) {
        somac_phantom_free(ph);
        cli_error("out of memory");
        return EXIT_IO;
    }
    outdir o;
    frames_ctx fc = {NULL, 0, 0};
    if (out_s) {
        if ((rc = outdir_begin(&o, out_s))) {
            somac_free(s);
            somac_phantom_free(ph);
            return rc;
        }
        fc.o = &o;
    }
    somac_nav_result r;
    st = somac_navigate(s, ph, path, &no, out_s ? on_frame : NULL, &fc, cli_progress,
                        "navigate", &r);
    if (st) {
        cli_error("navigate: %s", somac_errmsg(s));
        somac_free(s);
        somac_phantom_free(ph);
        if (out_s)
            outdir_abort(&o);
        return cli_exit_for(st);
    }
    int N = somac_get_design(s)->segments;
    somac_free(s);
    if (out_s) {
        FILE *f = outdir_open(&o, "steps.csv");
        if (f) {
            write_csv(f, &r);
            outdir_close(&o, f, "steps.csv");
        }
        cli_write_json(&o, "summary.json", summary_json(&r, path_s, model_based));
        if (!o.failed && !nofig && overview(&o, ph, &r, N, path_s))
            outdir_error(&o, "navigate: the overview figure failed");
        if ((rc = outdir_commit(&o))) {
            somac_nav_result_free(&r);
            somac_phantom_free(ph);
            return rc;
        }
    }
    somac_phantom_free(ph);
    if (c.json) {
        rc = cli_emit_json(summary_json(&r, path_s, model_based));
        somac_nav_result_free(&r);
        return rc;
    }
    cli_out out;
    if ((rc = cli_out_open(&out))) {
        somac_nav_result_free(&r);
        return rc;
    }
    fprintf(out.f, "Navigation of path %s (%s controller)\n", path_s,
            model_based ? "model-based" : "model-free");
    fprintf(out.f, "  path length        %.1f mm\n", r.path_length * 1e3);
    fprintf(out.f, "  reached            %s%s%s\n", r.reached ? "yes" : "no",
                   r.reached ? "" : ": ", r.reason);
    fprintf(out.f, "  states, pushes     %d, %d (%d stalled: pushed at the best field)\n", r.n,
            r.pushes, r.stalled);
    fprintf(out.f, "  max contact force  %.4g N\n", r.max_force);
    fprintf(out.f, "  max penetration    %.4g mm (min clearance %.4g mm)\n",
            r.max_penetration * 1e3, (isfinite(r.min_clearance) ? r.min_clearance : 0.0) * 1e3);
    fprintf(out.f, "  max image error    %.2f px (detected vs true lumen centre)\n",
            r.max_image_error);
    fprintf(out.f, "  max control error  %.2f px at a push\n", r.max_ctrl_error);
    somac_nav_result_free(&r);
    return cli_out_emit(&out);
}
