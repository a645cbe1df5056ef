/* nav_impl.h -- private to libsomac: the phantom behind somac_phantom and
 * the path centreline used by the navigation (src/nav/).  tests/ and bench/
 * may include it. */
#ifndef SOMAC_NAV_IMPL_H
#define SOMAC_NAV_IMPL_H

#include <math.h>

#include "somac/nav.h"
#include "util/util_impl.h"

static inline double somac__v3_dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
static inline double somac__v3_dist(const double a[3], const double b[3])
{
    double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    return sqrt(somac__v3_dot(d, d));
}
/* a / |a| in place; returns |a|. */
static inline double somac__v3_unit(double a[3])
{
    double n = sqrt(somac__v3_dot(a, a));
    if (n > 0.0)
        for (int j = 0; j < 3; j++)
            a[j] /= n;
    return n;
}

#define SOMAC__ID_MAX 64

struct somac_phantom {
    int nn;                       /* nodes */
    char (*id)[SOMAC__ID_MAX];
    double (*p)[3];               /* node positions [m] */
    double *r;                    /* lumen radii [m] */
    int nb;                       /* branches */
    int (*br)[2];                 /* node indices */
    int np;                       /* paths */
    char (*pname)[SOMAC__ID_MAX];
    int *plen;                    /* nodes per path */
    int **pnode;                  /* node indices per path */
    int **pbr;                    /* branch index per path edge (plen - 1) */
    int has_robot;
    double robot_base[3], reach;  /* [m] */
};

/* Clearance over a subset of branches (idx[0..n-1]; idx NULL: all). */
double somac__clearance_sub(const somac_phantom *ph, const int *idx, int n, const double p[3],
                            double grad[3]);
/* camera.c: the camera's numbers are in range. */
int somac__camera_ok(const somac_camera *c);
/* The hard union (max over idx[0..n-1] of r - d): at most the smooth one. */
double somac__clearance_hard(const somac_phantom *ph, const int *idx, int n, const double p[3]);
/* The branch whose tube holds p deepest (largest r - d), or -1 if none. */
int somac__branch_at(const somac_phantom *ph, const double p[3]);

#endif
