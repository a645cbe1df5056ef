/* test_source_eq.c -- the equilibrium in a field source (src/model/field_eq.c):
 * the Jacobian against central differences in a coil pair and an EPM (fixed
 * aim and following the tip), the inexact Newton's root against the exact
 * Jacobian's, the general path against the uniform fast path (a uniform
 * field wrapped in a sum is not recognised as uniform), the per-magnet
 * loads against a direct computation from the source, and the gradient
 * study with the per-thread memos warm against the same in a fresh thread. */
#include <check.h>
#include <math.h>
#include <pthread.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/analysis_impl.h"
#include "somac.h"
#include "testutil.h"

static somac *paper_ctx(void)
{
    somac_design d;
    somac_design_default(&d);
    somac *s = somac_create(&d);
    ck_assert_ptr_nonnull(s);
    return s;
}

static somac_magnet n52(void)
{
    return (somac_magnet){1.44, 50e-3, 50e-3, SOMAC_MAGNET_CYLINDER};
}

/* kind 0: coil pair, 1: EPM at a fixed aim, 2: EPM following the tip,
 * 3: uniform 40 mT inside a sum (the general path), 4: the shipped pair
 * (data/coils_paper.ini), 5: dipole EPM following the tip, 6: coil pair +
 * EPM following the tip (a sum) */
static somac_source *make_source(int kind)
{
    somac_source *src = NULL;
    char msg[256] = "";
    int rc;
    if (kind == 0) {
        double c[3] = {0, -3e-3, 5e-3};
        rc = somac_source_coil_pair(60e-3, 90e-3, c, 40e-3, &src, msg, sizeof msg);
    } else if (kind == 4) {
        double c[3] = {0, 0, 15e-3};
        rc = somac_source_coil_pair(30e-3, 42.80e-3, c, 40e-3, &src, msg, sizeof msg);
    } else if (kind == 5) {
        somac_magnet m = n52();
        m.model = SOMAC_MAGNET_DIPOLE;
        double h;
        ck_assert_int_eq(somac_epm_height(&m, 40e-3, &h, msg, sizeof msg), 0);
        rc = somac_source_epm(&m, h, NULL, &src, msg, sizeof msg);
    } else if (kind == 6) {
        somac_source *parts[2] = {make_source(0), make_source(2)};
        rc = somac_source_sum(parts, 2, &src, msg, sizeof msg);
    } else if (kind == 3) {
        somac_source *u;
        ck_assert_int_eq(somac_source_uniform(40e-3, &u, msg, sizeof msg), 0);
        rc = somac_source_sum(&u, 1, &src, msg, sizeof msg);
    } else {
        somac_magnet m = n52();
        double h;
        ck_assert_int_eq(somac_epm_height(&m, 40e-3, &h, msg, sizeof msg), 0);
        double aim[3] = {0, -4e-3, 8e-3};
        rc = somac_source_epm(&m, h, kind == 1 ? aim : NULL, &src, msg, sizeof msg);
    }
    ck_assert_msg(rc == 0, "%s", msg);
    return src;
}

static void check_jacobian(const somac__problem *p, const double *x, double tol)
{
    int n = somac__problem_size(p);
    double F[40], J[40 * 40], Fp[40], Fm[40], xx[40];
    ck_assert_int_eq(somac__residual(p, x, F, J), 0);
    for (int j = 0; j < n; j++) {
        double h = 1e-6;
        memcpy(xx, x, sizeof(double) * (size_t)n);
        xx[j] = x[j] + h;
        ck_assert_int_eq(somac__residual(p, xx, Fp, NULL), 0);
        xx[j] = x[j] - h;
        ck_assert_int_eq(somac__residual(p, xx, Fm, NULL), 0);
        for (int i = 0; i < n; i++) {
            double fd = (Fp[i] - Fm[i]) / (2 * h);
            ck_assert_msg(fabs(fd - J[i * n + j]) <= tol * (1 + fabs(fd)),
                          "kind %d t %d: J[%d][%d] = %.10g, FD %.10g", p->kind, p->t, i, j,
                          J[i * n + j], fd);
        }
    }
}

