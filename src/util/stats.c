/* stats.c -- mean and sample standard deviation. */
#include "util_impl.h"

void somac__mean_sd(const double *v, int n, double *mean, double *sd)
{
    double m = 0.0, ss = 0.0;
    for (int i = 0; i < n; i++)
        m += v[i] / n;
    for (int i = 0; i < n; i++)
        ss += (v[i] - m) * (v[i] - m);
    *mean = m;
    *sd = n > 1 ? sqrt(ss / (n - 1)) : 0.0;
}
