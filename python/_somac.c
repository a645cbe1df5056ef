/* _somac.c -- the CPython extension under the `somac` package (issue 13).
 *
 * Every call into libsomac made by the Python bindings is in this file, so a
 * renamed library function is adapted here and nowhere else.  The pure-Python
 * layer (python/somac/) adds units, friendly constructors and plotting.
 *
 * Objects:
 *   Design      a somac_design and its context (created on first use, freed
 *               when a key changes), guarded by a lock so that the GIL can be
 *               released around every computation;
 *   Stiffness, Advance, State, Efficiency
 *               results: the library's fixed-size structs, converted to NumPy
 *               arrays (SI units, the names of the CLI's JSON keys) when an
 *               attribute is read;
 *   Source      a field source (somac/field.h).
 *
 * Errors: a library status becomes somac.InputError (SOMAC_EINVAL),
 * somac.ConvergenceError (SOMAC_ENOCONV), somac.DesignError (SOMAC_EDESIGN)
 * or MemoryError, each carrying the library's one-line message; all derive
 * from somac.Error.  Arguments are checked here (type, finiteness, shape)
 * before the library sees them.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <structmember.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include <somac.h>

#define MSGLEN 512

static PyObject *Error, *InputError, *DesignError, *ConvergenceError;

/* ------------------------------------------------------------------------ */
/* Errors and conversions                                                    */

static PyObject *raise_status(int status, const char *msg)
{
    PyObject *type;
    switch (status) {
    case SOMAC_EINVAL: type = InputError; break;
    case SOMAC_ENOCONV: type = ConvergenceError; break;
    case SOMAC_EDESIGN: type = DesignError; break;
    case SOMAC_ENOMEM: return PyErr_NoMemory();
    default: type = Error; break;
    }
    PyErr_SetString(type, msg && *msg ? msg : somac_strerror(status));
    return NULL;
}

static PyObject *input_error(const char *fmt, const char *name)
{
    PyErr_Format(InputError, fmt, name);
    return NULL;
}

/* A finite real from any Python number (bool refused); -1 with InputError. */
static int to_double(PyObject *o, const char *name, double *v)
{
    if (PyBool_Check(o) || !(PyFloat_Check(o) || PyLong_Check(o) || PyNumber_Check(o))
        || PyUnicode_Check(o)) {
        PyErr_Format(InputError, "%s: expected a number, got %.60s", name, Py_TYPE(o)->tp_name);
        return -1;
    }
    double x = PyFloat_AsDouble(o);
    if (x == -1.0 && PyErr_Occurred()) {
        PyErr_Clear();
        PyErr_Format(InputError, "%s: expected a number, got %.60s", name, Py_TYPE(o)->tp_name);
        return -1;
    }
    if (!isfinite(x)) {
        PyErr_Format(InputError, "%s: %R is not finite", name, o);
        return -1;
    }
    *v = x;
    return 0;
}

static int to_int(PyObject *o, const char *name, long lo, long hi, int *v)
{
    if (PyBool_Check(o) || !PyLong_Check(o)) {
        PyErr_Format(InputError, "%s: expected an integer, got %.60s", name, Py_TYPE(o)->tp_name);
        return -1;
    }
    int overflow;
    long x = PyLong_AsLongAndOverflow(o, &overflow);
    if (overflow || x < lo || x > hi) {
        PyErr_Format(InputError, "%s: %R is outside %ld..%ld", name, o, lo, hi);
        return -1;
    }
    *v = (int)x;
    return 0;
}

/* A UTF-8 string without NUL bytes (the library reads C strings). */
static const char *to_cstr(PyObject *o, const char *name)
{
    if (!PyUnicode_Check(o)) {
        PyErr_Format(InputError, "%s: expected a str, got %.60s", name, Py_TYPE(o)->tp_name);
        return NULL;
    }
    Py_ssize_t n;
    const char *s = PyUnicode_AsUTF8AndSize(o, &n);
    if (!s) {
        PyErr_Clear();
        input_error("%s: not encodable as UTF-8", name);
        return NULL;
    }
    if ((Py_ssize_t)strlen(s) != n) {
        input_error("%s: contains a NUL character", name);
        return NULL;
    }
    return s;
}

/* A path: str or os.PathLike, as a new bytes object (or NULL). */
static PyObject *to_path(PyObject *o, const char *name)
{
    PyObject *b = NULL;
    if (!PyUnicode_FSConverter(o, &b)) {
        PyErr_Clear();
        PyErr_Format(InputError, "%s: expected a path, got %.60s", name, Py_TYPE(o)->tp_name);
        return NULL;
    }
    if ((Py_ssize_t)strlen(PyBytes_AS_STRING(b)) != PyBytes_GET_SIZE(b)) {
        Py_DECREF(b);
        input_error("%s: contains a NUL character", name);
        return NULL;
    }
    return b;
}

/* An array of doubles with ndim in [mind, maxd], C-contiguous, all finite. */
static PyArrayObject *to_array(PyObject *o, const char *name, int mind, int maxd)
{
    if (PyUnicode_Check(o) || PyBytes_Check(o) || o == Py_None) {
        PyErr_Format(InputError, "%s: expected numbers, got %.60s", name, Py_TYPE(o)->tp_name);
        return NULL;
    }
    PyArrayObject *a = (PyArrayObject *)PyArray_FROMANY(o, NPY_DOUBLE, mind, maxd,
                                                        NPY_ARRAY_CARRAY_RO | NPY_ARRAY_FORCECAST);
    if (!a) {
        PyErr_Clear();
        PyErr_Format(InputError, "%s: expected an array of numbers with %d..%d dimensions",
                     name, mind, maxd);
        return NULL;
    }
    const double *v = PyArray_DATA(a);
    npy_intp n = PyArray_SIZE(a);
    for (npy_intp i = 0; i < n; i++)
        if (!isfinite(v[i])) {
            Py_DECREF(a);
            input_error("%s: contains a value that is not finite", name);
            return NULL;
        }
    return a;
}

/* A point of 3 finite coordinates. */
static int to_vec3(PyObject *o, const char *name, double v[3])
{
    PyArrayObject *a = to_array(o, name, 1, 1);
    if (!a)
        return -1;
    if (PyArray_DIM(a, 0) != 3) {
        Py_DECREF(a);
        PyErr_Format(InputError, "%s: expected 3 coordinates", name);
        return -1;
    }
    memcpy(v, PyArray_DATA(a), 3 * sizeof(double));
    Py_DECREF(a);
    return 0;
}

static PyObject *arr1(const double *v, int n)
{
    npy_intp dims[1] = {n};
    PyObject *a = PyArray_SimpleNew(1, dims, NPY_DOUBLE);
    if (a && n)
        memcpy(PyArray_DATA((PyArrayObject *)a), v, (size_t)n * sizeof(double));
    return a;
}

static PyObject *arr2(const double (*v)[2], int n)
{
    npy_intp dims[2] = {n, 2};
    PyObject *a = PyArray_SimpleNew(2, dims, NPY_DOUBLE);
    if (a && n)
        memcpy(PyArray_DATA((PyArrayObject *)a), v, (size_t)n * 2 * sizeof(double));
    return a;
}

static PyObject *nan_array(int nd, npy_intp *dims)
{
    PyObject *a = PyArray_SimpleNew(nd, dims, NPY_DOUBLE);
    if (a) {
        double *v = PyArray_DATA((PyArrayObject *)a);
        npy_intp n = PyArray_SIZE((PyArrayObject *)a);
        for (npy_intp i = 0; i < n; i++)
            v[i] = NAN;
    }
    return a;
}

/* Solver statistics as in the CLI's JSON ("solver"). */
static PyObject *stats_dict(const somac_stats *s)
{
    return Py_BuildValue("{s:s, s:s, s:i, s:i, s:d}", "status", somac_strerror(s->status),
                         "method", somac_method_name(s->method), "iterations", s->iterations,
                         "evaluations", s->evaluations, "residual", s->residual);
}

static PyObject *contact_obj(const int c[2])
{
    if (!c[0])
        Py_RETURN_NONE;
    return Py_BuildValue("(ii)", c[0], c[1]);
}

/* Set d[key] = v, stealing v; -1 on failure (v released). */
static int dset(PyObject *d, const char *key, PyObject *v)
{
    if (!v)
        return -1;
    int rc = PyDict_SetItemString(d, key, v);
    Py_DECREF(v);
    return rc;
}

/* Results are allocated without zeroing (they are filled by the library
 * before anyone sees them) and hold no Python references. */
static PyObject *result_new(PyTypeObject *type)
{
    PyObject *o = PyObject_Malloc((size_t)type->tp_basicsize);
    if (!o)
        return PyErr_NoMemory();
    return PyObject_Init(o, type);
}

static void result_dealloc(PyObject *o)
{
    PyObject_Free(o);
}

/* Every public attribute of a result, as a dict (the CLI's JSON object). */
static PyObject *result_to_dict(PyObject *self, PyObject *Py_UNUSED(ignored))
{
    PyObject *d = PyDict_New();
    if (!d)
        return NULL;
    for (PyGetSetDef *g = Py_TYPE(self)->tp_getset; g && g->name; g++) {
        if (g->name[0] == '_')
            continue;
        if (dset(d, g->name, g->get(self, g->closure))) {
            Py_DECREF(d);
            return NULL;
        }
    }
    return d;
}

static PyObject *status_ok(PyObject *Py_UNUSED(self), void *Py_UNUSED(c))
{
    return PyUnicode_FromString("ok");
}

#define TO_DICT_METHOD                                                                      \
    {"to_dict", result_to_dict, METH_NOARGS,                                                \
     "to_dict()\n--\n\nEvery attribute as a dict keyed like the CLI's --json output."}

/* ------------------------------------------------------------------------ */
/* State                                                                     */

typedef struct {
    PyObject_HEAD
    somac_state s;
} StateObject;

static PyTypeObject StateType;

#define STATE(o) (&((StateObject *)(o))->s)

static PyObject *st_theta(PyObject *o, void *c) { (void)c; return PyFloat_FromDouble(STATE(o)->theta); }
static PyObject *st_free(PyObject *o, void *c) { (void)c; return PyLong_FromLong(STATE(o)->t); }
static PyObject *st_alpha(PyObject *o, void *c) { (void)c; return arr1(STATE(o)->alpha, STATE(o)->t); }
static PyObject *st_phi(PyObject *o, void *c) { (void)c; return arr1(STATE(o)->phi, STATE(o)->t + 1); }
static PyObject *st_magnets(PyObject *o, void *c) { (void)c; return arr2(STATE(o)->pos, STATE(o)->t + 1); }
static PyObject *st_torque(PyObject *o, void *c) { (void)c; return arr1(STATE(o)->torque, STATE(o)->t); }
static PyObject *st_snaps(PyObject *o, void *c) { (void)c; return PyLong_FromLong(STATE(o)->snaps); }
static PyObject *st_solver(PyObject *o, void *c) { (void)c; return stats_dict(&STATE(o)->stats); }
static PyObject *st_contact(PyObject *o, void *c) { (void)c; return contact_obj(STATE(o)->contact); }

static PyGetSetDef state_getset[] = {
    {"status", status_ok, NULL, "'ok' (a failed solve raises instead).", NULL},
    {"theta", st_theta, NULL, "Field direction theta [rad].", NULL},
    {"free", st_free, NULL, "Number t of free segments.", NULL},
    {"alpha", st_alpha, NULL, "Spring angles alpha_1..alpha_t [rad], shape (t,).", NULL},
    {"magnets", st_magnets, NULL,
     "Magnet centres 1..t+1 (tip first; t+1 clamped at the origin) as (y, z) [m], shape (t+1, 2).",
     NULL},
    {"torque", st_torque, NULL, "Spring torques T_1..T_t [N m], shape (t,).", NULL},
    {"snaps", st_snaps, NULL, "Snap-through jumps on the way from theta = 0 (forward shapes).",
     NULL},
    {"solver", st_solver, NULL,
     "Solver statistics: dict of status, method, iterations, evaluations, residual [rad].", NULL},
    {"contact", st_contact, NULL,
     "None, or the (1-based) pair of non-adjacent magnets that overlap (not physical).", NULL},
    {"phi", st_phi, NULL, "Magnet orientations 1..t+1 [rad], shape (t+1,).", NULL},
    {NULL, NULL, NULL, NULL, NULL}};

static PyObject *state_repr(PyObject *o)
{
    const somac_state *s = STATE(o);
    char buf[64];
    snprintf(buf, sizeof buf, "%.6f", s->theta * 180.0 / M_PI);
    return PyUnicode_FromFormat("<somac.State t=%d theta=%s deg>", s->t, buf);
}

static PyMethodDef result_methods[] = {TO_DICT_METHOD, {NULL, NULL, 0, NULL}};

static PyTypeObject StateType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "somac.State",
    .tp_basicsize = sizeof(StateObject),
    .tp_dealloc = result_dealloc,
    .tp_repr = state_repr,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "One equilibrium state with t free segments (forward shape or advancement "
              "state).\n\nAttributes are NumPy arrays in SI units named as the keys of "
              "`somac shape --json`.",
    .tp_methods = result_methods,
    .tp_getset = state_getset,
};

static PyObject *state_wrap(const somac_state *s)
{
    PyObject *o = result_new(&StateType);
    if (o)
        *STATE(o) = *s;
    return o;
}

/* theta of the states t = 2..N as an array. */
static PyObject *state_thetas(const somac_state *states, int N)
{
    double th[SOMAC_MAX_SEGMENTS];
    for (int t = 2; t <= N; t++)
        th[t - 2] = states[t - 2].theta;
    return arr1(th, N - 1);
}

/* A list over the states t = 2..N (design steps or advancement states) of
 * what each gives: 0 the angles, 1 the magnets, 2 the statistics with the
 * contact, 3 the State, 4 {"n": t, "solver": statistics}. */
enum { L_ALPHA, L_MAGNETS, L_SOLVER, L_STATE, L_STEP };

static PyObject *state_list(const somac_state *states, int N, int what)
{
    PyObject *l = PyList_New(N - 1);
    for (int t = 2; l && t <= N; t++) {
        const somac_state *st = &states[t - 2];
        PyObject *e = NULL, *s;
        switch (what) {
        case L_ALPHA: e = arr1(st->alpha, t); break;
        case L_MAGNETS: e = arr2(st->pos, t + 1); break;
        case L_SOLVER:
            e = stats_dict(&st->stats);
            if (e && dset(e, "contact", contact_obj(st->contact)))
                Py_CLEAR(e);
            break;
        case L_STATE: e = state_wrap(st); break;
        default:
            e = (s = stats_dict(&st->stats)) ? Py_BuildValue("{s:i, s:N}", "n", t, "solver", s)
                                             : NULL;
        }
        if (!e) {
            Py_CLEAR(l);
            break;
        }
        PyList_SET_ITEM(l, t - 2, e);
    }
    return l;
}

/* ------------------------------------------------------------------------ */
/* Stiffness design (Table I)                                                */

typedef struct {
    PyObject_HEAD
    somac_stiffness_design r;
} StiffnessObject;

#define SDES(o) (&((StiffnessObject *)(o))->r)

static PyObject *sd_kb(PyObject *o, void *c) { (void)c; return arr1(SDES(o)->kb, SDES(o)->segments); }
static PyObject *sd_segments(PyObject *o, void *c) { (void)c; return PyLong_FromLong(SDES(o)->segments); }
static PyObject *sd_target(PyObject *o, void *c) { (void)c; return arr1(SDES(o)->target, 2); }

