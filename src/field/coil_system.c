/* coil_system.c -- a general system of fixed coils, B linear in the
 * currents.  For a commanded theta the currents solve
 *     min |W (A I - b(theta))|^2 + lambda |I|^2,   |I_k| <= Imax_k,
 * where the rows of A are the field (and, if commanded, the five independent
 * gradient entries xx, xy, xz, yy, yz times gradient_weight) at the aim
 * point per ampere of each coil, b the commanded values, and
 * lambda = 1e-12 max diag(A^T A) makes the currents unique when there are
 * more coils than rows (bias ~1e-12 relative; the free currents are
 * computed as A_F^T (A_F A_F^T + lambda)^-1 r, so the minimum-norm part is
 * well conditioned and smooth in theta).  The box-constrained problem
 * is solved by a primal active-set method (Nocedal & Wright, Alg. 16.3, for
 * a strictly convex quadratic with bounds), from I = 0.
 *
 * dB/dtheta: with the active set fixed (bound currents constant),
 * dI_F = H_FF^-1 (A^T db/dtheta)_F, so dB/dtheta(p) = sum_k B_k(p) dI_k;
 * exact wherever the active set does not change with theta. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "field_impl.h"

#define MAXN SOMAC_FIELD_MAX_COILS
#define MAXR 8

typedef struct {
    somac_source base;
    int n, rows;
    somac_source *coil[MAXN]; /* unit-current coils (owned) */
    double Imax[MAXN];        /* current bounds [A] */
    double A[MAXR][MAXN];     /* rows per ampere [T/A] */
    double H[MAXN][MAXN];     /* A^T A + lambda I [T^2/A^2] */
    double lambda;            /* Tikhonov weight [T^2/A^2] */
    double strength, wg, grad[3][3];
} sys_src;

static const int grow[5][2] = {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}};

/* Commanded rows b and db/dtheta. */
static void sys_target(const sys_src *s, double theta, double *b, double *db)
{
    double u[3];
    somac__u(theta, u);
    for (int i = 0; i < 3; i++)
        b[i] = s->strength * u[i];
    db[0] = 0;
    db[1] = -s->strength * u[2]; /* x_hat x u */
    db[2] = s->strength * u[1];
    for (int r = 3; r < s->rows; r++) {
        b[r] = s->wg * s->grad[grow[r - 3][0]][grow[r - 3][1]];
        db[r] = 0;
    }
}

/* Solve M y = r by Cholesky in place (M n x n SPD, stride MAXN); 0 if not SPD. */
static int chol_solve(int n, double M[][MAXN], double *r)
{
    for (int j = 0; j < n; j++) {
        double d = M[j][j];
        for (int k = 0; k < j; k++)
            d -= M[j][k] * M[j][k];
        if (!(d > 0))
            return 0;
        M[j][j] = sqrt(d);
        for (int i = j + 1; i < n; i++) {
            double t = M[i][j];
            for (int k = 0; k < j; k++)
                t -= M[i][k] * M[j][k];
            M[i][j] = t / M[j][j];
        }
    }
    for (int i = 0; i < n; i++) {
        for (int k = 0; k < i; k++)
            r[i] -= M[i][k] * r[k];
        r[i] /= M[i][i];
    }
    for (int i = n - 1; i >= 0; i--) {
        for (int k = i + 1; k < n; k++)
            r[i] -= M[k][i] * r[k];
        r[i] /= M[i][i];
    }
    return 1;
}

/* The free currents y[0..nf-1] (indices F) minimising
 * |A_F y - r|^2 + lambda |y|^2, as y = A_F^T (A_F A_F^T + lambda)^-1 r when
 * there are at least as many free currents as rows (the minimum-norm
 * solution, computed without the ill-conditioned A^T A), else from the
 * normal equations.  0 if the system is singular. */
static int free_solve(const sys_src *s, const int *F, int nf, const double *r, double *y)
{
    double M[MAXN][MAXN];
    int m = s->rows;
    if (nf >= m) {
        double z[MAXR];
        for (int i = 0; i < m; i++) {
            z[i] = r[i];
            for (int j = 0; j < m; j++) {
                M[i][j] = i == j ? s->lambda : 0;
                for (int a = 0; a < nf; a++)
                    M[i][j] += s->A[i][F[a]] * s->A[j][F[a]];
            }
        }
        if (!chol_solve(m, M, z))
            return 0;
        for (int a = 0; a < nf; a++) {
            y[a] = 0;
            for (int i = 0; i < m; i++)
                y[a] += s->A[i][F[a]] * z[i];
        }
        return 1;
    }
    for (int a = 0; a < nf; a++) {
        y[a] = 0;
        for (int i = 0; i < m; i++)
            y[a] += s->A[i][F[a]] * r[i];
        for (int c = 0; c < nf; c++)
            M[a][c] = s->H[F[a]][F[c]];
    }
    return chol_solve(nf, M, y);
}

