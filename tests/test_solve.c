/* test_solve.c -- the O(t) Newton step (solve/structured.c) against the dense
 * LU of the full analytic Jacobian (model/equilibrium.c, util/dense.c): on
 * every state met by the stiffness design and the advancement of the test
 * designs (N = 2..32, explicit stiffnesses) the two steps agree to 1e-13
 * (relative to max |dx|) with no fallback; at 10^4 random points (random
 * angles, stiffnesses, targets; many ill-conditioned) all but 1% agree to
 * 1e-13 and the rest solve their own matrix to 1e-11 against long double.  The
 * residual of the parts is the dense path's residual bit for bit and the parts
 * rebuild the dense Jacobian; whole solves on both paths reach the same roots. */
#include <check.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_rng.h>

#include "somac.h"
#include "testutil.h"
#include "analysis/analysis_impl.h" /* private: problems, both Newton paths */
#include "solve/solve_impl.h"

#define STEP_TOL 1e-13 /* max |dx_s - dx_d| / max |dx_d| */

static int n_cmp, n_fallback, n_ref;
static double worst, worst_ref_s, worst_ref_d;

/* A x = -F in long double with partial pivoting (A row-major n x n): the
 * reference for steps where the two double solves part by more than STEP_TOL. */
static void solve_ld(int n, const long double *A, const double *F, long double *x)
{
    long double M[SOMAC__NMAX][SOMAC__NMAX + 1];
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++)
            M[i][j] = A[(size_t)i * n + j];
        M[i][n] = -(long double)F[i];
    }
    for (int k = 0; k < n; k++) {
        int q = k;
        for (int i = k + 1; i < n; i++)
            if (fabsl(M[i][k]) > fabsl(M[q][k]))
                q = i;
        for (int j = 0; j <= n; j++) {
            long double tmp = M[k][j];
            M[k][j] = M[q][j];
            M[q][j] = tmp;
        }
        for (int i = k + 1; i < n; i++) {
            long double f = M[i][k] / M[k][k];
            for (int j = k; j <= n; j++)
                M[i][j] -= f * M[k][j];
        }
    }
    for (int i = n - 1; i >= 0; i--) {
        long double v = M[i][n];
        for (int j = i + 1; j < n; j++)
            v -= M[i][j] * x[j];
        x[i] = v / M[i][i];
    }
}

/* Structured and dense steps at x agree; returns 1 if the structured step
 * declined (small pivot). */