static PyObject *sd_theta(PyObject *o, void *c) { (void)c; return state_thetas(SDES(o)->step, SDES(o)->segments); }
static PyObject *sd_alpha(PyObject *o, void *c) { (void)c; return state_list(SDES(o)->step, SDES(o)->segments, L_ALPHA); }
static PyObject *sd_steps(PyObject *o, void *c) { (void)c; return state_list(SDES(o)->step, SDES(o)->segments, L_STEP); }
static PyObject *sd_states(PyObject *o, void *c) { (void)c; return state_list(SDES(o)->step, SDES(o)->segments, L_STATE); }

static PyGetSetDef sd_getset[] = {
    {"status", status_ok, NULL, "'ok' (a failed design raises instead).", NULL},
    {"segments", sd_segments, NULL, "Number of segments N.", NULL},
    {"kb", sd_kb, NULL, "Bending stiffnesses k_b,1..k_b,N [N m/rad], shape (N,) (Table I).",
     NULL},
    {"theta", sd_theta, NULL, "Design field directions theta*_n, n = 2..N [rad], shape (N-1,).",
     NULL},
    {"alpha", sd_alpha, NULL, "Spring angles of step n = 2..N: a list of arrays of n angles [rad].",
     NULL},
    {"target", sd_target, NULL, "Lumen centre p_t (y, z) [m].", NULL},
    {"steps", sd_steps, NULL, "Solver statistics per step: list of {'n', 'solver'}.", NULL},
    {"_states", sd_states, NULL, "The design states of steps n = 2..N (list of State).", NULL},
    {NULL, NULL, NULL, NULL, NULL}};

/* Table I, as `somac design` prints it. */
static PyObject *sd_str(PyObject *o)
{
    const somac_stiffness_design *r = SDES(o);
    size_t cap = 256 + (size_t)r->segments * (64 + 12 * (size_t)r->segments);
    char *buf = PyMem_Malloc(cap);
    if (!buf)
        return PyErr_NoMemory();
    size_t k = 0;
    k += (size_t)snprintf(buf + k, cap - k,
                          "Recursive stiffness design (Table I)\n"
                          "  lumen centre p_t = (%.4f, %.4f) mm\n\n"
                          "   n   k_b [1e-5 N m/rad]   theta*_n [deg]   alpha*_1..n [deg]\n",
                          r->target[0] * 1e3, r->target[1] * 1e3);
    for (int n = 1; n <= r->segments && k < cap; n++) {
        k += (size_t)snprintf(buf + k, cap - k, "  %2d   %18.4f", n, r->kb[n - 1] * 1e5);
        if (n >= 2 && k < cap) {
            const somac_state *st = &r->step[n - 2];
            k += (size_t)snprintf(buf + k, cap - k, "   %14.4f  ", st->theta * 180.0 / M_PI);
            for (int i = 0; i < n && k < cap; i++)
                k += (size_t)snprintf(buf + k, cap - k, " %.4f", st->alpha[i] * 180.0 / M_PI);
        }
        if (k < cap)
            k += (size_t)snprintf(buf + k, cap - k, "\n");
    }
    if (k >= cap)
        k = cap - 1;
    while (k > 0 && buf[k - 1] == '\n')
        k--;
    PyObject *s = PyUnicode_FromStringAndSize(buf, (Py_ssize_t)k);
    PyMem_Free(buf);
    return s;
}

static PyObject *sd_repr(PyObject *o)
{
    const somac_stiffness_design *r = SDES(o);
    char buf[32 * SOMAC_MAX_SEGMENTS + 64];
    size_t k = (size_t)snprintf(buf, sizeof buf, "<somac.Stiffness kb=[");
    for (int n = 0; n < r->segments && k < sizeof buf - 32; n++)
        k += (size_t)snprintf(buf + k, sizeof buf - k, "%s%.2f", n ? " " : "", r->kb[n] * 1e5);
    snprintf(buf + k, sizeof buf - k, "] e-5 N m/rad>");
    return PyUnicode_FromString(buf);
}

static PyTypeObject StiffnessType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "somac.Stiffness",
    .tp_basicsize = sizeof(StiffnessObject),
    .tp_dealloc = result_dealloc,
    .tp_repr = sd_repr,
    .tp_str = sd_str,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "The recursive stiffness design (paper Section III-C, Table I).\n\n"
              "Attributes as the keys of `somac design --json` (SI units); str() prints "
              "Table I.",
    .tp_methods = result_methods,
    .tp_getset = sd_getset,
};

/* ------------------------------------------------------------------------ */
/* Advancement (Section IV-A)                                                */

typedef struct {
    PyObject_HEAD
    somac_advance a;
} AdvanceObject;

#define ADV(o) (&((AdvanceObject *)(o))->a)

static PyObject *ad_gamma(PyObject *o, void *c) { (void)c; return PyFloat_FromDouble(ADV(o)->gamma); }
static PyObject *ad_sigma(PyObject *o, void *c) { (void)c; return PyFloat_FromDouble(ADV(o)->sigma); }
static PyObject *ad_dmax(PyObject *o, void *c) { (void)c; return PyFloat_FromDouble(ADV(o)->dmax); }
static PyObject *ad_segments(PyObject *o, void *c) { (void)c; return PyLong_FromLong(ADV(o)->segments); }
static PyObject *ad_target(PyObject *o, void *c) { (void)c; return arr1(ADV(o)->target, 2); }
static PyObject *ad_pivot(PyObject *o, void *c) { (void)c; return arr2(ADV(o)->pivot, ADV(o)->segments - 1); }

static PyObject *ad_theta(PyObject *o, void *c) { (void)c; return state_thetas(ADV(o)->state, ADV(o)->segments); }

static PyObject *ad_alpha(PyObject *o, void *c) { (void)c; return state_list(ADV(o)->state, ADV(o)->segments, L_ALPHA); }
static PyObject *ad_magnets(PyObject *o, void *c) { (void)c; return state_list(ADV(o)->state, ADV(o)->segments, L_MAGNETS); }
static PyObject *ad_solver(PyObject *o, void *c) { (void)c; return state_list(ADV(o)->state, ADV(o)->segments, L_SOLVER); }
static PyObject *ad_states(PyObject *o, void *c) { (void)c; return state_list(ADV(o)->state, ADV(o)->segments, L_STATE); }

static PyGetSetDef ad_getset[] = {
    {"status", status_ok, NULL, "'ok' (a failed advancement raises instead).", NULL},
    {"gamma", ad_gamma, NULL, "Target direction gamma [rad].", NULL},
    {"segments", ad_segments, NULL, "Number of segments N (states t = 2..N).", NULL},
    {"theta", ad_theta, NULL, "Field direction per state t = 2..N [rad], shape (N-1,).", NULL},
    {"alpha", ad_alpha, NULL, "Spring angles per state: list of arrays of t angles [rad].", NULL},
    {"magnets", ad_magnets, NULL,
     "Magnet centres per state: list of (t+1, 2) arrays of (y, z) [m], tip first.", NULL},
    {"pivot", ad_pivot, NULL, "Pivot (magnet t in state t) per state, (N-1, 2) [m].", NULL},
    {"sigma", ad_sigma, NULL, "RMS pivot deviation sigma_gamma, eq. (14) [m].", NULL},
    {"dmax", ad_dmax, NULL, "Largest pivot distance d_gamma,max, eq. (15) [m].", NULL},
    {"target", ad_target, NULL, "Lumen centre p_t (y, z) [m].", NULL},
    {"solver", ad_solver, NULL,
     "Solver statistics per state t = 2..N: list of dicts (with 'contact').", NULL},
    {"states", ad_states, NULL, "The states t = 2..N as a list of State.", NULL},
    {NULL, NULL, NULL, NULL, NULL}};

static PyObject *ad_repr(PyObject *o)
{
    const somac_advance *a = ADV(o);
    char buf[160];
    snprintf(buf, sizeof buf, "<somac.Advance gamma=%.4f deg sigma=%.4f mm dmax=%.4f mm>",
             a->gamma * 180.0 / M_PI, a->sigma * 1e3, a->dmax * 1e3);
    return PyUnicode_FromString(buf);
}

static PyTypeObject AdvanceType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "somac.Advance",
    .tp_basicsize = sizeof(AdvanceObject),
    .tp_dealloc = result_dealloc,
    .tp_repr = ad_repr,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "Steering-pivot advancement toward gamma (paper Section IV-A).\n\n"
              "Attributes as the keys of `somac advance --json` (SI units).",
    .tp_methods = result_methods,
    .tp_getset = ad_getset,
};

/* ------------------------------------------------------------------------ */
/* Efficiency (Section IV-C)                                                 */

typedef struct {
    PyObject_HEAD
    somac_efficiency e;
} EfficiencyObject;

#define EFF(o) (&((EfficiencyObject *)(o))->e)

static PyObject *maybe(int ok, double v)
{
    if (!ok)
        Py_RETURN_NONE;
    return PyFloat_FromDouble(v);
}

static PyObject *ef_gamma(PyObject *o, void *c) { (void)c; return PyFloat_FromDouble(EFF(o)->gamma); }
static PyObject *ef_lengths(PyObject *o, void *c) { (void)c; return PyLong_FromLong(EFF(o)->lengths); }
static PyObject *ef_bmean(PyObject *o, void *c) { (void)c; return maybe(EFF(o)->bending_defined, EFF(o)->bending_mean); }
static PyObject *ef_bsd(PyObject *o, void *c) { (void)c; return maybe(EFF(o)->bending_defined, EFF(o)->bending_sd); }
static PyObject *ef_pmean(PyObject *o, void *c) { (void)c; return PyFloat_FromDouble(EFF(o)->propulsion_mean); }
static PyObject *ef_psd(PyObject *o, void *c) { (void)c; return PyFloat_FromDouble(EFF(o)->propulsion_sd); }
static PyObject *ef_prop(PyObject *o, void *c) { (void)c; return arr1(EFF(o)->propulsion, EFF(o)->lengths - 1); }

static PyObject *ef_bending(PyObject *o, void *c)
{
    (void)c;
    if (!EFF(o)->bending_defined)
        Py_RETURN_NONE;
    return arr1(EFF(o)->bending, EFF(o)->lengths);
}

static PyGetSetDef ef_getset[] = {
    {"status", status_ok, NULL, "'ok' (a failed advancement raises instead).", NULL},
    {"gamma", ef_gamma, NULL, "Target direction gamma [rad].", NULL},
    {"lengths", ef_lengths, NULL, "Number of lengths t = 2..N (N - 1).", NULL},
    {"bending", ef_bending, NULL,
     "Bending efficiency (alpha_t + alpha_t-1) / sum alpha per length, or None when the "
     "chain is straight (gamma = 0).", NULL},
    {"bending_mean", ef_bmean, NULL, "Mean bending efficiency (None when undefined).", NULL},
    {"bending_sd", ef_bsd, NULL, "Its sample standard deviation (None when undefined).", NULL},
    {"propulsion", ef_prop, NULL, "Propulsion efficiency per push t -> t+1 (N - 2 values).",
     NULL},
    {"propulsion_mean", ef_pmean, NULL, "Mean propulsion efficiency.", NULL},
    {"propulsion_sd", ef_psd, NULL, "Its sample standard deviation.", NULL},
    {NULL, NULL, NULL, NULL, NULL}};

static PyTypeObject EfficiencyType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "somac.Efficiency",
    .tp_basicsize = sizeof(EfficiencyObject),
    .tp_dealloc = result_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "Bending and propulsion efficiency of one advancement (paper Section IV-C).\n\n"
              "Attributes as the per-gamma objects of `somac efficiency --json`.",
    .tp_methods = result_methods,
    .tp_getset = ef_getset,
};

/* ------------------------------------------------------------------------ */
/* Design                                                                    */

typedef struct {
    PyObject_HEAD
    somac_design d;
    somac_solver_opts opts;
    int have_opts;
    somac *ctx;            /* NULL until first use; freed when d changes */
    int ctx_status;        /* somac_status_of(ctx) right after creation */
    PyThread_type_lock lock; /* held around every use of d and ctx */
} DesignObject;

static PyTypeObject DesignType;

/* Lock held.  Creates the context if needed; returns its creation status
 * (the message is then somac_errmsg(ctx)), or SOMAC_ENOMEM. */
static int design_ctx(DesignObject *self)
{
    if (!self->ctx) {
        self->ctx = somac_create(&self->d);
        if (!self->ctx)
            return SOMAC_ENOMEM;
        self->ctx_status = somac_status_of(self->ctx);
        if (self->have_opts && self->ctx_status == SOMAC_OK)
            somac_set_solver(self->ctx, &self->opts);
    }
    return self->ctx_status;
}

static void design_drop_ctx(DesignObject *self)
{
    somac_free(self->ctx);
    self->ctx = NULL;
    self->ctx_status = SOMAC_OK;
}

/* The message of a failed call on the context (lock held). */
static void design_msg(DesignObject *self, int st, char *msg)
{
    const char *m = self->ctx ? somac_errmsg(self->ctx) : NULL;
    snprintf(msg, MSGLEN, "%s", m && *m ? m : somac_strerror(st));
}

#define LOCK(self)                                                                          \
    do {                                                                                    \
        if (!PyThread_acquire_lock((self)->lock, NOWAIT_LOCK)) {                            \
            Py_BEGIN_ALLOW_THREADS PyThread_acquire_lock((self)->lock, WAIT_LOCK);          \
            Py_END_ALLOW_THREADS                                                            \
        }                                                                                   \
    } while (0)
#define UNLOCK(self) PyThread_release_lock((self)->lock)

/* Run fn(ctx, arg) on the design's context with the GIL released and the
 * lock held; on failure the message is written to msg.  Returns the status. */
typedef int (*ctx_fn)(somac *ctx, void *arg);

static int with_ctx(DesignObject *self, ctx_fn fn, void *arg, char *msg)
{
    int st;
    Py_BEGIN_ALLOW_THREADS
    PyThread_acquire_lock(self->lock, WAIT_LOCK);
    st = design_ctx(self);
    if (!st)
        st = fn(self->ctx, arg);
    if (st)
        design_msg(self, st, msg);
    PyThread_release_lock(self->lock);
    Py_END_ALLOW_THREADS
    return st;
}

static PyObject *design_new(PyTypeObject *type, PyObject *args, PyObject *kw)
{
    (void)args;
    (void)kw;
    DesignObject *self = (DesignObject *)type->tp_alloc(type, 0);
    if (!self)
        return NULL;
    somac_design_default(&self->d);
    somac_solver_default(&self->opts);
    self->lock = PyThread_allocate_lock();
    if (!self->lock) {
        Py_DECREF(self);
        return PyErr_NoMemory();
    }
    return (PyObject *)self;
}

static void design_dealloc(DesignObject *self)
{
    somac_free(self->ctx);
    if (self->lock)
        PyThread_free_lock(self->lock);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

static int design_init(DesignObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"path", NULL};
    PyObject *path = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "|O:Design", kwlist, &path))
        return -1;
    somac_design d;
    somac_design_default(&d);
    if (path != Py_None) {
        PyObject *b = to_path(path, "path");
        if (!b)
            return -1;
        char msg[MSGLEN];
        int st = somac_design_load(&d, PyBytes_AS_STRING(b), msg, sizeof msg);
        Py_DECREF(b);
        if (st) {
            raise_status(st, msg);
            return -1;
        }
    }
    LOCK(self);
    self->d = d;
    design_drop_ctx(self);
    UNLOCK(self);
    return 0;
}

/* One value in the library's text form: str as given, a number as its exact
 * decimal (SI), a sequence of numbers as a comma list. */