/* The Jacobian matches the central differences of the residual in every
 * source: with the sources' analytic dG terms (the default, exact = 0) and
 * with those terms from central differences of G (s->exact_jac). */
static void jacobian_fd(int kind, int exact)
{
    {
        somac *s = paper_ctx();
        double kb[SOMAC_MAX_SEGMENTS];
        ck_assert_int_eq(somac_kb(s, kb), SOMAC_OK);
        somac_set_source(s, make_source(kind));
        s->exact_jac = exact;
        unsigned seed = 11u + (unsigned)kind;
        for (int rep = 0; rep < 12; rep++) {
            seed = seed * 1103515245u + 12345u;
            int t = 2 + (int)(seed >> 16) % 5;
            somac__kind pk = rep % 2 ? SOMAC__FORWARD : SOMAC__ADVANCE;
            somac__problem p = {.s = s, .kind = pk, .t = t, .kb = kb, .theta = 1.9,
                                .gamma = 2.0, .target = {-40e-3, -60e-3}};
            double x[40];
            int n = somac__problem_size(&p);
            for (int i = 0; i < n; i++) {
                seed = seed * 1103515245u + 12345u;
                x[i] = 0.05 + 0.5 * (double)(seed >> 16) / 65536.0;
            }
            if (pk != SOMAC__FORWARD)
                x[0] = 1.5 + x[0];
            check_jacobian(&p, x, 2e-6);
        }
        somac_free(s);
    }
}

START_TEST(jacobian_fd_sources)
{
    for (int kind = 0; kind < 4; kind++)
        jacobian_fd(kind, 1);
}
END_TEST

START_TEST(jacobian_fd_analytic)
{
    for (int kind = 0; kind < 7; kind++)
        jacobian_fd(kind, 0);
}
END_TEST

/* The same for chains longer than the paper's (N = 12: the Jacobian's
 * columns in more than one block of four, field_eq.c), in sources that do
 * and do not follow the tip; random states off the wires. */
START_TEST(jacobian_fd_long_chains)
{
    const int kinds[3] = {0, 2, 6}, ts[4] = {7, 8, 11, 12};
    for (int q = 0; q < 3; q++) {
        somac_design d;
        somac_design_default(&d);
        d.segments = 12;
        somac *s = somac_create(&d);
        ck_assert_ptr_nonnull(s);
        double kb[SOMAC_MAX_SEGMENTS];
        ck_assert_int_eq(somac_kb(s, kb), SOMAC_OK);
        somac_set_source(s, make_source(kinds[q]));
        unsigned seed = 101u + (unsigned)q;
        int checked = 0;
        for (int rep = 0; rep < 8; rep++) {
            int t = ts[rep % 4];
            somac__kind pk = rep / 4 ? SOMAC__FORWARD : SOMAC__ADVANCE;
            somac__problem p = {.s = s, .kind = pk, .t = t, .kb = kb, .theta = 1.9,
                                .gamma = 2.0, .target = {-40e-3, -60e-3}};
            double x[40], F[40];
            int n = somac__problem_size(&p), ok = 0;
            for (int tries = 0; tries < 20 && !ok; tries++) {
                for (int i = 0; i < n; i++) {
                    seed = seed * 1103515245u + 12345u;
                    x[i] = 0.02 + 0.2 * (double)(seed >> 16) / 65536.0;
                }
                if (pk != SOMAC__FORWARD)
                    x[0] = 1.5 + x[0];
                ok = somac__residual(&p, x, F, NULL) == 0; /* (not against a wire) */
            }
            if (!ok)
                continue;
            check_jacobian(&p, x, 2e-6);
            checked++;
        }
        ck_assert_msg(checked >= 6, "kind %d: %d of 8 states checked", kinds[q], checked);
        somac_free(s);
    }
}
END_TEST

/* The advancement toward gamma [deg] in source kind reaches the states of
 * the one whose dG terms come from central differences of G; with iters,
 * each stage solve also takes as many Newton iterations (within one, for
 * rounding at the tolerance): the analytic dG make the same Newton steps. */
