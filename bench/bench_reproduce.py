#!/usr/bin/python3
"""`somac reproduce --no-figures` as a process against the SciPy implementation
of the same computation (bench/scipy_reproduce.py), in the same run (issue 15's
target: at least 800x).

    /usr/bin/python3 bench/bench_reproduce.py [BUILD_DIR] [--somac-runs 21] [--scipy-runs 3]

The somac runs (median of >= 21) and the SciPy runs (median of >= 3) are
interleaved in blocks, so both see the same machine load; wall time and the
child's CPU time (user + sys, less sensitive to other load) are reported,
with the load average before and after.  somac's reproduce also computes the
gradient study in the coil pair and the EPM (beyond the paper; the SciPy
script does not): build/somac_bench_reproduce times that part in the
library, and the ratio is given both for the whole process and for the
process minus that part (labelled as an estimate).  It also gives
somac_reproduce() in the library on 1 and on 2 threads (the same runs) and
their ratio.  Table I and the other
results of the two are compared (largest relative difference of k_b, and
absolute differences of the sweeps, efficiencies and shapes).
"""

import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


def arg(name, default):
    if name in sys.argv:
        return int(sys.argv[sys.argv.index(name) + 1])
    return default


def timed(cmd):
    """wall and CPU (user + sys of the child) seconds of one process"""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    t1 = time.perf_counter()
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return t1 - t0, cpu