static int value_text(PyObject *v, const char *key, char *buf, size_t n)
{
    if (PyUnicode_Check(v)) {
        const char *s = to_cstr(v, key);
        if (!s)
            return -1;
        if (strlen(s) >= n) {
            input_error("%s: value too long", key);
            return -1;
        }
        snprintf(buf, n, "%s", s);
        return 0;
    }
    if (PyLong_Check(v) && !PyBool_Check(v)) {
        int overflow;
        long long x = PyLong_AsLongLongAndOverflow(v, &overflow);
        if (overflow) {
            input_error("%s: integer out of range", key);
            return -1;
        }
        snprintf(buf, n, "%lld", x);
        return 0;
    }
    if (PyFloat_Check(v) || (PyNumber_Check(v) && !PySequence_Check(v) && !PyBool_Check(v))) {
        double x;
        if (to_double(v, key, &x))
            return -1;
        snprintf(buf, n, "%.17g", x);
        return 0;
    }
    if (PyBool_Check(v) || v == Py_None) {
        PyErr_Format(InputError, "%s: expected a number or a str, got %.60s", key,
                     Py_TYPE(v)->tp_name);
        return -1;
    }
    PyArrayObject *a = to_array(v, key, 1, 1);
    if (!a)
        return -1;
    npy_intp m = PyArray_DIM(a, 0);
    const double *x = PyArray_DATA(a);
    size_t k = 0;
    buf[0] = 0;
    for (npy_intp i = 0; i < m; i++) {
        int w = snprintf(buf + k, n - k, "%s%.17g", i ? "," : "", x[i]);
        if (w < 0 || (size_t)w >= n - k) {
            Py_DECREF(a);
            input_error("%s: too many values", key);
            return -1;
        }
        k += (size_t)w;
    }
    Py_DECREF(a);
    return 0;
}

static PyObject *design_set(DesignObject *self, PyObject *args)
{
    PyObject *key, *value;
    if (!PyArg_ParseTuple(args, "OO:set", &key, &value))
        return NULL;
    const char *k = to_cstr(key, "key");
    if (!k)
        return NULL;
    if (strchr(k, '=') || strlen(k) > 64)
        return input_error("key: '%.64s' is not a design key (write set('section.key', value))", k);
    char val[2048], assign[2200], msg[MSGLEN];
    if (value_text(value, k, val, sizeof val))
        return NULL;
    snprintf(assign, sizeof assign, "%s=%s", k, val);
    LOCK(self);
    somac_design d = self->d;
    int st = somac_design_set(&d, assign, msg, sizeof msg);
    if (st == SOMAC_OK) {
        self->d = d;
        design_drop_ctx(self);
    }
    UNLOCK(self);
    if (st)
        return raise_status(st, msg);
    Py_RETURN_NONE;
}

static PyObject *design_get(DesignObject *self, PyObject *arg)
{
    const char *k = to_cstr(arg, "key");
    if (!k)
        return NULL;
    LOCK(self);
    somac_design d = self->d;
    UNLOCK(self);
    int i = somac_key_index(k);
    if (i >= 0) {
        double v = somac_key_value(&d, i);
        if (!isnan(v))
            return PyFloat_FromDouble(v);
    }
    if (!strcmp(k, "spring.segments"))
        return PyLong_FromLong(d.segments);
    if (!strcmp(k, "spring.stiffness")) {
        if (!d.n_stiffness)
            Py_RETURN_NONE;
        return arr1(d.stiffness, d.n_stiffness);
    }
    return input_error("unknown design key '%.64s'", k);
}

static PyObject *design_copy(DesignObject *self, PyObject *Py_UNUSED(ignored))
{
    PyObject *o = PyObject_CallNoArgs((PyObject *)Py_TYPE(self));
    if (!o)
        return NULL;
    if (!PyObject_TypeCheck(o, &DesignType)) {
        Py_DECREF(o);
        PyErr_SetString(PyExc_TypeError, "copy: the subclass did not make a Design");
        return NULL;
    }
    DesignObject *c = (DesignObject *)o;
    LOCK(self);
    somac_design d = self->d;
    somac_solver_opts op = self->opts;
    int have = self->have_opts;
    UNLOCK(self);
    LOCK(c);
    c->d = d;
    c->opts = op;
    c->have_opts = have;
    design_drop_ctx(c);
    UNLOCK(c);
    return o;
}

static PyObject *design_check(DesignObject *self, PyObject *Py_UNUSED(ignored))
{
    char msg[MSGLEN];
    LOCK(self);
    int st = design_ctx(self);
    if (st)
        design_msg(self, st, msg);
    UNLOCK(self);
    if (st)
        return raise_status(st, msg);
    Py_RETURN_NONE;
}

static PyObject *design_set_solver(DesignObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"ftol", "max_iter", "alpha_max", "alpha_min", "fallback", NULL};
    PyObject *ftol = NULL, *max_iter = NULL, *amax = NULL, *amin = NULL, *fb = NULL;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "|$OOOOO:set_solver", kwlist, &ftol, &max_iter,
                                     &amax, &amin, &fb))
        return NULL;
    LOCK(self);
    somac_solver_opts o = self->opts;
    UNLOCK(self);
    int f;
    if ((ftol && to_double(ftol, "ftol", &o.ftol)) ||
        (max_iter && to_int(max_iter, "max_iter", 1, 100000, &o.max_iter)) ||
        (amax && to_double(amax, "alpha_max", &o.alpha_max)) ||
        (amin && to_double(amin, "alpha_min", &o.alpha_min)))
        return NULL;
    if (fb) {
        if (!PyBool_Check(fb))
            return input_error("%s: expected True or False", "fallback");
        f = fb == Py_True;
        o.fallback = f;
    }
    if (!(o.ftol > 0) || !(o.alpha_max > 0) || o.alpha_max > 2 * M_PI || o.alpha_min > 0 ||
        o.alpha_min < -o.alpha_max)
        return input_error("%s: need ftol > 0, 0 < alpha_max <= 2 pi, -alpha_max <= alpha_min <= 0",
                           "set_solver");
    LOCK(self);
    self->opts = o;
    self->have_opts = 1;
    design_drop_ctx(self);
    UNLOCK(self);
    Py_RETURN_NONE;
}

static PyObject *design_solver(DesignObject *self, PyObject *Py_UNUSED(ignored))
{
    LOCK(self);
    somac_solver_opts o = self->opts;
    UNLOCK(self);
    return Py_BuildValue("{s:d, s:i, s:d, s:d, s:O}", "ftol", o.ftol, "max_iter", o.max_iter,
                         "alpha_max", o.alpha_max, "alpha_min", o.alpha_min, "fallback",
                         o.fallback ? Py_True : Py_False);
}

static PyObject *design_derived(DesignObject *self, double (*f)(const somac_design *))
{
    LOCK(self);
    double v = f(&self->d);
    UNLOCK(self);
    return PyFloat_FromDouble(v);
}

static PyObject *design_spring_length(DesignObject *s, PyObject *u) { (void)u; return design_derived(s, somac_design_spring_length); }
static PyObject *design_dipole_moment(DesignObject *s, PyObject *u) { (void)u; return design_derived(s, somac_design_dipole_moment); }
static PyObject *design_total_length(DesignObject *s, PyObject *u) { (void)u; return design_derived(s, somac_design_total_length); }

struct kb_arg {
    double kb[SOMAC_MAX_SEGMENTS];
    int N;
};

static int run_kb(somac *ctx, void *arg)
{
    struct kb_arg *k = arg;
    k->N = somac_get_design(ctx)->segments;
    return somac_kb(ctx, k->kb);
}

static PyObject *design_kb(DesignObject *self, PyObject *Py_UNUSED(ignored))
{
    struct kb_arg k;
    char msg[MSGLEN];
    int st = with_ctx(self, run_kb, &k, msg);
    if (st)
        return raise_status(st, msg);
    return arr1(k.kb, k.N);
}

static int run_stiffness(somac *ctx, void *out)
{
    return somac_stiffness_design_of(ctx, out);
}

static PyObject *design_stiffness(DesignObject *self, PyObject *Py_UNUSED(ignored))
{
    PyObject *r = result_new(&StiffnessType);
    if (!r)
        return NULL;
    char msg[MSGLEN];
    int st = with_ctx(self, run_stiffness, SDES(r), msg);
    if (st) {
        Py_DECREF(r);
        return raise_status(st, msg);
    }
    return r;
}

/* gamma in [0, pi] (checked here so the message names the argument). */
static int check_gamma(double g)
{
    if (g < 0.0 || g > M_PI) {
        PyErr_Format(InputError, "gamma: %.6g rad (%.4g deg) is outside 0..180 deg", g,
                     g * 180.0 / M_PI);
        return -1;
    }
    return 0;
}

/* Advancements toward every gamma of an array: a dict of arrays. */
static PyObject *design_advance_many(DesignObject *self, PyObject *gamma)
{
    PyArrayObject *g = to_array(gamma, "gamma", 0, 1);
    if (!g)
        return NULL;
    npy_intp n = PyArray_SIZE(g);
    const double *gv = PyArray_DATA(g);
    for (npy_intp i = 0; i < n; i++)
        if (check_gamma(gv[i])) {
            Py_DECREF(g);
            return NULL;
        }
    LOCK(self);
    int N = self->d.segments;
    UNLOCK(self);
    npy_intp d1[1] = {n}, d2[2] = {n, N - 1}, d3[3] = {n, N - 1, 2}, d3a[3] = {n, N - 1, N},
             d4[4] = {n, N - 1, N + 1, 2};
    PyObject *sig = nan_array(1, d1), *dmx = nan_array(1, d1), *th = nan_array(2, d2),
             *piv = nan_array(3, d3), *alp = nan_array(3, d3a), *mag = nan_array(4, d4),
             *res = nan_array(1, d1), *stl = PyList_New(n), *out = NULL, *gam = NULL;
    int *status = PyMem_Calloc((size_t)n + 1, sizeof *status);
    somac_advance *a = PyMem_Malloc(sizeof *a);
    double target[2] = {NAN, NAN};
    if (!sig || !dmx || !th || !piv || !alp || !mag || !res || !stl || !status || !a) {
        if (!PyErr_Occurred())
            PyErr_NoMemory();
        goto done;
    }
    char msg[MSGLEN];
    int st = 0;
    Py_BEGIN_ALLOW_THREADS
    PyThread_acquire_lock(self->lock, WAIT_LOCK);
    st = design_ctx(self);
    for (npy_intp i = 0; !st && i < n; i++) {
        int s = somac_advance_gamma(self->ctx, gv[i], a);
        status[i] = s;
        if (s == SOMAC_ENOCONV)
            continue;
        if (s) {
            st = s;
            break;
        }
        target[0] = a->target[0];
        target[1] = a->target[1];
        ((double *)PyArray_DATA((PyArrayObject *)sig))[i] = a->sigma;
        ((double *)PyArray_DATA((PyArrayObject *)dmx))[i] = a->dmax;
        double *tv = (double *)PyArray_DATA((PyArrayObject *)th) + i * (N - 1);
        double *pv = (double *)PyArray_DATA((PyArrayObject *)piv) + i * (N - 1) * 2;
        double *av = (double *)PyArray_DATA((PyArrayObject *)alp) + i * (N - 1) * N;
        double *mv = (double *)PyArray_DATA((PyArrayObject *)mag) + i * (N - 1) * (N + 1) * 2;
        double rmax = 0;
        for (int t = 2; t <= N; t++) {
            const somac_state *sv = &a->state[t - 2];
            tv[t - 2] = sv->theta;
            pv[2 * (t - 2)] = a->pivot[t - 2][0];
            pv[2 * (t - 2) + 1] = a->pivot[t - 2][1];
            memcpy(av + (t - 2) * N, sv->alpha, (size_t)t * sizeof(double));
            memcpy(mv + (t - 2) * (N + 1) * 2, sv->pos, (size_t)(t + 1) * 2 * sizeof(double));
            if (sv->stats.residual > rmax)
                rmax = sv->stats.residual;
        }
        ((double *)PyArray_DATA((PyArrayObject *)res))[i] = rmax;
    }
    if (st)
        design_msg(self, st, msg);
    PyThread_release_lock(self->lock);
    Py_END_ALLOW_THREADS
    if (st) {
        raise_status(st, msg);
        goto done;
    }
    for (npy_intp i = 0; i < n; i++) {
        PyObject *s = PyUnicode_FromString(somac_strerror(status[i]));
        if (!s)
            goto done;
        PyList_SET_ITEM(stl, i, s);
    }
    gam = PyArray_NewCopy(g, NPY_CORDER);
    if (!gam)
        goto done;
    out = PyDict_New();
    if (!out || dset(out, "gamma", gam) || dset(out, "sigma", sig) || dset(out, "dmax", dmx) ||
        dset(out, "theta", th) || dset(out, "pivot", piv) || dset(out, "alpha", alp) ||
        dset(out, "magnets", mag) || dset(out, "residual", res) || dset(out, "status", stl) ||
        dset(out, "target", arr1(target, 2)) || dset(out, "segments", PyLong_FromLong(N))) {
        sig = dmx = th = piv = alp = mag = res = stl = NULL;
        Py_CLEAR(out);
        goto done;
    }
    sig = dmx = th = piv = alp = mag = res = stl = NULL;
done:
    Py_XDECREF(sig);
    Py_XDECREF(dmx);
    Py_XDECREF(th);
    Py_XDECREF(piv);
    Py_XDECREF(alp);
    Py_XDECREF(mag);
    Py_XDECREF(res);
    Py_XDECREF(stl);
    Py_DECREF(g);
    PyMem_Free(status);
    PyMem_Free(a);
    return out;
}

/* One advancement, and with eff != NULL its efficiency. */
struct advance_arg {
    double gamma;
    somac_advance *a;
    somac_efficiency *eff;
};

static int run_advance(somac *ctx, void *arg)
{
    struct advance_arg *aa = arg;
    int st = somac_advance_gamma(ctx, aa->gamma, aa->a);
    if (!st && aa->eff)
        st = somac_efficiency_of(ctx, aa->a, aa->eff);
    return st;
}

static PyObject *design_advance(DesignObject *self, PyObject *gamma)
{
    if (!PyFloat_CheckExact(gamma) && !PyLong_CheckExact(gamma) && !PyUnicode_Check(gamma) &&
        !PyBool_Check(gamma) && (PySequence_Check(gamma) || PyArray_Check(gamma)))
        if (!PyArray_Check(gamma) || PyArray_NDIM((PyArrayObject *)gamma) > 0)
            return design_advance_many(self, gamma);
    double g;
    if (to_double(gamma, "gamma", &g) || check_gamma(g))
        return NULL;
    PyObject *r = result_new(&AdvanceType);
    if (!r)
        return NULL;
    char msg[MSGLEN];
    struct advance_arg aa = {g, ADV(r), NULL};
    int st = with_ctx(self, run_advance, &aa, msg);
    if (st) {
        Py_DECREF(r);
        return raise_status(st, msg);
    }
    return r;
}

struct shape_arg {
    double theta;
    int t;
    somac_state *out;
};

static int run_shape(somac *ctx, void *arg)
{
    struct shape_arg *sa = arg;
    return somac_shape_state(ctx, sa->theta, sa->t, sa->out);
}

static PyObject *design_shape(DesignObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"theta", "free", NULL};
    PyObject *theta, *freeo = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O|O:shape", kwlist, &theta, &freeo))
        return NULL;
    double th;
    int t = 0;
    if (to_double(theta, "theta", &th))
        return NULL;
    LOCK(self);
    int N = self->d.segments;
    UNLOCK(self);
    if (freeo != Py_None && to_int(freeo, "free", 1, N, &t))
        return NULL;
    if (!t)
        t = N;
    PyObject *r = result_new(&StateType);
    if (!r)
        return NULL;
    char msg[MSGLEN];
    struct shape_arg sa = {th, t, STATE(r)};
    int st = with_ctx(self, run_shape, &sa, msg);
    if (st) {
        Py_DECREF(r);
        return raise_status(st, msg);
    }
    return r;
}