/* Currents I (and dI/dtheta if dI) for theta; the residual and bound count. */
static int sys_solve(const sys_src *s, double theta, double *I, double *dI, double *resid,
                     int *n_bound)
{
    int n = s->n, state[MAXN], F[MAXN];
    double b[MAXR], db[MAXR], f[MAXN], y[MAXN], rr[MAXR];
    sys_target(s, theta, b, db);
    double fmaxv = 0;
    for (int k = 0; k < n; k++) {
        f[k] = 0;
        for (int r = 0; r < s->rows; r++)
            f[k] += s->A[r][k] * b[r];
        fmaxv = fmax(fmaxv, fabs(f[k]));
        I[k] = 0;
        state[k] = 0;
    }
    int done = 0;
    for (int it = 0; it < 20 * n + 20 && !done; it++) {
        int nf = 0;
        for (int k = 0; k < n; k++)
            if (!state[k])
                F[nf++] = k;
        for (int i = 0; i < s->rows; i++) {
            rr[i] = b[i];
            for (int k = 0; k < n; k++)
                if (state[k])
                    rr[i] -= s->A[i][k] * I[k];
        }
        if (nf && !free_solve(s, F, nf, rr, y))
            return SOMAC_FIELD_ENOCONV;
        double t = 1;
        int block = -1, side = 0;
        for (int a = 0; a < nf; a++) {
            int k = F[a];
            double hi = s->Imax[k], lo = -s->Imax[k];
            if (y[a] > hi && (hi - I[k]) / (y[a] - I[k]) < t) {
                t = (hi - I[k]) / (y[a] - I[k]);
                block = k;
                side = 1;
            } else if (y[a] < lo && (lo - I[k]) / (y[a] - I[k]) < t) {
                t = (lo - I[k]) / (y[a] - I[k]);
                block = k;
                side = -1;
            }
        }
        if (block >= 0) {
            for (int a = 0; a < nf; a++)
                I[F[a]] += t * (y[a] - I[F[a]]);
            I[block] = side * s->Imax[block];
            state[block] = side;
            continue;
        }
        for (int a = 0; a < nf; a++)
            I[F[a]] = y[a];
        /* multipliers of the bound currents: release the worst wrong sign */
        int worst = -1;
        double wv = 1e-13 * (fmaxv > 0 ? fmaxv : 1);
        for (int k = 0; k < n; k++) {
            if (!state[k])
                continue;
            double g = -f[k];
            for (int j = 0; j < n; j++)
                g += s->H[k][j] * I[j];
            double viol = state[k] > 0 ? g : -g; /* at the upper bound g must be <= 0 */
            if (viol > wv) {
                wv = viol;
                worst = k;
            }
        }
        if (worst < 0)
            done = 1;
        else
            state[worst] = 0;
    }
    if (!done)
        return SOMAC_FIELD_ENOCONV;
    if (resid) {
        double r2 = 0;
        for (int r = 0; r < s->rows; r++) {
            double e = -b[r];
            for (int k = 0; k < n; k++)
                e += s->A[r][k] * I[k];
            r2 += e * e;
        }
        *resid = sqrt(r2);
    }
    int nb = 0;
    for (int k = 0; k < n; k++)
        nb += state[k] != 0;
    if (n_bound)
        *n_bound = nb;
    if (dI) {
        int nf = 0;
        for (int k = 0; k < n; k++)
            if (!state[k])
                F[nf++] = k;
        if (nf && !free_solve(s, F, nf, db, y))
            return SOMAC_FIELD_ENOCONV;
        for (int k = 0; k < n; k++)
            dI[k] = 0;
        for (int a = 0; a < nf; a++)
            dI[F[a]] = y[a];
    }
    return SOMAC_FIELD_OK;
}

static int sys_eval(const somac_source *src, double theta, const double tip[3],
                    const double p[3], somac_field_value *v, char *msg, size_t msglen)
{
    (void)tip;
    const sys_src *s = (const sys_src *)src;
    double I[MAXN], dI[MAXN];
    int rc = sys_solve(s, theta, I, dI, NULL, NULL);
    if (rc) {
        somac__msg(msg, msglen, "coil system: the current solve failed");
        return rc;
    }
    memset(v, 0, sizeof *v);
    for (int k = 0; k < s->n; k++) {
        somac_field_value w;
        if ((rc = s->coil[k]->type->eval(s->coil[k], theta, NULL, p, &w, msg, msglen)))
            return rc;
        for (int i = 0; i < 3; i++) {
            v->B[i] += I[k] * w.B[i];
            v->dB_dtheta[i] += dI[k] * w.B[i];
            for (int j = 0; j < 3; j++)
                v->G[i][j] += I[k] * w.G[i][j];
        }
    }
    return SOMAC_FIELD_OK;
}

