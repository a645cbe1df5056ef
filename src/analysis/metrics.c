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

double somac_shape_error(const somac_advance *a, const somac_advance *ref)
{
    int N = a->segments;
    double sum = 0.0;
    for (int t = 2; t <= N; t++) {
        const somac_state *p = &a->state[t - 2], *q = &ref->state[t - 2];
        double ss = 0.0;
        for (int i = 0; i <= t; i++) {
            double dy = p->pos[i][0] - q->pos[i][0], dz = p->pos[i][1] - q->pos[i][1];
            ss += dy * dy + dz * dz;
        }
        sum += sqrt(ss / (t + 1));
    }
    return sum / (N - 1);
}

