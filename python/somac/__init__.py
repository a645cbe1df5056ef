"""somac: multi-segment magnetically actuated catheters (Tan et al., SO-MAC).

Python bindings of libsomac (a C extension, ``somac._somac``, with this thin
pure-Python layer on top).  Everything is in SI units (m, T, rad, N m/rad);
text with a unit ("35 mT", "2 mm", "130 deg") is accepted wherever a design
value is set.  Results carry the names of the CLI's ``--json`` keys and hold
NumPy arrays.

Quick start::

    import somac
    d = somac.Design()                     # the paper's SO-MAC
    print(d.stiffness())                   # Table I
    a = d.advance(somac.deg(130))          # steering-pivot advancement
    a.sigma, a.dmax                        # eqs. (14), (15) [m]
    d.set("field.strength", "35 mT")
    s = d.shape(somac.deg(120), free=3)    # forward shape (Fig. 7)
    sw = d.sweep("field.strength=35mT:45mT:1mT")
    sw["columns"]["sigma"]                 # one array per CSV column

Errors are exceptions carrying the library's one-line message:
``somac.InputError`` (bad value, key, file or argument; also a ValueError),
``somac.DesignError`` (a physically impossible design),
``somac.ConvergenceError`` (the solver did not converge); all derive from
``somac.Error``.

Threads: every computation releases the GIL.  One Design may be used from
several threads (its calls are serialised by a lock); separate designs run
in parallel.  Sweeps run on the library's OpenMP threads.

Modules: ``somac.field`` (field sources: B and its gradient at points),
``somac.plot`` (matplotlib figures: shapes, Fig. 5, Fig. 7; optional).
"""

import math as _math
import numbers as _numbers

import numpy as _np

from . import _somac
from ._somac import (
    Error, InputError, DesignError, ConvergenceError,
    State, Stiffness, Advance, Efficiency,
    LIBRARY_VERSION, MAX_SEGMENTS, MU0,
    parse_quantity, nonoptimised_stiffness, pivot_errors, wrap_theta,
    spring_kb_from_kc, spring_kc_from_kb, spring_ekb, read_catalog,
)

__version__ = LIBRARY_VERSION

__all__ = [
    "Design", "Error", "InputError", "DesignError", "ConvergenceError",
    "State", "Stiffness", "Advance", "Efficiency",
    "deg", "quantity", "parse_quantity", "nonoptimised_stiffness", "pivot_errors",
    "wrap_theta", "spring", "spring_kb_from_kc", "spring_kc_from_kb", "spring_ekb",
    "spring_measure", "spring_search", "read_catalog", "field", "plot", "KEYS",
    "LIBRARY_VERSION", "MAX_SEGMENTS", "MU0",
]

#: Every design key: its kind of quantity, display unit, valid range [SI]
#: (lo, hi] (or open at hi), and whether a sweep can vary it (the library's
#: key table; README, "Design files").
KEYS = _somac._keys()

#: The American spelling, as the CLI still accepts --nonoptimized.
nonoptimized_stiffness = nonoptimised_stiffness


def deg(x):
    """Degrees to radians (scalars or arrays): ``deg(130)`` -> 2.2689..."""
    return _np.deg2rad(x) if _np.ndim(x) else _math.radians(x)


def quantity(value, kind):
    """A value in SI: a number as is, a str with a unit parsed by the library.

    ``quantity("35 mT", "field")`` -> 0.035; ``quantity(0.035, "field")`` ->
    0.035.  kind is one of number, length, field, angle, stiffness, mass,
    modulus, spring_rate, pixel.  Raises InputError for bad text or a
    non-finite number.
    """
    if isinstance(value, str):
        return parse_quantity(value, kind)
    if isinstance(value, bool) or not isinstance(value, _numbers.Real):
        raise InputError("%s: expected a number or a str with a unit, got %s"
                         % (kind, type(value).__name__))
    v = float(value)
    if not _math.isfinite(v):
        raise InputError("%s: %r is not finite" % (kind, value))
    return v