def load():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def main():
    pos = [a for i, a in enumerate(sys.argv[1:], 1)
           if not a.startswith("--") and not sys.argv[i - 1].startswith("--")]
    build = pos[0] if pos else os.path.join(HERE, "..", "build")
    somac = os.path.join(build, "somac")
    parts = os.path.join(build, "somac_bench_reproduce")
    ns, np_ = max(21, arg("--somac-runs", 21)), max(3, arg("--scipy-runs", 3))
    tmp = tempfile.mkdtemp(prefix="bench_reproduce_")
    shm = None
    try:
        out_c, out_py = os.path.join(tmp, "somac"), os.path.join(tmp, "scipy")
        somac_cmd = [somac, "reproduce", "--no-figures", "--out", out_c]
        # the same into tmpfs: what the disk's fsync latency costs (outdir
        # fsyncs every file before the swap)
        shm = tempfile.mkdtemp(prefix="bench_reproduce_", dir="/dev/shm") \
            if os.path.isdir("/dev/shm") else None
        shm_cmd = [somac, "reproduce", "--no-figures", "--out", os.path.join(shm, "o")] \
            if shm else None
        scipy_cmd = [sys.executable, os.path.join(HERE, "scipy_reproduce.py"), out_py, "--quiet"]
        print("load average before: " + load())
        sw, sc, pw, pc, tw, tc = [], [], [], [], [], []
        per = (ns + np_ - 1) // np_
        timed(somac_cmd)  # warm the page cache
        for b in range(np_):
            for _ in range(per if b < np_ - 1 else ns - per * (np_ - 1)):
                w, c = timed(somac_cmd)
                sw.append(w)
                sc.append(c)
                if shm_cmd:
                    w, c = timed(shm_cmd)
                    tw.append(w)
                    tc.append(c)
            w, c = timed(scipy_cmd)
            pw.append(w)
            pc.append(c)
        grad = grad_cpu = lib = None
        if os.access(parts, os.X_OK):
            lines = subprocess.run([parts, "21"], check=True, capture_output=True,
                                   text=True).stdout.splitlines()
            line = lines[0].split()
            # "reproduce X ms gradient Y ms cpu reproduce A ms gradient B ms"
            grad, grad_cpu = float(line[4]) * 1e-3, float(line[11]) * 1e-3
            # "reproduce threads 1 wall X ms threads 2 wall Y ms cpu Z ms ratio Rx ..."
            if len(lines) > 1 and lines[1].startswith("reproduce threads"):
                w = lines[1].split()
                lib = float(w[4]), float(w[9]), float(w[12])
        print("load average after:  " + load())

        med = statistics.median
        print("\n%-52s %12s %12s" % ("", "wall [ms]", "CPU [ms]"))
        print("%-52s %12.2f %12.2f" % ("somac reproduce --no-figures (median of %d)" % len(sw),
                                       1e3 * med(sw), 1e3 * med(sc)))
        if tw:
            print("%-52s %12.2f %12.2f" % ("  the same with --out on tmpfs (/dev/shm)",
                                           1e3 * med(tw), 1e3 * med(tc)))
        print("%-52s %12.1f %12.1f" % ("SciPy scipy_reproduce.py (median of %d)" % len(pw),
                                       1e3 * med(pw), 1e3 * med(pc)))
        print("%-52s %11.0fx %11.0fx" % ("ratio, whole process", med(pw) / med(sw),
                                         med(pc) / med(sc)))
        if tw:
            print("%-52s %11.0fx %11.0fx" % ("ratio, whole process, --out on tmpfs",
                                             med(pw) / med(tw), med(pc) / med(tc)))
        if lib is not None:
            print("%-52s %12.2f" % ("somac_reproduce() in the library, 1 thread", lib[0]))
            print("%-52s %12.2f %12.2f" % ("somac_reproduce() in the library, 2 threads",
                                           lib[1], lib[2]))
            print("%-52s %11.2fx" % ("  ratio 1 / 2 threads (the same runs)", lib[0] / lib[1]))
        if grad is not None:
            print("%-52s %12.2f %12.2f" % ("  of which the gradient study (library, median of 21)",
                                           1e3 * grad, 1e3 * grad_cpu))
            # the study runs on all threads beside the rest: of the wall time it
            # takes its 1-thread time scaled as the library's 1 -> 2 threads
            gw = grad * lib[1] / lib[0] if lib is not None else grad
            print("%-52s %11.0fx %11.0fx" % (
                "ratio, process minus the gradient study (estimate)",
                med(pw) / (med(sw) - gw), med(pc) / (med(sc) - grad_cpu)))
            if tw:
                print("%-52s %11.0fx %11.0fx" % (
                    "  the same, --out on tmpfs (estimate)",
                    med(pw) / (med(tw) - gw), med(pc) / (med(tc) - grad_cpu)))

        # the two computations agree
        r = json.load(open(os.path.join(out_c, "results.json")))
        kb = np.array(r["kb"])
        kp = np.loadtxt(os.path.join(out_py, "table1.csv"), delimiter=",", skiprows=1)[:, 1]
        print("\nTable I, somac: " + " ".join("%.10e" % k for k in kb))
        print("Table I, SciPy: " + " ".join("%.10e" % k for k in kp))
        print("largest relative difference of k_b: %.2e" % np.max(np.abs(kp / kb - 1)))

        def diff(name, cols_c, cols_p):
            a = np.genfromtxt(os.path.join(out_c, name), delimiter=",", skip_header=1,
                              usecols=cols_c)
            b = np.genfromtxt(os.path.join(out_py, name), delimiter=",", skip_header=1,
                              usecols=cols_p)
            same_nan = np.array_equal(np.isnan(a), np.isnan(b))
            print("%-24s largest |difference| %.2e%s" % (name, np.nanmax(np.abs(a - b)),
                                                         "" if same_nan else " (NaN differ)"))

        diff("fig5_pivot_errors.csv", [0, 1, 2], [0, 1, 2])
        diff("fig6_field_sweep.csv", [0, 1, 2, 3, 4], [0, 1, 2, 3, 4])
        diff("fig6_distance_sweep.csv", [0, 1, 2, 3, 4], [0, 1, 2, 3, 4])
        diff("fig6_efficiency.csv", list(range(9)), list(range(9)))
        diff("fig7_shapes.csv", [0, 1, 3, 4, 5, 6, 7, 8], list(range(8)))
    finally:
        shutil.rmtree(tmp)
        if shm:
            shutil.rmtree(shm)


if __name__ == "__main__":
    main()
