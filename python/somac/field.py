"""Field sources (somac/field.h): B and its gradient at points, for a
commanded field direction theta.

World frame as in the model: x out of the bending plane, the catheter bends
in the y-z plane, a commanded direction is u(theta) = (0, -sin theta,
cos theta).  SI units (m, T, T/m, A, rad); every length, field and current
argument also takes text with a unit ("40 mT", "50 mm").

    import somac.field as F
    src = F.coil_pair(radius="50 mm", separation="50 mm", strength="40 mT")
    src.B([0, 0, 0.01], theta=somac.deg(30))       # (3,) [T]
    src.G(points)                                   # (n, 3, 3) [T/m]
    src.eval(points)    # dict of B, G, dB_dtheta, dB_dtip

Every gradient is analytic.  Evaluation releases the GIL and never writes to
the source, so threads may share one.  A point where the field is not
defined (on a wire, inside a winding or a magnet) raises somac.InputError
naming the point.
"""

import numpy as _np

from . import _somac
from ._somac import coil_pair_current as _coil_pair_current
from ._somac import coil_pair_fit as _coil_pair_fit

__all__ = ["Source", "uniform", "loop", "coil", "coil_pair", "coil_pair_current",
           "coil_pair_fit", "coil_system", "magnet", "epm", "epm_height",
           "magnet_axial_field", "magnet_side_field", "sum"]


def _q(value, kind):
    from . import quantity
    return quantity(value, kind)


def _vec(v, kind="length"):
    if isinstance(v, str):
        raise _somac.InputError("expected 3 coordinates, got a str")
    try:
        vals = list(v)
    except TypeError:
        raise _somac.InputError("expected 3 coordinates, got %s" % type(v).__name__) from None
    if len(vals) != 3:
        raise _somac.InputError("expected 3 coordinates, got %d" % len(vals))
    return [_q(x, kind) for x in vals]


class Source:
    """A field source.  Make one with the functions of somac.field.

    Attributes: ``name`` ("uniform", "coil", "coil pair", "coil system",
    "cylinder", "dipole", "epm", "sum"), ``tip_dependence`` ("none",
    "translates", "partly").
    """

    __slots__ = ("_c", "_make")

    def __init__(self, make):
        self._make = make          # rebuilds the C object (sums take ownership)
        self._c = make()

    @property
    def name(self):
        """The kind of source."""
        return self._c.name

    @property
    def tip_dependence(self):
        """How the source depends on the tip position passed to eval()."""
        return self._c.tip_dependence

    def B(self, p, theta=0.0, tip=None):
        """Field [T] at p [m]: shape (3,) for one point, (n, 3) for n points."""
        return self._c.eval(p, theta, tip, "B")

    def G(self, p, theta=0.0, tip=None):
        """Gradient G[i][j] = dB_i/dp_j [T/m]: (3, 3) or (n, 3, 3)."""
        return self._c.eval(p, theta, tip, "G")

    def eval(self, p, theta=0.0, tip=None):
        """Everything at p: dict of B, G, dB_dtheta [T/rad], dB_dtip [T/m]."""
        return self._c.eval(p, theta, tip, "all")

    def currents(self, theta):
        """Coil systems: dict of currents [A], residual [T], n_bound for theta."""
        return self._c.currents(theta)

    def __repr__(self):
        return "<somac.field.Source %s>" % self.name


def uniform(strength):
    """Uniform field B = strength u(theta), G = 0 (the paper's model)."""
    b = _q(strength, "field")
    return Source(lambda: _somac._uniform(b))


def _coil_dict(centre, axis, r_inner, r_outer, length, turns, current, n_radial, n_axial):
    return {"centre": _vec(centre), "axis": _vec(axis, "number"),
            "r_inner": _q(r_inner, "length"), "r_outer": _q(r_outer, "length"),
            "length": _q(length, "length"), "turns": _q(turns, "number"),
            "current": _q(current, "number"), "n_radial": int(n_radial),
            "n_axial": int(n_axial)}


def coil(centre, axis, r_inner, r_outer, length, turns, current, n_radial=0, n_axial=0):
    """A fixed coil: a filament loop (r_inner == r_outer, length 0) or a thick
    coil with a rectangular winding (Gauss-Legendre quadrature of loops,
    n_radial x n_axial nodes, 0: 6).  current [A] per turn."""
    spec = _coil_dict(centre, axis, r_inner, r_outer, length, turns, current,
                      n_radial, n_axial)
    return Source(lambda: _somac._coil(spec))


def loop(centre, axis, radius, current):
    """A filament loop of the given radius [m] and current [A]."""
    return coil(centre, axis, radius, radius, 0.0, 1.0, current)


