/* mc_impl.h -- private to libsomac: the tolerance study's accumulators and
 * the per-sample evaluation.  Folders above mc/ may include it, as may tests/
 * and bench/. */
#ifndef SOMAC_MC_IMPL_H
#define SOMAC_MC_IMPL_H

#include <stdint.h>

#include "somac/tolerance.h"
#include "somac/batch.h"
#include "analysis/analysis_impl.h"
#include "io/io_impl.h"

/* Fixed-point scales of the exact sums: a value x [m] (less its shift) is
 * counted as round(x * SCALE). */
#define SOMAC__TOL_SCALE 17592186044416.0   /* 2^44 per m: 5.7e-14 m */
#define SOMAC__TOL_YSCALE 1073741824.0      /* 2^30 per m (Sobol outputs) */
#define SOMAC__TOL_YCLIP 33554432LL         /* |q| <= 2^25 (3.1 cm): Sobol sums of
                                               squares < 2^127 for 2^20 samples */
#define SOMAC__TOL_NBINS 1000               /* histogram bins ... */
#define SOMAC__TOL_BINW 5e-6                /* ... of 0.005 mm: 0..5 mm */
#define SOMAC__TOL_BLOCK 16                 /* samples per work item */

typedef __int128 somac__i128;

/* Raw buffer layout: head, acc[nq], hist[nq][nbins + 1], ysum[Q], sob[Q][nf]. */
typedef struct {
    uint64_t magic;
    int64_t nq, nb, nf;
    int64_t done, failed, sobol_n, sobol_failed;
    int64_t solves, fallbacks;
} somac__tol_head;

typedef struct {
    somac__i128 s1, s2;   /* sums of q and q^2 */
    int64_t n, pad;
    double min, max;      /* [m] */
} somac__tol_acc;

typedef struct {
    somac__i128 sa, saa, sb, sbb; /* f(A), f(B): sums and squares */
    /* for the intervals (delta method), with s = a + b and h = a^2 + b^2: */
    somac__i128 hh, hs, ss;       /* sums of h^2, h s, s^2 */
    somac__i128 pad;
} somac__tol_ysum;

typedef struct {
    somac__i128 g1, g2; /* sum of f(B) d and of (f(B) d)^2, d = f(AB_i) - f(A) */
    somac__i128 t1, t2; /* sum of d^2 and of d^4 */
    somac__i128 d1, bd2; /* sum of d and of f(B) d^2 (to centre f(B) at the end) */
    somac__i128 bdh, dh, bds, ds; /* sums of b d h, d h, b d s, d s */
    somac__i128 tth, tts;         /* sums of d^2 h, d^2 s */
} somac__tol_sob;

struct somac_tol_study {
    int status;
    char err[256];
    somac_design d;            /* nominal design */
    double kb[SOMAC_MAX_SEGMENTS]; /* nominal k_b [N m/rad] */
    somac_tol_spec sp;
    somac_tol_opts o;
    int N, L, G;               /* segments, lengths N - 1, directions */
    int nr;                    /* per-sample results: G (4 + 2L) + 4 */
    int nq;                    /* accumulators: (G + 1)(4 + 2L) */
    int nf;                    /* factors: N springs + SOMAC_TOL_NPARAMS */
    int fdim[SOMAC_MAX_SEGMENTS + SOMAC_TOL_NPARAMS];
    int foff[SOMAC_MAX_SEGMENTS + SOMAC_TOL_NPARAMS];
    int D;                     /* draws per sample */
    /* nominal advancement per direction and length */
    double (*theta)[SOMAC_MAX_SEGMENTS];                       /* [G][L] */
    double (*alpha)[SOMAC_MAX_SEGMENTS][SOMAC_MAX_SEGMENTS];   /* [G][L][t] */
    double (*pos)[SOMAC_MAX_SEGMENTS][SOMAC_MAX_SEGMENTS + 1][2]; /* [G][L][t+1] */
    double *jinv;              /* J^-1 of the nominal forward problem per
                                  (gamma, t), NMAX x NMAX blocks, t x t used */
    double *nomr;              /* nominal per-sample results [nr] */
    double *shift;             /* per accumulator [nq] */
    void *raw;
    size_t rawsize;
};

/* Per-thread workspace of the evaluation. */
typedef struct {
    struct somac ctx;
    double *xa, *xb, *xab;     /* draws [D] */
    double *ra, *rb, *rab;     /* results [nr] */
    double (*yab)[4];          /* Sobol outputs of AB_f [nf] */
    somac_state state;         /* fallback solve */
    long fallbacks;            /* states solved by continuation */
    /* somac__tol_eval(): one stage's lanes (one per direction), per direction
     * its pivots [m], tip and shape sums [m], first failed state */
    somac_batch_lane lane[SOMAC_TOL_MAX_GAMMA];
    int lane_g[SOMAC_TOL_MAX_GAMMA];
    double piv[SOMAC_TOL_MAX_GAMMA][SOMAC_MAX_SEGMENTS][2];
    double tipsum[SOMAC_TOL_MAX_GAMMA], shsum[SOMAC_TOL_MAX_GAMMA];
    int failed_at[SOMAC_TOL_MAX_GAMMA];
} somac__tol_ws;

/* Index of per-sample result / accumulator: direction g (G = pooled), offset k
 * (0..3 the quantities, 4 + t - 2 tip at t, 4 + L + t - 2 shape at t). */
static inline int somac__tol_idx(const somac_tol_study *st, int g, int k)
{
    return g * (4 + 2 * st->L) + k;
}

/* sample.c */
/* Draws of sample j, stream (0 = A, 1 = B) for factor f into x (scaled by its
 * tolerance; zero for an inactive factor). */
void somac__tol_draw(const somac_tol_study *st, long j, int stream, int f, double *x);
/* Evaluate one prototype with draws x into r[nr]; returns SOMAC_OK or the
 * failure; *solves counts stage solves.  The one function a batch kernel
 * replaces. */
int somac__tol_eval(const somac_tol_study *st, const double *x, somac__tol_ws *w,
                    double *r, long *solves);
/* tests and bench/ only: non-zero solves each direction alone (the scalar
 * reference of the batch path) */
extern int somac__tol_scalar;

/* stats.c */
size_t somac__tol_raw_layout(int nq, int nf, size_t *off_hist, size_t *off_y,
                             size_t *off_sob);
void somac__tol_raw_init(void *raw, int nq, int nf);
void somac__tol_add(const somac_tol_study *st, void *raw, const double *r);
/* Sobol sums of one base sample: the outputs Y (per-sample means over gamma,
 * the last 4 results) of A, B and AB_f for every factor (inactive ones are
 * skipped). */
void somac__tol_add_sobol(const somac_tol_study *st, void *raw, const double *ya,
                          const double *yb, const double (*yab)[4]);
/* 1 if factor f has a nonzero tolerance. */
int somac__tol_active(const somac_tol_study *st, int f);

#endif
