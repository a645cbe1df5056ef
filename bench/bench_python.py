"""Bench of the Python bindings (issue 13); not a test.

    PYTHONPATH=build/python /usr/bin/python3 bench/bench_python.py [build/somac]

1. The overhead of one Python call: design.advance(gamma) (the stage solves
   t = 2..6, ending with the t = 6 stage) timed from Python, against the same
   somac_advance_gamma() call timed in a C loop inside the extension
   (Design._bench_c_advance); the difference is what the binding adds per
   call (argument check, lock, GIL release, the result object).  Also a
   trivial call (design.get) and a call plus one array attribute.
2. A 10^4-case sweep (101 field strengths x 101 gamma) from Python against
   `somac sweep` as a process (CSV and --json to /dev/null).

Medians over samples interleaved in the same run (the machine is shared).
"""

import math
import os
import statistics
import subprocess
import sys
import time

import somac

HERE = os.path.dirname(os.path.abspath(__file__))
CLI = sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "..", "build", "somac")


def per_call(fn, reps):
    t0 = time.perf_counter_ns()
    for _ in range(reps):
        fn()
    return (time.perf_counter_ns() - t0) / reps


def median_of(samples):
    return statistics.median(samples)


def main():
    d = somac.Design()
    adv = d.advance
    for deg in (0.0, 130.0):
        g = math.radians(deg)
        adv(g)
        reps, nsamp = 200, 301
        py, c, attr = [], [], []
        for k in range(nsamp):
            if k % 2:
                py.append(per_call(lambda: adv(g), reps))
                c.append(d._bench_c_advance(g, reps))
            else:
                c.append(d._bench_c_advance(g, reps))
                py.append(per_call(lambda: adv(g), reps))
            attr.append(per_call(lambda: adv(g).sigma, reps))
        diffs = [p - q for p, q in zip(py, c)]
        print("advance(%g deg), stages t = 2..6, medians of %d samples of %d calls:"
              % (deg, nsamp, reps))
        print("  C call (somac_advance_gamma, timed in C)   %8.0f ns" % median_of(c))
        print("  Python call design.advance(g)              %8.0f ns" % median_of(py))
        print("  overhead per call (median of paired diff.) %8.0f ns" % median_of(diffs))
        print("  Python call + .sigma                       %8.0f ns" % median_of(attr))
    get = [per_call(lambda: d.get("field.strength"), 2000) for _ in range(31)]
    print("  trivial call design.get(key)               %8.0f ns" % median_of(get))
    nul = [per_call(lambda: None, 2000) for _ in range(31)]
    print("  the Python loop itself (lambda: None)      %8.0f ns" % median_of(nul))

    # 10^4-case sweep: Python vs the CLI process.
    vary, gam = "field.strength=30mT:50mT:0.2mT", "0:180deg:1.8deg"
    n = d.sweep(vary, gamma=gam)["ncases"]
    tp, tcsv, tjson = [], [], []
    for _ in range(5):
        t0 = time.perf_counter()
        d.sweep(vary, gamma=gam)
        tp.append(time.perf_counter() - t0)
        for args, acc in (([], tcsv), (["--json"], tjson)):
            t0 = time.perf_counter()
            subprocess.run([CLI, "sweep", "--vary", vary, "--gamma", gam, *args],
                           stdout=subprocess.DEVNULL, check=True)
            acc.append(time.perf_counter() - t0)
    print("\nsweep of %d cases (%s, gamma %s), medians of 5:" % (n, vary, gam))
    print("  Python design.sweep() -> dict of arrays    %8.1f ms" % (median_of(tp) * 1e3))
    print("  somac sweep (process, CSV to /dev/null)    %8.1f ms" % (median_of(tcsv) * 1e3))
    print("  somac sweep --json (process, /dev/null)    %8.1f ms" % (median_of(tjson) * 1e3))


if __name__ == "__main__":
    main()