static int compare_at(const somac__problem *p, const double *x)
{
    int n = somac__problem_size(p);
    double Fd[SOMAC__NMAX], Fs[SOMAC__NMAX], J[SOMAC__NMAX * SOMAC__NMAX];
    double dxd[SOMAC__NMAX], dxs[SOMAC__NMAX];
    somac__jparts jp;
    int rd = somac__residual(p, x, Fd, J);
    int rs = somac__residual_parts(p, x, Fs, &jp);
    ck_assert_int_eq(rs, rd);
    if (rd != 0)
        return 0;
    for (int i = 0; i < n; i++)
        ck_assert_msg(Fs[i] == Fd[i], "F_%d: parts %.17g, dense %.17g", i, Fs[i], Fd[i]);
    /* the parts rebuild the dense Jacobian (to rounding) */
    int m = jp.m, b = jp.bordered;
    for (int r = 0; r < m; r++) {
        double cum = 0.0;
        for (int q = 0; q <= r; q++)
            cum += jp.c[q];
        if (b)
            ck_assert(fabs(J[(size_t)r * n] - cum / jp.kb[r]) <= 1e-12 * (fabs(cum / jp.kb[r]) + 1));
        for (int k = 0; k < m; k++) {
            double ck = 0.0;
            for (int q = 0; q <= (k < r ? k : r); q++)
                ck += jp.c[q];
            double want = (-ck + (k == r ? jp.e[r] : 0.0)) / jp.kb[r];
            double got = J[(size_t)r * n + b + k];
            ck_assert_msg(fabs(got - want) <= 1e-12 * (fabs(want) + 1e-3),
                          "J[%d][%d] = %.17g, parts give %.17g", r, b + k, got, want);
        }
    }
    if (b)
        for (int k = 0; k < m; k++)
            ck_assert(J[(size_t)m * n + 1 + k] == jp.a[k]);
    double J0[SOMAC__NMAX * SOMAC__NMAX];
    memcpy(J0, J, sizeof(double) * (size_t)n * (size_t)n);
    if (somac__dense_solve(n, J, Fd, dxd) != 0)
        return 0;
    n_cmp++;
    if (somac__structured_step(&jp, Fs, dxs) != 0) {
        n_fallback++;
        return 1;
    }
    double big = 0.0, diff = 0.0;
    for (int i = 0; i < n; i++) {
        big = fmax(big, fabs(dxd[i]));
        diff = fmax(diff, fabs(dxs[i] - dxd[i]));
    }
    double rel = big > 0.0 ? diff / big : diff;
    worst = fmax(worst, rel);
    if (rel <= STEP_TOL)
        return 0;
    /* An ill-conditioned J: its two representations (dense entries, the
     * parts) differ by rounding and so do their exact solutions.  Each solve
     * must then be accurate for its own matrix: the long-double solutions of
     * the dense J and of J rebuilt from the parts in long double. */
    long double ref[SOMAC__NMAX], refs[SOMAC__NMAX];
    long double Jl[SOMAC__NMAX * SOMAC__NMAX] = {0};
    for (int i = 0; i < n * n; i++)
        Jl[i] = J0[i];
    solve_ld(n, Jl, Fd, ref);
    memset(Jl, 0, sizeof Jl);
    for (int r = 0; r < m; r++) {
        long double cum = 0.0L;
        for (int k = 0; k <= r; k++)
            cum += jp.c[k];
        if (b)
            Jl[(size_t)r * n] = cum / jp.kb[r];
        for (int k = 0; k < m; k++) {
            long double ck = 0.0L;
            for (int q = 0; q <= (k < r ? k : r); q++)
                ck += jp.c[q];
            Jl[(size_t)r * n + b + k] = (-ck + (k == r ? (long double)jp.e[r] : 0.0L)) / jp.kb[r];
        }
    }
    if (b)
        for (int k = 0; k < m; k++)
            Jl[(size_t)m * n + 1 + k] = jp.a[k];
    solve_ld(n, Jl, Fs, refs);
    double es = 0.0, ed = 0.0, br = 0.0;
    for (int i = 0; i < n; i++) {
        es = fmax(es, (double)fabsl(dxs[i] - refs[i]));
        ed = fmax(ed, (double)fabsl(dxd[i] - ref[i]));
        br = fmax(br, (double)fabsl(ref[i]));
    }
    n_ref++;
    worst_ref_s = fmax(worst_ref_s, es / br);
    worst_ref_d = fmax(worst_ref_d, ed / br);
    ck_assert_msg(es <= 1e-11 * br,
                  "kind %d t = %d: steps differ by %.3g (rel); errors against long double: "
                  "structured %.3g, dense %.3g", p->kind, p->t, rel, es / br, ed / br);
    return 0;
}

/* Both Newton paths from x0: the same root. */
static void compare_solve(const somac__problem *p, const double *x0)
{
    int n = somac__problem_size(p);
    double xs[SOMAC__NMAX], xd[SOMAC__NMAX];
    somac_stats ss, sd;
    somac__problem q = *p;
    memcpy(xs, x0, sizeof xs);
    memcpy(xd, x0, sizeof xd);
    q.dense = 0;
    int rs = somac__solve(&q, xs, &ss);
    q.dense = 1;
    int rd = somac__solve(&q, xd, &sd);
    ck_assert_int_eq(rs, rd);
    if (rs != SOMAC_OK)
        return;
    for (int i = 0; i < n; i++)
        ck_assert_msg(fabs(xs[i] - xd[i]) <= 1e-12, "root x_%d: %.17g vs %.17g", i, xs[i], xd[i]);
}

