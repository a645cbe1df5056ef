"""Plotting helpers (matplotlib, imported only when a function is called).

    import somac, somac.plot
    d = somac.Design()
    somac.plot.fig5(d).savefig("fig5.png")          # pivot errors over gamma
    somac.plot.fig7(d).savefig("fig7.png")          # forward shapes per length
    somac.plot.shape(d.shape(somac.deg(120), 3), design=d)

Axes are in mm and degrees (the paper's figures); the data stay SI.  Every
function takes an optional matplotlib Axes (`ax`) and returns the Axes (or
the Figure for the fig* helpers).  With no display, select the Agg backend
(MPLBACKEND=Agg) before importing matplotlib.
"""

import numpy as _np

__all__ = ["shape", "advance", "pivot_errors", "fig5", "fig7"]


def _plt():
    import matplotlib.pyplot as plt
    return plt


def _axes(ax):
    if ax is None:
        _, ax = _plt().subplots()
    return ax


def shape(state, design=None, ax=None, label=None, color=None, per_spring=16):
    """Draw one state: the centreline (with `design`, springs as arcs) or the
    polyline through the magnet centres, and the magnets as squares.
    Returns the Axes."""
    ax = _axes(ax)
    mags = _np.asarray(state.magnets) * 1e3
    if design is not None:
        line = design.centerline(state, per_spring) * 1e3
    else:
        line = mags
    (h,) = ax.plot(line[:, 0], line[:, 1], "-", color=color, label=label, lw=1.5)
    ax.plot(mags[:, 0], mags[:, 1], "s", color=h.get_color(), ms=4)
    ax.set_xlabel("y [mm]")
    ax.set_ylabel("z [mm]")
    ax.set_aspect("equal", adjustable="datalim")
    return ax


def advance(adv, design=None, ax=None):
    """Draw every state t = 2..N of an advancement and its pivots (Fig. 9)."""
    ax = _axes(ax)
    for st in adv.states:
        shape(st, design, ax, label="t = %d" % st.free)
    piv = _np.asarray(adv.pivot) * 1e3
    ax.plot(piv[:, 0], piv[:, 1], "ks", mfc="none", ms=9, label="pivot")
    ax.set_title("advancement toward gamma = %.0f deg" % _np.rad2deg(adv.gamma))
    ax.legend(fontsize="small")
    return ax


def pivot_errors(result, ax=None):
    """sigma_gamma and d_gamma,max [mm] over gamma [deg] (the paper's Fig. 5).

    result: the dict of ``design.advance(gammas)`` (an array of gamma) or a
    list of somac.Advance."""
    ax = _axes(ax)
    if isinstance(result, dict):
        g, s, d = result["gamma"], result["sigma"], result["dmax"]
    else:
        g = _np.array([a.gamma for a in result])
        s = _np.array([a.sigma for a in result])
        d = _np.array([a.dmax for a in result])
    g = _np.rad2deg(g)
    ax.plot(g, _np.asarray(s) * 1e3, "o-", label=r"$\sigma_\gamma$")
    ax.plot(g, _np.asarray(d) * 1e3, "s-", label=r"$d_{\gamma,\max}$")
    ax.set_xlabel(r"$\gamma$ [deg]")
    ax.set_ylabel("pivot error [mm]")
    ax.grid(True, alpha=0.3)
    ax.legend()
    return ax


def fig5(design, gamma=None):
    """Fig. 5: pivot errors of the design for gamma = 0..180 deg (10 deg steps
    unless gamma [rad] is given).  Returns the Figure."""
    if gamma is None:
        gamma = _np.deg2rad(_np.arange(0.0, 181.0, 10.0))
    fig, ax = _plt().subplots(figsize=(6, 4))
    pivot_errors(design.advance(_np.asarray(gamma, dtype=float)), ax)
    ax.set_title("Steering-pivot errors (Fig. 5)")
    fig.tight_layout()
    return fig


def fig7(design, theta=None):
    """Fig. 7: forward shapes for t = 2..N free segments (one panel each) at
    field directions theta (default 30..180 deg in 30 deg steps).  A state
    that does not converge is left out.  Returns the Figure."""
    from . import Error
    if theta is None:
        theta = _np.deg2rad(_np.arange(30.0, 181.0, 30.0))
    N = design.get("spring.segments")
    cols = min(3, N - 1)
    rows = -(-(N - 1) // cols)
    fig, axs = _plt().subplots(rows, cols, figsize=(4 * cols, 4 * rows), squeeze=False)
    for k, t in enumerate(range(2, N + 1)):
        ax = axs[k // cols][k % cols]
        for th in theta:
            try:
                st = design.shape(float(th), t)
            except Error:
                continue
            shape(st, design, ax, label="%.0f deg" % _np.rad2deg(th))
        ax.set_title("t = %d" % t)
        ax.legend(fontsize="x-small")
    for k in range(N - 1, rows * cols):
        axs[k // cols][k % cols].set_visible(False)
    fig.suptitle("Forward shapes (Fig. 7)")
    fig.tight_layout()
    return fig