static void same_roots(int kind, double gamma, int iters)
{
    somac *a = paper_ctx(), *b = paper_ctx();
    somac_set_source(a, make_source(kind));
    somac_set_source(b, make_source(kind));
    b->exact_jac = 1;
    somac_advance ra, rb;
    ck_assert_int_eq(somac_advance_gamma(a, gamma * M_PI / 180, &ra), SOMAC_OK);
    ck_assert_int_eq(somac_advance_gamma(b, gamma * M_PI / 180, &rb), SOMAC_OK);
    for (int k = 0; k < ra.segments - 1; k++) {
        if (iters)
            ck_assert_msg(abs(ra.state[k].stats.iterations - rb.state[k].stats.iterations) <= 1,
                          "kind %d state %d: %d iterations, %d with the FD dG", kind, k,
                          ra.state[k].stats.iterations, rb.state[k].stats.iterations);
        ck_assert_double_eq_tol(ra.state[k].theta, rb.state[k].theta, 1e-10);
        for (int i = 0; i < ra.state[k].t; i++)
            ck_assert_double_eq_tol(ra.state[k].alpha[i], rb.state[k].alpha[i], 1e-10);
    }
    somac_free(a);
    somac_free(b);
}

/* The default Jacobian (analytic dG) converges to the root of the one with
 * central-difference dG. */
START_TEST(inexact_newton_root)
{
    for (int kind = 0; kind < 3; kind++)
        same_roots(kind, 130, 0);
}
END_TEST

START_TEST(analytic_newton_steps)
{
    for (int kind = 0; kind < 6; kind++)
        if (kind != 3)
            same_roots(kind, 110, 1);
}
END_TEST

/* A uniform field through the general path equals the fast path. */
START_TEST(general_path_uniform)
{
    somac *a = paper_ctx(), *b = paper_ctx();
    somac_set_source(b, make_source(3));
    for (int g = 0; g <= 180; g += 30) {
        somac_advance ra, rb;
        ck_assert_int_eq(somac_advance_gamma(a, g * M_PI / 180, &ra), SOMAC_OK);
        ck_assert_int_eq(somac_advance_gamma(b, g * M_PI / 180, &rb), SOMAC_OK);
        
        for (int k = 0; k < ra.segments - 1; k++) {
            ck_assert_double_eq_tol(ra.state[k].theta, rb.state[k].theta, 1e-10);
            for (int i = 0; i < ra.state[k].t; i++) {
                ck_assert_double_eq_tol(ra.state[k].alpha[i], rb.state[k].alpha[i], 1e-10);
                ck_assert_double_eq_tol(ra.state[k].torque[i], rb.state[k].torque[i], 1e-15);
            }
        }
    }
    somac_free(a);
    somac_free(b);
}
END_TEST

/* An explicit uniform source at design.field takes the fast path: Table I
 * (the paper's values) and the advancement are bit for bit the default's. */
START_TEST(uniform_source_exact)
{
    somac *a = paper_ctx(), *b = paper_ctx();
    somac_source *u;
    ck_assert_int_eq(somac_source_uniform(40e-3, &u, NULL, 0), 0);
    somac_set_source(b, u);
    double ka[SOMAC_MAX_SEGMENTS], kbb[SOMAC_MAX_SEGMENTS];
    ck_assert_int_eq(somac_kb(a, ka), SOMAC_OK);
    ck_assert_int_eq(somac_kb(b, kbb), SOMAC_OK);
    const double table1[6] = {3.81, 13.37, 18.71, 21.28, 22.54, 23.17};
    for (int i = 0; i < 6; i++) {
        ck_assert_double_eq_tol(kbb[i] * 1e5, table1[i], 0.005);
        ck_assert(ka[i] == kbb[i]);
    }
    somac_advance ra, rb;
    ck_assert_int_eq(somac_advance_gamma(a, 140 * M_PI / 180, &ra), SOMAC_OK);
    ck_assert_int_eq(somac_advance_gamma(b, 140 * M_PI / 180, &rb), SOMAC_OK);
    ck_assert(ra.sigma == rb.sigma && ra.dmax == rb.dmax);
    for (int k = 0; k < ra.segments - 1; k++) {
        ck_assert(ra.state[k].theta == rb.state[k].theta);
        for (int i = 0; i < ra.state[k].t; i++)
            ck_assert(ra.state[k].alpha[i] == rb.state[k].alpha[i]
                      && ra.state[k].torque[i] == rb.state[k].torque[i]);
    }
    somac_free(a);
    somac_free(b);
}
END_TEST