/* Every state of design d: the design steps, then the advancement of 19
 * gammas; each problem at its start value and at its root. */
static void check_design(const somac_design *d)
{
    somac *s = somac_create(d);
    ck_assert_ptr_nonnull(s);
    somac_stiffness_design sd;
    double kb[SOMAC_MAX_SEGMENTS];
    if (d->n_stiffness == 0) {
        ck_assert_int_eq(somac_stiffness_design_of(s, &sd), SOMAC_OK);
        for (int n = 3; n <= d->segments; n++) {
            const somac_state *st = &sd.step[n - 2], *prev = &sd.step[n - 3];
            somac__problem p = {.s = s, .kind = SOMAC__DESIGN, .t = n, .kb = sd.kb,
                                .alpha_fix = d->design_angle,
                                .target = {sd.target[0], sd.target[1]}};
            double x[SOMAC__NMAX] = {prev->theta, SOMAC__DELTA};
            for (int i = 0; i < n - 2; i++)
                x[2 + i] = prev->alpha[i];
            compare_at(&p, x);
            compare_solve(&p, x);
            x[0] = st->theta;
            memcpy(&x[1], st->alpha, sizeof(double) * (size_t)(n - 1));
            compare_at(&p, x);
        }
    }
    ck_assert_int_eq(somac_kb(s, kb), SOMAC_OK);
    for (int g = 0; g <= 18; g++) {
        static somac_advance a;
        ck_assert_int_eq(somac_advance_gamma(s, g * 10 * M_PI / 180, &a), SOMAC_OK);
        for (int t = 2; t <= d->segments; t++) {
            const somac_state *st = &a.state[t - 2];
            somac__problem p = {.s = s, .kind = SOMAC__ADVANCE, .t = t, .kb = kb,
                                .gamma = a.gamma, .target = {a.target[0], a.target[1]}};
            double x[SOMAC__NMAX];
            if (t == 2) {
                x[0] = a.gamma + d->beta * a.gamma / (2 * d->design_angle);
                x[1] = x[2] = 0.5 * a.gamma;
            } else {
                x[0] = a.state[t - 3].theta;
                x[1] = SOMAC__DELTA;
                memcpy(&x[2], a.state[t - 3].alpha, sizeof(double) * (size_t)(t - 1));
            }
            compare_at(&p, x);
            compare_solve(&p, x);
            x[0] = st->theta;
            memcpy(&x[1], st->alpha, sizeof(double) * (size_t)t);
            compare_at(&p, x);
            /* the forward problem at this state */
            somac__problem f = {.s = s, .kind = SOMAC__FORWARD, .t = t, .kb = kb,
                                .theta = st->theta};
            compare_at(&f, st->alpha);
        }
    }
    somac_free(s);
}

START_TEST(steps_on_test_designs)
{
    n_cmp = n_fallback = n_ref = 0;
    worst = worst_ref_s = worst_ref_d = 0.0;
    somac_design d;
    somac_design_default(&d);
    check_design(&d);
    char msg[256];
    ck_assert_msg(somac_design_load(&d, SOMAC_DATA_DIR "/table2.ini", msg, sizeof msg) == 0, "%s",
                  msg);
    check_design(&d);
    /* N = 2..32 with the lumen beyond the reach */
    for (int N = 2; N <= SOMAC_MAX_SEGMENTS; N += N < 8 ? 1 : 4) {
        somac_design_default(&d);
        d.segments = N;
        double reach = (N - 2) * (somac_design_spring_length(&d) + d.magnet_length);
        d.lumen_distance = fmax(d.lumen_distance, reach + 0.03);
        check_design(&d);
    }
    fprintf(stderr, "test designs: %d steps compared, %d fell back to the dense LU, "
            "worst relative difference %.3g\n", n_cmp, n_fallback, worst);
    ck_assert_int_gt(n_cmp, 1000);
    ck_assert_int_eq(n_fallback, 0); /* no small pivot on any state of the test designs */
    ck_assert_int_eq(n_ref, 0);      /* and all within STEP_TOL of the dense LU */
}
END_TEST

