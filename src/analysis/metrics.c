/* metrics.c -- the numbers that judge an advancement: the pivot errors of
 * eqs. (14)-(15) (Section IV-A) and the shape error against the standard
 * shape used by the sweeps (Section IV-B). */
#include "analysis_impl.h"

void somac_pivot_errors(int n, const double (*p)[2], double *sigma, double *dmax)
{
    double my = 0.0, mz = 0.0, ss = 0.0, dm = 0.0;
    for (int i = 0; i < n; i++) {
        my += p[i][0] / n;
        mz += p[i][1] / n;
    }
    for (int i = 0; i < n; i++) {
        ss += (p[i][0] - my) * (p[i][0] - my) + (p[i][1] - mz) * (p[i][1] - mz);
        for (int j = i + 1; j < n; j++)
            dm = fmax(dm, hypot(p[i][0] - p[j][0], p[i][1] - p[j][1]));
    }
    *sigma = sqrt(ss / n); /* eq. (14): 1/(N-1) over the N-1 states t = 2..N */
    *dmax = dm;            /* eq. (15) */
}

double somac__shape_rmse(int t, const somac_state *p, const somac_state *q)
{
    double ss = 0.0;
    for (int i = 0; i <= t; i++) {
        double dy = p->pos[i][0] - q->pos[i][0], dz = p->pos[i][1] - q->pos[i][1];
        ss += dy * dy + dz * dz;
    }
    return sqrt(ss / (t + 1));
}

double somac_shape_error(const somac_advance *a, const somac_advance *ref)
{
    int N = a->segments;
    double sum = 0.0;
    for (int t = 2; t <= N; t++)
        sum += somac__shape_rmse(t, &a->state[t - 2], &ref->state[t - 2]);
    return sum / (N - 1);
}


/* Solver noise as 0 (issue 12 item 7): an angle below the Newton tolerance
 * ftol [rad] and a length below ftol times the chain's length [m] are below
 * what the solve resolves (gamma = 0 gives theta ~ 1.5e-11 deg). */
static double denoise(double v, double tol)
{
    return fabs(v) < tol ? 0.0 : v;
}

void somac_state_denoise(const somac_design *d, somac_state *st)
{
    somac_solver_opts so;
    somac_solver_default(&so);
    double ang = so.ftol, len = so.ftol * somac_design_total_length(d);
    st->theta = denoise(st->theta, ang);
    for (int i = 0; i < st->t && i < SOMAC_MAX_SEGMENTS; i++)
        st->alpha[i] = denoise(st->alpha[i], ang);
    for (int i = 0; i <= st->t && i <= SOMAC_MAX_SEGMENTS; i++) {
        st->phi[i] = denoise(st->phi[i], ang);
        st->pos[i][0] = denoise(st->pos[i][0], len);
        st->pos[i][1] = denoise(st->pos[i][1], len);
    }
}

void somac_advance_denoise(const somac_design *d, somac_advance *a)
{
    somac_solver_opts so;
    somac_solver_default(&so);
    double len = so.ftol * somac_design_total_length(d);
    for (int t = 2; t <= a->segments && t - 2 < SOMAC_MAX_SEGMENTS; t++) {
        somac_state_denoise(d, &a->state[t - 2]);
        a->pivot[t - 2][0] = denoise(a->pivot[t - 2][0], len);
        a->pivot[t - 2][1] = denoise(a->pivot[t - 2][1], len);
    }
    a->sigma = denoise(a->sigma, len);
    a->dmax = denoise(a->dmax, len);
}
