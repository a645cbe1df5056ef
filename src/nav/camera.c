/* camera.c -- the tip camera (a pinhole looking along magnet 1) and lumen
 * detection from its image alone (Otsu's threshold, 4-connected components).
 * Detection is a small own implementation (histogram, one flood fill per
 * component): it needs no image library in libsomac and works on the grey
 * buffer the renderer gives. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "nav/nav_impl.h"

void somac_camera_default(somac_camera *c)
{
    c->width = 400;
    c->height = 400;
    c->fov = 120.0 * M_PI / 180.0;
    c->range = 0.04;
    c->falloff = 0.015;
}

int somac__camera_ok(const somac_camera *c)
{
    return c && c->width >= 8 && c->height >= 8 && c->width <= 4096 && c->height <= 4096 &&
           c->fov > 0.01 && c->fov < 3.1 && c->range > 0.0 && c->falloff > 0.0;
}

/* right = dir x up: the image's u axis. */
static void basis(const double dir[3], const double up[3], double right[3])
{
    right[0] = dir[1] * up[2] - dir[2] * up[1];
    right[1] = dir[2] * up[0] - dir[0] * up[2];
    right[2] = dir[0] * up[1] - dir[1] * up[0];
    somac__v3_unit(right);
}

int somac_camera_project(const somac_camera *c, const double eye[3], const double dir[3],
                         const double up[3], const double q[3], double px[2])
{
    double r[3], d[3] = {q[0] - eye[0], q[1] - eye[1], q[2] - eye[2]};
    basis(dir, up, r);
    double z = somac__v3_dot(d, dir);
    if (!(z > 0.0))
        return 0;
    double f = 0.5 * c->width / tan(0.5 * c->fov); /* focal length [px] */
    px[0] = 0.5 * c->width + f * somac__v3_dot(d, r) / z;
    px[1] = 0.5 * c->height - f * somac__v3_dot(d, up) / z;
    return 1;
}