/* The context of the random points: N = 32, explicit stiffnesses. */
static somac *random_context(void)
{
    somac_design d;
    somac_design_default(&d);
    d.segments = SOMAC_MAX_SEGMENTS;
    d.lumen_distance = 0.3;
    d.n_stiffness = SOMAC_MAX_SEGMENTS;
    for (int i = 0; i < SOMAC_MAX_SEGMENTS; i++)
        d.stiffness[i] = 1e-4;
    somac *s = somac_create(&d);
    ck_assert_ptr_nonnull(s);
    return s;
}

/* A random problem of a random kind with t springs in context s (stiffnesses
 * into kb) and a random point x, its angles up to amax / sqrt(t). */
static somac__problem random_problem(gsl_rng *r, const somac *s, int t, double *kb,
                                     double amax, double *x)
{
    for (int i = 0; i < t; i++)
        kb[i] = 1e-5 * pow(30.0, gsl_rng_uniform(r));
    somac__kind kind = (somac__kind)gsl_rng_uniform_int(r, 3);
    somac__problem p = {.s = s, .kind = kind, .t = t, .kb = kb,
                        .theta = 2 * M_PI * gsl_rng_uniform(r) - 0.5 * M_PI,
                        .alpha_fix = M_PI / 2 * gsl_rng_uniform(r),
                        .gamma = M_PI * gsl_rng_uniform(r),
                        .target = {0.08 * (gsl_rng_uniform(r) - 0.5),
                                   0.02 + 0.08 * gsl_rng_uniform(r)}};
    int n = somac__problem_size(&p);
    x[0] = 2 * M_PI * gsl_rng_uniform(r) - 0.5 * M_PI;
    for (int i = kind == SOMAC__FORWARD ? 0 : 1; i < n; i++)
        x[i] = amax * gsl_rng_uniform(r) / sqrt(t);
    return p;
}

START_TEST(steps_at_random_points)
{
    n_cmp = n_fallback = n_ref = 0;
    worst = worst_ref_s = worst_ref_d = 0.0;
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 15);
    somac *s = random_context();
    for (int k = 0; k < 10000; k++) {
        double kb[SOMAC_MAX_SEGMENTS], x[SOMAC__NMAX];
        int t = 2 + (int)gsl_rng_uniform_int(r, 9);
        if (k % 10 == 0)
            t = 2 + (int)gsl_rng_uniform_int(r, SOMAC_MAX_SEGMENTS - 1);
        somac__problem p = random_problem(r, s, t, kb, M_PI / 2, x);
        compare_at(&p, x);
    }
    gsl_rng_free(r);
    somac_free(s);
    fprintf(stderr, "random points: %d steps compared, %d fell back to the dense LU, "
            "worst relative difference %.3g; %d beyond %g, there worst error against long "
            "double: structured %.3g, dense LU %.3g\n", n_cmp, n_fallback, worst, n_ref,
            STEP_TOL, worst_ref_s, worst_ref_d);
    ck_assert_int_ge(n_cmp, 9000);
    ck_assert_int_le(n_fallback, n_cmp / 100);
    ck_assert_int_le(n_ref, n_cmp / 100);
}
END_TEST

/* The state from a converged evaluation (somac__fill_state_chain(), what the
 * stage solves use) is somac__fill_state()'s bit for bit, at random points of
 * every kind (DESIGN: the last spring's interaction computed apart), the
 * solves that leave such an evaluation leave it at their returned point, and
 * a solve seeded with the stage before's evaluation is the unseeded one bit
 * for bit. */