static void sys_free(somac_source *src)
{
    sys_src *s = (sys_src *)src;
    for (int k = 0; k < s->n; k++)
        somac_source_free(s->coil[k]);
}

static int sys_contact(const somac_source *src, double theta, const double tip[3], int n,
                       const double (*p)[3], double r, char *what, size_t len)
{
    const sys_src *s = (const sys_src *)src;
    char w[64];
    int k = 0, i = somac__parts_contact(s->coil, s->n, theta, tip, n, p, r, &k, w, sizeof w);
    if (i) {
        int wire = strstr(w, "wire") != NULL;
        snprintf(what, len, "%s coil %d's %s", wire ? "against" : "inside", k,
                 wire ? "wire" : "winding");
    }
    return i;
}

static const somac__source_type sys_type = {"coil system", sys_eval, sys_free, NULL,
                                            sys_contact};

int somac_coil_system_currents(const somac_source *src, double theta, double *I,
                               double *residual, int *n_bound)
{
    if (!src || src->type != &sys_type || !I || !isfinite(theta))
        return SOMAC_FIELD_EINVAL;
    return sys_solve((const sys_src *)src, theta, I, NULL, residual, n_bound);
}

int somac_source_coil_system(const somac_coil_system_spec *sp, somac_source **out,
                             char *msg, size_t msglen)
{
    *out = NULL;
    if (!sp || sp->n < 1 || sp->n > MAXN || !sp->coils)
        return somac__msg(msg, msglen, "coil system: needs 1..%d coils (got %d)", MAXN,
                          sp ? sp->n : 0);
    if (!somac__finite3(sp->aim))
        return somac__msg(msg, msglen, "coil system: aim point is not finite");
    if (sp->aim[0] != 0)
        return somac__msg(msg, msglen, "coil system: aim point must lie in the bending plane (x = 0, got %g m)",
                          sp->aim[0]);
    if (!(sp->strength >= 0) || !isfinite(sp->strength))
        return somac__msg(msg, msglen, "coil system: strength must be >= 0 (got %g T)", sp->strength);
    if (!(sp->gradient_weight >= 0) || !isfinite(sp->gradient_weight))
        return somac__msg(msg, msglen, "coil system: gradient weight must be >= 0 (got %g m)",
                          sp->gradient_weight);
    for (int i = 0; i < 3; i++)
        if (!somac__finite3(sp->gradient[i]))
            return somac__msg(msg, msglen, "coil system: commanded gradient is not finite");
    sys_src *s = (sys_src *)somac__source_alloc(sizeof *s, &sys_type, SOMAC_TIP_NONE);
    if (!s)
        return SOMAC_FIELD_ENOMEM;
    int rc = SOMAC_FIELD_OK;
    s->rows = sp->gradient_weight > 0 ? 8 : 3;
    s->strength = sp->strength;
    s->wg = sp->gradient_weight;
    memcpy(s->grad, sp->gradient, sizeof s->grad);
    for (int k = 0; k < sp->n; k++) {
        somac_coil c = sp->coils[k];
        if (!(c.current >= 0) || !isfinite(c.current)) {
            rc = somac__msg(msg, msglen, "coil system: coil %d: current bound must be >= 0 (got %g A)",
                            k + 1, c.current);
            goto fail;
        }
        s->Imax[k] = c.current;
        c.current = 1;
        if ((rc = somac_source_coil(&c, &s->coil[k], msg, msglen)))
            goto fail;
        s->n = k + 1;
        somac_field_value w;
        if ((rc = s->coil[k]->type->eval(s->coil[k], 0, NULL, sp->aim, &w, msg, msglen)))
            goto fail;
        for (int i = 0; i < 3; i++)
            s->A[i][k] = w.B[i];
        for (int r = 3; r < s->rows; r++)
            s->A[r][k] = s->wg * w.G[grow[r - 3][0]][grow[r - 3][1]];
    }
    double dmax = 0;
    for (int i = 0; i < s->n; i++)
        for (int j = 0; j < s->n; j++) {
            s->H[i][j] = 0;
            for (int r = 0; r < s->rows; r++)
                s->H[i][j] += s->A[r][i] * s->A[r][j];
            if (i == j)
                dmax = fmax(dmax, s->H[i][i]);
        }
    if (!(dmax > 0)) {
        rc = somac__msg(msg, msglen, "coil system: no coil makes a field at the aim point");
        goto fail;
    }
    s->lambda = 1e-12 * dmax;
    for (int i = 0; i < s->n; i++)
        s->H[i][i] += s->lambda;
    *out = &s->base;
    return SOMAC_FIELD_OK;
fail:
    somac_source_free(&s->base);
    return rc;
}