static PyObject *design_efficiency(DesignObject *self, PyObject *gamma)
{
    double g;
    if (to_double(gamma, "gamma", &g) || check_gamma(g))
        return NULL;
    PyObject *r = result_new(&EfficiencyType);
    somac_advance *a = PyMem_Malloc(sizeof *a);
    if (!r || !a) {
        Py_XDECREF(r);
        PyMem_Free(a);
        return PyErr_NoMemory();
    }
    char msg[MSGLEN];
    struct advance_arg aa = {g, a, EFF(r)};
    int st = with_ctx(self, run_advance, &aa, msg);
    PyMem_Free(a);
    if (st) {
        Py_DECREF(r);
        return raise_status(st, msg);
    }
    EFF(r)->gamma = g;
    return r;
}

/* State from given angles (somac_state_eval): no solve. */
static PyObject *design_state(DesignObject *self, PyObject *args)
{
    PyObject *theta, *alpha;
    if (!PyArg_ParseTuple(args, "OO:state", &theta, &alpha))
        return NULL;
    double th;
    if (to_double(theta, "theta", &th))
        return NULL;
    PyArrayObject *a = to_array(alpha, "alpha", 1, 1);
    if (!a)
        return NULL;
    int t = (int)PyArray_DIM(a, 0);
    LOCK(self);
    int N = self->d.segments;
    UNLOCK(self);
    if (t < 1 || t > N) {
        Py_DECREF(a);
        return input_error("alpha: needs 1..N angles (%s)", "one per free segment");
    }
    PyObject *r = result_new(&StateType);
    if (!r) {
        Py_DECREF(a);
        return NULL;
    }
    char msg[MSGLEN];
    LOCK(self);
    int st = design_ctx(self);
    int more = !st && t > self->d.segments; /* the design changed meanwhile */
    if (more)
        st = SOMAC_EINVAL, snprintf(msg, sizeof msg, "alpha: more angles than segments");
    if (!st) {
        memset(STATE(r), 0, sizeof(somac_state));
        st = somac_state_eval(self->ctx, t, th, PyArray_DATA(a), STATE(r));
    }
    if (st && !more)
        design_msg(self, st, msg);
    UNLOCK(self);
    Py_DECREF(a);
    if (st) {
        Py_DECREF(r);
        return raise_status(st, msg);
    }
    return r;
}

/* Equilibrium residuals F (eq. 8) and the Jacobian: cheap, for controllers. */
static PyObject *design_residual(DesignObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"theta", "alpha", "kb", "jacobian", NULL};
    PyObject *theta, *alpha, *kbo = Py_None;
    int jac = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "OO|O$p:residual", kwlist, &theta, &alpha, &kbo,
                                     &jac))
        return NULL;
    double th, F[SOMAC_MAX_SEGMENTS], J[SOMAC_MAX_SEGMENTS * (SOMAC_MAX_SEGMENTS + 1)],
        kb[SOMAC_MAX_SEGMENTS];
    if (to_double(theta, "theta", &th))
        return NULL;
    PyArrayObject *a = to_array(alpha, "alpha", 1, 1);
    if (!a)
        return NULL;
    int t = (int)PyArray_DIM(a, 0);
    char msg[MSGLEN];
    LOCK(self);
    int N = self->d.segments;
    int st = (t >= 1 && t <= N) ? design_ctx(self) : SOMAC_EINVAL;
    if (t < 1 || t > N)
        snprintf(msg, sizeof msg, "alpha: needs 1..%d angles", N);
    else if (st)
        design_msg(self, st, msg);
    UNLOCK(self);
    if (!st && kbo == Py_None) {
        PyObject *k = design_kb(self, NULL);
        if (!k) {
            Py_DECREF(a);
            return NULL;
        }
        if (PyArray_DIM((PyArrayObject *)k, 0) < t) { /* changed by another thread */
            Py_DECREF(k);
            Py_DECREF(a);
            return input_error("alpha: more angles than the design has %s", "segments");
        }
        memcpy(kb, PyArray_DATA((PyArrayObject *)k), (size_t)t * sizeof(double));
        Py_DECREF(k);
    } else if (!st) {
        PyArrayObject *k = to_array(kbo, "kb", 1, 1);
        if (!k) {
            Py_DECREF(a);
            return NULL;
        }
        if (PyArray_DIM(k, 0) < t) {
            Py_DECREF(k);
            Py_DECREF(a);
            return input_error("kb: needs at least %s values", "t");
        }
        memcpy(kb, PyArray_DATA(k), (size_t)t * sizeof(double));
        Py_DECREF(k);
        for (int i = 0; i < t; i++)
            if (!(kb[i] > 0)) {
                Py_DECREF(a);
                return input_error("kb: every value must be %s", "> 0");
            }
    }
    if (!st) {
        LOCK(self);
        st = design_ctx(self);
        int more = !st && t > self->d.segments; /* the design changed meanwhile */
        if (more)
            st = SOMAC_EINVAL, snprintf(msg, sizeof msg, "alpha: more angles than segments");
        if (!st)
            st = somac_equilibrium(self->ctx, t, th, PyArray_DATA(a), kb, F, jac ? J : NULL);
        if (st && !more)
            design_msg(self, st, msg);
        UNLOCK(self);
    }
    Py_DECREF(a);
    if (st)
        return raise_status(st, msg);
    PyObject *f = arr1(F, t);
    if (!f || !jac)
        return f;
    npy_intp dims[2] = {t, t + 1};
    PyObject *j = PyArray_SimpleNew(2, dims, NPY_DOUBLE);
    if (!j) {
        Py_DECREF(f);
        return NULL;
    }
    memcpy(PyArray_DATA((PyArrayObject *)j), J, (size_t)t * (size_t)(t + 1) * sizeof(double));
    return Py_BuildValue("(NN)", f, j);
}

static PyObject *design_centerline(DesignObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"state", "per_spring", NULL};
    PyObject *so, *pero = NULL;
    int per = 16;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O|O:centerline", kwlist, &so, &pero))
        return NULL;
    if (!PyObject_TypeCheck(so, &StateType))
        return input_error("state: expected a %s", "somac.State");
    if (pero && to_int(pero, "per_spring", 1, 1000, &per))
        return NULL;
    const somac_state *s = STATE(so);
    int max = 2 * (s->t + 1) + s->t * (per - 1);
    double (*pts)[2] = PyMem_Malloc((size_t)max * sizeof *pts);
    if (!pts)
        return PyErr_NoMemory();
    char msg[MSGLEN];
    LOCK(self);
    int st = design_ctx(self), n = -1;
    if (!st && s->t > self->d.segments)
        st = SOMAC_EINVAL, snprintf(msg, sizeof msg, "state: has more segments than the design");
    else if (st)
        design_msg(self, st, msg);
    if (!st)
        n = somac_centreline(self->ctx, s, per, pts, max);
    UNLOCK(self);
    if (st) {
        PyMem_Free(pts);
        return raise_status(st, msg);
    }
    if (n < 0) {
        PyMem_Free(pts);
        return raise_status(SOMAC_EINVAL, "centerline: too many points");
    }
    PyObject *r = arr2((const double(*)[2])pts, n);
    PyMem_Free(pts);
    return r;
}

/* A sweep as a dict: the keys of `somac sweep --json` (status, axes, kb),
 * ncases and columns (one array per CSV column). */
static PyObject *sweep_dict(const somac_sweep *sw)
{
    if (!sw)
        Py_RETURN_NONE;
    PyObject *out = PyDict_New(), *cols = PyDict_New(), *axes = PyList_New(sw->naxes);
    npy_intp n = sw->ncases, d1[1] = {n};
    PyObject *c[5] = {NULL, NULL, NULL, NULL, NULL}, *val[2] = {NULL, NULL},
             *stat = PyList_New(n);
    for (int k = 0; k < 4; k++)
        c[k] = nan_array(1, d1);
    for (int k = 0; k < sw->naxes; k++)
        val[k] = nan_array(1, d1);
    int fail = !out || !cols || !axes || !stat || !c[0] || !c[1] || !c[2] || !c[3] || !val[0] ||
               (sw->naxes == 2 && !val[1]);
    for (npy_intp i = 0; !fail && i < n; i++) {
        const somac_sweep_case *cs = &sw->cases[i];
        for (int k = 0; k < sw->naxes; k++)
            ((double *)PyArray_DATA((PyArrayObject *)val[k]))[i] = cs->value[k];
        ((double *)PyArray_DATA((PyArrayObject *)c[0]))[i] = cs->gamma;
        if (cs->status == SOMAC_OK) {
            ((double *)PyArray_DATA((PyArrayObject *)c[1]))[i] = cs->sigma;
            ((double *)PyArray_DATA((PyArrayObject *)c[2]))[i] = cs->dmax;
            ((double *)PyArray_DATA((PyArrayObject *)c[3]))[i] = cs->shape_error;
        }
        PyObject *s = PyUnicode_FromString(somac_strerror(cs->status));
        if (!s)
            fail = 1;
        else
            PyList_SET_ITEM(stat, i, s);
    }
    for (int k = 0; !fail && k < sw->naxes; k++) {
        PyObject *a = Py_BuildValue("{s:s, s:d, s:d, s:d, s:i}", "name", sw->axis[k].name,
                                    "from", sw->axis[k].from, "to", sw->axis[k].to, "step",
                                    sw->axis[k].step, "n", sw->axis[k].n);
        if (!a)
            fail = 1;
        else
            PyList_SET_ITEM(axes, k, a);
    }
    for (int k = 0; !fail && k < sw->naxes; k++) {
        fail = PyDict_SetItemString(cols, sw->axis[k].name, val[k]) != 0;
    }
    if (!fail)
        fail = PyDict_SetItemString(cols, "gamma", c[0]) || PyDict_SetItemString(cols, "sigma", c[1]) ||
               PyDict_SetItemString(cols, "dmax", c[2]) ||
               PyDict_SetItemString(cols, "shape_error", c[3]) ||
               PyDict_SetItemString(cols, "status", stat);
    if (!fail) {
        Py_INCREF(cols);
        Py_INCREF(axes);
        fail = dset(out, "status", PyUnicode_FromString("ok")) || dset(out, "axes", axes) ||
               dset(out, "kb", arr1(sw->kb, sw->segments)) || dset(out, "columns", cols) ||
               dset(out, "ncases", PyLong_FromLong(sw->ncases));
    }
    for (int k = 0; k < 4; k++)
        Py_XDECREF(c[k]);
    Py_XDECREF(val[0]);
    Py_XDECREF(val[1]);
    Py_XDECREF(stat);
    Py_XDECREF(cols);
    Py_XDECREF(axes);
    if (fail) {
        Py_XDECREF(out);
        if (!PyErr_Occurred())
            PyErr_NoMemory();
        return NULL;
    }
    return out;
}

struct sweep_arg {
    const somac_axis *axes;
    int naxes;
    const somac_axis *gamma;
    int threads;
    somac_sweep *out;
};

static int run_sweep(somac *ctx, void *arg)
{
    struct sweep_arg *sa = arg;
    return somac_sweep_run(ctx, sa->axes, sa->naxes, sa->gamma, sa->threads, NULL, NULL,
                           &sa->out);
}

/* Sweep: axes as "key=FROM:TO:STEP" strings, gamma as "FROM:TO:STEP". */
static PyObject *design_sweep(DesignObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"vary", "gamma", "threads", NULL};
    PyObject *vary, *gamma, *tho = NULL;
    int threads = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "OO|O:_sweep", kwlist, &vary, &gamma, &tho))
        return NULL;
    if (tho && to_int(tho, "threads", 0, 1024, &threads))
        return NULL;
    if (!PyList_Check(vary) || PyList_GET_SIZE(vary) < 1 || PyList_GET_SIZE(vary) > 2)
        return input_error("vary: expected 1 or 2 axes (%s)", "'section.key=FROM:TO:STEP'");
    somac_axis ax[2], gax;
    char msg[MSGLEN];
    int naxes = (int)PyList_GET_SIZE(vary);
    for (int i = 0; i < naxes; i++) {
        const char *s = to_cstr(PyList_GET_ITEM(vary, i), "vary");
        if (!s)
            return NULL;
        int st = somac_axis_parse(s, &ax[i], msg, sizeof msg);
        if (st)
            return raise_status(st, msg);
    }
    const char *gs = to_cstr(gamma, "gamma");
    if (!gs)
        return NULL;
    int st = somac_gamma_axis_parse(gs, &gax, msg, sizeof msg);
    if (st)
        return raise_status(st, msg);
    if (threads < 0 || threads > 1024)
        return input_error("threads: must be in %s (0: the library's default)", "0..1024");
    struct sweep_arg sa = {ax, naxes, &gax, threads, NULL};
    st = with_ctx(self, run_sweep, &sa, msg);
    somac_sweep *sw = sa.out;
    if (st)
        return raise_status(st, msg);
    PyObject *out = sweep_dict(sw);
    somac_sweep_free(sw);
    return out;
}

/* A list of n results made by wrap(i), or None where ok(i) is false. */
static PyObject *list_of(int n, PyObject *(*wrap)(const void *, int), const void *base,
                         const int *status)
{
    PyObject *l = PyList_New(n);
    for (int i = 0; l && i < n; i++) {
        PyObject *e;
        if (status && status[i] != SOMAC_OK) {
            e = Py_None;
            Py_INCREF(e);
        } else
            e = wrap(base, i);
        if (!e) {
            Py_CLEAR(l);
            break;
        }
        PyList_SET_ITEM(l, i, e);
    }
    return l;
}

static PyObject *wrap_advance(const void *base, int i)
{
    PyObject *o = result_new(&AdvanceType);
    if (o)
        *ADV(o) = ((const somac_advance *)base)[i];
    return o;
}

static PyObject *wrap_efficiency(const void *base, int i)
{
    PyObject *o = result_new(&EfficiencyType);
    if (o)
        *EFF(o) = ((const somac_efficiency *)base)[i];
    return o;
}

static PyObject *wrap_state(const void *base, int i)
{
    return state_wrap(&((const somac_state *)base)[i]);
}

struct reproduce_arg {
    int threads;
    somac_reproduction *out;
};

static int run_reproduce(somac *ctx, void *arg)
{
    struct reproduce_arg *ra = arg;
    return somac_reproduce(ctx, ra->threads, NULL, NULL, &ra->out);
}

/* The whole simulation section (somac_reproduce). */
static PyObject *design_reproduce(DesignObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"threads", NULL};
    PyObject *tho = NULL;
    int threads = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "|O:reproduce", kwlist, &tho))
        return NULL;
    if (tho && to_int(tho, "threads", 0, 1024, &threads))
        return NULL;
    char msg[MSGLEN];
    struct reproduce_arg ra = {threads, NULL};
    int st = with_ctx(self, run_reproduce, &ra, msg);
    somac_reproduction *r = ra.out;
    if (st)
        return raise_status(st, msg);
    int N = r->design.segments, ns = r->nshape_t * r->nshape_theta;
    PyObject *t1 = result_new(&StiffnessType), *shapes = PyList_New(ns), *out = NULL;
    if (t1)
        *SDES(t1) = r->design;
    for (int k = 0; shapes && k < ns; k++) {
        PyObject *e = Py_BuildValue("{s:i, s:d, s:s}", "free", 2 + k / r->nshape_theta, "theta",
                                    r->shape_theta[k % r->nshape_theta], "status",
                                    somac_strerror(r->shape_status[k]));
        if (e && r->shape_status[k] == SOMAC_OK &&
            (dset(e, "alpha", arr1(r->shapes[k].alpha, r->shapes[k].t)) ||
             dset(e, "magnets", arr2(r->shapes[k].pos, r->shapes[k].t + 1)) ||
             dset(e, "state", wrap_state(r->shapes, k))))
            Py_CLEAR(e);
        if (!e) {
            Py_CLEAR(shapes);
            break;
        }
        PyList_SET_ITEM(shapes, k, e);
    }
    if (t1 && shapes)
        out = Py_BuildValue(
            "{s:s, s:N, s:N, s:O, s:N, s:N, s:N, s:N, s:N, s:N, s:d, s:d, s:d, s:d, s:O, s:N, s:N}",
            "status", "ok", "kb", arr1(r->design.kb, N), "target", arr1(r->design.target, 2),
            "table1", t1, "kb_nonoptimized", arr1(r->kb_nonopt, N), "advance",
            list_of(r->ngamma, wrap_advance, r->advance, NULL), "advance_nonoptimized",
            list_of(r->ngamma, wrap_advance, r->advance_nonopt, r->nonopt_status), "efficiency",
            list_of(r->ngamma, wrap_efficiency, r->eff, NULL), "efficiency_nonoptimized",
            list_of(r->ngamma, wrap_efficiency, r->eff_nonopt, r->nonopt_status),
            "shape_theta", arr1(r->shape_theta, r->nshape_theta), "sigma_max", r->sigma_max,
            "dmax_max", r->dmax_max, "gamma_sigma_max", r->gamma_sigma_max, "gamma_dmax_max",
            r->gamma_dmax_max, "shapes", shapes, "field_sweep", sweep_dict(r->field_sweep),
            "distance_sweep", sweep_dict(r->distance_sweep));
    Py_XDECREF(t1);
    Py_XDECREF(shapes);
    somac_reproduction_free(r);
    return out;
}