/* The paper's design with N segments, the lumen 30 mm beyond the reach, and
 * its stiffnesses in kb. */
static somac *design_n(int N, double *kb)
{
    somac_design d;
    somac_design_default(&d);
    d.segments = N;
    d.lumen_distance = fmax(d.lumen_distance,
                            (N - 2) * (somac_design_spring_length(&d) + d.magnet_length) + 0.03);
    somac *c = somac_create(&d);
    ck_assert_ptr_nonnull(c);
    ck_assert_int_eq(somac_kb(c, kb), SOMAC_OK);
    return c;
}

static int same_state(const somac_state *a, const somac_state *b)
{
    if (a->t != b->t || memcmp(&a->theta, &b->theta, sizeof a->theta)
        || a->contact[0] != b->contact[0] || a->contact[1] != b->contact[1])
        return 0;
    for (int i = 0; i < a->t; i++)
        if (memcmp(&a->alpha[i], &b->alpha[i], sizeof(double))
            || memcmp(&a->torque[i], &b->torque[i], sizeof(double)))
            return 0;
    for (int i = 0; i <= a->t; i++)
        if (memcmp(&a->phi[i], &b->phi[i], sizeof(double))
            || memcmp(a->pos[i], b->pos[i], 2 * sizeof(double)))
            return 0;
    return 1;
}

/* The two fills of the state at x (theta wrapped as the stages store it). */
static int states_agree(const somac__problem *p, const double *x, const somac__chainout *ch)
{
    double theta, alpha[SOMAC__NMAX];
    somac__unpack(p, x, &theta, alpha);
    theta = somac_wrap_theta(theta);
    somac__field f = somac__problem_field(p);
    somac_state a, b;
    memset(&a, 0, sizeof a);
    memset(&b, 0, sizeof b);
    somac__fill_state(p->s, &f, p->t, theta, alpha, &a);
    somac__fill_state_chain(p->s, &f, p->t, theta, alpha, ch, &b);
    return same_state(&a, &b);
}

START_TEST(state_from_evaluation)
{
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 16);
    somac *s = random_context();
    int filled = 0;
    for (int k = 0; k < 3000; k++) {
        double kb[SOMAC_MAX_SEGMENTS], x[SOMAC__NMAX], F[SOMAC__NMAX];
        int t = 2 + (int)gsl_rng_uniform_int(r, SOMAC_MAX_SEGMENTS - 1);
        somac__problem p = random_problem(r, s, t, kb, 2.5, x);
        somac__kind kind = p.kind;
        somac__chainout ch;
        somac__jparts jp;
        ck_assert_int_eq(somac__residual_chain(&p, x, F, &jp, &ch, NULL), 0);
        ck_assert_int_eq(ch.t, t);
        ck_assert_msg(states_agree(&p, x, &ch), "kind %d, t = %d: states differ", kind, t);
        filled++;
    }
    ck_assert_int_eq(filled, 3000);
    /* a converged solve: its evaluation is that of the returned point */
    for (int N = 3; N <= 32; N += 29) {
        double kb[SOMAC_MAX_SEGMENTS];
        somac *c = design_n(N, kb);
        static somac_advance adv;
        ck_assert_int_eq(somac_advance_gamma(c, 2.0, &adv), SOMAC_OK);
        somac__chainout prev; /* the stage before's evaluation: the seed */
        prev.t = 0;
        for (int t = 3; t <= N; t++) {
            somac__problem p = {.s = c, .kind = SOMAC__ADVANCE, .t = t, .kb = kb,
                                .target = {adv.target[0], adv.target[1]}};
            double x[SOMAC__NMAX] = {adv.state[t - 3].theta, SOMAC__DELTA};
            memcpy(&x[2], adv.state[t - 3].alpha, sizeof(double) * (size_t)(t - 1));
            double xs[SOMAC__NMAX];
            memcpy(xs, x, sizeof xs);
            somac_stats st, ss;
            somac__chainout ch;
            ck_assert_int_eq(somac__solve_chain(&p, x, &st, &ch, NULL), SOMAC_OK);
            ck_assert_int_eq(ch.t, t);
            /* seeded by the stage before (t >= 4): the same solve, bit for bit */
            ck_assert_int_eq(somac__solve_chain(&p, xs, &ss, &prev, &prev), SOMAC_OK);
            ck_assert_int_eq(prev.t, t);
            ck_assert_msg(memcmp(x, xs, sizeof(double) * (size_t)(t + 1)) == 0,
                          "N = %d, t = %d: the seeded solve differs", N, t);
            ck_assert_int_eq(st.iterations, ss.iterations);
            ck_assert_int_eq(st.evaluations, ss.evaluations);
            ck_assert(memcmp(&st.residual, &ss.residual, sizeof st.residual) == 0);
            ck_assert_msg(states_agree(&p, x, &ch), "N = %d, t = %d: solved state differs", N,
                          t);
        }
        somac_free(c);
    }
    gsl_rng_free(r);
    somac_free(s);
}
END_TEST

