/* stats.c -- exact, mergeable statistics of the tolerance study.
 *
 * A value x [m] enters an accumulator as the integer q = round((x - c) * 2^44)
 * (c: the nominal value of that quantity, so a zero tolerance gives q = 0 and
 * the nominal numbers exactly); the sums of q and q^2 are 128-bit integers,
 * the histogram counts are integers and min/max are exact.  Integer addition
 * is associative, so partial results merged in any order -- over threads or
 * MPI ranks -- are bit-identical.  (Chan's parallel merge of floating-point
 * moments would need a fixed reduction tree to be so.)  The Sobol sums are
 * the same with the outputs counted at 2^30 per m (about 1 nm).
 */
#include <stdlib.h>
#include <string.h>

#include "mc_impl.h"

#define MAGIC 0x534f4d4143544f4cULL /* "SOMACTOL" */
#define NQ 4                        /* Sobol outputs */

const double somac_tol_percentiles[SOMAC_TOL_NPCT] = {5, 25, 50, 75, 95};

static size_t up16(size_t n)
{
    return (n + 15) & ~(size_t)15;
}

size_t somac__tol_raw_layout(int nq, int nf, size_t *off_hist, size_t *off_y, size_t *off_sob)
{
    size_t o = sizeof(somac__tol_head) + (size_t)nq * sizeof(somac__tol_acc);
    *off_hist = o;
    o = up16(o + (size_t)nq * (SOMAC__TOL_NBINS + 1) * sizeof(int64_t));
    *off_y = o;
    o += NQ * sizeof(somac__tol_ysum);
    *off_sob = o;
    return o + (size_t)NQ * (size_t)nf * sizeof(somac__tol_sob);
}

typedef struct {
    somac__tol_head *h;
    somac__tol_acc *acc;
    int64_t *hist;
    somac__tol_ysum *y;
    somac__tol_sob *sob;
} view;

static view view_of(void *raw)
{
    view v;
    v.h = raw;
    size_t oh, oy, os;
    somac__tol_raw_layout((int)v.h->nq, (int)v.h->nf, &oh, &oy, &os);
    v.acc = (somac__tol_acc *)(v.h + 1);
    v.hist = (int64_t *)((char *)raw + oh);
    v.y = (somac__tol_ysum *)((char *)raw + oy);
    v.sob = (somac__tol_sob *)((char *)raw + os);
    return v;
}

void somac__tol_raw_init(void *raw, int nq, int nf)
{
    size_t oh, oy, os, size = somac__tol_raw_layout(nq, nf, &oh, &oy, &os);
    memset(raw, 0, size);
    somac__tol_head *h = raw;
    h->magic = MAGIC;
    h->nq = nq;
    h->nb = SOMAC__TOL_NBINS;
    h->nf = nf;
    view v = view_of(raw);
    for (int i = 0; i < nq; i++) {
        v.acc[i].min = HUGE_VAL;
        v.acc[i].max = -HUGE_VAL;
    }
}

void somac_tol_merge_raw(void *dst, const void *src)
{
    view a = view_of(dst), b = view_of((void *)src);
    int nq = (int)a.h->nq, nf = (int)a.h->nf;
    a.h->done += b.h->done;
    a.h->failed += b.h->failed;
    a.h->sobol_n += b.h->sobol_n;
    a.h->sobol_failed += b.h->sobol_failed;
    a.h->solves += b.h->solves;
    a.h->fallbacks += b.h->fallbacks;
    for (int i = 0; i < nq; i++) {
        a.acc[i].s1 += b.acc[i].s1;
        a.acc[i].s2 += b.acc[i].s2;
        a.acc[i].n += b.acc[i].n;
        a.acc[i].min = fmin(a.acc[i].min, b.acc[i].min);
        a.acc[i].max = fmax(a.acc[i].max, b.acc[i].max);
    }
    for (long k = 0; k < (long)nq * (SOMAC__TOL_NBINS + 1); k++)
        a.hist[k] += b.hist[k];
    for (int q = 0; q < NQ; q++) {
        a.y[q].sa += b.y[q].sa;
        a.y[q].saa += b.y[q].saa;
        a.y[q].sb += b.y[q].sb;
        a.y[q].sbb += b.y[q].sbb;
        a.y[q].hh += b.y[q].hh;
        a.y[q].hs += b.y[q].hs;
        a.y[q].ss += b.y[q].ss;
    }
    for (int k = 0; k < NQ * nf; k++) {
        a.sob[k].g1 += b.sob[k].g1;
        a.sob[k].g2 += b.sob[k].g2;
        a.sob[k].t1 += b.sob[k].t1;
        a.sob[k].t2 += b.sob[k].t2;
        a.sob[k].d1 += b.sob[k].d1;
        a.sob[k].bd2 += b.sob[k].bd2;
        a.sob[k].bdh += b.sob[k].bdh;
        a.sob[k].dh += b.sob[k].dh;
        a.sob[k].bds += b.sob[k].bds;
        a.sob[k].ds += b.sob[k].ds;
        a.sob[k].tth += b.sob[k].tth;
        a.sob[k].tts += b.sob[k].tts;
    }
}