def _key(name):
    """'field_strength' or 'field.strength' -> 'field.strength'."""
    if "." in name:
        return name
    section, _, rest = name.partition("_")
    return section + "." + rest if rest else name


def _num(value, kind):
    """Text for a range end: a str as given, a number as its exact repr (SI)."""
    if isinstance(value, str):
        return value.strip()
    return repr(quantity(value, kind))


def _axis(key, spec):
    if isinstance(spec, str):
        return "%s=%s" % (key, spec)
    try:
        lo, hi, step = spec
    except (TypeError, ValueError):
        raise InputError("%s: expected (from, to, step) or 'FROM:TO:STEP'" % key) from None
    kind = KEYS[key]["kind"] if key in KEYS else "number"
    return "%s=%s:%s:%s" % (key, _num(lo, kind), _num(hi, kind), _num(step, kind))


class Design(_somac.Design):
    """A catheter design and its solver context.

    ``Design()`` is the paper's SO-MAC (1.42 T, 1.5 mm x 2 mm magnets,
    r_d = 2 mm, alpha_d = 90 deg, N = 6, 40 mT, beta = 20 deg, d_p = 80 mm).
    ``Design("design.ini")`` reads an INI design file.  Keyword arguments set
    design keys, with a unit as text or as an SI number; the first underscore
    separates section and key::

        Design(field_strength="35 mT", lumen_distance=0.1, spring_segments=5)

    Methods (all SI): ``set(key, value)``, ``get(key)``, ``stiffness()``
    (Table I), ``kb()``, ``advance(gamma)`` (scalar or array),
    ``shape(theta, free)``, ``efficiency(gamma)``, ``sweep(vary, gamma)``,
    ``select_springs(catalog)``, ``validate(measurements)``,
    ``nonoptimised()``, ``reproduce()``, ``residual(theta, alpha)``,
    ``state(theta, alpha)``, ``centreline(state)``, ``set_solver(...)``.
    """

    centreline = _somac.Design.centerline  # the library's spelling

    def __init__(self, path=None, **keys):
        super().__init__(path)
        for name, value in keys.items():
            self.set(_key(name), value)

    def __reduce__(self):
        keys = {k: self.get(k) for k in KEYS if self.get(k) is not None}
        return (_rebuild, (type(self), keys))

    def to_dict(self):
        """Every design key and its value in SI (spring.stiffness None: recursive)."""
        return {k: self.get(k) for k in KEYS}

    def with_stiffness(self, kb):
        """A copy of this design with the explicit stiffnesses kb [N m/rad]."""
        d = self.copy()
        d.set("spring.stiffness", kb)
        return d

    def nonoptimised(self):
        """A copy with the paper's non-optimised comparison stiffness
        [k1, k2, 2 kN, 2 kN, 4 kN, 4 kN] (Fig. 6 g-i)."""
        return self.with_stiffness(nonoptimised_stiffness(self.kb()))

    nonoptimized = nonoptimised

    def shape(self, theta, free=None):
        """Forward shape for field direction theta [rad] with `free` segments.

        Reached by turning the field from 0 to theta (continuation; the library
        has no warm start).  theta may be an array: a list of State.  Raises
        ConvergenceError when no stable state exists on the path.
        """
        if _np.ndim(theta):
            return [super(Design, self).shape(t, free) for t in _array1(theta, "theta")]
        return super().shape(theta, free)

    def efficiency(self, gamma):
        """Bending and propulsion efficiency (Section IV-C) toward gamma [rad].

        A scalar gives a somac.Efficiency, an array a list of them.
        """
        if _np.ndim(gamma):
            return [super(Design, self).efficiency(g) for g in _array1(gamma, "gamma")]
        return super().efficiency(gamma)

    def sweep(self, vary, gamma="0:180deg:10deg", threads=0):
        """Sensitivity sweep of one or two design keys over gamma (Section IV-B).

        vary: "field.strength=35mT:45mT:1mT", a list of up to two such
        strings, or a dict {key: (from, to, step)} with SI numbers or text
        with units.  gamma: "FROM:TO:STEP" or (from, to, step) [rad].
        threads: 0 for the library's default (all cores from 1000 cases).
        The base design's k_b are held fixed (as in the paper).

        Returns a dict with the keys of ``somac sweep --json`` (status, axes,
        kb), ncases, and ``columns``: one array per CSV column (the swept
        keys, gamma, sigma, dmax, shape_error [SI]; NaN where a case has no
        numbers) and status (a list of str).  Cases are ordered with gamma
        fastest.
        """
        if isinstance(vary, str):
            axes = [vary]
        elif isinstance(vary, dict):
            axes = [_axis(k, v) for k, v in vary.items()]
        else:
            axes = list(vary)
        if not isinstance(gamma, str):
            gamma = _axis("gamma", gamma).partition("=")[2]
        return self._sweep(axes, gamma, threads)