/* The overlap check against every pair in order (the first (i, j), j >= i + 2,
 * with hypot below min(d_m, l_m)) on random chains bent hard enough to
 * curl through themselves. */
START_TEST(contact_against_all_pairs)
{
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(r, 17);
    somac_design d;
    somac_design_default(&d);
    d.segments = SOMAC_MAX_SEGMENTS;
    d.lumen_distance = 0.3;
    somac *s = somac_create(&d);
    ck_assert_ptr_nonnull(s);
    double lim = fmin(d.magnet_diameter, d.magnet_length);
    int hits = 0;
    for (int k = 0; k < 4000; k++) {
        int t = 3 + (int)gsl_rng_uniform_int(r, SOMAC_MAX_SEGMENTS - 2);
        double alpha[SOMAC_MAX_SEGMENTS];
        for (int i = 0; i < t; i++)
            alpha[i] = M_PI * (2.0 * gsl_rng_uniform(r) - 0.6);
        somac_state st;
        ck_assert_int_eq(somac_state_eval(s, t, 0.3, alpha, &st), SOMAC_OK);
        int ci = 0, cj = 0;
        for (int i = 0; i <= t && !ci; i++)
            for (int j = i + 2; j <= t; j++)
                if (hypot(st.pos[i][0] - st.pos[j][0], st.pos[i][1] - st.pos[j][1]) < lim) {
                    ci = i + 1;
                    cj = j + 1;
                    break;
                }
        ck_assert_int_eq(st.contact[0], ci);
        ck_assert_int_eq(st.contact[1], cj);
        hits += ci != 0;
    }
    ck_assert_int_ge(hits, 100); /* the test meets contacts */
    ck_assert_int_le(hits, 3900); /* and states without */
    gsl_rng_free(r);
    somac_free(s);
}
END_TEST

/* A tolerance so tight that a step from below 1e-6 (evaluated first without
 * its Jacobian, solve.c) often misses it: the point is evaluated again with
 * the Jacobian and the solve goes on; both paths still reach the same roots. */
