/* somac/measure.h -- validation against measured shapes (Section VI-B/C):
 * measurement files, stereo triangulation, registration into the model
 * frame, validation, calibration and synthetic measurements.
 *
 * Ownership: somac_measurements_read() and somac_synthesize() allocate *out
 * (free with somac_measurements_free()); somac_validate() allocates *out
 * (free with somac_validation_free()).  somac_calibrate() and
 * somac_synthesize() allocate working memory (GSL workspaces, a context, a
 * random generator) and free it before returning.  somac_triangulate(),
 * somac_register() and somac_cameras_read() allocate nothing.  Threads: the
 * `somac *` calls write the context (see core.h).
 */
#ifndef SOMAC_MEASURE_H
#define SOMAC_MEASURE_H

#include <stddef.h>
#include <stdio.h>
#include "core.h"
#include "analysis.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { SOMAC_EXP_SHAPE = 0, SOMAC_EXP_PIVOT = 1 };

/* One stereo capture: the three base feature points and magnets 1..t+1. */
typedef struct somac_capture {
    int experiment;       /* SOMAC_EXP_SHAPE (angle = theta) or SOMAC_EXP_PIVOT (gamma) */
    double angle;         /* [rad] */
    int t;                /* free segments */
    int trial;
    int line;             /* first file line of the capture */
    double base[3][3];    /* base points 1..3 [m] (measurement frame) */
    double magnet[SOMAC_MAX_SEGMENTS + 1][3]; /* magnets 1..t+1 [m] */
    double reproj[3 + SOMAC_MAX_SEGMENTS + 1]; /* reprojection error [px] (triangulated) */
    /* registration (somac_register) */
    int reference;        /* 1 for its group's reference capture */
    double reg_rmse;      /* base-point RMSE after registration [m] */
    double yz[SOMAC_MAX_SEGMENTS + 1][2]; /* magnets in the model frame [m] */
} somac_capture;

typedef struct somac_measurements {
    int n;
    somac_capture *cap;
    int triangulated;     /* 1 if read from pixels */
} somac_measurements;

/* Read a measurement CSV (see data/example_measurements.csv): columns
 * experiment (theta | gamma), angle, t, trial, point (base1, base2, base3 or
 * the magnet index 1..t+1), and x, y, z with a length unit in the header.
 * With cameras != NULL the file has pixel columns u1, v1, u2, v2 instead and
 * each point is triangulated (cameras: P1 then P2, 3x4 row-major each, in
 * world units of unit metres).  Missing or duplicate points, bad cells:
 * SOMAC_EINVAL with "path:line: ...". */
int somac_measurements_read(const char *path, const double *cameras, double unit,
                            somac_measurements **out, char *msg, size_t msglen);
void somac_measurements_free(somac_measurements *m);
/* Write in the same format (x, y, z in mm). */
int somac_measurements_write(const somac_measurements *m, FILE *f, const char *comment);

/* Read "P1: 12 numbers", "P2: 12 numbers" and "unit: mm" lines. */
int somac_cameras_read(const char *path, double P[24], double *unit, char *msg,
                       size_t msglen);

/* Triangulation of one point seen at uv1 by P1 and uv2 by P2 (3x4
 * row-major): linear (DLT, SVD), then refined by Gauss-Newton on the
 * reprojection error; writes X and the RMS reprojection error [px].
 * SOMAC_EINVAL if X lies behind a camera or the rays meet at under 0.01 deg. */
int somac_triangulate(const double P1[12], const double P2[12], const double uv1[2],
                      const double uv2[2], double X[3], double *reproj);

/* Project every capture onto the plane of its base points, register it
 * rigidly (SVD) onto the base points of its group's reference capture (the
 * shortest length of the same experiment, angle and trial), and express the
 * magnets in the model frame of the reference: origin at the midpoint of base
 * points 2 and 3 (the base magnet), z from base point 1 toward it, y toward
 * base point 2, x normal to the plane (dropped).  rmse: mean registration
 * RMSE over the registered (non-reference) captures [m]. */
int somac_register(somac_measurements *m, double *rmse, char *msg, size_t msglen);

typedef struct somac_stat {
    double mean, sd;      /* sd with 1/(n-1) */
    int n;
} somac_stat;

typedef struct somac_shape_group {
    double theta;
    int t;
    somac_stat error;     /* shape error over trials [m] */
} somac_shape_group;

typedef struct somac_pivot_group {
    double gamma;
    somac_stat sigma, dmax, tip; /* over trials [m] */
} somac_pivot_group;

typedef struct somac_validation {
    double registration_rmse;       /* [m] */
    int nsamples;                   /* shape captures */
    double *sample_error;           /* per shape capture [m] (index into cap, -1 if pivot) */
    somac_stat shape;               /* over all shape samples */
    int ngroups;
    somac_shape_group *groups;
    int npivot;
    somac_pivot_group *pivot;       /* per gamma */
    somac_stat sigma, dmax, tip;    /* over every (gamma, trial) */
    int failed;                     /* captures whose model did not converge */
} somac_validation;

/* Shape errors (RMSE over the t+1 magnets against the forward model at the
 * same theta and t), steering-pivot errors per gamma over trials (eqs. 14,
 * 15 on the measured pivots) and tip errors against the advancement. */
int somac_validate(somac *s, const somac_measurements *m, somac_validation **out);
void somac_validation_free(somac_validation *v);

typedef struct somac_calibration {
    double remanence_scale, remanence_se;
    double stiffness_scale, stiffness_se;
    double theta_offset, theta_offset_se; /* [rad] (0 if not fitted) */
    double correlation;   /* between the two scales: near +-1 means only their
                             ratio is determined by the data */
    double ratio, ratio_se; /* remanence_scale / stiffness_scale (delta method) */
    int remanence_fixed;  /* 1: the data did not determine the two scales apart
                             (the free fit ran to a bound), so the remanence
                             scale was held at 1 and only the ratio fitted */
    int fit_offset;
    double error_before, error_after;     /* mean shape error [m] */
    int iterations;
    int status;
} somac_calibration;

/* Fit a scale on the magnet remanence and one on all spring stiffnesses (and,
 * if fit_offset, a field-angle offset) to the registered shape captures by
 * nonlinear least squares (GSL multifit_nlinear, trust region), with standard
 * errors from the covariance. */
int somac_calibrate(somac *s, const somac_measurements *m, int fit_offset,
                    somac_calibration *out);

/* Synthetic measurements from the model, for tests and examples. */
typedef struct somac_synth_opts {
    int ntheta;  double theta[16];  /* shape trials */
    int ngamma;  double gamma[16];  /* pivot trials */
    int trials;
    double noise;            /* Gaussian noise per coordinate of the magnets [m] */
    double noise_base;       /* ... of the base points [m] */
    double remanence_scale;  /* truth relative to the design */
    double stiffness_scale;
    double theta_offset;     /* [rad] */
    double jitter;           /* per-capture rigid perturbation: rad and m */
    unsigned long seed;
} somac_synth_opts;

void somac_synth_default(somac_synth_opts *o);
int somac_synthesize(somac *s, const somac_synth_opts *o, somac_measurements **out);

#ifdef __cplusplus
}
#endif
#endif /* SOMAC_MEASURE_H */