/* Loads against a direct computation: F = grad(m . B) by central
 * differences of m . B, torque = m x B from the source. */
START_TEST(loads_direct)
{
    for (int kind = 0; kind < 3; kind++) {
        somac *s = paper_ctx();
        somac_source *src = make_source(kind);
        somac_set_source(s, src);
        somac_advance r;
        ck_assert_int_eq(somac_advance_gamma(s, 100 * M_PI / 180, &r), SOMAC_OK);
        const somac_state *st = &r.state[r.segments - 2];
        somac_loads L;
        ck_assert_int_eq(somac_state_loads(s, st, &L), SOMAC_OK);
        double m = somac_design_dipole_moment(somac_get_design(s));
        double tip[3] = {0, st->pos[0][0], st->pos[0][1]};
        for (int i = 0; i < st->t; i++) {
            double mv[3] = {0, -m * sin(st->phi[i]), m * cos(st->phi[i])};
            double p[3] = {0, st->pos[i][0], st->pos[i][1]}, B[3];
            ck_assert_int_eq(somac_source_eval(src, st->theta, tip, p, B, NULL, NULL), 0);
            double tx = mv[1] * B[2] - mv[2] * B[1];
            ck_assert_double_eq_tol(L.torque[i][0], tx, 1e-12 * fabs(m * 0.04));
            for (int a = 0; a < 3; a++) {
                double h = 1e-6, pp[3], pm[3], Bp[3], Bm[3];
                memcpy(pp, p, sizeof pp);
                memcpy(pm, p, sizeof pm);
                pp[a] += h;
                pm[a] -= h;
                /* the magnet alone moves: the tip the source follows stays */
                ck_assert_int_eq(somac_source_eval(src, st->theta, tip, pp, Bp, NULL, NULL), 0);
                ck_assert_int_eq(somac_source_eval(src, st->theta, tip, pm, Bm, NULL, NULL), 0);
                double fd = 0;
                for (int c = 0; c < 3; c++)
                    fd += mv[c] * (Bp[c] - Bm[c]) / (2 * h);
                ck_assert_msg(fabs(L.force[i][a] - fd) <= 1e-6 * fabs(fd) + 1e-12,
                              "kind %d magnet %d F_%d: %g vs %g", kind, i + 1, a, L.force[i][a],
                              fd);
            }
        }
        /* the spring torques of the state equal field + force parts + interaction */
        for (int n = 0; n < st->t; n++) {
            double tin, teq;
            somac_interaction(s, st->alpha[n], &tin, &teq);
            ck_assert_double_eq_tol(st->torque[n], L.field_torque[n] + L.force_torque[n] + tin + teq,
                                    1e-15);
        }
        somac_free(s);
    }
}
END_TEST

/* The shipped setups: the files name the library's setups, whose numbers
 * come from the fit and the height search (independent calls here). */
START_TEST(shipped_setups)
{
    const char *root = getenv("SOMAC_ROOT");
    ck_assert_ptr_nonnull(root);
    char path[1024], msg[512];
    somac_source_spec want[2];
    somac_setup_coils_paper(&want[0]);
    somac_setup_epm_ur5e(&want[1]);
    const char *file[2] = {"data/coils_paper.ini", "data/epm_ur5e.ini"};
    for (int k = 0; k < 2; k++) {
        somac_design d;
        somac_design_default(&d);
        snprintf(path, sizeof path, "%s/%s", root, file[k]);
        ck_assert_msg(somac_design_load(&d, path, msg, sizeof msg) == SOMAC_OK, "%s", msg);
        ck_assert(memcmp(&d.source, &want[k], sizeof d.source) == 0);
    }
    /* the pair fitted to the paper's 42/38/42 mT at -15/0/+15 mm */
    double z[3] = {-15e-3, 0, 15e-3}, b[3] = {42e-3, 38e-3, 42e-3}, sep, I, rms;
    ck_assert_int_eq(somac_coil_pair_fit(want[0].radius, z, b, 3, &sep, &I, &rms, msg,
                                         sizeof msg), 0);
    ck_assert_double_eq_tol(sep, want[0].separation, 0.005e-3);
    ck_assert(rms < 1e-6);
    /* the EPM height for 40 mT below it */
    somac_magnet m = {want[1].remanence, want[1].diameter, want[1].length, SOMAC_MAGNET_CYLINDER};
    double h;
    ck_assert_int_eq(somac_epm_height(&m, 40e-3, &h, msg, sizeof msg), 0);
    ck_assert_double_eq_tol(h, want[1].height, 0.001e-3);
}
END_TEST

