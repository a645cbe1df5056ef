/* somac/nav.h -- bronchoscopic navigation, simulated (paper Section VI-D):
 * an airway phantom of tapered tubes, the catheter in it (the free chain in
 * the EPM's field with a no-penetration wall contact), a camera on magnet 1,
 * lumen detection from its image and the visual-feedback controller.
 *
 * Frames and units: SI (m, T, rad, N).  Phantom coordinates are the
 * phantom's own world frame; "up" (+z of that frame) is the side the EPM
 * is on (the phantom lies on a table, the robot moves the EPM above it).
 *
 * The planar model: each bifurcation is navigated in the plane spanned by
 * the parent branch and the chosen child (the navigation plane).  In that
 * plane the chain is the existing model (magnet N+1, the base, clamped on
 * the path's centreline at the insertion depth, tangent to it; magnets
 * 1..N free), the EPM is `height` above the tip along the plane's normal.
 * What it leaves out: out-of-plane bending and twist of the chain (the
 * out-of-plane force components are not balanced), the tether behind the
 * base (assumed to follow the centreline), and gravity.
 *
 * Ownership: somac_phantom_read()/parse() allocate (somac_phantom_free);
 * somac_navigate() allocates the steps of its result
 * (somac_nav_result_free).  No call prints or exits.
 */
#ifndef SOMAC_NAV_H
#define SOMAC_NAV_H

#include <stddef.h>

#include "core.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------------------ */
/* Phantom                                                                   */

typedef struct somac_phantom somac_phantom; /* opaque */

/* Parse phantom JSON (text of len bytes; name is used in messages):
 *   {"nodes": [{"id": "t0", "p": [x, y, z], "r": radius}, ...],
 *    "branches": [["t0", "c1"], ...],
 *    "paths": {"a": ["t0", "c1", ...], ...},
 *    "robot": {"base": [x, y, z], "reach": R},           (optional)
 *    "comment": "..."}                                   (optional)
 * Checked: every member's type, finite numbers, unique ids, radius > 0,
 * each branch's nodes known and the branch longer than its larger radius,
 * no repeated branch, each path at least two nodes along branches.  On
 * failure SOMAC_EINVAL and a one-line message naming the JSON location
 * ("phantom.json: paths.a[2]: node \"x9\" is not a node"). */
int somac_phantom_parse(const char *text, size_t len, const char *name,
                        somac_phantom **out, char *msg, size_t msglen);
/* Read and parse a file (at most 16 MiB). */
int somac_phantom_read(const char *path, somac_phantom **out, char *msg, size_t msglen);
void somac_phantom_free(somac_phantom *ph);

int somac_phantom_n_nodes(const somac_phantom *ph);
int somac_phantom_n_branches(const somac_phantom *ph);
int somac_phantom_n_paths(const somac_phantom *ph);
const char *somac_phantom_path_name(const somac_phantom *ph, int k);
/* Index of the path called name, or -1. */
int somac_phantom_path_find(const somac_phantom *ph, const char *name);
/* Path length [m]: the sum of its branches' lengths, node to node. */
double somac_phantom_path_length(const somac_phantom *ph, int k);
/* Node i of path k: its position p [m] (may be NULL); returns the path's
 * number of nodes (0 for a bad k; p untouched when i is out of range). */
int somac_phantom_path_node(const somac_phantom *ph, int k, int i, double p[3]);
/* Branch i: end points a, b [m] and radii ra, rb [m]. */
void somac_phantom_branch(const somac_phantom *ph, int i, double a[3], double b[3],
                          double *ra, double *rb);

/* 1 and base [m] if the phantom names its robot (robot.base), else 0;
 * *reach (may be NULL) its reach [m]. */
int somac_phantom_robot(const somac_phantom *ph, double base[3], double *reach);

/* Lumen clearance at p [m]: the smooth union (over every branch) of each
 * tapered tube's r(p) - distance(p, axis), positive inside the lumen: the
 * distance to the wall (exact for one straight tube of constant radius).
 * Tubes are joined smoothly: the union is a log-sum-exp of width
 * SOMAC_LUMEN_BLEND.  grad (may be NULL) is its gradient. */
#define SOMAC_LUMEN_BLEND 2.5e-4
double somac_phantom_clearance(const somac_phantom *ph, const double p[3], double grad[3]);

/* ------------------------------------------------------------------------ */
/* Camera and lumen detection                                                */

typedef struct somac_camera {
    int width, height;  /* pixels [default 400 x 400] */
    double fov;         /* full horizontal field of view [rad] [120 deg] */
    double range;       /* rays end here: dark beyond [m] [0.04] */
    double falloff;     /* brightness 1 / (1 + (d / falloff)^2) [m] [0.015] */
} somac_camera;
void somac_camera_default(somac_camera *c);

/* Render the view from eye [m] along dir (unit), with up (unit, normal to
 * dir) the image's up: pinhole, each ray sphere-traced through the lumen to
 * the wall, the wall lit from the camera (Lambert) and darker with distance,
 * so the lumen ahead is dark.  img: width x height grey bytes, row 0 on
 * top. */
int somac_camera_render(const somac_phantom *ph, const somac_camera *c, const double eye[3],
                        const double dir[3], const double up[3], unsigned char *img);
/* Pixel (u right, v down, from the top-left corner) of world point q;
 * returns 0 when q is behind the camera. */
int somac_camera_project(const somac_camera *c, const double eye[3], const double dir[3],
                         const double up[3], const double q[3], double px[2]);