/* Spring selection from a catalogue (Table II). */
static PyObject *design_select_springs(DesignObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"catalog", "kb", NULL};
    PyObject *path, *kbo = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O|O:select_springs", kwlist, &path, &kbo))
        return NULL;
    PyObject *b = to_path(path, "catalog");
    if (!b)
        return NULL;
    double kb[SOMAC_MAX_SEGMENTS];
    LOCK(self);
    somac_design d = self->d;
    UNLOCK(self);
    int N = d.segments;
    if (kbo == Py_None) {
        PyObject *k = design_kb(self, NULL);
        if (!k) {
            Py_DECREF(b);
            return NULL;
        }
        if (PyArray_DIM((PyArrayObject *)k, 0) != N) { /* changed by another thread */
            Py_DECREF(k);
            Py_DECREF(b);
            return raise_status(SOMAC_EINVAL, "select_springs: the design changed meanwhile");
        }
        memcpy(kb, PyArray_DATA((PyArrayObject *)k), (size_t)N * sizeof(double));
        Py_DECREF(k);
    } else {
        PyArrayObject *k = to_array(kbo, "kb", 1, 1);
        if (!k) {
            Py_DECREF(b);
            return NULL;
        }
        if (PyArray_DIM(k, 0) != N) {
            Py_DECREF(k);
            Py_DECREF(b);
            return input_error("kb: needs one value per segment (%s)", "N");
        }
        memcpy(kb, PyArray_DATA(k), (size_t)N * sizeof(double));
        Py_DECREF(k);
        for (int i = 0; i < N; i++)
            if (!(kb[i] > 0)) {
                Py_DECREF(b);
                return input_error("kb: every value must be %s", "> 0");
            }
    }
    somac_catalogue_item *items = NULL;
    int nitems = 0, choice[SOMAC_MAX_SEGMENTS], st;
    char msg[MSGLEN];
    Py_BEGIN_ALLOW_THREADS
    st = somac_catalogue_read(PyBytes_AS_STRING(b), &items, &nitems, msg, sizeof msg);
    if (!st)
        st = somac_select_springs(&d, kb, N, items, nitems, choice, msg, sizeof msg);
    Py_END_ALLOW_THREADS
    Py_DECREF(b);
    if (st) {
        somac_catalogue_free(items);
        return raise_status(st, msg);
    }
    double col[8][SOMAC_MAX_SEGMENTS];
    PyObject *ids = PyList_New(N), *meas = PyList_New(N), *out = NULL;
    for (int n = 0; ids && meas && n < N; n++) {
        const somac_catalogue_item *it = &items[choice[n]];
        col[0][n] = n + 1;
        col[1][n] = kb[n];
        col[2][n] = it->spring.wire;
        col[3][n] = it->spring.outer;
        col[4][n] = it->spring.coils;
        col[5][n] = it->kb;
        col[6][n] = it->kc;
        col[7][n] = somac_spring_ekb(it->kb, kb[n]);
        PyList_SET_ITEM(ids, n, PyUnicode_FromString(it->id));
        PyList_SET_ITEM(meas, n, PyBool_FromLong(it->kc_measured > 0));
    }
    somac_catalogue_free(items);
    if (ids && meas) {
        for (int n = 0; n < N; n++)
            if (!PyList_GET_ITEM(ids, n))
                goto fail;
        out = PyDict_New();
        static const char *names[8] = {"n", "kb", "wire", "outer", "coils", "kb_star", "kc_star",
                                       "e_kb"};
        for (int k = 0; out && k < 8; k++)
            if (dset(out, names[k], arr1(col[k], N)))
                Py_CLEAR(out);
        if (out && (PyDict_SetItemString(out, "id", ids) ||
                    PyDict_SetItemString(out, "measured", meas) ||
                    dset(out, "status", PyUnicode_FromString("ok"))))
            Py_CLEAR(out);
    }
fail:
    Py_XDECREF(ids);
    Py_XDECREF(meas);
    return out;
}

static PyObject *stat_dict(const somac_stat *s)
{
    return Py_BuildValue("{s:d, s:d, s:i}", "mean", s->mean, "sd", s->sd, "n", s->n);
}

/* Validation against a measurement file (Section VI). */
static PyObject *design_validate(DesignObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"measurements", "cameras", "calibrate", "fit_offset", NULL};
    PyObject *path, *cams = Py_None;
    int calibrate = 0, fit_offset = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O|O$pp:validate", kwlist, &path, &cams,
                                     &calibrate, &fit_offset))
        return NULL;
    PyObject *b = to_path(path, "measurements"), *cb = NULL;
    if (!b)
        return NULL;
    if (cams != Py_None && !(cb = to_path(cams, "cameras"))) {
        Py_DECREF(b);
        return NULL;
    }
    char msg[MSGLEN];
    double P[24], unit = 1e-3, rmse = 0;
    somac_measurements *m = NULL;
    somac_validation *v = NULL;
    somac_calibration cal;
    int st = 0;
    Py_BEGIN_ALLOW_THREADS
    if (cb)
        st = somac_cameras_read(PyBytes_AS_STRING(cb), P, &unit, msg, sizeof msg);
    if (!st)
        st = somac_measurements_read(PyBytes_AS_STRING(b), cb ? P : NULL, unit, &m, msg,
                                     sizeof msg);
    if (!st)
        st = somac_register(m, &rmse, msg, sizeof msg);
    if (!st) {
        PyThread_acquire_lock(self->lock, WAIT_LOCK);
        st = design_ctx(self);
        if (!st)
            st = somac_validate(self->ctx, m, &v);
        if (!st && calibrate)
            st = somac_calibrate(self->ctx, m, fit_offset, &cal);
        if (st)
            design_msg(self, st, msg);
        PyThread_release_lock(self->lock);
    }
    Py_END_ALLOW_THREADS
    Py_DECREF(b);
    Py_XDECREF(cb);
    if (st) {
        somac_validation_free(v);
        somac_measurements_free(m);
        return raise_status(st, msg);
    }
    PyObject *groups = PyList_New(0), *pivot = PyList_New(0), *samples = PyList_New(0),
             *out = NULL;
    int fail = !groups || !pivot || !samples;
    for (int g = 0; !fail && g < v->ngroups; g++) {
        PyObject *e = Py_BuildValue("{s:d, s:i, s:N}", "theta", v->groups[g].theta, "t",
                                    v->groups[g].t, "error", stat_dict(&v->groups[g].error));
        fail = !e || PyList_Append(groups, e);
        Py_XDECREF(e);
    }
    for (int g = 0; !fail && g < v->npivot; g++) {
        const somac_pivot_group *p = &v->pivot[g];
        PyObject *e = Py_BuildValue("{s:d, s:N, s:N, s:N}", "gamma", p->gamma, "sigma",
                                    stat_dict(&p->sigma), "dmax", stat_dict(&p->dmax), "tip",
                                    stat_dict(&p->tip));
        fail = !e || PyList_Append(pivot, e);
        Py_XDECREF(e);
    }
    for (int j = 0; !fail && j < m->n; j++)
        if (v->sample_error[j] >= 0) {
            PyObject *e = Py_BuildValue("{s:d, s:i, s:i, s:d, s:d}", "theta", m->cap[j].angle,
                                        "t", m->cap[j].t, "trial", m->cap[j].trial, "error",
                                        v->sample_error[j], "registration_rmse",
                                        m->cap[j].reg_rmse);
            fail = !e || PyList_Append(samples, e);
            Py_XDECREF(e);
        }
    if (!fail)
        out = Py_BuildValue("{s:s, s:d, s:N, s:O, s:O, s:O, s:N, s:N, s:N, s:i}", "status", "ok",
                            "registration_rmse", v->registration_rmse, "shape",
                            stat_dict(&v->shape), "shape_groups", groups, "shape_samples",
                            samples, "pivot", pivot, "sigma", stat_dict(&v->sigma), "dmax",
                            stat_dict(&v->dmax), "tip", stat_dict(&v->tip), "failed", v->failed);
    if (out && calibrate) {
        PyObject *c = Py_BuildValue(
            "{s:d, s:d, s:d, s:d, s:d, s:d, s:d, s:d, s:d, s:d, s:d, s:i, s:O}", "ratio",
            cal.ratio, "ratio_se", cal.ratio_se, "remanence_scale", cal.remanence_scale,
            "remanence_se", cal.remanence_se, "stiffness_scale", cal.stiffness_scale,
            "stiffness_se", cal.stiffness_se, "theta_offset", cal.theta_offset, "theta_offset_se",
            cal.theta_offset_se, "correlation", cal.correlation, "error_before",
            cal.error_before, "error_after", cal.error_after, "iterations", cal.iterations,
            "remanence_fixed", cal.remanence_fixed ? Py_True : Py_False);
        if (dset(out, "calibration", c))
            Py_CLEAR(out);
    }
    Py_XDECREF(groups);
    Py_XDECREF(pivot);
    Py_XDECREF(samples);
    somac_validation_free(v);
    somac_measurements_free(m);
    return out;
}

/* Bench helper: median ns of n C calls of somac_advance_gamma (no Python). */
static PyObject *design_bench_c(DesignObject *self, PyObject *args)
{
    double g;
    int reps;
    if (!PyArg_ParseTuple(args, "di:_bench_c_advance", &g, &reps))
        return NULL;
    if (check_gamma(g) || reps < 1 || reps > 10000000)
        return PyErr_Occurred() ? NULL : input_error("reps: %s", "1..1e7");
    somac_advance *a = PyMem_Malloc(sizeof *a);
    if (!a)
        return PyErr_NoMemory();
    struct timespec t0, t1;
    int st = 0;
    Py_BEGIN_ALLOW_THREADS
    PyThread_acquire_lock(self->lock, WAIT_LOCK);
    st = design_ctx(self);
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (int i = 0; !st && i < reps; i++)
        st = somac_advance_gamma(self->ctx, g, a);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    PyThread_release_lock(self->lock);
    Py_END_ALLOW_THREADS
    PyMem_Free(a);
    if (st)
        return raise_status(st, "bench: advancement failed");
    return PyFloat_FromDouble(((double)(t1.tv_sec - t0.tv_sec) * 1e9 +
                               (double)(t1.tv_nsec - t0.tv_nsec)) / reps);
}

static PyObject *design_repr(DesignObject *self)
{
    LOCK(self);
    somac_design d = self->d;
    UNLOCK(self);
    char buf[256];
    snprintf(buf, sizeof buf,
             "<somac.Design N=%d |B|=%g mT beta=%g deg d_p=%g mm alpha_d=%g deg B_r=%g T "
             "%g x %g mm%s>",
             d.segments, d.field * 1e3, d.beta * 180 / M_PI, d.lumen_distance * 1e3,
             d.design_angle * 180 / M_PI, d.remanence, d.magnet_diameter * 1e3,
             d.magnet_length * 1e3, d.n_stiffness ? " explicit k_b" : "");
    return PyUnicode_FromString(buf);
}

static PyMethodDef design_methods[] = {
    {"set", (PyCFunction)design_set, METH_VARARGS,
     "set(key, value)\n--\n\nSet one design key, e.g. set('field.strength', '35 mT') or "
     "set('field.strength', 0.035) (a number is SI).  All or nothing: on InputError the "
     "design is unchanged."},
    {"get", (PyCFunction)design_get, METH_O,
     "get(key)\n--\n\nThe value of a design key in SI units (spring.segments as int; "
     "spring.stiffness as an array, or None for the recursive design)."},
    {"copy", (PyCFunction)design_copy, METH_NOARGS, "copy()\n--\n\nAn independent copy."},
    {"check", (PyCFunction)design_check, METH_NOARGS,
     "check()\n--\n\nRaise InputError/DesignError if the library refuses the design."},
    {"set_solver", (PyCFunction)(void (*)(void))design_set_solver, METH_VARARGS | METH_KEYWORDS,
     "set_solver(*, ftol=None, max_iter=None, alpha_max=None, alpha_min=None, "
     "fallback=None)\n--\n\nSolver options (somac_solver_opts)."},
    {"solver", (PyCFunction)design_solver, METH_NOARGS,
     "solver()\n--\n\nThe solver options as a dict."},
    {"spring_length", (PyCFunction)design_spring_length, METH_NOARGS,
     "spring_length()\n--\n\nl_s = r_d alpha_d [m]."},
    {"dipole_moment", (PyCFunction)design_dipole_moment, METH_NOARGS,
     "dipole_moment()\n--\n\n|m| = B_r V / mu0 [A m^2]."},
    {"total_length", (PyCFunction)design_total_length, METH_NOARGS,
     "total_length()\n--\n\nN l_s + (N+1) l_m [m]."},
    {"kb", (PyCFunction)design_kb, METH_NOARGS,
     "kb()\n--\n\nThe bending stiffnesses the analyses use [N m/rad]: the explicit list, "
     "else the recursive design's."},
    {"stiffness", (PyCFunction)design_stiffness, METH_NOARGS,
     "stiffness()\n--\n\nThe recursive stiffness design (Section III-C); print() it for "
     "Table I.  Returns somac.Stiffness."},
    {"advance", (PyCFunction)design_advance, METH_O,
     "advance(gamma)\n--\n\nSteering-pivot advancement toward gamma [rad] in 0..pi "
     "(Section IV-A).\n\nA scalar gives a somac.Advance; an array gives a dict of arrays "
     "over gamma: gamma, sigma, dmax (n,), theta (n, N-1), pivot (n, N-1, 2), alpha "
     "(n, N-1, N) and magnets (n, N-1, N+1, 2) padded with NaN, residual (largest solver "
     "residual per gamma), status (list of str; a non-converged gamma has NaNs), target, "
     "segments.  Other failures raise."},
    {"shape", (PyCFunction)(void (*)(void))design_shape, METH_VARARGS | METH_KEYWORDS,
     "shape(theta, free=None)\n--\n\nForward shape for field direction theta [rad] with "
     "`free` segments (default N), reached by turning the field from 0 (continuation; the "
     "library has no warm start).  Returns somac.State."},
    {"efficiency", (PyCFunction)design_efficiency, METH_O,
     "efficiency(gamma)\n--\n\nBending and propulsion efficiency of the advancement toward "
     "gamma (Section IV-C).  Returns somac.Efficiency."},
    {"state", (PyCFunction)design_state, METH_VARARGS,
     "state(theta, alpha)\n--\n\nThe state for given angles (no solve): poses and torques."},
    {"residual", (PyCFunction)(void (*)(void))design_residual, METH_VARARGS | METH_KEYWORDS,
     "residual(theta, alpha, kb=None, *, jacobian=False)\n--\n\nEquilibrium residuals "
     "F_n = T_n/k_b,n - alpha_n (eq. 8) [rad]; with jacobian=True also dF/d(theta, alpha) "
     "as (F, J)."},
    {"centerline", (PyCFunction)(void (*)(void))design_centerline, METH_VARARGS | METH_KEYWORDS,
     "centerline(state, per_spring=16)\n--\n\nPoints (y, z) [m] along the centreline, tip "
     "to base, shape (n, 2)."},
    {"_sweep", (PyCFunction)(void (*)(void))design_sweep, METH_VARARGS | METH_KEYWORDS,
     "_sweep(vary, gamma, threads=0)\n--\n\nLow level: use Design.sweep()."},
    {"reproduce", (PyCFunction)(void (*)(void))design_reproduce, METH_VARARGS | METH_KEYWORDS,
     "reproduce(threads=0)\n--\n\nThe paper's whole simulation section (somac_reproduce): a "
     "dict with status, kb, target, table1 (Stiffness), advance (list of Advance per gamma = "
     "0, 10, .. deg), advance_nonoptimized, efficiency, efficiency_nonoptimized (None where "
     "the comparison failed), kb_nonoptimized, field_sweep and distance_sweep (as sweep()), "
     "shapes (Fig. 7: dicts of free, theta, status, alpha, magnets, state), shape_theta, "
     "sigma_max, dmax_max and where (gamma_sigma_max, gamma_dmax_max)."},
    {"select_springs", (PyCFunction)(void (*)(void))design_select_springs,
     METH_VARARGS | METH_KEYWORDS,
     "select_springs(catalog, kb=None)\n--\n\nOne catalogue unit per spring position with "
     "the least total relative error (Table II).  Returns a dict of arrays per column: n, "
     "kb, id, wire, outer, coils, kb_star, kc_star, e_kb, measured (as `somac select "
     "--json`'s rows)."},
    {"validate", (PyCFunction)(void (*)(void))design_validate, METH_VARARGS | METH_KEYWORDS,
     "validate(measurements, cameras=None, *, calibrate=False, fit_offset=False)\n--\n\n"
     "Register the measured shapes and compare them with the model (Section VI); a dict "
     "keyed as `somac validate --json` (SI units)."},
    {"_bench_c_advance", (PyCFunction)design_bench_c, METH_VARARGS,
     "_bench_c_advance(gamma, reps)\n--\n\nBench only: mean ns per C call of the "
     "advancement, timed in C."},
    {NULL, NULL, 0, NULL}};