/* Open loop in a uniform field (through the general path) is the uniform
 * model: the same theta schedule gives the same states. */
START_TEST(open_loop_uniform)
{
    somac *s = paper_ctx();
    somac_set_source(s, make_source(3));
    static somac_source_advance r;
    for (int g = 20; g <= 180; g += 40) {
        ck_assert_int_eq(somac_advance_source(s, g * M_PI / 180, 1, &r), SOMAC_OK);
        ck_assert(r.tip_shift < 1e-12 && r.shape_shift < 1e-12);
        ck_assert_double_eq_tol(r.adv.sigma, r.uniform.sigma, 1e-12);
        ck_assert(r.gradient_ratio == 0.0 && r.out_of_plane == 0.0);
    }
    somac_free(s);
}
END_TEST

/* A state whose magnet sits inside the EPM: a one-line error naming it. */
START_TEST(loads_inside_magnet)
{
    somac *s = paper_ctx();
    somac_magnet m = n52();
    somac_source *src;
    double c[3] = {0, 0, 20e-3}, ax[3] = {0, 0, 1};
    ck_assert_int_eq(somac_source_magnet(&m, c, ax, &src, NULL, 0), 0);
    somac_set_source(s, src);
    somac_state st;
    double alpha[2] = {0.1, 0.1};
    ck_assert_int_eq(somac_state_eval(s, 2, 0.0, alpha, &st), SOMAC_OK);
    somac_loads L;
    ck_assert_int_eq(somac_state_loads(s, &st, &L), SOMAC_EINVAL);
    ck_assert_msg(strstr(somac_errmsg(s), "magnet 1") && strstr(somac_errmsg(s), "inside"), "%s",
                  somac_errmsg(s));
    ck_assert(!strchr(somac_errmsg(s), '\n'));
    somac_free(s);
}
END_TEST

/* A state with magnet 1 against coil 2's wire (the pair placed from its
 * position): its loads are refused with the contact named. */
START_TEST(loads_against_wire)
{
    somac *s = paper_ctx();
    somac_state st;
    double alpha[2] = {0.0, 0.0};
    ck_assert_int_eq(somac_state_eval(s, 2, 0.0, alpha, &st), SOMAC_OK);
    /* theta = 0: u = z_hat, coil 2's wire crosses the plane at c + (D/2) u + R y_hat,
     * here 0.8 mm from magnet 1 (inside its bounding radius 1.25 mm) */
    double R = 5e-3, D = 10e-3;
    double c[3] = {0, st.pos[0][0] - R - 0.8e-3, st.pos[0][1] - 0.5 * D};
    somac_source *src;
    ck_assert_int_eq(somac_source_coil_pair(R, D, c, 40e-3, &src, NULL, 0), 0);
    somac_set_source(s, src);
    somac_state in;
    ck_assert_int_eq(somac_state_eval(s, 2, 0.0, alpha, &in), SOMAC_OK);
    somac_loads L;
    ck_assert_int_eq(somac_state_loads(s, &in, &L), SOMAC_EINVAL);
    ck_assert_msg(strstr(somac_errmsg(s), "magnet 1 against coil 2's wire"), "%s",
                  somac_errmsg(s));
    somac_free(s);
}
END_TEST

