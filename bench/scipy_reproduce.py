#!/usr/bin/python3
"""The computation of `somac reproduce --no-figures`, written independently in
Python + NumPy + SciPy (the reference for issue 15's speed target).

    /usr/bin/python3 bench/scipy_reproduce.py [OUTDIR] [--quiet]

The paper (Tan et al., "Stiffness Optimization for Concentrated Bending in
Magnetically Actuated Catheters") and /work/shared/MODEL.md's conventions,
from the formulas, not from somac's code: point-dipole field and force (eqs.
4-7), the constant-length arcs (eqs. 1-3), the equilibria (eq. 8), the
recursive stiffness design (Section III-C, eqs. 10-12), the steering-pivot
advancement (eq. 13) and its pivot errors (eqs. 14-15), the |B| and d_p
sweeps with the shape error, the bending and propulsion efficiencies against
the non-optimised stiffness, and the forward shapes of Fig. 7 reached by
turning the field from 0.  Every square system is solved with
scipy.optimize.fsolve (MINPACK hybrd, finite-difference Jacobian) at
xtol = 1e-13, from the paper's start values.  Not included: somac's gradient
study in the coil-pair and EPM fields (beyond the paper); the bench times
somac with and without it.

Writes table1.csv, fig5_pivot_errors.csv, fig6_field_sweep.csv,
fig6_distance_sweep.csv, fig6_efficiency.csv, fig7_shapes.csv into OUTDIR
(default: a temporary directory) and prints Table I (full precision) and the
maxima.
"""

import math
import os
import sys
import tempfile

import numpy as np
from scipy.optimize import fsolve

MU0 = 4e-7 * math.pi
XTOL = 1e-13
DELTA = 1e-4  # the paper's small start angle [rad]


class Design:
    """The paper's SO-MAC (SI units)."""

    def __init__(self, field=0.040, lumen_distance=0.080):
        self.Br = 1.42
        self.dm = 1.5e-3
        self.lm = 2e-3
        self.rd = 2e-3
        self.alpha_d = math.pi / 2
        self.N = 6
        self.B = field
        self.beta = math.radians(20.0)
        self.dp = lumen_distance
        self.ls = self.rd * self.alpha_d
        self.h = self.lm / 2
        V = math.pi * (self.dm / 2) ** 2 * self.lm
        self.m = self.Br * V / MU0  # |m| [A m^2]

    # --- geometry (eqs. 1-3), vectorised over the springs ---
    def offset(self, a):
        """Centres of magnets n in the frames of magnets n+1: (t, 2) array of
        (y, z) for bending angles a (t,)."""
        a = np.asarray(a, dtype=float)
        small = np.abs(a) < 1e-6
        safe = np.where(small, 1.0, a)
        f1 = np.where(small, a / 2 - a ** 3 / 24, (1 - np.cos(a)) / safe)
        f2 = np.where(small, 1 - a * a / 6, np.sin(a) / safe)
        return np.stack([-self.ls * f1 - self.h * np.sin(a),
                         self.h * (1 + np.cos(a)) + self.ls * f2], axis=-1)

    def chain(self, alpha):
        """World orientations phi_i and centres p_i of magnets 1..t+1
        (magnet t+1 clamped at the origin along +z)."""
        alpha = np.asarray(alpha, dtype=float)
        t = len(alpha)
        phi = np.zeros(t + 1)
        phi[:t] = np.cumsum(alpha[::-1])[::-1]  # phi_i = alpha_i + ... + alpha_t
        r = self.offset(alpha)
        c, s = np.cos(phi[1:]), np.sin(phi[1:])  # the frame of magnet i+1
        step = np.stack([c * r[:, 0] - s * r[:, 1], s * r[:, 0] + c * r[:, 1]], axis=-1)
        pos = np.zeros((t + 1, 2))
        pos[:t] = np.cumsum(step[::-1], axis=0)[::-1]
        return phi, pos

    # --- magnetics (eqs. 4-7): magnet n in the field of magnet n+1 ---
    def interaction(self, a):
        """t_in + t_eq on springs with bending angles a (x-components), from
        the point-dipole field and force of magnet n+1 on magnet n."""
        a = np.asarray(a, dtype=float)
        r = self.offset(a)
        rho = np.hypot(r[:, 0], r[:, 1])
        u = r / rho[:, None]
        m1 = np.array([0.0, self.m])                                   # magnet n+1
        z = np.stack([-np.sin(a), np.cos(a)], axis=-1)                 # z_n
        m2 = self.m * z                                                # magnet n
        m1u, m2u, m12 = u @ m1, np.sum(m2 * u, axis=1), m2 @ m1
        B = MU0 / (4 * np.pi * rho ** 3)[:, None] * (3 * m1u[:, None] * u - m1)
        t_in = m2[:, 0] * B[:, 1] - m2[:, 1] * B[:, 0]
        f = 3 * MU0 / (4 * np.pi * rho ** 4)[:, None] * (
            m1u[:, None] * m2 + m2u[:, None] * m1 + m12[:, None] * u
            - 5 * (m1u * m2u)[:, None] * u)
        t_eq = self.h * (z[:, 0] * f[:, 1] - z[:, 1] * f[:, 0])
        return t_in + t_eq

    def torques(self, theta, alpha):
        """T_n of eq. (8), n = 1..t, and the chain."""
        alpha = np.asarray(alpha, dtype=float)
        phi, pos = self.chain(alpha)
        T = np.cumsum(self.m * self.B * np.sin(theta - phi[:-1])) + self.interaction(alpha)
        return T, phi, pos

    def aim(self, phi, pos, target):
        """z_1 toward p_t: phi_1 minus the direction of p_t - p_1, wrapped."""
        w = target - pos[0]
        d = phi[0] - math.atan2(-w[0], w[1])
        return math.remainder(d, 2 * math.pi)

    def ahead(self, phi, pos):
        return pos[0] + self.dp * np.array([-math.sin(phi[0]), math.cos(phi[0])])


