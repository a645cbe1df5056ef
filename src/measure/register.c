/* register.c -- bring measured shapes into the model frame, as the paper does
 * (Section VI-B): project each capture onto the plane of its three base
 * feature points, register it rigidly onto the base points of its group's
 * reference capture by SVD (Kabsch), and read the magnets in the model frame
 * of the reference's base points.
 *
 * Model frame from base points b1, b2, b3: origin O = (b2 + b3)/2, the base
 * magnet's centre; z = unit(O - b1), the clamp axis pointing distally; y =
 * unit(b2 - b3) made normal to z, so b2 lies on the +y side (the catheter
 * bends toward -y for positive theta); x = y x z, normal to the bending plane.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_linalg.h>

#include "measure_impl.h"

/* Least-squares rotation R and translation t with R p_i + t ~ q_i (Kabsch). */
static int kabsch(const double (*p)[3], const double (*q)[3], int n, double R[9], double t[3])
{
    double cp[3] = {0}, cq[3] = {0}, H[9] = {0}, V[9], S[3], w[3];
    for (int k = 0; k < n; k++)
        for (int i = 0; i < 3; i++) {
            cp[i] += p[k][i] / n;
            cq[i] += q[k][i] / n;
        }
    for (int k = 0; k < n; k++)
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                H[3 * i + j] += (p[k][i] - cp[i]) * (q[k][j] - cq[j]);
    gsl_matrix_view Hm = gsl_matrix_view_array(H, 3, 3), Vm = gsl_matrix_view_array(V, 3, 3);
    gsl_vector_view Sv = gsl_vector_view_array(S, 3), wv = gsl_vector_view_array(w, 3);
    if (gsl_linalg_SV_decomp(&Hm.matrix, &Vm.matrix, &Sv.vector, &wv.vector))
        return -1;
    /* H = U S V^T (U in H): R = V diag(1, 1, det(V U^T)) U^T */
    double U[9];
    memcpy(U, H, sizeof U);
    double det = 0;
    {
        double M[9];
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                M[3 * i + j] = V[3 * i] * U[3 * j] + V[3 * i + 1] * U[3 * j + 1] + V[3 * i + 2] * U[3 * j + 2];
        det = M[0] * (M[4] * M[8] - M[5] * M[7]) - M[1] * (M[3] * M[8] - M[5] * M[6])
              + M[2] * (M[3] * M[7] - M[4] * M[6]);
    }
    double d[3] = {1, 1, det < 0 ? -1 : 1};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            R[3 * i + j] = V[3 * i] * d[0] * U[3 * j] + V[3 * i + 1] * d[1] * U[3 * j + 1]
                           + V[3 * i + 2] * d[2] * U[3 * j + 2];
    for (int i = 0; i < 3; i++)
        t[i] = cq[i] - (R[3 * i] * cp[0] + R[3 * i + 1] * cp[1] + R[3 * i + 2] * cp[2]);
    return 0;
}

static void apply(const double R[9], const double t[3], const double x[3], double y[3])
{
    double r[3];
    for (int i = 0; i < 3; i++)
        r[i] = R[3 * i] * x[0] + R[3 * i + 1] * x[1] + R[3 * i + 2] * x[2] + t[i];
    memcpy(y, r, sizeof r);
}

int somac_register(somac_measurements *m, double *rmse, char *msg, size_t n)
{
    double sum = 0;
    int cnt = 0, ng = 0, rc = SOMAC_EINVAL;
    *rmse = 0;
    /* the reference of each group (experiment, angle, trial): its shortest
     * length, found in one pass over an index of the groups */
    somac__index ix = {0};
    int *group = malloc(sizeof(int) * (size_t)(m->n + 1));
    int *refof = malloc(sizeof(int) * (size_t)(m->n + 1));
    if (!group || !refof || somac__index_init(&ix, m->n)) {
        somac__msg(msg, n, "out of memory");
        rc = SOMAC_ENOMEM;
        goto done;
    }
    for (int j = 0; j < m->n; j++) {
        const somac_capture *c = &m->cap[j];
        somac__ckey key = {c->experiment, c->angle, 0, c->trial};
        int g = group[j] = somac__index_get(&ix, &key, ng);
        if (g == ng)
            refof[ng++] = j;
        else if (c->t < m->cap[refof[g]].t)
            refof[g] = j;
    }
    for (int j = 0; j < m->n; j++) {
        somac_capture *c = &m->cap[j];
        const somac_capture *ref = &m->cap[refof[group[j]]];
        c->reference = ref == c;
        /* the capture's own plane */
        double e1[3], e2[3], nrm[3];
        somac__sub3(c->base[1], c->base[0], e1);
        somac__sub3(c->base[2], c->base[0], e2);
        somac__cross(e1, e2, nrm);
        if (somac__unit3(nrm)) {
            somac__msg(msg, n, "line %d: the base points of this capture are collinear", c->line);
            goto done;
        }
        double pm[SOMAC_MAX_SEGMENTS + 1][3];
        for (int i = 0; i <= c->t; i++) {
            double d[3];
            somac__sub3(c->magnet[i], c->base[0], d);
            double h = somac__dot3(d, nrm);
            for (int q = 0; q < 3; q++)
                pm[i][q] = c->magnet[i][q] - h * nrm[q];
        }
        /* onto the reference's base points */
        double R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, t[3] = {0, 0, 0};
        c->reg_rmse = 0;
        if (!c->reference) {
            if (kabsch((const double (*)[3])c->base, (const double (*)[3])ref->base, 3, R, t)) {
                somac__msg(msg, n, "line %d: registration failed", c->line);
                goto done;
            }
            double ss = 0;
            for (int k = 0; k < 3; k++) {
                double b[3], d[3];
                apply(R, t, c->base[k], b);
                somac__sub3(b, ref->base[k], d);
                ss += somac__dot3(d, d);
            }
            c->reg_rmse = sqrt(ss / 3);
            sum += c->reg_rmse;
            cnt++;
        }
        /* the reference's model frame */
        double O[3], ez[3], ey[3];
        for (int q = 0; q < 3; q++)
            O[q] = 0.5 * (ref->base[1][q] + ref->base[2][q]);
        somac__sub3(O, ref->base[0], ez);
        somac__sub3(ref->base[1], ref->base[2], ey);
        if (somac__unit3(ez)) {
            somac__msg(msg, n, "line %d: base point 1 coincides with the base magnet", ref->line);
            goto done;
        }
        double pr = somac__dot3(ey, ez);
        for (int q = 0; q < 3; q++)
            ey[q] -= pr * ez[q];
        if (somac__unit3(ey)) {
            somac__msg(msg, n, "line %d: base points 2 and 3 lie on the clamp axis", ref->line);
            goto done;
        }
        for (int i = 0; i <= c->t; i++) {
            double w[3], d[3];
            apply(R, t, pm[i], w);
            somac__sub3(w, O, d);
            c->yz[i][0] = somac__dot3(d, ey);
            c->yz[i][1] = somac__dot3(d, ez);
        }
    }
    *rmse = cnt ? sum / cnt : 0;
    if (!isfinite(*rmse)) { /* coordinates too large for their squares */
        somac__msg(msg, n, "the registration error is not finite (coordinates too large)");
        goto done;
    }
    rc = SOMAC_OK;
done:
    somac__index_free(&ix);
    free(group);
    free(refof);
    return rc;
}
