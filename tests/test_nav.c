/* test_nav.c -- bronchoscopic navigation (issue 11): phantom files and their
 * checks, the camera and lumen detection, the wall contact, the controller,
 * and the three shipped paths. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "somac.h"
#include "testutil.h"

#define MM 1e-3
#define DEG (M_PI / 180.0)

static somac_phantom *parse(const char *json, char *msg, size_t n)
{
    somac_phantom *ph = NULL;
    int rc = somac_phantom_parse(json, strlen(json), "t.json", &ph, msg, n);
    if (rc)
        ck_assert_ptr_null(ph);
    return ph;
}

/* A straight tube of radius r [m], 100 mm long along -y. */
static somac_phantom *tube(double r)
{
    char js[512], msg[256];
    snprintf(js, sizeof js,
             "{\"nodes\": [{\"id\": \"a\", \"p\": [0, 0, 0], \"r\": %.6g},"
             " {\"id\": \"b\", \"p\": [0, -0.1, 0], \"r\": %.6g}],"
             " \"branches\": [[\"a\", \"b\"]], \"paths\": {\"s\": [\"a\", \"b\"]}}", r, r);
    somac_phantom *ph = parse(js, msg, sizeof msg);
    ck_assert_msg(ph != NULL, "%s", msg);
    return ph;
}

static void small_opts(somac_nav_opts *o)
{
    somac_nav_default(o);
    o->camera.width = o->camera.height = 64;
}