static PyTypeObject DesignType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "somac._somac.Design",
    .tp_basicsize = sizeof(DesignObject),
    .tp_dealloc = (destructor)design_dealloc,
    .tp_repr = (reprfunc)design_repr,
    .tp_flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_BASETYPE,
    .tp_doc = "Design(path=None)\n--\n\nA catheter design (default: the paper's SO-MAC), "
              "optionally read from an INI design file, and its solver context.",
    .tp_methods = design_methods,
    .tp_init = (initproc)design_init,
    .tp_new = design_new,
};

/* ------------------------------------------------------------------------ */
/* Field sources                                                             */

typedef struct {
    PyObject_HEAD
    somac_source *s;
    int ncoils; /* coil systems: number of coils */
} SourceObject;

static PyTypeObject SourceType;

static PyObject *source_wrap(int st, somac_source *s, const char *msg, int ncoils)
{
    if (st)
        return raise_status(st, msg);
    SourceObject *o = PyObject_New(SourceObject, &SourceType);
    if (!o) {
        somac_source_free(s);
        return NULL;
    }
    o->s = s;
    o->ncoils = ncoils;
    return (PyObject *)o;
}

static void source_dealloc(SourceObject *o)
{
    somac_source_free(o->s);
    PyObject_Free(o);
}

static int source_ok(SourceObject *o)
{
    if (!o->s) {
        PyErr_SetString(Error, "this source was consumed by a sum");
        return -1;
    }
    return 0;
}

static PyObject *source_eval(SourceObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"p", "theta", "tip", "what", NULL};
    PyObject *po, *tho = NULL, *tipo = Py_None;
    PyObject *whato = NULL;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O|OOO:eval", kwlist, &po, &tho, &tipo, &whato))
        return NULL;
    const char *what = whato ? to_cstr(whato, "what") : "all";
    if (!what)
        return NULL;
    if (source_ok(self))
        return NULL;
    double theta = 0, tip[3] = {0, 0, 0};
    if (tho && to_double(tho, "theta", &theta))
        return NULL;
    if (tipo != Py_None && to_vec3(tipo, "tip", tip))
        return NULL;
    int mode = !strcmp(what, "B") ? 1 : !strcmp(what, "G") ? 2 : !strcmp(what, "all") ? 0 : -1;
    if (mode < 0)
        return input_error("what: '%.20s' is not 'B', 'G' or 'all'", what);
    PyArrayObject *p = to_array(po, "p", 1, 2);
    if (!p)
        return NULL;
    int single = PyArray_NDIM(p) == 1;
    if (PyArray_DIM(p, PyArray_NDIM(p) - 1) != 3) {
        Py_DECREF(p);
        return input_error("p: expected points of 3 coordinates, shape (3,) or (n, %s)", "3");
    }
    npy_intp n = single ? 1 : PyArray_DIM(p, 0);
    npy_intp dB[2] = {n, 3}, dG[3] = {n, 3, 3};
    PyObject *B = PyArray_SimpleNew(2, dB, NPY_DOUBLE), *G = NULL, *dth = NULL, *dtip = NULL;
    if (mode != 1)
        G = PyArray_SimpleNew(3, dG, NPY_DOUBLE);
    if (mode == 0) {
        dth = PyArray_SimpleNew(2, dB, NPY_DOUBLE);
        dtip = PyArray_SimpleNew(3, dG, NPY_DOUBLE);
    }
    if (!B || (mode != 1 && !G) || (mode == 0 && (!dth || !dtip))) {
        Py_XDECREF(B);
        Py_XDECREF(G);
        Py_XDECREF(dth);
        Py_XDECREF(dtip);
        Py_DECREF(p);
        return NULL;
    }
    const double (*pp)[3] = PyArray_DATA(p);
    double (*Bv)[3] = PyArray_DATA((PyArrayObject *)B);
    double (*Gv)[3][3] = G ? PyArray_DATA((PyArrayObject *)G) : NULL;
    double (*Tv)[3] = dth ? PyArray_DATA((PyArrayObject *)dth) : NULL;
    double (*Uv)[3][3] = dtip ? PyArray_DATA((PyArrayObject *)dtip) : NULL;
    char msg[MSGLEN] = "";
    npy_intp bad = -1;
    int st = 0;
    const somac_source *s = self->s;
    Py_BEGIN_ALLOW_THREADS
    for (npy_intp i = 0; i < n; i++) {
        somac_field_value v;
        st = somac_source_eval_full(s, theta, tip, pp[i], &v, msg, sizeof msg);
        if (st) {
            bad = i;
            break;
        }
        memcpy(Bv[i], v.B, sizeof v.B);
        if (Gv)
            memcpy(Gv[i], v.G, sizeof v.G);
        if (Tv)
            memcpy(Tv[i], v.dB_dtheta, sizeof v.dB_dtheta);
        if (Uv)
            memcpy(Uv[i], v.dB_dtip, sizeof v.dB_dtip);
    }
    Py_END_ALLOW_THREADS
    Py_DECREF(p);
    if (st) {
        Py_DECREF(B);
        Py_XDECREF(G);
        Py_XDECREF(dth);
        Py_XDECREF(dtip);
        char m2[MSGLEN + 40];
        if (!single)
            snprintf(m2, sizeof m2, "point %ld: %s", (long)bad, msg);
        else
            snprintf(m2, sizeof m2, "%s", msg);
        return raise_status(st, m2);
    }
    if (single) {
        /* (1, 3) -> (3,), (1, 3, 3) -> (3, 3) */
        PyObject *arrs[4] = {B, G, dth, dtip};
        for (int k = 0; k < 4; k++)
            if (arrs[k]) {
                PyArrayObject *a = (PyArrayObject *)arrs[k];
                npy_intp d[2] = {3, 3};
                PyArray_Dims nd = {d, PyArray_NDIM(a) - 1};
                PyObject *r = PyArray_Newshape(a, &nd, NPY_CORDER);
                Py_DECREF(arrs[k]);
                arrs[k] = r;
                if (!r) {
                    for (int j = 0; j < 4; j++)
                        if (j != k)
                            Py_XDECREF(arrs[j]);
                    return NULL;
                }
            }
        B = arrs[0], G = arrs[1], dth = arrs[2], dtip = arrs[3];
    }
    if (mode == 1)
        return B;
    if (mode == 2) {
        Py_DECREF(B);
        return G;
    }
    return Py_BuildValue("{s:N, s:N, s:N, s:N}", "B", B, "G", G, "dB_dtheta", dth, "dB_dtip",
                         dtip);
}

static PyObject *source_name(SourceObject *self, void *c)
{
    (void)c;
    if (source_ok(self))
        return NULL;
    return PyUnicode_FromString(somac_source_name(self->s));
}

static PyObject *source_tip(SourceObject *self, void *c)
{
    (void)c;
    if (source_ok(self))
        return NULL;
    static const char *names[] = {"none", "translates", "partly"};
    int t = (int)somac_source_tip_dependence(self->s);
    return PyUnicode_FromString(t >= 0 && t <= 2 ? names[t] : "unknown");
}

static PyObject *source_currents(SourceObject *self, PyObject *theta)
{
    if (source_ok(self))
        return NULL;
    double th, I[SOMAC_FIELD_MAX_COILS], res;
    int nb;
    if (to_double(theta, "theta", &th))
        return NULL;
    if (!self->ncoils)
        return input_error("currents: %s is not a coil system", somac_source_name(self->s));
    int st = somac_coil_system_currents(self->s, th, I, &res, &nb);
    if (st)
        return raise_status(st, "currents: failed");
    return Py_BuildValue("{s:N, s:d, s:i}", "currents", arr1(I, self->ncoils), "residual", res,
                         "n_bound", nb);
}

static PyGetSetDef source_getset[] = {
    {"name", (getter)source_name, NULL, "The kind: 'uniform', 'coil', 'coil pair', ...", NULL},
    {"tip_dependence", (getter)source_tip, NULL,
     "'none', 'translates' (moves with the tip) or 'partly'.", NULL},
    {NULL, NULL, NULL, NULL, NULL}};

static PyMethodDef source_methods[] = {
    {"eval", (PyCFunction)(void (*)(void))source_eval, METH_VARARGS | METH_KEYWORDS,
     "eval(p, theta=0.0, tip=None, what='all')\n--\n\nField at points p [m], shape (3,) or "
     "(n, 3), for the commanded direction theta [rad]; tip [m] is magnet 1's position (for "
     "sources that follow it).  what='B' gives B [T] (3,)/(n, 3); 'G' the gradient "
     "G[i][j] = dB_i/dp_j [T/m] (3, 3)/(n, 3, 3); 'all' a dict of B, G, dB_dtheta, dB_dtip."},
    {"currents", (PyCFunction)source_currents, METH_O,
     "currents(theta)\n--\n\nCoil systems: the currents [A] for theta, the residual [T] and "
     "the number at their bound."},
    {NULL, NULL, 0, NULL}};

static PyObject *source_repr(SourceObject *self)
{
    return PyUnicode_FromFormat("<somac.Source %s>", self->s ? somac_source_name(self->s)
                                                              : "(consumed)");
}

static PyTypeObject SourceType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "somac._somac.Source",
    .tp_basicsize = sizeof(SourceObject),
    .tp_dealloc = (destructor)source_dealloc,
    .tp_repr = (reprfunc)source_repr,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "A field source (somac/field.h); made by the functions of somac.field.",
    .tp_methods = source_methods,
    .tp_getset = source_getset,
};

static PyObject *f_uniform(PyObject *m, PyObject *arg)
{
    (void)m;
    double b;
    if (to_double(arg, "strength", &b))
        return NULL;
    somac_source *s = NULL;
    char msg[MSGLEN];
    int st = somac_source_uniform(b, &s, msg, sizeof msg);
    return source_wrap(st, s, msg, 0);
}

/* A coil from a dict of its fields (centre, axis, r_inner, r_outer, length,
 * turns, current, n_radial, n_axial). */
static int coil_from(PyObject *o, somac_coil *c)
{
    if (!PyDict_Check(o)) {
        input_error("coil: expected a dict, got %.60s", Py_TYPE(o)->tp_name);
        return -1;
    }
    memset(c, 0, sizeof *c);
    static const char *reals[] = {"r_inner", "r_outer", "length", "turns", "current"};
    double *dst[] = {&c->r_inner, &c->r_outer, &c->length, &c->turns, &c->current};
    PyObject *v;
    if (!(v = PyDict_GetItemString(o, "centre")) || to_vec3(v, "centre", c->centre))
        return PyErr_Occurred() ? -1 : (input_error("coil: missing '%s'", "centre"), -1);
    if (!(v = PyDict_GetItemString(o, "axis")) || to_vec3(v, "axis", c->axis))
        return PyErr_Occurred() ? -1 : (input_error("coil: missing '%s'", "axis"), -1);
    for (int k = 0; k < 5; k++) {
        if (!(v = PyDict_GetItemString(o, reals[k])))
            return input_error("coil: missing '%s'", reals[k]), -1;
        if (to_double(v, reals[k], dst[k]))
            return -1;
    }
    if ((v = PyDict_GetItemString(o, "n_radial")) && to_int(v, "n_radial", 0, 64, &c->n_radial))
        return -1;
    if ((v = PyDict_GetItemString(o, "n_axial")) && to_int(v, "n_axial", 0, 64, &c->n_axial))
        return -1;
    return 0;
}

static PyObject *f_coil(PyObject *m, PyObject *arg)
{
    (void)m;
    somac_coil c;
    if (coil_from(arg, &c))
        return NULL;
    somac_source *s = NULL;
    char msg[MSGLEN];
    int st = somac_source_coil(&c, &s, msg, sizeof msg);
    return source_wrap(st, s, msg, 0);
}

static PyObject *f_coil_pair(PyObject *m, PyObject *args)
{
    (void)m;
    PyObject *ro, *so, *co, *bo;
    if (!PyArg_ParseTuple(args, "OOOO:coil_pair", &ro, &so, &co, &bo))
        return NULL;
    double r, sep, c[3], b;
    if (to_double(ro, "radius", &r) || to_double(so, "separation", &sep) ||
        to_vec3(co, "centre", c) || to_double(bo, "strength", &b))
        return NULL;
    somac_source *s = NULL;
    char msg[MSGLEN];
    int st = somac_source_coil_pair(r, sep, c, b, &s, msg, sizeof msg);
    return source_wrap(st, s, msg, 0);
}

static PyObject *f_coil_pair_current(PyObject *m, PyObject *args)
{
    (void)m;
    PyObject *ro, *so, *bo;
    if (!PyArg_ParseTuple(args, "OOO:coil_pair_current", &ro, &so, &bo))
        return NULL;
    double r, sep, b;
    if (to_double(ro, "radius", &r) || to_double(so, "separation", &sep) ||
        to_double(bo, "strength", &b))
        return NULL;
    if (!(r > 0) || !(sep > 0))
        return input_error("%s: radius and separation must be > 0", "coil_pair_current");
    return PyFloat_FromDouble(somac_coil_pair_current(r, sep, b));
}