int somac_camera_render(const somac_phantom *ph, const somac_camera *c, const double eye[3],
                        const double dir[3], const double up[3], unsigned char *img)
{
    if (!ph || !somac__camera_ok(c) || !img)
        return SOMAC_EINVAL;
    /* Only the branches that come within range of the eye. */
    int *idx = malloc((size_t)ph->nb * sizeof *idx);
    if (!idx)
        return SOMAC_ENOMEM;
    int n = 0;
    for (int k = 0; k < ph->nb; k++) {
        const double *a = ph->p[ph->br[k][0]], *b = ph->p[ph->br[k][1]];
        double ab[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        double ae[3] = {eye[0] - a[0], eye[1] - a[1], eye[2] - a[2]};
        double t = somac__v3_dot(ae, ab) / somac__v3_dot(ab, ab);
        t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
        double qq[3] = {a[0] + t * ab[0], a[1] + t * ab[1], a[2] + t * ab[2]};
        if (somac__v3_dist(qq, eye) < c->range + fmax(ph->r[ph->br[k][0]], ph->r[ph->br[k][1]]))
            idx[n++] = k;
    }
    double r[3];
    basis(dir, up, r);
    double f = 0.5 * c->width / tan(0.5 * c->fov);
    const double eps = 2e-6, pix = 0.5 / f;
    int W = c->width, H = c->height;
#pragma omp parallel for schedule(dynamic, 8) if (W * H > 20000)
    for (int v = 0; v < H; v++) {
        for (int u = 0; u < W; u++) {
            double x = (u + 0.5 - 0.5 * W) / f, y = (0.5 * H - v - 0.5) / f;
            double ray[3];
            for (int j = 0; j < 3; j++)
                ray[j] = dir[j] + x * r[j] + y * up[j];
            somac__v3_unit(ray);
            double t = 0.0, val = 0.0;
            for (int it = 0; it < 200 && t < c->range; it++) {
                double p[3] = {eye[0] + t * ray[0], eye[1] + t * ray[1], eye[2] + t * ray[2]};
                /* far from the wall the hard union (a lower bound of the
                 * smooth one's distance) sets the step; near it the smooth */
                double g = n ? somac__clearance_hard(ph, idx, n, p) : -1.0;
                if (g < 4.0 * SOMAC_LUMEN_BLEND && n)
                    g = somac__clearance_sub(ph, idx, n, p, NULL);
                if (g < eps + t * pix) { /* within the pixel's footprint */
                    double gr[3];
                    somac__clearance_sub(ph, idx, n, p, gr);
                    somac__v3_unit(gr); /* points into the lumen */
                    double lam = -somac__v3_dot(gr, ray);
                    lam = lam < 0.0 ? 0.0 : lam;
                    double dd = t / c->falloff;
                    val = (0.15 + 0.85 * lam) / (1.0 + dd * dd);
                    break;
                }
                t += g > eps ? g : eps;
            }
            int gv = (int)lrint(255.0 * val);
            img[(size_t)v * (size_t)W + (size_t)u] = (unsigned char)(gv < 0 ? 0 : (gv > 255 ? 255 : gv));
        }
    }
    free(idx);
    return SOMAC_OK;
}

/* Otsu's threshold: the level maximising the between-class variance. */
static int otsu(const unsigned char *img, size_t npx)
{
    double hist[256] = {0};
    for (size_t i = 0; i < npx; i++)
        hist[img[i]] += 1.0;
    double total = (double)npx, sum = 0.0;
    for (int i = 0; i < 256; i++)
        sum += i * hist[i];
    double wb = 0.0, sb = 0.0, best = -1.0;
    int level = 0;
    for (int t = 0; t < 256; t++) {
        wb += hist[t];
        if (wb == 0.0)
            continue;
        double wf = total - wb;
        if (wf == 0.0)
            break;
        sb += t * hist[t];
        double mb = sb / wb, mf = (sum - sb) / wf;
        double between = wb * wf * (mb - mf) * (mb - mf);
        if (between > best) {
            best = between;
            level = t;
        }
    }
    return level;
}

int somac_lumen_detect(const unsigned char *img, int w, int h, int min_area, int level,
                       somac_blob *blobs, int max, int *threshold)
{
    if (!img || w < 1 || h < 1 || max < 0 || (max > 0 && !blobs) || level > 255)
        return SOMAC_EINVAL;
    size_t npx = (size_t)w * (size_t)h;
    if (level < 0)
        level = otsu(img, npx);
    if (threshold)
        *threshold = level;
    int *lab = calloc(npx, sizeof *lab);
    int *stack = malloc(npx * sizeof *stack);
    if (!lab || !stack) {
        free(lab);
        free(stack);
        return SOMAC_ENOMEM;
    }
    int found = 0;
    for (size_t s0 = 0; s0 < npx; s0++) {
        if (lab[s0] || img[s0] > level)
            continue;
        int sp = 0;
        stack[sp++] = (int)s0;
        lab[s0] = 1;
        double su = 0.0, sv = 0.0;
        int area = 0;
        while (sp) {
            int k = stack[--sp];
            int u = k % w, v = k / w;
            su += u + 0.5;
            sv += v + 0.5;
            area++;
            int nb[4] = {u > 0 ? k - 1 : -1, u + 1 < w ? k + 1 : -1, v > 0 ? k - w : -1,
                         v + 1 < h ? k + w : -1};
            for (int j = 0; j < 4; j++)
                if (nb[j] >= 0 && !lab[nb[j]] && img[nb[j]] <= level) {
                    lab[nb[j]] = 1;
                    stack[sp++] = nb[j];
                }
        }
        if (area < min_area)
            continue;
        somac_blob b = {{su / area, sv / area}, area};
        /* keep the largest `max`, largest first */
        int pos = found < max ? found : max;
        while (pos > 0 && blobs[pos - 1].area < area) {
            if (pos < max)
                blobs[pos] = blobs[pos - 1];
            pos--;
        }
        if (pos < max)
            blobs[pos] = b;
        found++;
    }
    free(lab);
    free(stack);
    return found < max ? found : max;
}