/* Gravity ([magnet] density, [gravity] g, direction) in a uniform field:
 * the force on every magnet is rho V g along the direction, and the
 * Jacobian (exact here: G = 0) matches central differences. */
START_TEST(gravity_loads_and_jacobian)
{
    somac_design d;
    somac_design_default(&d);
    d.magnet_density = 7500.0;
    d.gravity = 9.81;
    d.gravity_direction = 0.5 * M_PI;
    somac *s = somac_create(&d);
    double kb[SOMAC_MAX_SEGMENTS];
    ck_assert_int_eq(somac_kb(s, kb), SOMAC_OK);
    somac_advance a;
    ck_assert_int_eq(somac_advance_gamma(s, 90 * M_PI / 180, &a), SOMAC_OK);
    somac_loads L;
    const somac_state *st = &a.state[3];
    ck_assert_int_eq(somac_state_loads(s, st, &L), SOMAC_OK);
    double w = 7500.0 * M_PI * 0.75e-3 * 0.75e-3 * 2e-3 * 9.81;
    for (int i = 0; i < st->t; i++) {
        ck_assert_double_eq_tol(L.force[i][1], -w, 1e-12 * w);
        ck_assert_double_eq_tol(L.force[i][2], 0.0, 1e-12 * w);
    }
    /* the spring torque's weight part: sum_{i<=n} ((p_i - s_n) x F_i)_x */
    for (int n = 0; n < st->t; n++) {
        double sy = st->pos[n][0] + 1e-3 * sin(st->phi[n]), sz = st->pos[n][1] - 1e-3 * cos(st->phi[n]);
        double q = 0;
        for (int i = 0; i <= n; i++)
            q += (st->pos[i][0] - sy) * 0.0 - (st->pos[i][1] - sz) * (-w);
        ck_assert_double_eq_tol(L.force_torque[n], q, 1e-12 * fabs(q) + 1e-20);
    }
    for (int rep = 0; rep < 6; rep++) {
        somac__problem p = {.s = s, .kind = rep % 2 ? SOMAC__FORWARD : SOMAC__ADVANCE,
                            .t = 2 + rep % 5, .kb = kb, .theta = 1.7, .gamma = 1.5,
                            .target = {-40e-3, -60e-3}};
        double x[40];
        for (int i = 0; i < somac__problem_size(&p); i++)
            x[i] = 0.1 + 0.07 * (i + rep);
        if (p.kind != SOMAC__FORWARD)
            x[0] = 1.8;
        check_jacobian(&p, x, 1e-6);
    }
    somac_free(s);
}
END_TEST

/* A catheter steered into a small coil pair (R = 6 mm, 16 mm apart, centred
 * at (0, 15 mm)): its wires cross the bending plane 10 mm from the centre,
 * inside the catheter's reach.  The advancement (compensated and open loop)
 * ends with the contact named: which magnet, which coil's wire, where; and
 * that point does lie within the magnet's bounding radius of that wire. */
/* A coil pair of 6 mm radius 16 mm apart at z = 15 mm: its wires lie within
 * the paper's catheter's reach. */
static void small_pair(somac_design *d)
{
    d->source.kind = SOMAC_SOURCE_COILS;
    d->source.radius = 6e-3;
    d->source.separation = 16e-3;
    d->source.centre[1] = 15e-3;
}