def coil_pair(radius, separation, strength, centre=(0.0, 0.0, 0.0)):
    """The model's coil pair: two coaxial loops along u(theta), scaled so that
    |B(centre)| = strength; turning theta turns the pair about centre."""
    args = (_q(radius, "length"), _q(separation, "length"), _vec(centre),
            _q(strength, "field"))
    return Source(lambda: _somac._coil_pair(*args))


def coil_pair_current(radius, separation, strength):
    """Current [A per one-turn loop] of the coil pair giving |B(centre)| = strength."""
    return _coil_pair_current(_q(radius, "length"), _q(separation, "length"),
                              _q(strength, "field"))


def coil_pair_fit(radius, z, b):
    """Fit a coil pair of the given radius to an on-axis profile |B|(z).

    Returns a dict of separation [m], current [A] and rms residual [T]."""
    return _coil_pair_fit(_q(radius, "length"), z, b)


def coil_system(coils, aim, strength, gradient_weight=0.0, gradient=None):
    """A coil system: currents solved per theta by box-constrained least squares
    so that B(aim) = strength u(theta) (and G(aim) = gradient if
    gradient_weight > 0).  coils: a list of dicts with the arguments of
    coil() (current = the coil's bound [A])."""
    specs = []
    if isinstance(coils, (str, bytes)) or not hasattr(coils, "__iter__"):
        raise _somac.InputError("coils: expected a list of dicts")
    for c in coils:
        if not isinstance(c, dict):
            raise _somac.InputError("coils: expected dicts, got %s" % type(c).__name__)
        c = dict(c)
        c.setdefault("n_radial", 0)
        c.setdefault("n_axial", 0)
        if "radius" in c:
            r = c.pop("radius")
            c.setdefault("r_inner", r)
            c.setdefault("r_outer", r)
            c.setdefault("length", 0.0)
            c.setdefault("turns", 1.0)
        specs.append(_coil_dict(**c))
    args = (specs, _vec(aim), _q(strength, "field"), _q(gradient_weight, "length"),
            None if gradient is None else _np.asarray(gradient, dtype=float))
    return Source(lambda: _somac._coil_system(*args))


def _magnet_args(remanence, diameter, length, model):
    if model not in ("cylinder", "dipole"):
        raise _somac.InputError("model: %r is not 'cylinder' or 'dipole'" % (model,))
    return (_q(remanence, "field"), _q(diameter, "length"), _q(length, "length"), model)


def magnet(remanence, diameter, length, centre, axis, model="cylinder"):
    """A fixed axially magnetised cylinder magnet (model 'cylinder', exact, or
    'dipole') at centre, magnetised along axis."""
    args = _magnet_args(remanence, diameter, length, model) + (_vec(centre), _vec(axis, "number"))
    return Source(lambda: _somac._magnet(*args))


def epm(remanence, diameter, length, height=None, strength=None, aim=None, model="cylinder"):
    """The model's external permanent magnet: `height` above the bending plane
    over the aim point (None: it follows the tip), north = -u(theta).  Give
    height, or strength to solve for the height giving |B| = strength below it."""
    margs = _magnet_args(remanence, diameter, length, model)
    if (height is None) == (strength is None):
        raise _somac.InputError("epm: give exactly one of height and strength")
    h = _q(height, "length") if height is not None else \
        _somac._epm_height(*margs, _q(strength, "field"))
    a = None if aim is None else _vec(aim)
    return Source(lambda: _somac._epm(*margs, h, a))


def epm_height(remanence, diameter, length, strength, model="cylinder"):
    """The EPM height [m] at which |B| straight below it equals strength."""
    return _somac._epm_height(*_magnet_args(remanence, diameter, length, model),
                              _q(strength, "field"))


def magnet_axial_field(remanence, diameter, length, d, model="cylinder"):
    """|B| [T] on a magnet's axis at distance d [m] from its centre."""
    return _somac._axial_field(*_magnet_args(remanence, diameter, length, model),
                               _q(d, "length"))


def magnet_side_field(remanence, diameter, length, d, model="cylinder"):
    """|B| [T] on a magnet's mid-plane at distance d [m] from its axis."""
    return _somac._side_field(*_magnet_args(remanence, diameter, length, model),
                              _q(d, "length"))


def sum(*parts):  # noqa: A001 (the library's name)
    """Superposition of sources (the parts stay usable on their own)."""
    if len(parts) == 1 and not isinstance(parts[0], Source):
        parts = tuple(parts[0])
    for p in parts:
        if not isinstance(p, Source):
            raise _somac.InputError("sum: %s is not a somac.field.Source" % type(p).__name__)
    makers = [p._make for p in parts]
    return Source(lambda: _somac._sum([m() for m in makers]))