START_TEST(bad_phantoms)
{
    static const struct {
        const char *json, *want;
    } cases[] = {
        {"{\"nodes\": [{\"id\": \"a\", \"p\": [0,0,0], \"r\": 0.005}, {\"id\": \"b\", \"p\": "
         "[0,-0.05,0], \"r\": 0.005}], \"branches\": [[\"a\", \"x\"]], \"paths\": {\"p\": "
         "[\"a\", \"b\"]}}",
         "t.json: branches[0][1]: \"x\" is not a node"},
        {"{\"nodes\": [{\"id\": \"a\", \"p\": [0,0,0], \"r\": 0.005}, {\"id\": \"b\", \"p\": "
         "[0,-0.05,0], \"r\": 0.005}, {\"id\": \"c\", \"p\": [0,-0.1,0], \"r\": 0.005}], "
         "\"branches\": [[\"a\", \"b\"], [\"b\", \"c\"]], \"paths\": {\"p\": [\"a\", \"c\"]}}",
         "t.json: paths.p[1]: no branch joins \"a\" to \"c\""},
        {"{\"nodes\": [{\"id\": \"a\", \"p\": [0,0,0], \"r\": 0.005}, {\"id\": \"b\", \"p\": "
         "[0,-0.05,0], \"r\": 0}], \"branches\": [[\"a\", \"b\"]], \"paths\": {\"p\": "
         "[\"a\", \"b\"]}}",
         "t.json: nodes[1].r: the lumen radius must be a number > 0 m"},
        {"{\"nodes\": [{\"id\": \"a\", \"p\": [0,0,0], \"r\": 0.005}, {\"id\": \"b\", \"p\": "
         "[0,-0.003,0], \"r\": 0.005}], \"branches\": [[\"a\", \"b\"]], \"paths\": {\"p\": "
         "[\"a\", \"b\"]}}",
         "t.json: branches[0]: \"a\"-\"b\" is 3 mm long, not longer than its radius 5 mm"},
        {"{\"nodes\": [{\"id\": \"a\", \"p\": [0,0,0], \"r\": 0.005}, {\"id\": \"b\", \"p\": "
         "[0,-0.05,0], \"r\": 0.005}], \"branches\": [[\"a\", \"b\"]], \"paths\": {\"p\": "
         "[\"a\", \"b\", \"q\"]}}",
         "t.json: paths.p[2]: \"q\" is not a node"},
        {"{\"nodes\": [{\"id\": \"a\", \"p\": [0,0], \"r\": 0.005}]}",
         "t.json: nodes[0].p: expected [x, y, z]"},
        {"{\"nodes\": [{\"id\": \"a\", \"p\": [0,0,0], \"r\": 0.005}, {\"id\": \"a\", \"p\": "
         "[0,-0.05,0], \"r\": 0.005}]}",
         "t.json: nodes[1].id: \"a\" is given twice"},
        {"{\"nodes\": [", "t.json: line 1"},
        {"[1, 2]", "t.json: expected a JSON object"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char msg[256] = "";
        somac_phantom *ph = parse(cases[i].json, msg, sizeof msg);
        ck_assert_msg(ph == NULL, "case %zu accepted", i);
        ck_assert_msg(strstr(msg, cases[i].want) != NULL, "case %zu: got \"%s\", want \"%s\"",
                      i, msg, cases[i].want);
    }
}
END_TEST

/* The shipped phantom: the paper's path lengths (23.1, 19.5, 16.2 cm), two
 * 60 deg turns on path a, path c ending nearly perpendicular to the
 * trachea -- from the node coordinates of the file. */
START_TEST(shipped_phantom)
{
    const char *file = getenv("SOMAC_PHANTOM");
    ck_assert_ptr_nonnull(file);
    char msg[256];
    somac_phantom *ph = NULL;
    ck_assert_msg(somac_phantom_read(file, &ph, msg, sizeof msg) == 0, "%s", msg);
    static const char *names[] = {"a", "b", "c"};
    static const double paper_cm[] = {23.1, 19.5, 16.2};
    for (int k = 0; k < 3; k++) {
        int p = somac_phantom_path_find(ph, names[k]);
        ck_assert_int_ge(p, 0);
        ck_assert_double_eq_tol(somac_phantom_path_length(ph, p) * 100.0, paper_cm[k], 0.05);
    }
    /* turns at the interior nodes, from the coordinates */
    double turn[3][16];
    int nt[3];
    for (int k = 0; k < 3; k++) {
        int p = somac_phantom_path_find(ph, names[k]);
        int n = somac_phantom_path_node(ph, p, 0, NULL);
        double q[16][3];
        for (int i = 0; i < n && i < 16; i++)
            somac_phantom_path_node(ph, p, i, q[i]);
        nt[k] = 0;
        for (int i = 1; i + 1 < n && i < 15; i++) {
            double u[3], w[3], uu = 0, ww = 0, uw = 0;
            for (int j = 0; j < 3; j++) {
                u[j] = q[i][j] - q[i - 1][j];
                w[j] = q[i + 1][j] - q[i][j];
                uu += u[j] * u[j];
                ww += w[j] * w[j];
                uw += u[j] * w[j];
            }
            turn[k][nt[k]++] = acos(uw / sqrt(uu * ww)) / DEG;
        }
        if (k == 2) { /* path c: the last branch against the trachea */
            double u[3], w[3], uu = 0, ww = 0, uw = 0;
            for (int j = 0; j < 3; j++) {
                u[j] = q[1][j] - q[0][j];
                w[j] = q[n - 1][j] - q[n - 2][j];
                uu += u[j] * u[j];
                ww += w[j] * w[j];
                uw += u[j] * w[j];
            }
            double ang = acos(uw / sqrt(uu * ww)) / DEG;
            ck_assert_msg(ang > 80.0 && ang <= 90.0, "path c ends %g deg from the trachea", ang);
        }
    }
    int sixty = 0;
    for (int i = 0; i < nt[0]; i++)
        sixty += fabs(turn[0][i] - 60.0) < 0.5;
    ck_assert_int_eq(sixty, 2); /* path a: two 60 deg turns */
    ck_assert_int_eq(somac_phantom_path_find(ph, "z"), -1);
    somac_phantom_free(ph);
}
END_TEST

/* The camera on the axis of a straight tube: one dark lumen, its centroid
 * the image centre (the image is symmetric). */
START_TEST(camera_on_axis)
{
    somac_phantom *ph = tube(5 * MM);
    somac_camera c;
    somac_camera_default(&c);
    c.width = c.height = 80;
    unsigned char *img = malloc(80 * 80);
    double eye[3] = {0, -0.01, 0}, dir[3] = {0, -1, 0}, up[3] = {0, 0, 1};
    ck_assert_int_eq(somac_camera_render(ph, &c, eye, dir, up, img), 0);
    /* the centre is dark (the lumen ahead), the corners lit (the wall) */
    ck_assert_int_lt(img[40 * 80 + 40], 20);
    ck_assert_int_gt(img[0], img[40 * 80 + 40] + 50);
    somac_blob b[4];
    int lv;
    int n = somac_lumen_detect(img, 80, 80, 4, -1, b, 4, &lv);
    ck_assert_int_eq(n, 1);
    ck_assert_int_gt(lv, 0);
    ck_assert_double_eq_tol(b[0].c[0], 40.0, 1e-6);
    ck_assert_double_eq_tol(b[0].c[1], 40.0, 1e-6);
    /* a point on the axis projects to the centre; one off to the right */
    double q[3] = {0, -0.05, 0}, px[2];
    ck_assert(somac_camera_project(&c, eye, dir, up, q, px));
    ck_assert_double_eq_tol(px[0], 40.0, 1e-9);
    double q2[3] = {-0.01, -0.02, 0}; /* right = dir x up = -x */
    ck_assert(somac_camera_project(&c, eye, dir, up, q2, px));
    ck_assert_double_gt(px[0], 40.0);
    /* the lumen clearance on the axis is the radius */
    double g[3];
    ck_assert_double_eq_tol(somac_phantom_clearance(ph, q, g), 5 * MM, 1e-12);
    free(img);
    somac_phantom_free(ph);
}
END_TEST

/* A straight tube is traversed with zero image error. */
START_TEST(straight_tube)
{
    somac_phantom *ph = tube(5 * MM);
    somac_design d;
    somac_design_default(&d);
    somac *s = somac_create(&d);
    somac_nav_opts o;
    small_opts(&o);
    o.step = 5 * MM;
    somac_nav_result r;
    ck_assert_int_eq(somac_navigate(s, ph, 0, &o, NULL, NULL, NULL, NULL, &r), 0);
    ck_assert_msg(r.reached, "%s", r.reason);
    ck_assert_double_lt(r.max_image_error, 0.5);
    ck_assert_double_lt(r.max_ctrl_error, 0.5);
    int seen = 0; /* near the dead end no lumen is in view (NAN): pushed blind */
    for (int k = 0; k < r.n; k++)
        if (isfinite(r.steps[k].err[0])) {
            ck_assert_double_lt(fabs(r.steps[k].err[0]), 0.5);
            seen++;
        }
    ck_assert_int_gt(seen, r.n / 2);
    ck_assert_double_eq(r.max_force, 0.0); /* straight on the axis: no contact */
    somac_nav_result_free(&r);
    somac_free(s);
    somac_phantom_free(ph);
}
END_TEST

/* From a perturbed start (the field 20 deg off the axis) the controller
 * brings the error under the tolerance before the first push. */
START_TEST(controller_perturbed)
{
    somac_phantom *ph = tube(5 * MM);
    somac_design d;
    somac_design_default(&d);
    somac *s = somac_create(&d);
    somac_nav_opts o;
    small_opts(&o);
    o.step = 5 * MM;
    o.theta0 = 20 * DEG;
    o.tol_px = 1.0;
    somac_nav_result r;
    ck_assert_int_eq(somac_navigate(s, ph, 0, &o, NULL, NULL, NULL, NULL, &r), 0);
    ck_assert_msg(r.reached, "%s", r.reason);
    ck_assert_double_gt(fabs(r.steps[0].err[0]), 1.0); /* perturbed */
    int first_push = -1;
    for (int k = 1; k < r.n && first_push < 0; k++)
        if (r.steps[k].push)
            first_push = k;
    ck_assert_int_gt(first_push, 1);
    ck_assert_double_lt(fabs(r.steps[first_push - 1].err[0]), 1.0);
    ck_assert_int_eq(r.stalled, 0);
    ck_assert_double_lt(r.max_ctrl_error, 1.0);
    somac_nav_result_free(&r);
    somac_free(s);
    somac_phantom_free(ph);
}
END_TEST

/* A lumen narrower than the magnets is refused before the run. */
START_TEST(narrow_lumen)
{
    somac_phantom *ph = tube(0.6 * MM); /* magnets: 1.5 mm diameter */
    somac_design d;
    somac_design_default(&d);
    somac *s = somac_create(&d);
    somac_nav_opts o;
    small_opts(&o);
    somac_nav_result r;
    ck_assert_int_eq(somac_navigate(s, ph, 0, &o, NULL, NULL, NULL, NULL, &r), 0);
    ck_assert(!r.reached);
    ck_assert_int_eq(r.n, 0);
    ck_assert_msg(strstr(r.reason, "narrower than the magnets") != NULL, "%s", r.reason);
    somac_nav_result_free(&r);
    somac_free(s);
    somac_phantom_free(ph);
}
END_TEST

/* The EPM out of the robot's reach ends the run with the reason. */
START_TEST(epm_reach)
{
    somac_phantom *ph = tube(5 * MM);
    somac_design d;
    somac_design_default(&d);
    somac *s = somac_create(&d);
    somac_nav_opts o;
    small_opts(&o);
    o.reach = 0.08; /* from the origin: the EPM is 63 mm up, the tip 33 mm on */
    somac_nav_result r;
    ck_assert_int_eq(somac_navigate(s, ph, 0, &o, NULL, NULL, NULL, NULL, &r), 0);
    ck_assert(!r.reached);
    ck_assert_msg(strstr(r.reason, "the EPM cannot reach") != NULL, "%s", r.reason);
    somac_nav_result_free(&r);
    somac_free(s);
    somac_phantom_free(ph);
}
END_TEST

/* Contact: the field turned 90 deg in a 1.5 mm lumen would bend the free
 * chain far through the wall (its tip moves more than the lumen's radius
 * sideways in free space); in the tube it presses on the wall and no magnet
 * centre comes closer to the wall than its radius (tolerance 1 um: the
 * body's centreline is checked every 1/8 spring, the contact points never
 * enter the barrier's g <= 0). */
START_TEST(contact_no_penetration)
{
    somac_phantom *ph = tube(1.5 * MM);
    somac_design d;
    somac_design_default(&d);
    somac *s = somac_create(&d);
    somac_nav_opts o;
    small_opts(&o);
    double alpha[SOMAC_MAX_SEGMENTS] = {0};
    somac_nav_step st;
    for (int k = 1; k <= 18; k++) { /* turn the field in 5 deg steps */
        int rc = somac_nav_solve(s, ph, 0, &o, 0.0, 5.0 * k * DEG, alpha, &st);
        ck_assert_msg(rc == 0, "%s", somac_errmsg(s));
        ck_assert_double_gt(st.clearance, -1e-6);
        for (int i = 0; i < d.segments; i++) {
            double x = st.magnets[i][0], z = st.magnets[i][2];
            ck_assert_double_le(hypot(x, z), 1.5 * MM - 0.75 * MM + 1e-6);
        }
    }
    ck_assert_double_gt(st.contact_max, 0.0);
    /* the same field in free space moves the tip sideways by more than the
     * lumen allows (independent: the model's forward shape) */
    static somac_state fs;
    ck_assert_int_eq(somac_shape_state(s, 90 * DEG, d.segments, &fs), 0);
    ck_assert_double_gt(fabs(fs.pos[0][0]), 1.5 * MM);
    somac_free(s);
    somac_phantom_free(ph);
}
END_TEST

/* The three shipped paths are reached, with no wall penetration. */
START_TEST(shipped_paths)
{
    const char *file = getenv("SOMAC_PHANTOM");
    char msg[256];
    somac_phantom *ph = NULL;
    ck_assert_msg(somac_phantom_read(file, &ph, msg, sizeof msg) == 0, "%s", msg);
    somac_design d;
    somac_design_default(&d);
    somac *s = somac_create(&d);
    static const char *names[] = {"a", "b", "c"};
    for (int k = 0; k < 3; k++) {
        somac_nav_opts o;
        small_opts(&o);
        somac_nav_result r;
        int p = somac_phantom_path_find(ph, names[k]);
        ck_assert_int_eq(somac_navigate(s, ph, p, &o, NULL, NULL, NULL, NULL, &r), 0);
        ck_assert_msg(r.reached, "path %s: %s", names[k], r.reason);
        ck_assert_double_gt(r.min_clearance, -1e-6);
        ck_assert_double_eq(r.max_penetration, 0.0);
        ck_assert_double_lt(r.max_ctrl_error, o.camera.width * 0.04);
        somac_nav_result_free(&r);
    }
    somac_free(s);
    somac_phantom_free(ph);
}
END_TEST

int main(void)
{
    Suite *su = suite_create("nav");
    TCase *tc = tcase_create("nav");
    tcase_set_timeout(tc, 600);
    tcase_add_test(tc, bad_phantoms);
    tcase_add_test(tc, shipped_phantom);
    tcase_add_test(tc, camera_on_axis);
    tcase_add_test(tc, straight_tube);
    tcase_add_test(tc, controller_perturbed);
    tcase_add_test(tc, narrow_lumen);
    tcase_add_test(tc, epm_reach);
    tcase_add_test(tc, contact_no_penetration);
    tcase_add_test(tc, shipped_paths);
    suite_add_tcase(su, tc);
    return test_run(su);
}