static PyObject *f_coil_pair_fit(PyObject *m, PyObject *args)
{
    (void)m;
    PyObject *ro, *zo, *bo;
    if (!PyArg_ParseTuple(args, "OOO:coil_pair_fit", &ro, &zo, &bo))
        return NULL;
    double r;
    if (to_double(ro, "radius", &r))
        return NULL;
    PyArrayObject *z = to_array(zo, "z", 1, 1), *b = z ? to_array(bo, "b", 1, 1) : NULL;
    if (!b) {
        Py_XDECREF(z);
        return NULL;
    }
    if (PyArray_DIM(z, 0) != PyArray_DIM(b, 0) || PyArray_DIM(z, 0) > 1000000) {
        Py_DECREF(z);
        Py_DECREF(b);
        return input_error("%s: z and b need the same length", "coil_pair_fit");
    }
    double sep, cur, rms;
    char msg[MSGLEN];
    int st;
    Py_BEGIN_ALLOW_THREADS
    st = somac_coil_pair_fit(r, PyArray_DATA(z), PyArray_DATA(b), (int)PyArray_DIM(z, 0), &sep,
                             &cur, &rms, msg, sizeof msg);
    Py_END_ALLOW_THREADS
    Py_DECREF(z);
    Py_DECREF(b);
    if (st)
        return raise_status(st, msg);
    return Py_BuildValue("{s:d, s:d, s:d}", "separation", sep, "current", cur, "rms", rms);
}

static PyObject *f_coil_system(PyObject *m, PyObject *args)
{
    (void)m;
    PyObject *coils, *aimo, *bo, *wo, *go;
    if (!PyArg_ParseTuple(args, "OOOOO:coil_system", &coils, &aimo, &bo, &wo, &go))
        return NULL;
    if (!PyList_Check(coils) || PyList_GET_SIZE(coils) < 1 ||
        PyList_GET_SIZE(coils) > SOMAC_FIELD_MAX_COILS) {
        PyErr_Format(InputError, "coils: expected a list of 1..%d coils", SOMAC_FIELD_MAX_COILS);
        return NULL;
    }
    somac_coil c[SOMAC_FIELD_MAX_COILS];
    somac_coil_system_spec sp;
    memset(&sp, 0, sizeof sp);
    sp.n = (int)PyList_GET_SIZE(coils);
    for (int i = 0; i < sp.n; i++)
        if (coil_from(PyList_GET_ITEM(coils, i), &c[i]))
            return NULL;
    sp.coils = c;
    if (to_vec3(aimo, "aim", sp.aim) || to_double(bo, "strength", &sp.strength) ||
        to_double(wo, "gradient_weight", &sp.gradient_weight))
        return NULL;
    if (go != Py_None) {
        PyArrayObject *g = to_array(go, "gradient", 2, 2);
        if (!g)
            return NULL;
        if (PyArray_DIM(g, 0) != 3 || PyArray_DIM(g, 1) != 3) {
            Py_DECREF(g);
            return input_error("gradient: expected a %s matrix", "3 x 3");
        }
        memcpy(sp.gradient, PyArray_DATA(g), sizeof sp.gradient);
        Py_DECREF(g);
    }
    somac_source *s = NULL;
    char msg[MSGLEN];
    int st = somac_source_coil_system(&sp, &s, msg, sizeof msg);
    return source_wrap(st, s, msg, sp.n);
}

static int magnet_from(PyObject *args, somac_magnet *mg, int i0)
{
    PyObject *r = PyTuple_GET_ITEM(args, i0), *d = PyTuple_GET_ITEM(args, i0 + 1),
             *l = PyTuple_GET_ITEM(args, i0 + 2), *mo = PyTuple_GET_ITEM(args, i0 + 3);
    if (to_double(r, "remanence", &mg->remanence) || to_double(d, "diameter", &mg->diameter) ||
        to_double(l, "length", &mg->length))
        return -1;
    const char *model = to_cstr(mo, "model");
    if (!model)
        return -1;
    if (!strcmp(model, "cylinder"))
        mg->model = SOMAC_MAGNET_CYLINDER;
    else if (!strcmp(model, "dipole"))
        mg->model = SOMAC_MAGNET_DIPOLE;
    else
        return input_error("model: '%.20s' is not 'cylinder' or 'dipole'", model), -1;
    return 0;
}

static PyObject *f_magnet(PyObject *m, PyObject *args)
{
    (void)m;
    if (!PyTuple_Check(args) || PyTuple_GET_SIZE(args) != 6)
        return input_error("%s(remanence, diameter, length, model, centre, axis)", "_magnet");
    somac_magnet mg;
    double c[3], ax[3];
    if (magnet_from(args, &mg, 0) || to_vec3(PyTuple_GET_ITEM(args, 4), "centre", c) ||
        to_vec3(PyTuple_GET_ITEM(args, 5), "axis", ax))
        return NULL;
    somac_source *s = NULL;
    char msg[MSGLEN];
    int st = somac_source_magnet(&mg, c, ax, &s, msg, sizeof msg);
    return source_wrap(st, s, msg, 0);
}

static PyObject *f_epm(PyObject *m, PyObject *args)
{
    (void)m;
    if (!PyTuple_Check(args) || PyTuple_GET_SIZE(args) != 6)
        return input_error("%s(remanence, diameter, length, model, height, aim)", "_epm");
    somac_magnet mg;
    double h, aim[3];
    PyObject *ao = PyTuple_GET_ITEM(args, 5);
    if (magnet_from(args, &mg, 0) || to_double(PyTuple_GET_ITEM(args, 4), "height", &h) ||
        (ao != Py_None && to_vec3(ao, "aim", aim)))
        return NULL;
    somac_source *s = NULL;
    char msg[MSGLEN];
    int st = somac_source_epm(&mg, h, ao == Py_None ? NULL : aim, &s, msg, sizeof msg);
    return source_wrap(st, s, msg, 0);
}

/* Magnet fields: what = 0 axial, 1 side (mid-plane), 2 EPM height. */
static PyObject *magnet_scalar(PyObject *args, int what)
{
    if (!PyTuple_Check(args) || PyTuple_GET_SIZE(args) != 5)
        return input_error("%s(remanence, diameter, length, model, value)", "magnet field");
    somac_magnet mg;
    double x;
    if (magnet_from(args, &mg, 0) || to_double(PyTuple_GET_ITEM(args, 4), "value", &x))
        return NULL;
    if (!(mg.remanence > 0) || !(mg.diameter > 0) || !(mg.length > 0))
        return input_error("%s: remanence, diameter and length must be > 0", "magnet");
    if (what == 2) {
        double h;
        char msg[MSGLEN];
        int st = somac_epm_height(&mg, x, &h, msg, sizeof msg);
        if (st)
            return raise_status(st, msg);
        return PyFloat_FromDouble(h);
    }
    if (what == 0 && !(x > mg.length / 2))
        return input_error("d: must exceed %s", "length/2");
    if (what == 1 && !(x > mg.diameter / 2))
        return input_error("d: must exceed %s", "diameter/2");
    return PyFloat_FromDouble(what == 0 ? somac_magnet_axial_field(&mg, x)
                                        : somac_magnet_side_field(&mg, x));
}

static PyObject *f_axial(PyObject *m, PyObject *a) { (void)m; return magnet_scalar(a, 0); }
static PyObject *f_side(PyObject *m, PyObject *a) { (void)m; return magnet_scalar(a, 1); }
static PyObject *f_epm_height(PyObject *m, PyObject *a) { (void)m; return magnet_scalar(a, 2); }

/* Sum of freshly made sources: takes their C objects (they become empty). */
static PyObject *f_sum(PyObject *m, PyObject *arg)
{
    (void)m;
    if (!PyList_Check(arg) || PyList_GET_SIZE(arg) < 1 || PyList_GET_SIZE(arg) > 4096)
        return input_error("parts: expected a list of %s", "1..4096 sources");
    Py_ssize_t n = PyList_GET_SIZE(arg);
    for (Py_ssize_t i = 0; i < n; i++) {
        PyObject *o = PyList_GET_ITEM(arg, i);
        if (!PyObject_TypeCheck(o, &SourceType))
            return input_error("parts: %.60s is not a source", Py_TYPE(o)->tp_name);
        if (source_ok((SourceObject *)o))
            return NULL;
        for (Py_ssize_t j = 0; j < i; j++)
            if (PyList_GET_ITEM(arg, j) == o)
                return input_error("parts: %s", "the same source twice");
    }
    somac_source **parts = PyMem_Malloc((size_t)n * sizeof *parts);
    if (!parts)
        return PyErr_NoMemory();
    for (Py_ssize_t i = 0; i < n; i++)
        parts[i] = ((SourceObject *)PyList_GET_ITEM(arg, i))->s;
    somac_source *s = NULL;
    char msg[MSGLEN];
    int st = somac_source_sum(parts, (int)n, &s, msg, sizeof msg);
    PyMem_Free(parts);
    if (!st)
        for (Py_ssize_t i = 0; i < n; i++)
            ((SourceObject *)PyList_GET_ITEM(arg, i))->s = NULL;
    return source_wrap(st, s, msg, 0);
}

/* ------------------------------------------------------------------------ */
/* Springs, units and other module functions                                 */

static PyObject *f_spring(PyObject *m, PyObject *args, PyObject *kw)
{
    (void)m;
    static char *kwlist[] = {"wire", "outer", "coils", "E", "nu", "design", NULL};
    PyObject *wo, *oo, *co, *Eo = NULL, *nuo = NULL, *dso = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "OOO|OOO:spring", kwlist, &wo, &oo, &co, &Eo,
                                     &nuo, &dso))
        return NULL;
    somac_spring sp;
    somac_spring_default(&sp);
    if (to_double(wo, "wire", &sp.wire) || to_double(oo, "outer", &sp.outer) ||
        to_double(co, "coils", &sp.coils) || (Eo && to_double(Eo, "E", &sp.E)) ||
        (nuo && to_double(nuo, "nu", &sp.nu)))
        return NULL;
    somac_design d;
    if (dso != Py_None) {
        if (!PyObject_TypeCheck(dso, &DesignType))
            return input_error("design: expected a %s", "somac.Design");
        DesignObject *dd = (DesignObject *)dso;
        LOCK(dd);
        d = dd->d;
        UNLOCK(dd);
    }
    somac_spring_props p;
    char msg[MSGLEN];
    int st = somac_spring_eval(&sp, dso != Py_None ? &d : NULL, &p, msg, sizeof msg);
    if (st)
        return raise_status(st, msg);
    return Py_BuildValue("{s:d, s:d, s:d, s:d, s:d, s:d, s:d, s:d, s:d, s:d, s:O, s:O, s:O}",
                         "wire", sp.wire, "outer", sp.outer, "coils", sp.coils, "E", sp.E, "nu",
                         sp.nu, "D", p.D, "kb", p.kb, "kc", p.kc, "index", p.index,
                         "solid_height", p.solid, "fits", p.fits ? Py_True : Py_False,
                         "solid_ok", p.solid_ok ? Py_True : Py_False, "index_ok",
                         p.index_ok ? Py_True : Py_False);
}

static PyObject *f_spring_convert(PyObject *args, int to_kb)
{
    PyObject *a, *b, *c, *d;
    if (!PyArg_ParseTuple(args, "OOOO", &a, &b, &c, &d))
        return NULL;
    double k, D, E, nu;
    if (to_double(a, to_kb ? "kc" : "kb", &k) || to_double(b, "D", &D) || to_double(c, "E", &E) ||
        to_double(d, "nu", &nu))
        return NULL;
    if (!(k > 0) || !(D > 0) || !(E > 0) || !(nu > -1 && nu < 0.5))
        return input_error("%s: need k > 0, D > 0, E > 0, -1 < nu < 0.5", "spring");
    return PyFloat_FromDouble(to_kb ? somac_spring_kb_from_kc(k, D, E, nu)
                                    : somac_spring_kc_from_kb(k, D, E, nu));
}

static PyObject *f_kb_from_kc(PyObject *m, PyObject *a) { (void)m; return f_spring_convert(a, 1); }
static PyObject *f_kc_from_kb(PyObject *m, PyObject *a) { (void)m; return f_spring_convert(a, 0); }

static PyObject *f_ekb(PyObject *m, PyObject *args)
{
    (void)m;
    PyObject *a, *b;
    double ks, k;
    if (!PyArg_ParseTuple(args, "OO:spring_ekb", &a, &b))
        return NULL;
    if (to_double(a, "kb_star", &ks) || to_double(b, "kb", &k))
        return NULL;
    if (!(k > 0))
        return input_error("kb: must be %s", "> 0");
    return PyFloat_FromDouble(somac_spring_ekb(ks, k));
}

static PyObject *f_spring_measure(PyObject *m, PyObject *args)
{
    (void)m;
    PyObject *mo, *dlo, *go;
    if (!PyArg_ParseTuple(args, "OOO:spring_measure", &mo, &dlo, &go))
        return NULL;
    double mass, g;
    if (to_double(mo, "mass", &mass) || to_double(go, "g", &g))
        return NULL;
    PyArrayObject *dl = to_array(dlo, "dl", 1, 1);
    if (!dl)
        return NULL;
    if (PyArray_DIM(dl, 0) > 1000000) {
        Py_DECREF(dl);
        return input_error("dl: %s", "too many trials");
    }
    double kc, sd;
    char msg[MSGLEN];
    int st = somac_spring_measure(mass, g, PyArray_DATA(dl), (int)PyArray_DIM(dl, 0), &kc, &sd,
                                  msg, sizeof msg);
    Py_DECREF(dl);
    if (st)
        return raise_status(st, msg);
    return Py_BuildValue("(dd)", kc, sd);
}

static PyObject *f_read_catalog(PyObject *m, PyObject *arg)
{
    (void)m;
    PyObject *b = to_path(arg, "catalog");
    if (!b)
        return NULL;
    somac_catalogue_item *it = NULL;
    int n = 0, st;
    char msg[MSGLEN];
    Py_BEGIN_ALLOW_THREADS
    st = somac_catalogue_read(PyBytes_AS_STRING(b), &it, &n, msg, sizeof msg);
    Py_END_ALLOW_THREADS
    Py_DECREF(b);
    if (st)
        return raise_status(st, msg);
    npy_intp d1[1] = {n};
    static const char *names[] = {"wire", "outer", "coils", "E", "nu", "kc_measured", "kb", "kc"};
    PyObject *out = PyDict_New(), *ids = PyList_New(n), *stock = PyList_New(n),
             *line = PyList_New(n);
    PyObject *cols[8];
    int fail = !out || !ids || !stock || !line;
    for (int k = 0; k < 8; k++)
        fail |= !(cols[k] = PyArray_SimpleNew(1, d1, NPY_DOUBLE));
    for (int i = 0; !fail && i < n; i++) {
        double v[8] = {it[i].spring.wire, it[i].spring.outer, it[i].spring.coils, it[i].spring.E,
                       it[i].spring.nu, it[i].kc_measured, it[i].kb, it[i].kc};
        for (int k = 0; k < 8; k++)
            ((double *)PyArray_DATA((PyArrayObject *)cols[k]))[i] = v[k];
        PyObject *s = PyUnicode_DecodeUTF8(it[i].id, (Py_ssize_t)strlen(it[i].id), "replace");
        if (!s) {
            fail = 1;
            break;
        }
        PyList_SET_ITEM(ids, i, s);
        PyList_SET_ITEM(stock, i, PyLong_FromLong(it[i].stock));
        PyList_SET_ITEM(line, i, PyLong_FromLong(it[i].line));
    }
    somac_catalogue_free(it);
    for (int k = 0; k < 8; k++)
        if (!fail && PyDict_SetItemString(out, names[k], cols[k]))
            fail = 1;
    if (!fail)
        fail = PyDict_SetItemString(out, "id", ids) || PyDict_SetItemString(out, "stock", stock) ||
               PyDict_SetItemString(out, "line", line);
    for (int k = 0; k < 8; k++)
        Py_XDECREF(cols[k]);
    Py_XDECREF(ids);
    Py_XDECREF(stock);
    Py_XDECREF(line);
    if (fail) {
        Py_XDECREF(out);
        return PyErr_Occurred() ? NULL : PyErr_NoMemory();
    }
    return out;
}