typedef struct somac_blob {
    double c[2];  /* centroid (u, v) [px] */
    int area;     /* [px] */
} somac_blob;
/* Dark regions: pixels at or below level (level < 0: Otsu's threshold of
 * the grey histogram), 4-connected components of at least min_area pixels,
 * their centroids (largest first, at most max).  Returns the number found
 * (>= 0, at most max), SOMAC_EINVAL or SOMAC_ENOMEM; *threshold (may be
 * NULL) the level used.  The navigation runs it at Otsu's level and at 0.6,
 * 0.35 and 0.2 of it and keeps the level that separates the most lumens
 * (two lumens of a bifurcation seen far off merge at Otsu's level). */
int somac_lumen_detect(const unsigned char *img, int w, int h, int min_area, int level,
                       somac_blob *blobs, int max, int *threshold);

/* ------------------------------------------------------------------------ */
/* Navigation                                                                */

typedef struct somac_nav_opts {
    somac_camera camera;
    double step;         /* insertion per push [m] [1 mm] */
    double tol_px;       /* push when the image error is below this [px] [4 % of width] */
    double max_dtheta;   /* controller step limit [rad] [5 deg] */
    double probe;        /* probing move of the Jacobian start [rad] [2 deg] */
    int budget;          /* controller iterations per push [40] */
    int model_based;     /* 1: theta from the model and the map (compare) */
    double theta0;       /* start offset of the field from the base axis [rad] [0] */
    double look_ahead;   /* the target lumen centre: this far along the path
                            ahead of the tip [m] [15 mm] */
    double dhat;         /* barrier active below this clearance [m] [0.1 mm] */
    double kappa;        /* barrier stiffness [N/m] [50] */
    double reach;        /* robot reach [m]; 0: the phantom's robot, else none */
    double robot_base[3];/* with reach > 0 [m] */
    int frames_every;    /* call the frame callback every this many pushes [10] */
    int detect_width;    /* the controller's image: the camera's view rendered
                            this wide (when narrower than the camera; errors
                            are scaled to the camera's pixels); 0: the
                            camera's own [100] */
} somac_nav_opts;
void somac_nav_default(somac_nav_opts *o);

/* One quasi-static state (a controller iteration or a push). */
typedef struct somac_nav_step {
    double insertion;     /* base arc length along the path [m] */
    double theta;         /* field direction from the base axis [rad] */
    double theta_world;   /* field direction in the plane from the first
                             branch's axis [rad] */
    double epm[3];        /* EPM centre [m] (phantom frame) */
    double epm_axis[3];   /* EPM north axis (unit) */
    double B_tip[3];      /* field at magnet 1 [T] (phantom frame) */
    double err[2];        /* image error: detected lumen centre minus
                             image centre (u, v) [px] */
    double det_err;       /* |detected minus projected true lumen centre| [px]
                             (NAN when the true centre is out of view or the
                             path's dead end is within the look-ahead) */
    double contact_max;   /* largest contact force [N] */
    double contact_sum;   /* sum of contact forces [N] */
    double clearance;     /* smallest wall clearance minus the body radius [m] */
    int push;             /* 1: this state followed a push */
    int blobs;            /* dark regions seen */
    double magnets[SOMAC_MAX_SEGMENTS + 1][3]; /* magnet 1..N+1 centres [m] */
    double normal[3];     /* navigation-plane normal (unit) */
    double alpha[SOMAC_MAX_SEGMENTS]; /* spring angles [rad] */
} somac_nav_step;

typedef struct somac_nav_result {
    int reached;           /* 1: the tip got to the path's end */
    char reason[256];      /* why not (empty when reached) */
    double path_length;    /* [m] */
    int n;                 /* states */
    somac_nav_step *steps; /* n states (allocated) */
    int pushes;            /* pushes made */
    double max_force;      /* largest contact force [N] */
    double max_penetration;/* largest wall penetration of a body [m] (>= 0) */
    double min_clearance;  /* smallest clearance minus body radius [m] */
    double max_image_error;/* largest |det_err| [px] */
    double max_ctrl_error; /* largest |err u| at a push (not stalled) [px] */
    int stalled;           /* pushes made without reaching the tolerance:
                              the error had not improved in 8 iterations
                              (pushed at the best field found) */
} somac_nav_result;

/* Frame callback: the image of state k (width x height grey). */
typedef void (*somac_nav_frame_fn)(const unsigned char *img, int w, int h, int k,
                                   void *user);

/* Navigate path `path` of ph with the design of s (its [source] if it is an
 * EPM, else the paper's EPM, somac_setup_epm_ur5e(), following the tip).
 * Returns SOMAC_OK when the run was simulated (reached or not: see
 * out->reached and out->reason), SOMAC_EINVAL for bad options, SOMAC_ENOMEM.
 * A lumen on the path narrower than the magnets is refused before the run
 * (reached 0 with the reason).  progress (may be NULL) as somac_progress_fn. */
int somac_navigate(somac *s, const somac_phantom *ph, int path, const somac_nav_opts *o,
                   somac_nav_frame_fn frame, void *user,
                   void (*progress)(int done, int total, void *), void *puser,
                   somac_nav_result *out);
void somac_nav_result_free(somac_nav_result *r);

/* The catheter in the airway, one quasi-static state, for tests: base at
 * arc length `insertion` along path, field theta from the base axis,
 * warm start alpha (N values, updated).  Fills *st.  SOMAC_ENOCONV with a
 * message on s when no state is found. */
int somac_nav_solve(somac *s, const somac_phantom *ph, int path, const somac_nav_opts *o,
                    double insertion, double theta, double *alpha, somac_nav_step *st);

#ifdef __cplusplus
}
#endif
#endif /* SOMAC_NAV_H */
