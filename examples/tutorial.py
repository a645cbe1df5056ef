"""somac from Python: Table I, Fig. 5 and Fig. 7 of Tan et al. (the SO-MAC).

    PYTHONPATH=build/python MPLBACKEND=Agg /usr/bin/python3 examples/tutorial.py OUTDIR

prints Table I and the Fig. 5 maxima and writes OUTDIR/table1.png,
OUTDIR/fig5_pivot_errors.png, OUTDIR/fig7_shapes.png and
OUTDIR/fig9_advance.png.  ctest runs it (python_tutorial) and it checks what
it prints against the paper.  docs/python.md walks through the same steps.
"""

import math
import os
import sys

import numpy as np

import somac

out = sys.argv[1] if len(sys.argv) > 1 else "tutorial_out"
os.makedirs(out, exist_ok=True)

# 1. The paper's design and its recursive stiffness design (Table I).
design = somac.Design()                 # or somac.Design("data/so-mac.ini")
table1 = design.stiffness()
print(table1)                            # Table I, as `somac design` prints it
kb = table1.kb                           # [N m/rad], a NumPy array
paper = [3.81, 13.37, 18.71, 21.28, 22.54, 23.17]
assert [round(k * 1e5, 2) for k in kb] == paper, kb

# 2. Fig. 5: advancement toward gamma = 0..180 deg, pivot errors (eqs. 14-15).
gamma = np.deg2rad(np.arange(0.0, 181.0, 10.0))
adv = design.advance(gamma)              # dict of arrays over gamma
i, j = np.argmax(adv["sigma"]), np.argmax(adv["dmax"])
print("\nFig. 5: max sigma_gamma = %.5f mm at %g deg (paper 0.13 mm), "
      "max d_gamma,max = %.5f mm at %g deg (paper 0.33 mm)"
      % (adv["sigma"][i] * 1e3, math.degrees(gamma[i]), adv["dmax"][j] * 1e3,
         math.degrees(gamma[j])))
assert round(adv["dmax"].max() * 1e3, 2) == 0.33
assert adv["status"] == ["ok"] * len(gamma)

# 3. One advancement in detail, and a forward shape (Fig. 7).
a = design.advance(somac.deg(130))
print("gamma = 130 deg: sigma = %.4f mm, d_max = %.4f mm; theta per t = %s deg"
      % (a.sigma * 1e3, a.dmax * 1e3, np.round(np.rad2deg(a.theta), 4)))
s = design.shape(somac.deg(120), free=3)
print("forward shape theta = 120 deg, t = 3: alpha = %s deg (%s, %d iterations)"
      % (np.round(np.rad2deg(s.alpha), 4), s.solver["method"], s.solver["iterations"]))

# 4. Figures (matplotlib is optional for the bindings, needed here).
try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("skipped: matplotlib is not installed (apt-get install python3-matplotlib)")
    sys.exit(77)
import somac.plot

fig, ax = plt.subplots(figsize=(6, 3.5))
n = np.arange(1, len(kb) + 1)
ax.bar(n - 0.2, kb * 1e5, 0.4, label="somac")
ax.bar(n + 0.2, paper, 0.4, label="paper (Table I)")
ax.set_xlabel("spring n")
ax.set_ylabel(r"$k_{b,n}$ [$10^{-5}$ N m/rad]")
ax.set_title("Recursive stiffness design (Table I)")
ax.legend()
fig.tight_layout()
fig.savefig(os.path.join(out, "table1.png"), dpi=120)

somac.plot.fig5(design).savefig(os.path.join(out, "fig5_pivot_errors.png"), dpi=120)
somac.plot.fig7(design).savefig(os.path.join(out, "fig7_shapes.png"), dpi=100)
fig, ax = plt.subplots(figsize=(6, 6))
somac.plot.advance(design.advance(math.pi), design, ax)
fig.savefig(os.path.join(out, "fig9_advance.png"), dpi=120)
for f in ("table1.png", "fig5_pivot_errors.png", "fig7_shapes.png", "fig9_advance.png"):
    assert os.path.getsize(os.path.join(out, f)) > 1000, f
print("figures written to %s" % out)
