/* structured.c -- the Newton step of eq. (8) in O(t) from the Jacobian's
 * terms (somac__jparts, model/equilibrium.c).
 *
 * The torque rows times k_b are  (L c) dtheta + (E - L C L^T) dalpha = -k_b F,
 * with E = diag(e), C = diag(c) and L the all-ones lower triangle.  In
 * y = L^T dalpha (y_i = dalpha_i + ... + dalpha_m) and after L^-1 on the left
 * (differences of consecutive rows) this is
 *   c dtheta + T y = g,   g_i = r_i - r_{i-1},  r = -k_b F,
 *   T = L^-1 E L^-T - C   tridiagonal, symmetric:
 *   T_ii = e_i + e_{i-1} - c_i (e_0 term absent for i = 1), T_{i,i-1} = -e_{i-1},
 * and the extra row a . dalpha = -F_x becomes b . y = -F_x with b = L^-1 a
 * (b_i = a_i - a_{i-1}).  One factorisation of T serves T u = g and T v = c;
 * then dtheta = (b.u + F_x) / (b.v) and y = u - dtheta v (block elimination of
 * the border, i.e. Sherman-Morrison for the theta column), and
 * dalpha_i = y_i - y_{i+1}.  The factorisation is Gaussian elimination with
 * partial pivoting on the tridiagonal (LAPACK's dgtsv); a pivot small against
 * the norm of T, or a border b.v small against its terms (cancellation), sends
 * the step to the dense LU (the caller does that when this returns -1). */
#include "solve_impl.h"


/* |v| for the pivot and cancellation tests (fabs: one and-mask; only
 * compared, so the sign of a zero does not matter) */
static inline double absd(double v)
{
    return fabs(v);
}

/* T u = u and T v = v in place (v only if nv), T given by its diagonals dl
 * (sub), d, du (super), overwritten, and tnorm, its largest row sum:
 * Gaussian elimination with partial pivoting (LAPACK's dgtsv scheme, one
 * reciprocal per pivot), both right-hand sides carried along.  -1 if a pivot
 * is below SOMAC__PIVOT_TOL times tnorm (or NaN). */
static int tri_solve(int m, double *dl, double *d, double *du, double *u, double *v, int nv,
                     double tnorm)
{
    if (m < 1)
        return -1;
    double du2[SOMAC__NMAX], iw[SOMAC__NMAX];
    double tol = SOMAC__PIVOT_TOL * tnorm;
    /* the row being eliminated in locals (cd, cdu, cu, cv: its d, du, u, v
     * so far; each step waited on the stores of the last), the same
     * operations in the same order as the arrays' version */
    double cd = d[0], cdu = du[0], cu = u[0], cv = v[0];
    for (int i = 0; i < m - 1; i++) {
        double nl = dl[i], nd = d[i + 1], ndu = du[i + 1], nu = u[i + 1], nw = v[i + 1];
        du2[i] = 0.0;
        if (absd(cd) >= absd(nl)) {
            if (!(absd(cd) > tol))
                return -1;
            double ip = 1.0 / cd, l = nl * ip;
            iw[i] = ip;
            d[i] = cd;
            du[i] = cdu;
            u[i] = cu;
            v[i] = cv;
            cd = nd - l * cdu;
            cdu = ndu;
            cu = nu - l * cu;
            cv = nw - l * cv;
        } else {
            if (!(absd(nl) > tol))
                return -1;
            double ip = 1.0 / nl, l = cd * ip;
            iw[i] = ip;
            d[i] = nl;
            du[i] = nd;
            u[i] = nu;
            v[i] = nw;
            cd = cdu - l * nd;
            if (i < m - 2) {
                du2[i] = ndu;
                cdu = -l * ndu;
            } else {
                cdu = ndu;
            }
            cu = cu - l * nu;
            cv = cv - l * nw;
        }
    }
    d[m - 1] = cd;
    du[m - 1] = cdu;
    u[m - 1] = cu;
    v[m - 1] = cv;
    if (!(absd(cd) > tol))
        return -1;
    iw[m - 1] = 1.0 / cd;
    /* the last row (no super-diagonal: u * iw, what the general row gives
     * with zero terms), then the rest (a1 = du[i]) */
    double x1 = u[m - 1] * iw[m - 1], y1 = v[m - 1] * iw[m - 1], x2 = 0.0, y2 = 0.0;
    u[m - 1] = x1;
    if (nv)
        v[m - 1] = y1;
    for (int i = m - 2; i >= 0; i--) {
        double a1 = du[i];
        double x = (u[i] - a1 * x1 - du2[i] * x2) * iw[i];
        u[i] = x;
        x2 = x1;
        x1 = x;
        if (nv) {
            double y = (v[i] - a1 * y1 - du2[i] * y2) * iw[i];
            v[i] = y;
            y2 = y1;
            y1 = y;
        }
    }
    return 0;
}

int somac__structured_step(const somac__jparts *jp, const double *F, double *dx)
{
    int m = jp->m, b = jp->bordered;
    double dl[SOMAC__NMAX], d[SOMAC__NMAX], du[SOMAC__NMAX];
    double u[SOMAC__NMAX], v[SOMAC__NMAX];
    const double *e = jp->e, *c = jp->c;

    /* T, its right-hand sides and its largest row sum |d_i| + |e_i-1| + |e_i| */
    double rp = 0.0, ep = 0.0, aep = 0.0, tnorm = 0.0;
    for (int i = 0; i < m; i++) {
        double r = -jp->kb[i] * F[i];
        d[i] = e[i] + ep - c[i];
        du[i] = dl[i] = -e[i]; /* T_{i,i+1} = T_{i+1,i} = -e_i */
        u[i] = r - rp;
        v[i] = c[i];
        double ae = absd(e[i]);
        double rs = absd(d[i]) + aep + (i + 1 < m ? ae : 0.0);
        tnorm = rs > tnorm ? rs : tnorm;
        rp = r;
        ep = e[i];
        aep = ae;
    }
    if (tri_solve(m, dl, d, du, u, v, b, tnorm) != 0)
        return -1;
    /* the border: dth = (b.u + F_x) / (b.v), b_i = a_i - a_i-1 */
    double th = 0.0;
    if (b) {
        double bu = 0.0, bv = 0.0, bvabs = 0.0, ap = 0.0;
        for (int i = 0; i < m; i++) {
            double bi = jp->a[i] - ap;
            ap = jp->a[i];
            bu += bi * u[i];
            bv += bi * v[i];
            bvabs += absd(bi * v[i]);
        }
        if (!(absd(bv) > SOMAC__BORDER_TOL * bvabs))
            return -1;
        th = (bu - -F[m]) / bv;
    }
    /* y = u - dth v and dalpha_i = y_i - y_i+1, into dx; NaN anywhere: -1 */
    double yn = 0.0, bad = 0.0;
    for (int i = m - 1; i >= 0; i--) {
        double y = u[i] - th * v[i];
        bad += 0.0 * (dx[b + i] = y - yn);
        yn = y;
    }
    /* (one step of iterative refinement in the original variables was tried:
     * it left the agreement with the dense LU unchanged, test_solve) */
    if (b)
        bad += 0.0 * (dx[0] = th);
    return bad == 0.0 ? 0 : -1;
}