/* A (FROM, TO, STEP) triple of finite numbers. */
static int to_range(PyObject *o, const char *name, double r[3])
{
    PyArrayObject *a = to_array(o, name, 1, 1);
    if (!a)
        return -1;
    int ok = PyArray_DIM(a, 0) == 3;
    if (ok)
        memcpy(r, PyArray_DATA(a), 3 * sizeof(double));
    Py_DECREF(a);
    if (!ok)
        input_error("%s: expected (from, to, step)", name);
    return ok ? 0 : -1;
}

/* The feasible springs of a grid, nearest a target k_b first (or by k_b). */
static PyObject *f_spring_search(PyObject *m, PyObject *args, PyObject *kw)
{
    (void)m;
    static char *kwlist[] = {"kb", "design", "wire", "outer", "coils", "E", "nu", NULL};
    PyObject *kbo, *dso, *wo = Py_None, *oo = Py_None, *co = Py_None, *Eo = NULL, *nuo = NULL;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "OO|OOOOO:_spring_search", kwlist, &kbo, &dso,
                                     &wo, &oo, &co, &Eo, &nuo))
        return NULL;
    double target;
    somac_spring sp;
    somac_spring_default(&sp);
    somac_spring_grid g;
    somac_spring_grid_default(&g);
    if (to_double(kbo, "kb", &target) || (Eo && to_double(Eo, "E", &sp.E)) ||
        (nuo && to_double(nuo, "nu", &sp.nu)) || (oo != Py_None && to_range(oo, "outer", g.outer)) ||
        (co != Py_None && to_range(co, "coils", g.coils)))
        return NULL;
    if (target < 0)
        return input_error("kb: must be %s", ">= 0 (0: the reachable range)");
    if (wo != Py_None) {
        PyArrayObject *w = to_array(wo, "wire", 1, 1);
        if (!w)
            return NULL;
        npy_intp n = PyArray_DIM(w, 0);
        if (n < 1 || n > SOMAC_SPRING_MAX_WIRES) {
            Py_DECREF(w);
            PyErr_Format(InputError, "wire: expected 1..%d diameters", SOMAC_SPRING_MAX_WIRES);
            return NULL;
        }
        memcpy(g.wire, PyArray_DATA(w), (size_t)n * sizeof(double));
        g.nwire = (int)n;
        Py_DECREF(w);
    }
    if (!PyObject_TypeCheck(dso, &DesignType))
        return input_error("design: expected a %s", "somac.Design");
    DesignObject *dd = (DesignObject *)dso;
    LOCK(dd);
    somac_design d = dd->d;
    UNLOCK(dd);
    somac_spring_candidate *cs = NULL;
    int nc = 0, st;
    char msg[MSGLEN];
    Py_BEGIN_ALLOW_THREADS
    st = somac_spring_search(&sp, &d, &g, target, &cs, &nc, msg, sizeof msg);
    Py_END_ALLOW_THREADS
    if (st)
        return raise_status(st, msg);
    static const char *names[] = {"wire", "outer", "coils", "E", "nu", "D", "kb", "kc", "index",
                                  "solid_height", "error"};
    static const char *flags[] = {"fits", "solid_ok", "index_ok"};
    npy_intp d1[1] = {nc};
    PyObject *out = PyDict_New();
    for (int k = 0; out && k < 11; k++) {
        PyObject *a = PyArray_SimpleNew(1, d1, NPY_DOUBLE);
        for (int i = 0; a && i < nc; i++) {
            const somac_spring_candidate *c = &cs[i];
            double v[11] = {c->spring.wire, c->spring.outer, c->spring.coils, c->spring.E,
                            c->spring.nu, c->props.D, c->props.kb, c->props.kc, c->props.index,
                            c->props.solid, c->error};
            ((double *)PyArray_DATA((PyArrayObject *)a))[i] = v[k];
        }
        if (dset(out, names[k], a))
            Py_CLEAR(out);
    }
    for (int k = 0; out && k < 3; k++) {
        PyObject *a = PyArray_SimpleNew(1, d1, NPY_BOOL);
        for (int i = 0; a && i < nc; i++) {
            const somac_spring_props *p = &cs[i].props;
            int v[3] = {p->fits, p->solid_ok, p->index_ok};
            ((npy_bool *)PyArray_DATA((PyArrayObject *)a))[i] = (npy_bool)(v[k] != 0);
        }
        if (dset(out, flags[k], a))
            Py_CLEAR(out);
    }
    somac_spring_candidates_free(cs);
    return out;
}

/* The design keys (somac_key_info), for the Python layer. */
static PyObject *f_keys(PyObject *m, PyObject *Py_UNUSED(ignored))
{
    (void)m;
    static const char *kinds[] = {"number", "length", "field", "angle", "stiffness", "mass",
                                  "modulus", "spring_rate", "pixel"};
    PyObject *out = PyDict_New();
    for (int i = 0; out && i < somac_key_count(); i++) {
        somac_key_info k;
        if (somac_key_info_of(i, &k))
            continue;
        char name[96];
        snprintf(name, sizeof name, "%s.%s", k.section, k.name);
        int q = (int)k.quantity;
        PyObject *e = Py_BuildValue("{s:s, s:s, s:d, s:d, s:d, s:O, s:O}", "kind",
                                    q >= 0 && q < 9 ? kinds[q] : "number", "unit", k.unit,
                                    "scale", k.scale, "lo", k.lo, "hi", k.hi, "hi_open",
                                    k.hi_open ? Py_True : Py_False, "real",
                                    k.real ? Py_True : Py_False);
        if (dset(out, name, e))
            Py_CLEAR(out);
    }
    return out;
}

static PyObject *f_parse_quantity(PyObject *m, PyObject *args)
{
    (void)m;
    PyObject *to, *ko;
    if (!PyArg_ParseTuple(args, "OO:parse_quantity", &to, &ko))
        return NULL;
    const char *text = to_cstr(to, "text"), *kind = text ? to_cstr(ko, "kind") : NULL;
    if (!kind)
        return NULL;
    static const char *kinds[] = {"number", "length", "field", "angle", "stiffness", "mass",
                                  "modulus", "spring_rate", "pixel"};
    int q = -1;
    for (int i = 0; i < 9; i++)
        if (!strcmp(kind, kinds[i]))
            q = i;
    if (q < 0)
        return input_error("kind: '%.30s' is not a quantity (length, field, angle, ...)", kind);
    double v;
    char msg[MSGLEN];
    int st = somac_parse_quantity(text, (somac_quantity)q, &v, msg, sizeof msg);
    if (st)
        return raise_status(st, msg);
    return PyFloat_FromDouble(v);
}

static PyObject *f_nonopt(PyObject *m, PyObject *arg)
{
    (void)m;
    PyArrayObject *k = to_array(arg, "kb", 1, 1);
    if (!k)
        return NULL;
    int N = (int)PyArray_DIM(k, 0);
    if (N < 2 || N > SOMAC_MAX_SEGMENTS) {
        Py_DECREF(k);
        return input_error("kb: needs 2..32 values (%s)", "one per segment");
    }
    double out[SOMAC_MAX_SEGMENTS];
    somac_nonoptimised_stiffness(N, PyArray_DATA(k), out);
    Py_DECREF(k);
    return arr1(out, N);
}

static PyObject *f_pivot_errors(PyObject *m, PyObject *arg)
{
    (void)m;
    PyArrayObject *p = to_array(arg, "pivots", 2, 2);
    if (!p)
        return NULL;
    if (PyArray_DIM(p, 0) < 2 || PyArray_DIM(p, 0) > 1000000 || PyArray_DIM(p, 1) != 2) {
        Py_DECREF(p);
        return input_error("pivots: expected n >= 2 points (y, z), %s", "shape (n, 2)");
    }
    double s, d;
    somac_pivot_errors((int)PyArray_DIM(p, 0), PyArray_DATA(p), &s, &d);
    Py_DECREF(p);
    return Py_BuildValue("{s:d, s:d}", "sigma", s, "dmax", d);
}

static PyObject *f_wrap_theta(PyObject *m, PyObject *arg)
{
    (void)m;
    double t;
    if (to_double(arg, "theta", &t))
        return NULL;
    return PyFloat_FromDouble(somac_wrap_theta(t));
}

static PyMethodDef module_methods[] = {
    {"_uniform", f_uniform, METH_O, "_uniform(strength)\n--\n\nUniform field source."},
    {"_coil", f_coil, METH_O, "_coil(spec: dict)\n--\n\nA fixed coil."},
    {"_coil_pair", f_coil_pair, METH_VARARGS,
     "_coil_pair(radius, separation, centre, strength)\n--\n\nThe model's coil pair."},
    {"_coil_system", f_coil_system, METH_VARARGS,
     "_coil_system(coils, aim, strength, gradient_weight, gradient)\n--\n\nA coil system."},
    {"_magnet", f_magnet, METH_VARARGS,
     "_magnet(remanence, diameter, length, model, centre, axis)\n--\n\nA fixed magnet."},
    {"_epm", f_epm, METH_VARARGS,
     "_epm(remanence, diameter, length, model, height, aim)\n--\n\nThe model's EPM."},
    {"_sum", f_sum, METH_O, "_sum(parts)\n--\n\nSum; takes the parts' C objects."},
    {"_axial_field", f_axial, METH_VARARGS, "Magnet |B| on its axis at distance d [T]."},
    {"_side_field", f_side, METH_VARARGS, "Magnet |B| on its mid-plane at distance d [T]."},
    {"_epm_height", f_epm_height, METH_VARARGS, "EPM height for |B| below it [m]."},
    {"coil_pair_current", f_coil_pair_current, METH_VARARGS,
     "coil_pair_current(radius, separation, strength)\n--\n\nCurrent [A per one-turn loop] "
     "of the coil pair giving |B(centre)| = strength [T]."},
    {"coil_pair_fit", f_coil_pair_fit, METH_VARARGS,
     "coil_pair_fit(radius, z, b)\n--\n\nFit a coil pair to an on-axis profile: dict of "
     "separation [m], current [A], rms [T]."},
    {"spring", (PyCFunction)(void (*)(void))f_spring, METH_VARARGS | METH_KEYWORDS,
     "spring(wire, outer, coils, E=200e9, nu=0.3, design=None)\n--\n\nWahl's formulas for a "
     "helical spring (SI): dict keyed as `somac spring stiffness --json`."},
    {"spring_kb_from_kc", f_kb_from_kc, METH_VARARGS,
     "spring_kb_from_kc(kc, D, E, nu)\n--\n\nk_b = E D^2 / (2 (2G + E)) k_c [N m/rad]."},
    {"spring_kc_from_kb", f_kc_from_kb, METH_VARARGS,
     "spring_kc_from_kb(kb, D, E, nu)\n--\n\nInverse of spring_kb_from_kc [N/m]."},
    {"spring_ekb", f_ekb, METH_VARARGS,
     "spring_ekb(kb_star, kb)\n--\n\nRelative error |k_b* - k_b| / k_b (Table II)."},
    {"_spring_measure", f_spring_measure, METH_VARARGS,
     "_spring_measure(mass, dl, g)\n--\n\n(k_c, sd) from hanging-mass trials."},
    {"read_catalog", f_read_catalog, METH_O,
     "read_catalog(path)\n--\n\nA spring catalogue as a dict of columns (SI): id, wire, "
     "outer, coils, E, nu, stock, kc_measured, kb, kc, line."},
    {"_spring_search", (PyCFunction)(void (*)(void))f_spring_search, METH_VARARGS | METH_KEYWORDS,
     "_spring_search(kb, design, wire=None, outer=None, coils=None, E=200e9, nu=0.3)\n--\n\n"
     "Low level: use somac.spring_search()."},
    {"_keys", f_keys, METH_NOARGS, "_keys()\n--\n\nThe design-key table (somac_key_info)."},
    {"parse_quantity", f_parse_quantity, METH_VARARGS,
     "parse_quantity(text, kind)\n--\n\n'40 mT' as kind 'field' -> 0.04: the library's unit "
     "parser (kinds: number, length, field, angle, stiffness, mass, modulus, spring_rate, "
     "pixel)."},
    {"nonoptimised_stiffness", f_nonopt, METH_O,
     "nonoptimised_stiffness(kb)\n--\n\nThe paper's non-optimised comparison "
     "[k1, k2, 2 kN, 2 kN, 4 kN, 4 kN] [N m/rad]."},
    {"pivot_errors", f_pivot_errors, METH_O,
     "pivot_errors(pivots)\n--\n\nsigma (eq. 14) and dmax (eq. 15) [m] of n >= 2 pivot "
     "positions, shape (n, 2)."},
    {"wrap_theta", f_wrap_theta, METH_O,
     "wrap_theta(theta)\n--\n\ntheta moved by whole turns into [-pi/2, 3pi/2)."},
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef module_def = {
    PyModuleDef_HEAD_INIT, "somac._somac",
    "The C extension of the somac package: libsomac's API for Python.  Use the package "
    "`somac`, which re-exports everything here.",
    -1, module_methods, NULL, NULL, NULL, NULL};

static PyObject *new_error(PyObject *m, const char *name, PyObject *bases, const char *doc)
{
    char full[64];
    snprintf(full, sizeof full, "somac.%s", name);
    PyObject *e = PyErr_NewExceptionWithDoc(full, doc, bases, NULL);
    if (e && PyModule_AddObjectRef(m, name, e) < 0)
        Py_CLEAR(e);
    return e;
}

PyMODINIT_FUNC PyInit__somac(void);
PyMODINIT_FUNC PyInit__somac(void)
{
    import_array();
    /* somac_create() switches GSL's error handler off, a process-wide
     * setting: do it once now, before any thread. */
    somac_design d;
    somac_design_default(&d);
    somac_free(somac_create(&d));

    PyTypeObject *types[] = {&DesignType, &StateType, &StiffnessType, &AdvanceType,
                             &EfficiencyType, &SourceType};
    for (size_t i = 0; i < sizeof types / sizeof types[0]; i++)
        if (PyType_Ready(types[i]) < 0)
            return NULL;
    PyObject *m = PyModule_Create(&module_def);
    if (!m)
        return NULL;
    Error = new_error(m, "Error", NULL, "Base class of every error somac raises.");
    if (!Error)
        goto fail;
    PyObject *b = PyTuple_Pack(2, Error, PyExc_ValueError);
    if (!b)
        goto fail;
    InputError = new_error(m, "InputError", b,
                           "Bad input (SOMAC_EINVAL): a value, key, file or argument.");
    Py_DECREF(b);
    DesignError = new_error(m, "DesignError", Error,
                            "A physically impossible design (SOMAC_EDESIGN), with the reason.");
    ConvergenceError = new_error(m, "ConvergenceError", Error,
                                 "The solver did not converge (SOMAC_ENOCONV).");
    if (!InputError || !DesignError || !ConvergenceError)
        goto fail;
    const char *names[] = {"Design", "State", "Stiffness", "Advance", "Efficiency", "Source"};
    for (size_t i = 0; i < sizeof types / sizeof types[0]; i++)
        if (PyModule_AddObjectRef(m, names[i], (PyObject *)types[i]) < 0)
            goto fail;
    if (PyModule_AddStringConstant(m, "LIBRARY_VERSION", SOMAC_VERSION) < 0 ||
        PyModule_AddIntConstant(m, "MAX_SEGMENTS", SOMAC_MAX_SEGMENTS) < 0 ||
        PyModule_AddObject(m, "MU0", PyFloat_FromDouble(SOMAC_MU0)) < 0)
        goto fail;
    return m;
fail:
    Py_DECREF(m);
    return NULL;
}
