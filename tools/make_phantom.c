/* make_phantom.c -- writes data/phantom_bronchial.json, the airway phantom
 * of `somac navigate`, from Weibel's symmetric model A (E. R. Weibel,
 * Morphometry of the Human Lung, 1963, Table: diameter d and length l per
 * generation, adult lung at about 3/4 of total capacity):
 *
 *   generation      0     1     2     3     4     5     6
 *   d [mm]       18.0  12.2   8.3   5.6   4.5   3.5   2.8
 *   l [mm]      120.0  47.6  19.0   7.6  12.7  10.7   9.0
 *
 * Each branch is a tube of its generation's length; a node's radius is the
 * mean of the radii of the generations it joins (so a tube tapers from the
 * mean with its parent to the mean with its children; the trachea's top and
 * the dead ends keep their generation's radius).  The tree lies in one plane
 * (z = 0, a phantom laid flat with the EPM above it, +z), trachea along -y.
 * The three paths of the paper's Fig. 12, with their lengths set to the
 * paper's 23.1, 19.5 and 16.2 cm by the length of each path's last branch
 * (the one departure from Weibel, stated per path below):
 *   a (left): trachea, left main bronchus at 35 deg, two 60 deg turns (at the
 *     ends of generations 1 and 3), last branch (gen. 6) 13.4 mm (Weibel 9.0);
 *   b (right): trachea, right main bronchus at 25 deg (split at the upper-lobe
 *     take-off 15.4 mm below the carina), intermedius, a 30 deg turn, last
 *     branch (gen. 3) 8.4 mm (Weibel 7.6);
 *   c (right upper lobe): trachea, 15.4 mm of the right main bronchus, the
 *     upper-lobe bronchus (gen. 2) 60 deg off it, so 85 deg from the trachea
 *     (nearly perpendicular), last branch (gen. 3) 7.6 mm.
 * Every bifurcation on a path also has its sibling (a dead end of Weibel's
 * length, 40 deg to the other side), so the camera sees two lumens there.
 * Usage: make_phantom > data/phantom_bronchial.json */
#include <math.h>
#include <stdio.h>
#include <string.h>

static const double WD[] = {18.0, 12.2, 8.3, 5.6, 4.5, 3.5, 2.8}; /* mm */
static const double WL[] = {120.0, 47.6, 19.0, 7.6, 12.7, 10.7, 9.0};

#define MAXN 64
static struct { char id[16]; double p[2]; double r; } node[MAXN];
static int nn;
static char br[MAXN][2][16];
static int nbr;

static double rg(int g) { return WD[g] / 2.0; }

static int add_node(const char *id, const double p[2], double r)
{
    snprintf(node[nn].id, sizeof node[nn].id, "%s", id);
    node[nn].p[0] = p[0];
    node[nn].p[1] = p[1];
    node[nn].r = r;
    return nn++;
}

/* A child of node a in direction ang [deg from -y, + toward +x], length l
 * [mm]; radius r at its far end. */
static int grow(int a, const char *id, double ang, double l, double r)
{
    double t = ang * M_PI / 180.0;
    double p[2] = {node[a].p[0] + l * sin(t), node[a].p[1] - l * cos(t)};
    int k = add_node(id, p, r);
    snprintf(br[nbr][0], 16, "%s", node[a].id);
    snprintf(br[nbr][1], 16, "%s", id);
    nbr++;
    return k;
}

int main(void)
{
    double o[2] = {0.0, 0.0};
    int t0 = add_node("t0", o, rg(0));
    int c = grow(t0, "carina", 0.0, WL[0], (rg(0) + rg(1)) / 2);
    /* path a: left */
    int a1 = grow(c, "a1", -35.0, WL[1], (rg(1) + rg(2)) / 2);
    grow(a1, "a1s", -35.0 - 40.0, WL[2], rg(2));
    int a2 = grow(a1, "a2", -35.0 + 60.0, WL[2], (rg(2) + rg(3)) / 2);
    grow(a2, "a2s", 25.0 + 40.0, WL[3], rg(3));
    int a3 = grow(a2, "a3", 25.0, WL[3], (rg(3) + rg(4)) / 2);
    grow(a3, "a3s", 25.0 + 40.0, WL[4], rg(4));
    int a4 = grow(a3, "a4", 25.0 - 60.0, WL[4], (rg(4) + rg(5)) / 2);
    grow(a4, "a4s", -35.0 + 40.0, WL[5], rg(5));
    int a5 = grow(a4, "a5", -35.0, WL[5], (rg(5) + rg(6)) / 2);
    grow(a5, "a5s", -35.0 + 40.0, WL[6], rg(6));
    grow(a5, "a6", -35.0 - 15.0, 13.4, rg(6));
    /* paths b and c: right */
    int r1 = grow(c, "r1", 25.0, 15.4, rg(1));
    int r2 = grow(r1, "r2", 25.0, WL[1] - 15.4, (rg(1) + rg(2)) / 2);
    int r3 = grow(r2, "r3", 25.0 + 30.0, WL[2], (rg(2) + rg(3)) / 2);
    grow(r2, "r3s", 25.0 - 30.0, WL[2], rg(2));
    grow(r3, "r4", 55.0 - 20.0, 8.4, rg(3));
    grow(r3, "r4s", 55.0 + 40.0, WL[3], rg(3));
    int u1 = grow(r1, "u1", 25.0 + 60.0, WL[2], (rg(2) + rg(3)) / 2);
    grow(u1, "u2", 85.0, WL[3], rg(3));
    grow(u1, "u2s", 85.0 - 40.0, WL[3], rg(3));

    printf("{\n  \"comment\": \"made by tools/make_phantom.c from Weibel's model A (1963); "
           "lengths and radii in m, z up (the EPM side)\",\n");
    printf("  \"nodes\": [\n");
    for (int i = 0; i < nn; i++)
        printf("    {\"id\": \"%s\", \"p\": [%.6f, %.6f, 0], \"r\": %.5f}%s\n", node[i].id,
               node[i].p[0] * 1e-3, node[i].p[1] * 1e-3, node[i].r * 1e-3, i + 1 < nn ? "," : "");
    printf("  ],\n  \"branches\": [\n");
    for (int i = 0; i < nbr; i++)
        printf("    [\"%s\", \"%s\"]%s\n", br[i][0], br[i][1], i + 1 < nbr ? "," : "");
    printf("  ],\n  \"paths\": {\n");
    printf("    \"a\": [\"t0\", \"carina\", \"a1\", \"a2\", \"a3\", \"a4\", \"a5\", \"a6\"],\n");
    printf("    \"b\": [\"t0\", \"carina\", \"r1\", \"r2\", \"r3\", \"r4\"],\n");
    printf("    \"c\": [\"t0\", \"carina\", \"r1\", \"u1\", \"u2\"]\n  },\n");
    printf("  \"robot\": {\"base\": [0.35, -0.12, -0.05], \"reach\": 0.85}\n}\n");
    return 0;
}
