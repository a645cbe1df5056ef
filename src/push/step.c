/* step.c -- one increment of the push: minimise the elastic + magnetic
 * energy plus the friction dissipation (or a dead load) over the free
 * unknowns by Newton's method with a Levenberg shift where the Hessian is
 * not positive definite and an Armijo line search, so that it descends to a
 * stable minimum: a buckled shape where the straight one is unstable. */
#include <gsl/gsl_eigen.h>
#include <gsl/gsl_matrix.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "push_impl.h"

/* The free unknowns and their scale (angles times the body radius). */
static int free_set(const somac__push_sys *sys, int axial_only, int *idx, double *sc)
{
    int m = 0;
    for (int i = 1; i < sys->n; i++)
        for (int c = 0; c < 3; c++) {
            if (axial_only && c)
                continue;
            idx[m] = 3 * i + c;
            sc[m] = c == 2 ? 1.0 / sys->lr : 1.0;
            m++;
        }
    return m;
}

static double objective(const somac__push_sys *sys, const double *q, const somac__push_min *m,
                        double *g, double *H)
{
    int N3 = 3 * sys->n;
    if (g)
        memset(g, 0, sizeof(double) * (size_t)N3);
    if (H)
        memset(H, 0, sizeof(double) * (size_t)N3 * (size_t)N3);
    double P = somac__push_energy(sys, q, g, H);
    if (m->mu)
        P += somac__push_friction(sys, q, m->qprev, m->mu, g, H, NULL, NULL);
    else
        P += somac__push_deadload(sys, q, m->mu_dead, g, H);
    return P;
}

/* In-place Cholesky of the m x m matrix A (lower); 0, or -1 if not PD. */
static int cholesky(int m, double *A)
{
    for (int j = 0; j < m; j++) {
        double d = A[j * m + j];
        for (int k = 0; k < j; k++)
            d -= A[j * m + k] * A[j * m + k];
        if (!(d > 0))
            return -1;
        d = sqrt(d);
        A[j * m + j] = d;
        for (int i = j + 1; i < m; i++) {
            double v = A[i * m + j];
            for (int k = 0; k < j; k++)
                v -= A[i * m + k] * A[j * m + k];
            A[i * m + j] = v / d;
        }
    }
    return 0;
}

static void chol_solve(int m, const double *L, double *x)
{
    for (int i = 0; i < m; i++) {
        for (int k = 0; k < i; k++)
            x[i] -= L[i * m + k] * x[k];
        x[i] /= L[i * m + i];
    }
    for (int i = m - 1; i >= 0; i--) {
        for (int k = i + 1; k < m; k++)
            x[i] -= L[k * m + i] * x[k];
        x[i] /= L[i * m + i];
    }
}