START_TEST(tight_tolerance_reevaluates)
{
    somac_design d;
    somac_design_default(&d);
    somac *s = somac_create(&d);
    ck_assert_ptr_nonnull(s);
    double kb[SOMAC_MAX_SEGMENTS];
    ck_assert_int_eq(somac_kb(s, kb), SOMAC_OK);
    static somac_advance a[19];
    for (int g = 0; g <= 18; g++)
        ck_assert_int_eq(somac_advance_gamma(s, g * 10 * M_PI / 180, &a[g]), SOMAC_OK);
    somac_solver_opts o;
    somac_solver_default(&o);
    o.ftol = 2e-15;
    o.fallback = 0;
    somac_set_solver(s, &o);
    int again = 0, solved = 0;
    for (int g = 1; g <= 18; g++)
        for (int t = 3; t <= d.segments; t++) {
            somac__problem p = {.s = s, .kind = SOMAC__ADVANCE, .t = t, .kb = kb,
                                .target = {a[g].target[0], a[g].target[1]}};
            double x[SOMAC__NMAX] = {a[g].state[t - 3].theta, SOMAC__DELTA};
            memcpy(&x[2], a[g].state[t - 3].alpha, sizeof(double) * (size_t)(t - 1));
            somac_stats st;
            double xs[SOMAC__NMAX];
            memcpy(xs, x, sizeof xs);
            if (somac__solve(&p, xs, &st) != SOMAC_OK)
                continue;
            solved++;
            again += st.evaluations > st.iterations + 1;
            ck_assert_double_le(st.residual, o.ftol);
            compare_solve(&p, x);
        }
    fprintf(stderr, "ftol %g: %d stage solves converged, %d evaluated a point again\n", o.ftol,
            solved, again);
    ck_assert_int_ge(solved, 40);
    ck_assert_int_ge(again, 5);
    somac_free(s);
}
END_TEST

/* The advancement's start (somac__advance_start(): eq. 13 with the tip
 * spring's start from the series of the tip angles) against eq. 13's own
 * start: from the same state t-1, the stage solved from the paper's start
 * [theta*_t-1, delta, alpha*_t-1] reaches the advancement's state t to
 * 1e-12 in every angle, on N = 6, 16, 24, 32 and 19 gammas.  The start
 * differs from eq. 13 only in the tip spring (springs 2..t bit for bit, for
 * the seeded evaluation), only below delta, never in the paper's N = 6, and
 * does in the long designs (else this compared nothing). */
START_TEST(advance_start_same_roots)
{
    static const int Ns[] = {6, 16, 24, 32};
    for (size_t q = 0; q < sizeof Ns / sizeof Ns[0]; q++) {
        int N = Ns[q], lowered = 0;
        double kb[SOMAC_MAX_SEGMENTS];
        somac *c = design_n(N, kb);
        for (int g = 0; g <= 18; g++) {
            static somac_advance a;
            ck_assert_int_eq(somac_advance_gamma(c, g * 10 * M_PI / 180, &a), SOMAC_OK);
            for (int t = 3; t <= N; t++) {
                const somac_state *st = &a.state[t - 2], *prev = &a.state[t - 3];
                double xa[SOMAC__NMAX], x[SOMAC__NMAX] = {prev->theta, SOMAC__DELTA};
                memcpy(&x[2], prev->alpha, sizeof(double) * (size_t)(t - 1));
                somac__advance_start(t, a.state, xa);
                ck_assert(memcmp(xa, x, sizeof(double)) == 0);
                ck_assert(memcmp(&xa[2], &x[2], sizeof(double) * (size_t)(t - 1)) == 0);
                ck_assert(xa[1] > 0.0 && xa[1] <= SOMAC__DELTA);
                lowered += xa[1] != SOMAC__DELTA;
                somac__problem p = {.s = c, .kind = SOMAC__ADVANCE, .t = t, .kb = kb,
                                    .target = {a.target[0], a.target[1]}};
                somac_stats ss;
                ck_assert_int_eq(somac__solve(&p, x, &ss), SOMAC_OK);
                double dth = fabs(somac_wrap_theta(x[0]) - st->theta);
                ck_assert_msg(dth <= 1e-12, "N = %d, gamma %d deg, t = %d: theta differs by %g",
                              N, 10 * g, t, dth);
                for (int i = 0; i < t; i++)
                    ck_assert_msg(fabs(x[1 + i] - st->alpha[i]) <= 1e-12,
                                  "N = %d, gamma %d deg, t = %d: alpha_%d differs by %g", N,
                                  10 * g, t, i + 1, fabs(x[1 + i] - st->alpha[i]));
            }
        }
        if (N == 6)
            ck_assert_int_eq(lowered, 0);
        else
            ck_assert_int_ge(lowered, 19);
        somac_free(c);
    }
}
END_TEST