static void add1(view *v, int i, double x, double c)
{
    somac__tol_acc *a = &v->acc[i];
    int64_t q = llround((x - c) * SOMAC__TOL_SCALE);
    a->s1 += q;
    a->s2 += (somac__i128)q * q;
    a->n++;
    a->min = fmin(a->min, x);
    a->max = fmax(a->max, x);
    long b = x >= 0.0 ? (long)(x / SOMAC__TOL_BINW) : 0;
    if (b > SOMAC__TOL_NBINS)
        b = SOMAC__TOL_NBINS;
    v->hist[(long)i * (SOMAC__TOL_NBINS + 1) + b]++;
}

void somac__tol_add(const somac_tol_study *st, void *raw, const double *r)
{
    view v = view_of(raw);
    int K = 4 + 2 * st->L;
    for (int g = 0; g < st->G; g++)
        for (int k = 0; k < K; k++) {
            int i = somac__tol_idx(st, g, k), ip = somac__tol_idx(st, st->G, k);
            add1(&v, i, r[i], st->shift[i]);
            add1(&v, ip, r[i], st->shift[ip]);
        }
}

static int64_t yq(double y, double c)
{
    double q = nearbyint((y - c) * SOMAC__TOL_YSCALE);
    if (q > (double)SOMAC__TOL_YCLIP)
        q = (double)SOMAC__TOL_YCLIP;
    if (q < -(double)SOMAC__TOL_YCLIP)
        q = -(double)SOMAC__TOL_YCLIP;
    return (int64_t)q;
}

void somac__tol_add_sobol(const somac_tol_study *st, void *raw, const double *ya,
                          const double *yb, const double (*yab)[4])
{
    view v = view_of(raw);
    v.h->sobol_n++;
    for (int q = 0; q < NQ; q++) {
        double c = st->nomr[somac__tol_idx(st, st->G, q)];
        int64_t a = yq(ya[q], c), b = yq(yb[q], c);
        v.y[q].sa += a;
        v.y[q].saa += (somac__i128)a * a;
        v.y[q].sb += b;
        v.y[q].sbb += (somac__i128)b * b;
        int64_t sab = a + b;
        somac__i128 h = (somac__i128)a * a + (somac__i128)b * b;
        v.y[q].hh += h * h;
        v.y[q].hs += h * sab;
        v.y[q].ss += (somac__i128)sab * sab;
        for (int f = 0; f < st->nf; f++) {
            if (!somac__tol_active(st, f))
                continue;
            int64_t ab = yq(yab[f][q], c), d = ab - a;
            somac__i128 g = (somac__i128)b * d, t = (somac__i128)d * d;
            somac__tol_sob *s = &v.sob[q * st->nf + f];
            s->g1 += g;
            s->g2 += g * g;
            s->t1 += t;
            s->t2 += t * t;
            s->d1 += d;
            s->bd2 += (somac__i128)b * t;
            s->bdh += g * h;
            s->dh += (somac__i128)d * h;
            s->bds += g * sab;
            s->ds += (somac__i128)d * sab;
            s->tth += t * h;
            s->tts += t * sab;
        }
    }
}

/* ---- results ---- */

static int qindex(const somac_tol_study *st, int q, int g, int t)
{
    if (q < 0 || q >= SOMAC_TOLQ_N || g < -1 || g >= st->G)
        return -1;
    int gg = g < 0 ? st->G : g;
    if (t == 0)
        return somac__tol_idx(st, gg, q);
    if (t < 2 || t > st->N || (q != SOMAC_TOLQ_TIP && q != SOMAC_TOLQ_SHAPE))
        return -1;
    return somac__tol_idx(st, gg, 4 + (q == SOMAC_TOLQ_SHAPE ? st->L : 0) + t - 2);
}

int somac_tol_hist(const somac_tol_study *st, int q, int g, int t, const int64_t **counts,
                   int *nbins, double *width)
{
    int i = qindex(st, q, g, t);
    if (i < 0)
        return SOMAC_EINVAL;
    view v = view_of(st->raw);
    *counts = v.hist + (long)i * (SOMAC__TOL_NBINS + 1);
    *nbins = SOMAC__TOL_NBINS;
    *width = SOMAC__TOL_BINW;
    return SOMAC_OK;
}