START_TEST(contact_named)
{
    somac_design d;
    somac_design_default(&d);
    small_pair(&d);
    somac *s = somac_create(&d);
    ck_assert_int_eq(somac_status_of(s), SOMAC_OK);
    somac_advance a;
    static somac_source_advance r;
    int named = 0;
    for (int g = 60; g <= 180; g += 30) {
        int rc = somac_advance_gamma(s, g * M_PI / 180, &a);
        const char *e = somac_errmsg(s);
        if (rc == SOMAC_OK || !strstr(e, "wire"))
            continue;
        ck_assert_int_eq(rc, SOMAC_EDESIGN);
        int mag, coil;
        double y, z;
        const char *at = strstr(e, "magnet ");
        ck_assert_msg(at && sscanf(at, "magnet %d against coil %d's wire at (%lf, %lf) mm", &mag,
                                   &coil, &y, &z) == 4, "%s", e);
        ck_assert(!strchr(e, '\n'));
        /* the wire of coil k: theta unknown here, so over every turn of the pair */
        double best = INFINITY, rm = hypot(0.75e-3, 1e-3);
        for (double th = -M_PI; th < M_PI; th += 1e-4) {
            double u[2] = {-sin(th), cos(th)}, v[2] = {cos(th), sin(th)};
            for (int side = -1; side <= 1; side += 2) {
                double sg = coil == 1 ? -1 : 1;
                double wy = sg * 8e-3 * u[0] + side * 6e-3 * v[0];
                double wz = 15e-3 + sg * 8e-3 * u[1] + side * 6e-3 * v[1];
                best = fmin(best, hypot(y * 1e-3 - wy, z * 1e-3 - wz));
            }
        }
        ck_assert_msg(best <= rm + 1e-5, "%s: %g mm from coil %d's wire", e, best * 1e3, coil);
        named++;
        ck_assert_int_eq(somac_advance_source(s, g * M_PI / 180, 0, &r), SOMAC_EDESIGN);
        ck_assert_msg(strstr(somac_errmsg(s), "'s wire"), "%s", somac_errmsg(s));
    }
    ck_assert_msg(named > 0, "no advancement ran into the pair's wires");
    somac_free(s);
}
END_TEST

/* The per-thread memos of the field layer and of the contact walk
 * (src/field/source.c, src/analysis/advance_source.c) change no result: the
 * gradient study in both of the paper's setups (its rows at 160 and 170 deg
 * in the coil pair fail, one named by a contact walk) in a fresh thread,
 * whose memos are empty, against the same study in this thread after it has
 * run the study and other sources before: every row bit for bit, every
 * reason the same. */
typedef struct study_run {
    int setup, rc;
    somac_gradient_row rows[18];
} study_run;

static void run_study(study_run *r)
{
    somac_design d;
    somac_design_default(&d);
    if (r->setup == 0)
        somac_setup_coils_paper(&d.source);
    else
        somac_setup_epm_ur5e(&d.source);
    double g[18];
    for (int k = 0; k < 18; k++)
        g[k] = (k + 1) * 10.0 * M_PI / 180.0;
    char why[256];
    memset(r->rows, 0, sizeof r->rows);
    r->rc = somac_gradient_study(&d, 18, g, r->rows, why, sizeof why);
}

static void *study_thread(void *arg)
{
    run_study(arg);
    return NULL;
}

START_TEST(memos_change_nothing)
{
    study_run warm[2], cold[2];
    for (int k = 0; k < 2; k++) { /* this thread's memos warm (twice, and both setups) */
        warm[k].setup = k;
        run_study(&warm[k]);
        run_study(&warm[k]);
    }
    for (int k = 0; k < 2; k++) {
        cold[k].setup = k;
        pthread_t th;
        ck_assert_int_eq(pthread_create(&th, NULL, study_thread, &cold[k]), 0);
        ck_assert_int_eq(pthread_join(th, NULL), 0);
        ck_assert_int_eq(warm[k].rc, 0);
        ck_assert_int_eq(cold[k].rc, 0);
        int failed = 0;
        for (int g = 0; g < 18; g++) {
            const somac_gradient_row *a = &warm[k].rows[g], *b = &cold[k].rows[g];
            ck_assert_int_eq(a->status, b->status);
            ck_assert_str_eq(a->reason, b->reason);
            ck_assert_msg(memcmp(a, b, offsetof(somac_gradient_row, reason)) == 0,
                          "setup %d, row %d: the numbers differ", k, g);
            failed += a->status != SOMAC_OK;
        }
        if (k == 0) /* the coil pair's two rows that run into its wire or do not converge */
            ck_assert_int_ge(failed, 1);
    }
}
END_TEST


/* A walk that clears this thread's walk memo (somac__contact_walk() from
 * another start). */
static void other_walk(somac *s, const somac__problem *p, const double *x0)
{
    double y[SOMAC__NMAX];
    memcpy(y, x0, sizeof y);
    y[0] += 0.25;
    somac__contact_walk(s, p, y, "other");
}