/* somac__shape_states() (shape.c: the continuations toward several angles
 * share their common first steps) against somac_shape_state() one angle at a
 * time: the same status and the same state, bit for bit, for every t of the
 * test designs and angle lists, with continuations that fail among them.
 * None of them snaps (a fold passed by relaxation): a search over N = 3..8,
 * 75 stiffness patterns, the uniform field, the coil pair and the EPM, with
 * and without gravity, 5..355 deg (2026-12) found no design that does, so
 * that branch of the shared continuation is not compared here. */
static int shapes_same(somac *s, int t, int n, const double *deg, int *snaps, int *fails)
{
    double th[16] = {0};
    somac_state a[16], b;
    int st[16];
    for (int k = 0; k < n; k++)
        th[k] = deg[k] * M_PI / 180.0;
    somac__shape_states(s, t, n, th, a, st);
    for (int k = 0; k < n; k++) {
        memset(&b, 0, sizeof b);
        int rb = somac_shape_state(s, th[k], t, &b);
        ck_assert_msg(st[k] == rb, "t = %d, %g deg: status %d, alone %d", t, deg[k], st[k], rb);
        ck_assert_msg(memcmp(&a[k], &b, sizeof b) == 0, "t = %d, %g deg: the states differ", t,
                      deg[k]);
        *snaps += rb == SOMAC_OK ? b.snaps : 0;
        *fails += rb != SOMAC_OK;
    }
    return n;
}

START_TEST(shape_states_shared_steps)
{
    static const double lists[][8] = {{30, 60, 90, 120, 150, 180},
                                      {5, 7.5, 90, 200, 270, 350},
                                      {45, 300, 359, 360},
                                      {10, 10.000001, 179.99, 180}};
    static const int nl[] = {6, 6, 4, 4};
    int cases = 0, snaps = 0, fails = 0;
    for (int v = 0; v < 4; v++) {
        somac_design d;
        somac_design_default(&d);
        if (v == 1)
            d.segments = 12;
        if (v == 2) { /* soft tip springs */
            d.n_stiffness = d.segments;
            for (int i = 0; i < d.segments; i++)
                d.stiffness[i] = (i < 2 ? 0.4e-5 : 20e-5);
        }
        if (v == 3) {
            char msg[256];
            ck_assert_msg(somac_design_load(&d, SOMAC_DATA_DIR "/table2.ini", msg, sizeof msg) == 0,
                          "%s", msg);
        }
        somac *s = somac_create(&d);
        ck_assert_ptr_nonnull(s);
        for (int t = 2; t <= d.segments; t++)
            for (int l = 0; l < 4; l++)
                cases += shapes_same(s, t, nl[l], lists[l], &snaps, &fails);
        somac_free(s);
    }
    fprintf(stderr, "shape states: %d compared, %d snaps, %d failed\n", cases, snaps, fails);
    ck_assert_int_gt(fails, 0);         /* failed continuations compared */
    ck_assert_int_gt(cases - fails, 0); /* and solved ones */
}
END_TEST

static Suite *suite(void)
{
    Suite *s = suite_create("solve");
    TCase *tc = tcase_create("structured");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, steps_on_test_designs);
    tcase_add_test(tc, steps_at_random_points);
    tcase_add_test(tc, state_from_evaluation);
    tcase_add_test(tc, contact_against_all_pairs);
    tcase_add_test(tc, tight_tolerance_reevaluates);
    tcase_add_test(tc, advance_start_same_roots);
    tcase_add_test(tc, shape_states_shared_steps);
    suite_add_tcase(s, tc);
    return s;
}

int main(void)
{
    return test_run(suite());
}