int somac__push_minimise(const somac__push_sys *sys, double *q, somac__push_min *m)
{
    int N3 = 3 * sys->n, idx[3 * SOMAC_PUSH_MAX_BODIES];
    double sc[3 * SOMAC_PUSH_MAX_BODIES];
    int nf = free_set(sys, m->axial_only, idx, sc);
    double *g = malloc(sizeof(double) * (size_t)N3), *H = malloc(sizeof(double) * (size_t)N3 * N3);
    double *A = malloc(sizeof(double) * (size_t)nf * nf), *d = malloc(sizeof(double) * (size_t)nf);
    double *gs = malloc(sizeof(double) * (size_t)nf), *qt = malloc(sizeof(double) * (size_t)N3);
    int rc = -1;
    m->iterations = 0;
    if (!g || !H || !A || !d || !gs || !qt)
        goto done;
    double tau = 0, last = INFINITY, span = sys->n * (2 * sys->half + sys->ls);
    for (int it = 0; it < m->max_iter; it++) {
        double P = objective(sys, q, m, g, H), gmax = 0;
        for (int a = 0; a < nf; a++) {
            /* scaled unknown v = theta * lr: dP/dv = dP/dtheta / lr */
            gs[a] = g[idx[a]] * sc[a];
            gmax = fmax(gmax, fabs(gs[a]));
        }
        if (!isfinite(P) || !isfinite(gmax))
            goto done;
        /* converged; or at the rounding floor: the last Newton step moved
         * nothing (below 1e-13 of the catheter's length) */
        if (gmax <= m->gtol || (it > 0 && last < 1e-13 * span && gmax <= 1e3 * m->gtol)) {
            rc = 0;
            goto done;
        }
        m->iterations++;
        /* Newton step with a Levenberg shift tau * diag where needed */
        for (tau = tau > 1e-8 ? tau * 1e-3 : 0;; tau = tau > 0 ? tau * 10 : 1e-10) {
            for (int a = 0; a < nf; a++)
                for (int b = 0; b < nf; b++)
                    A[a * nf + b] = H[idx[a] * N3 + idx[b]] * sc[a] * sc[b];
            for (int a = 0; a < nf; a++)
                A[a * nf + a] += tau * (fabs(A[a * nf + a]) + 1e-300);
            if (cholesky(nf, A) == 0)
                break;
            if (tau > 1e12)
                goto done;
        }
        if (tau < 1e-10)
            tau = 0;
        for (int a = 0; a < nf; a++)
            d[a] = -gs[a];
        chol_solve(nf, A, d);
        double slope = 0;
        for (int a = 0; a < nf; a++)
            slope += gs[a] * d[a];
        double t = 1;
        int ok = 0;
        /* a decrease below the rounding of P: take the Newton step whole */
        int whole = -slope <= 1e-14 * fabs(P);
        for (int ls = 0; ls < 50; ls++, t *= 0.5) {
            memcpy(qt, q, sizeof(double) * (size_t)N3);
            for (int a = 0; a < nf; a++)
                qt[idx[a]] += t * d[a] * sc[a];
            double Pt = objective(sys, qt, m, NULL, NULL);
            if (whole || Pt <= P + 1e-4 * t * slope) {
                ok = 1;
                break;
            }
        }
        if (!ok) {
            /* no decrease within rounding: converged if the step is at the
             * size of rounding in the coordinates */
            double dmax = 0;
            for (int a = 0; a < nf; a++)
                dmax = fmax(dmax, fabs(d[a]));
            rc = dmax < 1e-12 * (sys->n * sys->diameter) ? 0 : -1;
            goto done;
        }
        last = 0;
        for (int a = 0; a < nf; a++)
            last = fmax(last, fabs(t * d[a]));
        memcpy(q, qt, sizeof(double) * (size_t)N3);
    }
done:
    free(g);
    free(H);
    free(A);
    free(d);
    free(gs);
    free(qt);
    return rc;
}

int somac__push_min_eig(const somac__push_sys *sys, const double *q, double mu_dead,
                        double *lambda, double *mode)
{
    int N3 = 3 * sys->n, idx[3 * SOMAC_PUSH_MAX_BODIES];
    double sc[3 * SOMAC_PUSH_MAX_BODIES];
    int nf = free_set(sys, 0, idx, sc);
    double *H = calloc((size_t)N3 * N3, sizeof *H), *g = calloc((size_t)N3, sizeof *g);
    gsl_matrix *A = gsl_matrix_alloc((size_t)nf, (size_t)nf);
    gsl_matrix *V = gsl_matrix_alloc((size_t)nf, (size_t)nf);
    gsl_vector *ev = gsl_vector_alloc((size_t)nf);
    gsl_eigen_symmv_workspace *w = gsl_eigen_symmv_alloc((size_t)nf);
    int rc = SOMAC_ENOMEM;
    if (!H || !g || !A || !V || !ev || !w)
        goto done;
    somac__push_energy(sys, q, g, H);
    somac__push_deadload(sys, q, mu_dead, g, H);
    for (int a = 0; a < nf; a++)
        for (int b = 0; b < nf; b++)
            gsl_matrix_set(A, (size_t)a, (size_t)b,
                           0.5 * (H[idx[a] * N3 + idx[b]] + H[idx[b] * N3 + idx[a]]) * sc[a] * sc[b]);
    if (gsl_eigen_symmv(A, ev, V, w)) {
        rc = SOMAC_ENOCONV;
        goto done;
    }
    size_t k = gsl_vector_min_index(ev);
    *lambda = gsl_vector_get(ev, k);
    if (mode) {
        memset(mode, 0, sizeof(double) * (size_t)N3);
        for (int a = 0; a < nf; a++)
            mode[idx[a]] = gsl_matrix_get(V, (size_t)a, k) * sc[a];
    }
    rc = SOMAC_OK;
done:
    free(H);
    free(g);
    if (A)
        gsl_matrix_free(A);
    if (V)
        gsl_matrix_free(V);
    if (ev)
        gsl_vector_free(ev);
    if (w)
        gsl_eigen_symmv_free(w);
    return rc;
}