int somac_tol_stat_of(const somac_tol_study *st, int q, int g, int t, somac_tol_stat *out)
{
    int i = qindex(st, q, g, t);
    if (i < 0)
        return SOMAC_EINVAL;
    view v = view_of(st->raw);
    const somac__tol_acc *a = &v.acc[i];
    memset(out, 0, sizeof *out);
    out->n = (long)a->n;
    if (g >= 0)
        out->nominal = st->nomr[i];
    else { /* pooled: the mean of the nominal values over gamma */
        double s = 0.0;
        for (int k = 0; k < st->G; k++)
            s += st->nomr[i - (st->G - k) * (4 + 2 * st->L)];
        out->nominal = s / st->G;
    }
    if (a->n == 0) {
        out->mean = out->sd = out->min = out->max = NAN;
        for (int k = 0; k < SOMAC_TOL_NPCT; k++)
            out->pct[k] = NAN;
        return SOMAC_OK;
    }
    long double n = (long double)a->n, s1 = (long double)a->s1, s2 = (long double)a->s2;
    out->mean = st->shift[i] + (double)(s1 / n / SOMAC__TOL_SCALE);
    if (a->s1 == 0 && a->s2 == 0)
        out->mean = st->shift[i] + 0.0; /* exactly the shift */
    long double var = a->n > 1 ? (s2 - s1 * s1 / n) / (n - 1) : 0.0L;
    out->sd = var > 0 ? (double)(sqrtl(var) / SOMAC__TOL_SCALE) : 0.0;
    out->min = a->min;
    out->max = a->max;
    const int64_t *h = v.hist + (long)i * (SOMAC__TOL_NBINS + 1);
    for (int k = 0; k < SOMAC_TOL_NPCT; k++) {
        double target = somac_tol_percentiles[k] / 100.0 * (double)a->n, cum = 0.0, x = a->max;
        for (int b = 0; b <= SOMAC__TOL_NBINS; b++) {
            if (h[b] && cum + (double)h[b] >= target) {
                double frac = (target - cum) / (double)h[b];
                x = b == SOMAC__TOL_NBINS ? a->max : (b + frac) * SOMAC__TOL_BINW;
                break;
            }
            cum += (double)h[b];
        }
        out->pct[k] = fmin(fmax(x, a->min), a->max);
    }
    return SOMAC_OK;
}

int somac_tol_sobol_of(const somac_tol_study *st, int q, int f, somac_tol_sobol *out)
{
    memset(out, 0, sizeof *out);
    if (q < 0 || q >= NQ || f < 0 || f >= st->nf)
        return SOMAC_EINVAL;
    view v = view_of(st->raw);
    out->active = somac__tol_active(st, f);
    out->n = (long)v.h->sobol_n;
    out->first = out->first_ci = out->total = out->total_ci = NAN;
    if (!out->active || v.h->sobol_n < 2)
        return SOMAC_OK;
    long double n = (long double)v.h->sobol_n;
    const somac__tol_ysum *y = &v.y[q];
    long double m = ((long double)y->sa + (long double)y->sb) / (2 * n);
    long double V = ((long double)y->saa + (long double)y->sbb) / (2 * n) - m * m;
    if (!(V > 0))
        return SOMAC_OK; /* the output does not vary: no index */
    const somac__tol_sob *s = &v.sob[q * st->nf + f];
    /* first order: Saltelli (2010), alpha = (f(B) - m) d with m the mean of
     * f(A) and f(B) (centring removes the mean's share of the estimator's
     * variance); total: Jansen, alpha = d^2 / 2.  Both are R = mean(alpha) / V,
     * V = mean(h) / 2 - m^2; the interval is the delta method's, with the
     * influence (alpha - R V) / V - R (w - mean w) / V, w = h / 2 - m s. */
    long double H = ((long double)y->saa + (long double)y->sbb) / n;     /* mean h */
    long double HH = (long double)y->hh / n, HS = (long double)y->hs / n;
    long double SS = (long double)y->ss / n, S1 = 2 * m;                /* mean s */
    long double Ew = H / 2 - m * S1, Eww = HH / 4 - m * HS + m * m * SS;
    long double varw = Eww - Ew * Ew;
    long double d1 = (long double)s->d1 / n;
    /* first order: sums of alpha, alpha^2, alpha h, alpha s */
    long double A = (long double)s->g1 / n - m * d1;
    long double AA = ((long double)s->g2 - 2 * m * (long double)s->bd2
                      + m * m * (long double)s->t1) / n;
    long double AH = ((long double)s->bdh - m * (long double)s->dh) / n;
    long double AS = ((long double)s->bds - m * (long double)s->ds) / n;
    long double R = A / V;
    long double cov = (AH / 2 - m * AS) - A * Ew;
    long double var = (AA - A * A - 2 * R * cov + R * R * varw) / (V * V);
    out->first = (double)R;
    out->first_ci = (double)(1.96L * sqrtl(var > 0 ? var / n : 0));
    /* total */
    A = (long double)s->t1 / (2 * n);
    AA = (long double)s->t2 / (4 * n);
    AH = (long double)s->tth / (2 * n);
    AS = (long double)s->tts / (2 * n);
    R = A / V;
    cov = (AH / 2 - m * AS) - A * Ew;
    var = (AA - A * A - 2 * R * cov + R * R * varw) / (V * V);
    out->total = (double)R;
    out->total_ci = (double)(1.96L * sqrtl(var > 0 ? var / n : 0));
    return SOMAC_OK;
}
