/* phantom.c -- airway phantom files (JSON, read with jansson) and the lumen
 * they describe: tapered tubes between nodes, joined by a smooth union. */
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <jansson.h>

#include "io/io_impl.h"
#include "nav/nav_impl.h"
#include "somac/units.h"

#define PH_MAX_BYTES (16u << 20)
#define PH_MAX_ITEMS 100000

void somac_phantom_free(somac_phantom *ph)
{
    if (!ph)
        return;
    for (int k = 0; k < ph->np; k++) {
        free(ph->pnode[k]);
        free(ph->pbr[k]);
    }
    free(ph->id);
    free(ph->p);
    free(ph->r);
    free(ph->br);
    free(ph->pname);
    free(ph->plen);
    free(ph->pnode);
    free(ph->pbr);
    free(ph);
}

static int fail(char *msg, size_t n, const char *name, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static int fail(char *msg, size_t n, const char *name, const char *fmt, ...)
{
    if (msg && n) {
        int k = snprintf(msg, n, "%s: ", name);
        if (k < 0 || (size_t)k >= n)
            k = 0;
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(msg + k, n - (size_t)k, fmt, ap);
        va_end(ap);
    }
    return SOMAC_EINVAL;
}

static int node_find(const somac_phantom *ph, const char *id)
{
    for (int i = 0; i < ph->nn; i++)
        if (strcmp(ph->id[i], id) == 0)
            return i;
    return -1;
}

static int branch_find(const somac_phantom *ph, int a, int b)
{
    for (int i = 0; i < ph->nb; i++)
        if ((ph->br[i][0] == a && ph->br[i][1] == b) || (ph->br[i][0] == b && ph->br[i][1] == a))
            return i;
    return -1;
}

/* A finite number of at most 1e6 in magnitude (lengths in m). */
static int num(json_t *v, double *out)
{
    if (!json_is_number(v))
        return 0;
    double x = json_number_value(v);
    if (!isfinite(x) || fabs(x) > 1e6)
        return 0;
    *out = x;
    return 1;
}

static int vec3(json_t *v, double out[3])
{
    if (!json_is_array(v) || json_array_size(v) != 3)
        return 0;
    for (int j = 0; j < 3; j++)
        if (!num(json_array_get(v, (size_t)j), &out[j]))
            return 0;
    return 1;
}

static const char *q(const char *t, char *buf, size_t n) { return somac_sanitize(t, buf, n); }

static int parse_nodes(somac_phantom *ph, json_t *nodes, const char *name, char *msg, size_t n)
{
    char b[64];
    if (!json_is_array(nodes) || json_array_size(nodes) == 0)
        return fail(msg, n, name, "nodes: expected a non-empty array");
    size_t nn = json_array_size(nodes);
    if (nn > PH_MAX_ITEMS)
        return fail(msg, n, name, "nodes: more than %d nodes", PH_MAX_ITEMS);
    ph->id = calloc(nn, sizeof *ph->id);
    ph->p = calloc(nn, sizeof *ph->p);
    ph->r = calloc(nn, sizeof *ph->r);
    if (!ph->id || !ph->p || !ph->r)
        return SOMAC_ENOMEM;
    for (size_t i = 0; i < nn; i++) {
        json_t *o = json_array_get(nodes, i);
        if (!json_is_object(o))
            return fail(msg, n, name, "nodes[%zu]: expected an object", i);
        const char *key;
        json_t *val;
        json_object_foreach(o, key, val) {
            if (strcmp(key, "id") && strcmp(key, "p") && strcmp(key, "r"))
                return fail(msg, n, name, "nodes[%zu]: unknown member \"%s\"", i, q(key, b, sizeof b));
        }
        json_t *id = json_object_get(o, "id");
        if (!json_is_string(id) || json_string_length(id) == 0 ||
            json_string_length(id) >= SOMAC__ID_MAX)
            return fail(msg, n, name, "nodes[%zu].id: expected a string of 1..%d characters", i,
                        SOMAC__ID_MAX - 1);
        if (node_find(ph, json_string_value(id)) >= 0)
            return fail(msg, n, name, "nodes[%zu].id: \"%s\" is given twice", i,
                        q(json_string_value(id), b, sizeof b));
        if (!vec3(json_object_get(o, "p"), ph->p[i]))
            return fail(msg, n, name, "nodes[%zu].p: expected [x, y, z] in m (finite, |.| <= 1e6)", i);
        json_t *r = json_object_get(o, "r");
        if (!r)
            return fail(msg, n, name, "nodes[%zu].r: missing (the lumen radius in m)", i);
        if (!num(r, &ph->r[i]) || !(ph->r[i] > 0.0))
            return fail(msg, n, name, "nodes[%zu].r: the lumen radius must be a number > 0 m", i);
        snprintf(ph->id[i], SOMAC__ID_MAX, "%s", json_string_value(id));
        ph->nn = (int)i + 1;
    }
    return SOMAC_OK;
}

static int node_ref(const somac_phantom *ph, json_t *v, const char *name, const char *where,
                    char *msg, size_t n, int *out)
{
    char b[64];
    if (!json_is_string(v))
        return fail(msg, n, name, "%s: expected a node id (a string)", where);
    *out = node_find(ph, json_string_value(v));
    if (*out < 0)
        return fail(msg, n, name, "%s: \"%s\" is not a node", where,
                    q(json_string_value(v), b, sizeof b));
    return SOMAC_OK;
}

static int parse_branches(somac_phantom *ph, json_t *brs, const char *name, char *msg, size_t n)
{
    char w[96];
    if (!json_is_array(brs) || json_array_size(brs) == 0)
        return fail(msg, n, name, "branches: expected a non-empty array");
    size_t nb = json_array_size(brs);
    if (nb > PH_MAX_ITEMS)
        return fail(msg, n, name, "branches: more than %d branches", PH_MAX_ITEMS);
    ph->br = calloc(nb, sizeof *ph->br);
    if (!ph->br)
        return SOMAC_ENOMEM;
    for (size_t i = 0; i < nb; i++) {
        json_t *e = json_array_get(brs, i);
        if (!json_is_array(e) || json_array_size(e) != 2)
            return fail(msg, n, name, "branches[%zu]: expected a pair of node ids", i);
        int ab[2];
        for (int j = 0; j < 2; j++) {
            snprintf(w, sizeof w, "branches[%zu][%d]", i, j);
            int rc = node_ref(ph, json_array_get(e, (size_t)j), name, w, msg, n, &ab[j]);
            if (rc)
                return rc;
        }
        if (ab[0] == ab[1])
            return fail(msg, n, name, "branches[%zu]: joins node \"%s\" to itself", i, ph->id[ab[0]]);
        if (branch_find(ph, ab[0], ab[1]) >= 0)
            return fail(msg, n, name, "branches[%zu]: \"%s\"-\"%s\" is given twice", i,
                        ph->id[ab[0]], ph->id[ab[1]]);
        double L = somac__v3_dist(ph->p[ab[0]], ph->p[ab[1]]);
        double rmax = fmax(ph->r[ab[0]], ph->r[ab[1]]);
        if (!(L > rmax))
            return fail(msg, n, name,
                        "branches[%zu]: \"%s\"-\"%s\" is %.3g mm long, not longer than its "
                        "radius %.3g mm", i, ph->id[ab[0]], ph->id[ab[1]], L * 1e3, rmax * 1e3);
        ph->br[i][0] = ab[0];
        ph->br[i][1] = ab[1];
        ph->nb = (int)i + 1;
    }
    return SOMAC_OK;
}

static int parse_paths(somac_phantom *ph, json_t *paths, const char *name, char *msg, size_t n)
{
    char w[160], b[64];
    if (!json_is_object(paths) || json_object_size(paths) == 0)
        return fail(msg, n, name, "paths: expected a non-empty object of node lists");
    size_t np = json_object_size(paths);
    ph->pname = calloc(np, sizeof *ph->pname);
    ph->plen = calloc(np, sizeof *ph->plen);
    ph->pnode = calloc(np, sizeof *ph->pnode);
    ph->pbr = calloc(np, sizeof *ph->pbr);
    if (!ph->pname || !ph->plen || !ph->pnode || !ph->pbr)
        return SOMAC_ENOMEM;
    const char *key;
    json_t *val;
    json_object_foreach(paths, key, val) {
        const char *kq = q(key, b, sizeof b);
        if (strlen(key) == 0 || strlen(key) >= SOMAC__ID_MAX)
            return fail(msg, n, name, "paths.%s: a path name has 1..%d characters", kq,
                        SOMAC__ID_MAX - 1);
        if (!json_is_array(val) || json_array_size(val) < 2)
            return fail(msg, n, name, "paths.%s: expected a list of at least two node ids", kq);
        size_t len = json_array_size(val);
        if (len > PH_MAX_ITEMS)
            return fail(msg, n, name, "paths.%s: too long", kq);
        int k = ph->np;
        ph->pnode[k] = calloc(len, sizeof(int));
        ph->pbr[k] = calloc(len, sizeof(int));
        ph->np = k + 1;
        if (!ph->pnode[k] || !ph->pbr[k])
            return SOMAC_ENOMEM;
        snprintf(ph->pname[k], SOMAC__ID_MAX, "%s", key);
        ph->plen[k] = (int)len;
        for (size_t i = 0; i < len; i++) {
            snprintf(w, sizeof w, "paths.%s[%zu]", kq, i);
            int rc = node_ref(ph, json_array_get(val, i), name, w, msg, n, &ph->pnode[k][i]);
            if (rc)
                return rc;
            if (i == 0)
                continue;
            int a = ph->pnode[k][i - 1], c = ph->pnode[k][i];
            ph->pbr[k][i - 1] = branch_find(ph, a, c);
            if (ph->pbr[k][i - 1] < 0)
                return fail(msg, n, name, "%s: no branch joins \"%s\" to \"%s\" (a path follows "
                            "branches)", w, ph->id[a], ph->id[c]);
            for (size_t j = 0; j + 1 < i; j++)
                if (ph->pnode[k][j] == c)
                    return fail(msg, n, name, "%s: the path comes back to \"%s\"", w, ph->id[c]);
        }
    }
    return SOMAC_OK;
}

static int parse_robot(somac_phantom *ph, json_t *rb, const char *name, char *msg, size_t n)
{
    if (!rb)
        return SOMAC_OK;
    if (!json_is_object(rb) || !vec3(json_object_get(rb, "base"), ph->robot_base))
        return fail(msg, n, name, "robot.base: expected [x, y, z] in m");
    if (!num(json_object_get(rb, "reach"), &ph->reach) || !(ph->reach > 0.0))
        return fail(msg, n, name, "robot.reach: expected a number > 0 m");
    ph->has_robot = 1;
    return SOMAC_OK;
}

int somac_phantom_parse(const char *text, size_t len, const char *name, somac_phantom **out,
                        char *msg, size_t msglen)
{
    char b[64];
    if (!out)
        return SOMAC_EINVAL;
    *out = NULL;
    if (!text)
        return fail(msg, msglen, name ? name : "phantom", "no text");
    if (!name)
        name = "phantom";
    json_error_t je;
    json_t *root = json_loadb(text, len, JSON_REJECT_DUPLICATES, &je);
    if (!root)
        return fail(msg, msglen, name, "line %d column %d: %s", je.line, je.column,
                    q(je.text, b, sizeof b));
    int rc = SOMAC_OK;
    somac_phantom *ph = calloc(1, sizeof *ph);
    if (!ph) {
        json_decref(root);
        return SOMAC_ENOMEM;
    }
    if (!json_is_object(root)) {
        rc = fail(msg, msglen, name, "expected a JSON object with nodes, branches and paths");
    } else {
        const char *key;
        json_t *val;
        json_object_foreach(root, key, val) {
            if (strcmp(key, "nodes") && strcmp(key, "branches") && strcmp(key, "paths") &&
                strcmp(key, "robot") && strcmp(key, "comment")) {
                rc = fail(msg, msglen, name, "unknown member \"%s\"", q(key, b, sizeof b));
                break;
            }
        }
        if (!rc)
            rc = parse_nodes(ph, json_object_get(root, "nodes"), name, msg, msglen);
        if (!rc)
            rc = parse_branches(ph, json_object_get(root, "branches"), name, msg, msglen);
        if (!rc)
            rc = parse_paths(ph, json_object_get(root, "paths"), name, msg, msglen);
        if (!rc)
            rc = parse_robot(ph, json_object_get(root, "robot"), name, msg, msglen);
    }
    json_decref(root);
    if (rc) {
        if (rc == SOMAC_ENOMEM && msg && msglen)
            snprintf(msg, msglen, "%s: out of memory", name);
        somac_phantom_free(ph);
        return rc;
    }
    *out = ph;
    return SOMAC_OK;
}

int somac_phantom_read(const char *path, somac_phantom **out, char *msg, size_t msglen)
{
    if (!out)
        return SOMAC_EINVAL;
    *out = NULL;
    char *buf = NULL;
    size_t len = 0;
    int rc = somac__text_read(path, "phantom file", PH_MAX_BYTES, &buf, &len, msg, msglen);
    if (rc)
        return rc;
    rc = somac_phantom_parse(buf, len, path, out, msg, msglen);
    free(buf);
    return rc;
}

int somac_phantom_n_nodes(const somac_phantom *ph) { return ph ? ph->nn : 0; }
int somac_phantom_n_branches(const somac_phantom *ph) { return ph ? ph->nb : 0; }
int somac_phantom_n_paths(const somac_phantom *ph) { return ph ? ph->np : 0; }

const char *somac_phantom_path_name(const somac_phantom *ph, int k)
{
    return (ph && k >= 0 && k < ph->np) ? ph->pname[k] : NULL;
}

int somac_phantom_path_find(const somac_phantom *ph, const char *name)
{
    if (!ph || !name)
        return -1;
    for (int k = 0; k < ph->np; k++)
        if (strcmp(ph->pname[k], name) == 0)
            return k;
    return -1;
}

double somac_phantom_path_length(const somac_phantom *ph, int k)
{
    if (!ph || k < 0 || k >= ph->np)
        return NAN;
    double L = 0.0;
    for (int i = 1; i < ph->plen[k]; i++)
        L += somac__v3_dist(ph->p[ph->pnode[k][i - 1]], ph->p[ph->pnode[k][i]]);
    return L;
}

void somac_phantom_branch(const somac_phantom *ph, int i, double a[3], double b[3], double *ra,
                          double *rb)
{
    int na = ph->br[i][0], nb = ph->br[i][1];
    for (int j = 0; j < 3; j++) {
        a[j] = ph->p[na][j];
        b[j] = ph->p[nb][j];
    }
    *ra = ph->r[na];
    *rb = ph->r[nb];
}

/* One tapered tube: r(t) - |p - axis(t)| with t the projection of p on the
 * axis clamped to [0, 1] (rounded ends), and its gradient. */
static double tube(const somac_phantom *ph, int k, const double p[3], double g[3])
{
    const double *a = ph->p[ph->br[k][0]], *b = ph->p[ph->br[k][1]];
    double ra = ph->r[ph->br[k][0]], rb = ph->r[ph->br[k][1]];
    double ab[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double ap[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
    double L2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
    double t = (ap[0] * ab[0] + ap[1] * ab[1] + ap[2] * ab[2]) / L2;
    int inner = t > 0.0 && t < 1.0;
    t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
    double d[3] = {ap[0] - t * ab[0], ap[1] - t * ab[1], ap[2] - t * ab[2]};
    double dn = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (g) {
        for (int j = 0; j < 3; j++)
            g[j] = (dn > 0.0 ? -d[j] / dn : 0.0) + (inner ? (rb - ra) * ab[j] / L2 : 0.0);
    }
    return ra + t * (rb - ra) - dn;
}

double somac__clearance_sub(const somac_phantom *ph, const int *idx, int n, const double p[3],
                            double grad[3])
{
    const double h = SOMAC_LUMEN_BLEND;
    double best = -DBL_MAX, sum = 0.0, acc[3] = {0, 0, 0};
    double gk[64], gg[64][3];
    if (n <= 64) { /* one evaluation per tube */
        for (int i = 0; i < n; i++) {
            gk[i] = tube(ph, idx ? idx[i] : i, p, grad ? gg[i] : NULL);
            best = gk[i] > best ? gk[i] : best;
        }
        for (int i = 0; i < n; i++)
            if (gk[i] > best - 30.0 * h) {
                double w = exp((gk[i] - best) / h);
                sum += w;
                if (grad)
                    for (int j = 0; j < 3; j++)
                        acc[j] += w * gg[i][j];
            }
    } else { /* two passes: the maximum, then the log-sum-exp */
        for (int i = 0; i < n; i++) {
            double g = tube(ph, idx ? idx[i] : i, p, NULL);
            best = g > best ? g : best;
        }
        for (int i = 0; i < n; i++) {
            double gv[3], g = tube(ph, idx ? idx[i] : i, p, gv);
            if (g > best - 30.0 * h) {
                double w = exp((g - best) / h);
                sum += w;
                if (grad)
                    for (int j = 0; j < 3; j++)
                        acc[j] += w * gv[j];
            }
        }
    }
    if (grad)
        for (int j = 0; j < 3; j++)
            grad[j] = acc[j] / sum;
    return best + h * log(sum);
}

double somac_phantom_clearance(const somac_phantom *ph, const double p[3], double grad[3])
{
    return somac__clearance_sub(ph, NULL, ph->nb, p, grad);
}

double somac__clearance_hard(const somac_phantom *ph, const int *idx, int n, const double p[3])
{
    double best = -DBL_MAX;
    for (int i = 0; i < n; i++) {
        double g = tube(ph, idx ? idx[i] : i, p, NULL);
        best = g > best ? g : best;
    }
    return best;
}

int somac__branch_at(const somac_phantom *ph, const double p[3])
{
    int best = -1;
    double bv = 0.0;
    for (int k = 0; k < ph->nb; k++) {
        double v = tube(ph, k, p, NULL);
        if (v > bv || best < 0) {
            bv = v;
            best = k;
        }
    }
    return bv > 0.0 ? best : -1;
}

int somac_phantom_robot(const somac_phantom *ph, double base[3], double *reach)
{
    if (!ph || !ph->has_robot)
        return 0;
    for (int j = 0; j < 3; j++)
        base[j] = ph->robot_base[j];
    if (reach)
        *reach = ph->reach;
    return 1;
}

int somac_phantom_path_node(const somac_phantom *ph, int k, int i, double p[3])
{
    if (!ph || k < 0 || k >= ph->np)
        return 0;
    if (p && i >= 0 && i < ph->plen[k])
        for (int j = 0; j < 3; j++)
            p[j] = ph->p[ph->pnode[k][i]][j];
    return ph->plen[k];
}