def solve(fun, x0):
    x, info, ier, msg = fsolve(fun, x0, xtol=XTOL, full_output=True)
    if ier != 1 and np.max(np.abs(info["fvec"])) > 1e-9:
        raise RuntimeError(msg)
    return x


def stiffness_design(d):
    """Table I: k_b,1..N and the design states (theta, alpha)."""
    ad = d.alpha_d
    theta = 2 * ad + d.beta
    alpha = np.array([ad, ad])
    T, phi, pos = d.torques(theta, alpha)
    kb = [abs(T[0]) / ad, abs(T[1]) / ad]
    target = d.ahead(phi, pos)
    steps = [(theta, alpha)]
    for n in range(3, d.N + 1):
        k = np.array(kb)

        def F(x):
            a = np.append(x[1:], ad)
            T, phi, pos = d.torques(x[0], a)
            return np.append(T[:n - 1] / k - a[:n - 1], d.aim(phi, pos, target))

        pth, pa = steps[-1]
        x0 = [pth, pa[0] / 2, pa[0] / 2] if n == 3 else [pth, DELTA] + list(pa[:n - 2])
        x = solve(F, np.array(x0))
        a = np.append(x[1:], ad)
        T, _, _ = d.torques(x[0], a)
        kb.append(abs(T[n - 1]) / ad)
        steps.append((x[0], a))
    return np.array(kb), steps


def advance(d, kb, gamma):
    """States t = 2..N toward gamma (eq. 13): list of (theta, alpha, pos)."""
    gmax = 2 * d.alpha_d
    states = []

    def F2(x):
        T, _, _ = d.torques(x[0], x[1:])
        return np.append(T / kb[:2] - x[1:], x[1] + x[2] - gamma)

    x = solve(F2, np.array([gamma + d.beta * gamma / gmax, gamma / 2, gamma / 2]))
    _, phi, pos = d.torques(x[0], x[1:])
    target = d.ahead(phi, pos)
    states.append((x[0], x[1:], pos))
    for t in range(3, d.N + 1):
        k = kb[:t]

        def F(x):
            T, phi, pos = d.torques(x[0], x[1:])
            return np.append(T / k - x[1:], d.aim(phi, pos, target))

        pth, pa, _ = states[-1]
        x = solve(F, np.array([pth, DELTA] + list(pa)))
        _, _, pos = d.torques(x[0], x[1:])
        states.append((x[0], x[1:], pos))
    return states


def pivot_errors(states):
    p = np.array([pos[len(a) - 1] for _, a, pos in states])  # magnet t of state t
    sigma = math.sqrt(np.mean(np.sum((p - p.mean(axis=0)) ** 2, axis=1)))
    dmax = max(np.linalg.norm(p[i] - p[j]) for i in range(len(p)) for j in range(i + 1, len(p)))
    return sigma, dmax


def shape_error(states, ref):
    return np.mean([math.sqrt(np.mean(np.sum((a[2] - b[2]) ** 2, axis=1)))
                    for a, b in zip(states, ref)])


def efficiency(d, states, gamma):
    bend = [(a[-1] + a[-2]) / a.sum() if a.sum() > 1e-12 else np.nan for _, a, _ in states]
    u = np.array([-math.sin(gamma), math.cos(gamma)])
    prop = [(states[i + 1][2][0] - states[i][2][0]) @ u / (d.ls + d.lm)
            for i in range(len(states) - 1)]
    return np.mean(bend), np.std(bend, ddof=1), np.mean(prop), np.std(prop, ddof=1)