/* The contact walk that reads the failed Newton's recorded path and tests
 * for contact only where the residual is not finite, against the walk that
 * evaluates and tests every point itself (somac__walk_reference): the same
 * status and message, at every failed state of the advancements in the
 * paper's coil pair and in a small pair whose wires the catheter reaches. */
START_TEST(walk_reads_newton_path)
{
    int recorded = 0;
    for (int k = 0; k < 2; k++) {
        somac_design d;
        somac_design_default(&d);
        if (k == 0)
            somac_setup_coils_paper(&d.source);
        else
            small_pair(&d);
        somac *s = somac_create(&d);
        ck_assert_int_eq(somac_status_of(s), SOMAC_OK);
        double kb[SOMAC_MAX_SEGMENTS];
        ck_assert_int_eq(somac_kb(s, kb), SOMAC_OK);
        static somac_advance a;
        for (int g = 10; g <= 180; g += 10) {
            double gamma = g * M_PI / 180.0;
            if (somac_advance_gamma(s, gamma, &a) == SOMAC_OK)
                continue;
            int t = 2;
            while (t <= d.segments && a.state[t - 2].t == t)
                t++;
            ck_assert_int_le(t, d.segments);
            /* the failed state's problem and start, as advance.c has them */
            somac__problem p = {.s = s, .kind = SOMAC__ADVANCE, .t = t, .kb = kb,
                                .gamma = gamma, .target = {a.target[0], a.target[1]}};
            double x0[SOMAC__NMAX] = {0.0}, x[SOMAC__NMAX];
            if (t == 2) {
                x0[0] = gamma + d.beta * gamma / (2.0 * d.design_angle);
                x0[1] = x0[2] = 0.5 * gamma;
            } else {
                somac__advance_start(t, a.state, x0);
            }
            memcpy(x, x0, sizeof x);
            somac_stats st;
            if (somac__solve(&p, x, &st) == SOMAC_OK)
                continue; /* (failed after its solve: not a walk's case) */
            somac__solve_key key;
            somac__solve_key_of(&p, x0, somac__problem_size(&p), &key);
            const somac__newton_path *np = somac__newton_path_of(&key);
            recorded += np != NULL;
            char ref[256];
            int rc[2];
            for (int use = 0; use < 2; use++) {
                somac__walk_reference = !use;
                other_walk(s, &p, x0);
                /* the walk that reads it finds the path as recorded (the
                 * reference walk and other_walk() solve nothing) */
                if (use == 1)
                    ck_assert_ptr_eq(somac__newton_path_of(&key), np);
                rc[use] = somac__contact_walk(s, &p, x0, "walk");
                if (use == 0)
                    snprintf(ref, sizeof ref, "%s", rc[0] ? somac_errmsg(s) : "");
            }
            ck_assert_int_eq(rc[1], rc[0]);
            ck_assert_str_eq(rc[1] ? somac_errmsg(s) : "", ref);
        }
        somac_free(s);
    }
    /* the paper's pair fails at 160 and 170 deg after a damped Newton */
    ck_assert_int_ge(recorded, 2);
}
END_TEST

int main(void)
{
    Suite *su = suite_create("source_eq");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, jacobian_fd_sources);
    tcase_add_test(tc, jacobian_fd_analytic);
    tcase_add_test(tc, jacobian_fd_long_chains);
    tcase_add_test(tc, analytic_newton_steps);
    tcase_add_test(tc, inexact_newton_root);
    tcase_add_test(tc, general_path_uniform);
    tcase_add_test(tc, uniform_source_exact);
    tcase_add_test(tc, loads_direct);
    tcase_add_test(tc, shipped_setups);
    tcase_add_test(tc, open_loop_uniform);
    tcase_add_test(tc, loads_inside_magnet);
    tcase_add_test(tc, gravity_loads_and_jacobian);
    tcase_add_test(tc, contact_named);
    tcase_add_test(tc, loads_against_wire);
    tcase_add_test(tc, memos_change_nothing);
    tcase_add_test(tc, walk_reads_newton_path);
    suite_add_tcase(su, tc);
    return test_run(su);
}