def _array1(x, name):
    """A 1-D sequence of numbers as a list of floats (InputError otherwise)."""
    try:
        a = _np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise InputError("%s: expected numbers" % name) from None
    if a.ndim != 1:
        raise InputError("%s: expected a scalar or a 1-D array, got shape %s"
                         % (name, a.shape))
    return a.tolist()


def _rebuild(cls, keys):
    d = cls()
    for k, v in keys.items():
        d.set(k, v)
    return d


def spring(wire, outer, coils, E=200e9, nu=0.3, design=None):
    """A helical spring by Wahl's formulas (Section V), checked against design.

    wire, outer [m] or text ("0.1 mm"), coils, E [Pa] or "200 GPa", nu.
    Returns a dict keyed as ``somac spring stiffness --json``: wire, outer,
    coils, E, nu, D, kb [N m/rad], kc [N/m], index, solid_height, fits,
    solid_ok, index_ok.
    """
    return _somac.spring(quantity(wire, "length"), quantity(outer, "length"),
                         quantity(coils, "number"), quantity(E, "modulus"),
                         quantity(nu, "number"), design)


def spring_search(kb=0.0, design=None, wire=None, outer=None, coils=None, E=200e9, nu=0.3):
    """The feasible springs of a grid for design (default: the SO-MAC).

    kb [N m/rad] > 0: sorted nearest that k_b first (column ``error``, the
    relative error); kb = 0: sorted by k_b, so the first and last rows bound
    the reachable range.  Grid (default the paper's): wire, a list of wire
    diameters; outer and coils, (from, to, step); lengths in m or text.
    Returns a dict of arrays: wire, outer, coils, E, nu, D, kb, kc, index,
    solid_height, error, fits, solid_ok, index_ok.
    """
    def rng(r, kind):
        return None if r is None else [quantity(x, kind) for x in r]
    return _somac._spring_search(
        quantity(kb, "stiffness"), design if design is not None else Design(),
        rng(wire, "length"), rng(outer, "length"), rng(coils, "number"),
        quantity(E, "modulus"), quantity(nu, "number"))


def spring_measure(mass, dl, g=9.80665):
    """Measured compression stiffness k_c = m g / mean(dl) and its sample sd.

    mass [kg] or "5 g"; dl: the length changes [m] (or texts "0.5 mm").
    Returns (kc, kc_sd) [N/m].
    """
    m = quantity(mass, "mass")
    if isinstance(dl, (str, bytes)):
        raise InputError("dl: expected a sequence of length changes")
    d = [quantity(x, "length") for x in dl] if not isinstance(dl, _np.ndarray) else dl
    return _somac._spring_measure(m, d, quantity(g, "number"))


from . import field  # noqa: E402  (needs the names above)

try:  # plotting is optional (matplotlib)
    from . import plot  # noqa: E402
except ImportError:  # pragma: no cover
    plot = None