def forward_shape(d, kb, theta_end, t):
    """The equilibrium reached by turning the field from 0 to theta_end."""
    k = kb[:t]
    x = np.zeros(t)
    th, step = 0.0, math.radians(5)
    while th < theta_end - 1e-12:
        nxt = min(theta_end, th + step)
        xn, info, ier, _ = fsolve(lambda a: d.torques(nxt, a)[0] / k - a, x, xtol=XTOL,
                                  full_output=True)
        if ier != 1 or np.max(np.abs(xn - x)) > 0.2:  # lost the branch: smaller step
            step /= 4
            if step < 1e-6:
                raise RuntimeError("forward shape: the branch ends")
            continue
        x, th, step = xn, nxt, min(2 * step, math.radians(5))
    return x


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    quiet = "--quiet" in sys.argv
    out = args[0] if args else tempfile.mkdtemp(prefix="scipy_reproduce_")
    os.makedirs(out, exist_ok=True)
    d = Design()
    kb, steps = stiffness_design(d)
    gammas = np.radians(np.arange(0, 181, 10))
    # Fig. 5 and the efficiencies, optimised and not
    adv = [advance(d, kb, g) for g in gammas]
    piv = np.array([pivot_errors(s) for s in adv])
    eff = np.array([efficiency(d, s, g) for s, g in zip(adv, gammas)])
    kb_non = np.array([kb[0], kb[1], 2 * kb[5], 2 * kb[5], 4 * kb[5], 4 * kb[5]])
    eff_non = []
    for g in gammas:
        try:
            eff_non.append(efficiency(d, advance(d, kb_non, g), g))
        except RuntimeError:
            eff_non.append((np.nan,) * 4)
    eff_non = np.array(eff_non)
    # Fig. 6: |B| and d_p sweeps with the stiffness held fixed
    sweeps = {}
    for name, values in (("field", np.linspace(0.035, 0.045, 11)),
                         ("distance", np.linspace(0.040, 0.140, 11))):
        rows = []
        for v in values:
            dv = Design(field=v) if name == "field" else Design(lumen_distance=v)
            for g, ref in zip(gammas, adv):
                s = advance(dv, kb, g)
                rows.append((v * 1e3, math.degrees(g), *(1e3 * np.array(pivot_errors(s))),
                             1e3 * shape_error(s, ref)))
        sweeps[name] = np.array(rows)
    # Fig. 7: forward shapes
    shapes = []
    for t in range(2, d.N + 1):
        for th in np.radians(np.arange(30, 181, 30)):
            a = forward_shape(d, kb, th, t)
            shapes.append([t, math.degrees(th)] + list(np.degrees(a)) + [np.nan] * (d.N - t))
    shapes = np.array(shapes)

    np.savetxt(os.path.join(out, "table1.csv"), np.column_stack([np.arange(1, d.N + 1), kb]),
               delimiter=",", header="n,kb [N m/rad]", comments="", fmt="%.17g")
    np.savetxt(os.path.join(out, "fig5_pivot_errors.csv"),
               np.column_stack([np.degrees(gammas), 1e3 * piv]), delimiter=",",
               header="gamma [deg],sigma [mm],dmax [mm]", comments="", fmt="%.17g")
    for name, rows in sweeps.items():
        np.savetxt(os.path.join(out, "fig6_%s_sweep.csv" % name), rows, delimiter=",",
                   header="%s,gamma [deg],sigma [mm],dmax [mm],shape_error [mm]"
                   % ("field.strength [mT]" if name == "field" else "lumen.distance [mm]"),
                   comments="", fmt="%.17g")
    np.savetxt(os.path.join(out, "fig6_efficiency.csv"),
               np.column_stack([np.degrees(gammas), eff, eff_non]), delimiter=",",
               header="gamma [deg],bending_mean,bending_sd,propulsion_mean,propulsion_sd,"
               "nonopt_bending_mean,nonopt_bending_sd,nonopt_propulsion_mean,"
               "nonopt_propulsion_sd", comments="", fmt="%.17g")
    np.savetxt(os.path.join(out, "fig7_shapes.csv"), shapes, delimiter=",",
               header="t,theta [deg]," + ",".join("alpha_%d [deg]" % (i + 1) for i in range(d.N)),
               comments="", fmt="%.17g")
    if not quiet:
        print("Table I, k_b [N m/rad]: " + " ".join("%.17g" % k for k in kb))
        print("max sigma %.6f mm, max d_max %.6f mm (gamma 0..180 deg)"
              % (1e3 * piv[:, 0].max(), 1e3 * piv[:, 1].max()))
        for name, rows in sweeps.items():
            print("%s sweep: max sigma %.4f mm, d_max %.4f mm, shape error %.4f mm"
                  % (name, rows[:, 2].max(), rows[:, 3].max(), rows[:, 4].max()))
        print("written to %s" % out)


if __name__ == "__main__":
    main()
