/* lines.c -- field lines in the bending plane: the in-plane part of B
 * followed from a start point by classical Runge-Kutta steps of fixed arc
 * length (for drawing; not used by the model). */
#include <math.h>

#include "field_impl.h"

/* unit in-plane direction of B at (y, z), or -1 */
static int dir(const somac_source *s, double theta, const double tip[3], double y, double z,
               double d[2])
{
    double p[3] = {0.0, y, z}, B[3];
    if (somac_source_eval(s, theta, tip, p, B, NULL, NULL))
        return -1;
    double n = hypot(B[1], B[2]);
    if (!(n > 0.0) || !isfinite(n))
        return -1;
    d[0] = B[1] / n;
    d[1] = B[2] / n;
    return 0;
}

int somac_field_line(const somac_source *s, double theta, const double tip[3],
                     const double start[2], double step, const double lo[2], const double hi[2],
                     int max, double (*pts)[2])
{
    if (!s || !pts || max < 1 || !(fabs(step) > 0.0))
        return SOMAC_FIELD_EINVAL;
    double y = start[0], z = start[1];
    int n = 0;
    while (n < max) {
        pts[n][0] = y;
        pts[n][1] = z;
        n++;
        double k1[2], k2[2], k3[2], k4[2];
        if (dir(s, theta, tip, y, z, k1)
            || dir(s, theta, tip, y + 0.5 * step * k1[0], z + 0.5 * step * k1[1], k2)
            || dir(s, theta, tip, y + 0.5 * step * k2[0], z + 0.5 * step * k2[1], k3)
            || dir(s, theta, tip, y + step * k3[0], z + step * k3[1], k4))
            break;
        y += step / 6.0 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]);
        z += step / 6.0 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]);
        if (y < lo[0] || y > hi[0] || z < lo[1] || z > hi[1])
            break;
    }
    return n;
}
