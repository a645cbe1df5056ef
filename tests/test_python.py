"""Tests of the Python bindings (issue 13), run by ctest through
python/run_pytest.py with the interpreter the module was built for.

Environment: PYTHONPATH holds build/python; SOMAC_CLI is the somac program
(default build/somac beside this tree); SOMAC_DATA the data/ folder.
Numbers come from the paper (Table I), closed forms computed here, or the
CLI's JSON for the same inputs (the same library through another edge).
"""

import gc
import json
import math
import os
import subprocess
import sys
import threading
import tracemalloc

import numpy as np
import pytest

import somac
import somac.field as F

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
CLI = os.environ.get("SOMAC_CLI", os.path.join(ROOT, "build", "somac"))
DATA = os.environ.get("SOMAC_DATA", os.path.join(ROOT, "data"))
MU0 = 4e-7 * math.pi


def cli_json(*args):
    """Run the CLI with --json (an argument list, never a shell)."""
    p = subprocess.run([CLI, *args, "--json"], stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE, check=False)
    assert p.returncode == 0, p.stderr.decode()
    return json.loads(p.stdout)


def plain(v):
    """NumPy arrays and tuples as nested lists, for comparison with JSON."""
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, dict):
        return {k: plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [plain(x) for x in v]
    if isinstance(v, np.generic):
        return v.item()
    return v


def same_as_json(ours, theirs, where=""):
    """Every key of the JSON object has exactly our value (bit for bit)."""
    if isinstance(theirs, dict):
        assert isinstance(ours, dict), where
        for k, v in theirs.items():
            if k == "provenance" and "." not in where and "[" not in where:
                continue  # the CLI's record of its version and design (issue 12)
            assert k in ours, "%s: key %r missing" % (where, k)
            same_as_json(ours[k], v, where + "." + k)
    elif isinstance(theirs, list):
        assert len(ours) == len(theirs), where
        for i, (a, b) in enumerate(zip(ours, theirs)):
            same_as_json(a, b, "%s[%d]" % (where, i))
    elif theirs is False and ours is None:
        pass  # "contact": false in JSON, None in Python
    else:
        assert ours == theirs, "%s: %r != %r" % (where, ours, theirs)


# ---------------------------------------------------------------------------
# The paper

def test_table1_to_the_printed_digits():
    kb = somac.Design().stiffness().kb
    assert [round(k * 1e5, 2) for k in kb] == [3.81, 13.37, 18.71, 21.28, 22.54, 23.17]


def test_print_stiffness_is_table1():
    text = str(somac.Design().stiffness())
    assert "Table I" in text
    for n, k in enumerate(["3.8108", "13.3674", "18.7118", "21.2791", "22.5422", "23.1706"], 1):
        assert any(line.split()[:2] == [str(n), k] for line in text.splitlines()), text


def test_design_theta2_is_two_alpha_d_plus_beta():
    # Section III-C: theta*_2 = 2 alpha_d + beta = 200 deg for the SO-MAC.
    r = somac.Design().stiffness()
    assert r.theta[0] == pytest.approx(math.radians(200), abs=1e-12)
    assert r.alpha[0].tolist() == pytest.approx([math.pi / 2] * 2, abs=1e-12)


def test_pivot_at_180_is_fixed():
    # README: at gamma = 180 deg the pivot stays at (-3, 3) mm for every t.
    a = somac.Design().advance(math.pi)
    assert np.allclose(a.pivot * 1e3, [-3.0, 3.0], atol=1e-9)
    assert a.sigma < 1e-12 and a.dmax < 1e-12


# ---------------------------------------------------------------------------
# Same results as the CLI's JSON

def test_design_json():
    ours = somac.Design().stiffness().to_dict()
    same_as_json(plain(ours), cli_json("design"), "design")


def test_design_file_and_set_json():
    ini = os.path.join(DATA, "so-mac.ini")
    d = somac.Design(ini, field_strength="35 mT", lumen_distance="0.1")
    theirs = cli_json("design", ini, "--set", "field.strength=35 mT", "--set",
                      "lumen.distance=0.1")
    same_as_json(plain(d.stiffness().to_dict()), theirs, "design")


def test_advance_json():
    a = somac.Design().advance(somac.parse_quantity("130deg", "angle"))
    same_as_json(plain(a.to_dict()), cli_json("advance", "--gamma", "130deg"), "advance")


def test_advance_array_equals_scalar():
    d = somac.Design()
    g = np.deg2rad(np.arange(0.0, 181.0, 20.0))
    many = d.advance(g)
    for i, gi in enumerate(g):
        one = d.advance(float(gi))
        assert many["sigma"][i] == one.sigma and many["dmax"][i] == one.dmax
        assert (many["theta"][i] == one.theta).all()
        assert (many["pivot"][i] == one.pivot).all()
        for t in range(2, 7):
            assert (many["alpha"][i, t - 2, :t] == one.alpha[t - 2]).all()
            assert np.isnan(many["alpha"][i, t - 2, t:]).all()
    assert many["status"] == ["ok"] * len(g)


def test_shape_json():
    s = somac.Design().shape(somac.parse_quantity("120deg", "angle"), free=3)
    same_as_json(plain(s.to_dict()), cli_json("shape", "--theta", "120deg", "--free", "3"),
                 "shape")


def test_sweep_json():
    d = somac.Design()
    ours = d.sweep("field.strength=35mT:45mT:5mT", gamma="0:180deg:30deg")
    theirs = cli_json("sweep", "--vary", "field.strength=35mT:45mT:5mT", "--gamma",
                      "0:180deg:30deg")
    sweep_same_as_json(ours, theirs)


def test_sweep_two_axes_and_tuple_forms():
    d = somac.Design()
    a = d.sweep(["field.strength=38mT:42mT:2mT", "lumen.distance=70mm:90mm:10mm"],
                gamma="30deg:90deg:30deg")
    b = d.sweep({"field.strength": ("38 mT", "42 mT", "2 mT"),
                 "lumen.distance": ("70 mm", "90 mm", "10 mm")},
                gamma=("30 deg", "90 deg", "30 deg"))
    assert a["ncases"] == 3 * 3 * 3
    for k, v in a["columns"].items():
        assert plain(v) == plain(b["columns"][k]), k


def test_sweep_threads_do_not_change_results():
    d = somac.Design()
    one = d.sweep("field.strength=30mT:50mT:1mT", threads=1)["columns"]
    two = d.sweep("field.strength=30mT:50mT:1mT", threads=2)["columns"]
    for k in one:
        if k == "status":
            assert one[k] == two[k]
        else:
            assert np.array_equal(one[k], two[k], equal_nan=True), k


def test_efficiency_json():
    d = somac.Design()
    g = np.deg2rad([0.0, 90.0, 180.0])
    theirs = cli_json("efficiency", "--gamma", "0:180deg:90deg")
    assert plain(d.kb()) == theirs["kb"]
    assert plain(somac.nonoptimised_stiffness(d.kb())) == theirs["kb_comparison"]
    for ours, obj in zip(d.efficiency(g), theirs["design"]):
        same_as_json(plain(ours.to_dict()), obj, "efficiency")
    for ours, obj in zip(d.nonoptimised().efficiency(g), theirs["comparison"]):
        same_as_json(plain(ours.to_dict()), obj, "comparison")


def test_spring_json_and_wahl():
    ours = somac.spring("0.1mm", "1.3mm", 5)
    same_as_json(ours, cli_json("spring", "stiffness", "--wire", "0.1mm", "--outer", "1.3mm",
                                "--coils", "5"), "spring")
    # Wahl's formulas (Section V), computed here.
    E, nu, d, D, c = 200e9, 0.3, 0.1e-3, 1.2e-3, 5
    G = E / (2 + 2 * nu)
    assert ours["kb"] == pytest.approx(E * d**4 / (32 * c * D) / (1 + E / (2 * G)), rel=1e-12)
    assert ours["kc"] == pytest.approx(G * d**4 / (8 * c * D**3), rel=1e-12)


def test_spring_search_json():
    ours = somac.spring_search("13.37e-5")
    theirs = cli_json("spring", "search", "--kb", "13.37e-5", "--top", "5")["springs"]
    for i, row in enumerate(theirs):
        for k, v in row.items():
            assert plain(ours[k][i]) == v, (i, k)
    assert (np.diff(ours["error"]) >= 0).all()
    rng = somac.spring_search()
    ends = cli_json("spring", "search")["range"]
    for i, row in zip((0, -1), ends):
        assert plain(rng["kb"][i]) == row["kb"]


def test_select_json():
    cat = os.path.join(DATA, "springs_catalog.csv")
    ours = somac.Design().select_springs(cat)
    theirs = cli_json("select", "--catalog", cat)["selection"]
    for i, row in enumerate(theirs):
        for k, v in row.items():
            assert plain(ours[k][i]) == v, (i, k)


def test_validate_json():
    path = os.path.join(DATA, "example_measurements.csv")
    ours = somac.Design().validate(path, calibrate=True, fit_offset=True)
    theirs = cli_json("validate", path, "--fit-offset")
    same_as_json(plain(ours), theirs, "validate")


def sweep_same_as_json(ours, theirs):
    same_as_json(plain({k: ours[k] for k in ("status", "axes", "kb")}),
                 {k: theirs[k] for k in ("status", "axes", "kb")}, "sweep")
    cols = ours["columns"]
    assert ours["ncases"] == len(theirs["cases"])
    names = [a["name"] for a in theirs["axes"]]
    for i, c in enumerate(theirs["cases"]):
        assert [cols[n][i] for n in names] == c["value"]
        assert cols["gamma"][i] == c["gamma"] and cols["status"][i] == c["status"]
        for k in ("sigma", "dmax", "shape_error"):
            if k in c:
                assert cols[k][i] == c[k]


def test_reproduce_json(tmp_path):
    out = tmp_path / "out"
    p = subprocess.run([CLI, "reproduce", "--out", str(out), "--no-figures"],
                       stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, check=False)
    assert p.returncode == 0, p.stderr.decode()
    theirs = json.loads((out / "results.json").read_text())
    ours = somac.Design().reproduce()
    for k in ("status", "kb", "target", "sigma_max", "dmax_max", "kb_nonoptimized"):
        assert plain(ours[k]) == theirs[k], k
    for a, b in zip(ours["advance"], theirs["advance"]):
        same_as_json(plain(a.to_dict()), b, "advance")
    for a, b in zip(ours["shapes"], theirs["shapes"]):
        same_as_json(plain(a), b, "shapes")
    for key in ("efficiency", "efficiency_nonoptimized"):
        for a, b in zip(ours[key], theirs[key]):
            if a is None:
                assert b["status"] != "ok"
            else:
                same_as_json(plain(a.to_dict()), b, key)
    for key in ("field_sweep", "distance_sweep"):
        sweep_same_as_json(ours[key], theirs[key])
    # The paper's Fig. 5 maxima, 0.33 mm and 0.13 mm (README: "About sigma = 0.13 mm"
    # on the rounding of the latter).
    assert round(ours["dmax_max"] * 1e3, 2) == 0.33
    assert abs(ours["sigma_max"] * 1e3 - 0.13) < 0.01


# ---------------------------------------------------------------------------
# Designs, units, keys

def test_units_as_text_or_si():
    a = somac.Design(field_strength="35 mT", magnet_diameter="1.2 mm", field_beta="25 deg")
    b = somac.Design(**{"field.strength": 0.035, "magnet.diameter": 0.0012,
                        "field.beta": math.radians(25)})
    assert a.get("field.strength") == 0.035
    assert a.get("magnet.diameter") == pytest.approx(1.2e-3, rel=1e-15)
    assert a.stiffness().kb == pytest.approx(b.stiffness().kb, rel=1e-12)


def test_set_get_roundtrip_and_copy():
    d = somac.Design()
    for key, v in [("field.strength", 0.0371), ("lumen.distance", 0.0912),
                   ("spring.design_angle", 1.3), ("magnet.remanence", 1.3)]:
        d.set(key, v)
        assert d.get(key) == v
    d.set("spring.segments", 5)
    assert d.get("spring.segments") == 5 and d.get("spring.stiffness") is None
    d.set("spring.stiffness", [1e-5, 2e-5, 3e-5, 4e-5, 5e-5])
    assert d.kb().tolist() == [1e-5, 2e-5, 3e-5, 4e-5, 5e-5]
    c = d.copy()
    c.set("field.strength", "40 mT")
    assert d.get("field.strength") == 0.0371 and c.get("field.strength") == 0.04
    assert isinstance(c, somac.Design)


def test_set_change_recomputes():
    d = somac.Design()
    k40 = d.kb()
    d.set("field.strength", "20 mT")
    assert d.kb().tolist() == somac.Design(field_strength=0.02).kb().tolist()
    assert d.kb()[0] != k40[0]


def test_residual_zero_at_the_design_state():
    d = somac.Design()
    a = d.advance(math.radians(130))
    for st in a.states:
        F_ = d.residual(st.theta, st.alpha)
        assert np.abs(F_).max() <= 1e-12
        F2, J = d.residual(st.theta, st.alpha, jacobian=True)
        assert J.shape == (st.free, st.free + 1)
        # Jacobian against a central difference in theta (computed here).
        h = 1e-6
        fp = d.residual(st.theta + h, st.alpha)
        fm = d.residual(st.theta - h, st.alpha)
        assert np.allclose(J[:, 0], (fp - fm) / (2 * h), rtol=1e-5, atol=1e-7)


def test_pivot_errors_closed_form():
    # eq. (14): RMS distance from the mean; eq. (15): largest pairwise distance.
    p = np.array([[0.0, 0.0], [3.0, 4.0], [6.0, 0.0]])
    r = somac.pivot_errors(p)
    m = p.mean(axis=0)
    assert r["sigma"] == pytest.approx(math.sqrt(((p - m) ** 2).sum(axis=1).mean()))
    assert r["dmax"] == pytest.approx(6.0)
    a = somac.Design().advance(math.radians(130))
    assert somac.pivot_errors(a.pivot) == {"sigma": a.sigma, "dmax": a.dmax}


def test_solver_statistics_on_every_result():
    d = somac.Design()
    for s in [d.shape(1.0, 2).solver] + d.advance(1.0).solver + \
             [x["solver"] for x in d.stiffness().steps]:
        assert s["status"] == "ok" and s["residual"] <= 1e-12
        assert s["method"] in ("direct", "newton", "hybrid", "continuation")
    assert d.advance(1.0).status == "ok"


def test_centerline_ends_at_the_magnets():
    d = somac.Design()
    s = d.shape(math.radians(90), 4)
    c = d.centerline(s, 8)
    assert c.shape == (2 * 5 + 4 * 7, 2)
    assert np.allclose(c[-1], [0, -d.get("magnet.length") / 2]) or \
        np.allclose(c[-1], [0, 0]) or np.allclose(c[-1], [0, d.get("magnet.length") / 2])


# ---------------------------------------------------------------------------
# Field sources (closed forms computed here)

def test_uniform_field():
    src = F.uniform("40 mT")
    th = 0.7
    assert src.B([0.01, 0.02, 0.03], theta=th) == pytest.approx(
        [0, -0.04 * math.sin(th), 0.04 * math.cos(th)], abs=1e-15)
    assert (src.G(np.zeros((5, 3))) == 0).all()
    assert src.name == "uniform"


def test_loop_on_axis_biot_savart():
    R, I = 0.05, 2.0
    src = F.loop([0, 0, 0], [0, 0, 1], R, I)
    z = np.array([0.0, 0.01, 0.05, 0.2])
    B = src.B(np.c_[np.zeros(4), np.zeros(4), z])
    assert B[:, 2] == pytest.approx(MU0 * I * R**2 / (2 * (R**2 + z**2) ** 1.5), rel=1e-12)


def test_coil_pair_strength_and_gradient():
    src = F.coil_pair("50 mm", "50 mm", "40 mT")
    th = math.radians(30)
    b = src.B([0, 0, 0], theta=th)
    assert np.linalg.norm(b) == pytest.approx(0.04, rel=1e-12)
    assert b / 0.04 == pytest.approx([0, -math.sin(th), math.cos(th)], abs=1e-12)
    p = np.array([0.0, 0.004, 0.007])
    G = src.G(p, theta=th)
    h = 1e-6
    for j in range(3):
        e = np.zeros(3)
        e[j] = h
        assert G[:, j] == pytest.approx((src.B(p + e, th) - src.B(p - e, th)) / (2 * h),
                                        abs=1e-9)


def test_field_sum_and_epm():
    a, b = F.uniform(0.01), F.coil_pair(0.05, 0.05, 0.03)
    s = F.sum(a, b)
    p = np.array([[0, 0.001, 0.002], [0, -0.003, 0.001]])
    assert s.B(p, 0.3) == pytest.approx(a.B(p, 0.3) + b.B(p, 0.3), rel=1e-14)
    assert a.B(p[0]).shape == (3,)  # the parts stay usable
    e = F.epm("1.42 T", "50 mm", "50 mm", strength="40 mT", aim=[0, 0, 0])
    assert np.linalg.norm(e.B([0, 0, 0])) == pytest.approx(0.04, rel=1e-9)
    ev = e.eval([0, 0, 0], 0.5)
    assert set(ev) == {"B", "G", "dB_dtheta", "dB_dtip"}


# ---------------------------------------------------------------------------
# Bad input: exceptions, never a crash

BAD_NUMBERS = [float("nan"), float("inf"), -float("inf"), "x", None, [[1, 2]], {}, True,
               object(), b"1", 1e400]


def test_exception_hierarchy():
    assert issubclass(somac.InputError, somac.Error)
    assert issubclass(somac.InputError, ValueError)
    assert issubclass(somac.DesignError, somac.Error)
    assert issubclass(somac.ConvergenceError, somac.Error)


@pytest.mark.parametrize("bad", BAD_NUMBERS, ids=repr)
def test_bad_numbers_raise(bad):
    d = somac.Design()
    for call in (lambda: d.advance(bad), lambda: d.shape(bad), lambda: d.efficiency(bad),
                 lambda: d.set("field.strength", bad), lambda: F.uniform(bad),
                 lambda: F.coil_pair(0.05, 0.05, bad), lambda: somac.spring(bad, 1e-3, 5),
                 lambda: d.residual(bad, [0.1])):
        with pytest.raises((somac.Error, TypeError)):
            call()
    assert d.stiffness().kb[0] == somac.Design().stiffness().kb[0]  # unchanged


def test_bad_values_carry_the_library_message():
    d = somac.Design()
    with pytest.raises(somac.InputError, match="field.beta"):
        d.set("field.beta", "95 deg")
    with pytest.raises(somac.InputError, match="unknown"):
        d.set("field.nope", 1.0)
    with pytest.raises(somac.InputError):
        d.set("field.strength", "-40 mT")
    d.set("spring.stiffness", [1e-5, 2e-5])   # checked with the whole design:
    with pytest.raises(somac.InputError, match="spring.stiffness has 2 values"):
        d.kb()
    d.set("spring.segments", 2)
    assert d.kb().tolist() == [1e-5, 2e-5]
    d = somac.Design()
    with pytest.raises(somac.InputError):
        d.set("field.strength", "40 mT\0")
    with pytest.raises(somac.InputError, match="gamma"):
        d.advance(4.0)
    with pytest.raises(somac.InputError):
        d.advance(-0.1)
    with pytest.raises(somac.InputError):
        d.advance(np.array([[0.1, float("nan")]]))
    with pytest.raises(somac.InputError):
        d.shape(1.0, free=7)
    with pytest.raises(somac.InputError):
        d.shape(1.0, free=0)
    with pytest.raises(somac.InputError):
        somac.Design("/nonexistent/design.ini")
    with pytest.raises(somac.InputError):
        somac.Design(os.path.join(DATA, "springs_catalog.csv"))
    with pytest.raises(somac.InputError):
        d.sweep("field.strength=45mT:35mT:1mT")
    with pytest.raises(somac.InputError):
        d.sweep("field.strength=35mT:45mT:1mT", gamma="0:270deg:10deg")
    with pytest.raises(somac.InputError):
        d.select_springs("/nonexistent.csv")
    with pytest.raises(somac.InputError):
        d.validate(os.path.join(DATA, "so-mac.ini"))
    with pytest.raises(somac.InputError):
        F.uniform(1.0).B([[0, 0]])                        # wrong shape
    with pytest.raises(somac.InputError):
        F.uniform(1.0).B(np.zeros((2, 3, 3)))
    with pytest.raises(somac.InputError):
        F.loop([0, 0, 0], [0, 0, 1], 0.05, 1.0).B([0.05, 0, 0])  # on the wire
    with pytest.raises(somac.InputError):
        somac.parse_quantity("40 furlongs", "length")


def test_design_error_and_convergence_error():
    d = somac.Design(lumen_distance="5 mm")
    with pytest.raises(somac.DesignError):
        d.stiffness()
    with pytest.raises(somac.DesignError):
        d.advance(1.0)
    # README: with t = 1 beyond about 165 deg no stable state exists.
    with pytest.raises(somac.ConvergenceError):
        somac.Design().shape(math.radians(179), free=1)


def test_wrong_argument_counts_are_type_errors():
    d = somac.Design()
    with pytest.raises(TypeError):
        d.set("field.strength")
    with pytest.raises(TypeError):
        d.shape()
    with pytest.raises((TypeError, somac.InputError)):
        d.centerline("not a state")


# ---------------------------------------------------------------------------
# No leaks: reference counts and memory stable over 1e5 calls

def _steady(fn, n=100_000):
    fn()
    gc.collect()
    tracemalloc.start()
    before = tracemalloc.get_traced_memory()[0]
    for _ in range(n):
        fn()
    gc.collect()
    after = tracemalloc.get_traced_memory()[0]
    tracemalloc.stop()
    return after - before


def test_no_leak_advance_and_errors():
    d = somac.Design()
    g = 1.234567
    refs = sys.getrefcount(g), sys.getrefcount(d)
    assert _steady(lambda: d.advance(g)) < 64 * 1024
    assert (sys.getrefcount(g), sys.getrefcount(d)) == refs

    def bad():
        try:
            d.set("field.strength", "nan")
        except somac.InputError:
            pass
    assert _steady(bad) < 64 * 1024
    assert sys.getrefcount(d) == refs[1]


def test_no_leak_attributes_and_fields():
    d = somac.Design()
    a = d.advance(1.0)
    src = F.coil_pair(0.05, 0.05, 0.04)
    p = np.array([0.0, 0.001, 0.002])
    refs = sys.getrefcount(a), sys.getrefcount(p)
    assert _steady(lambda: (a.alpha, a.magnets, a.solver, a.pivot), 100_000) < 64 * 1024
    assert _steady(lambda: src.B(p, 0.3)) < 64 * 1024
    assert (sys.getrefcount(a), sys.getrefcount(p)) == refs


# ---------------------------------------------------------------------------
# Threads: separate designs give the serial results

def test_threads_separate_designs():
    strengths = [0.030, 0.035, 0.040, 0.045]
    gammas = np.deg2rad(np.arange(0.0, 181.0, 15.0))

    def work(b):
        d = somac.Design(field_strength=b)
        return d.kb().tolist(), d.advance(gammas)["sigma"].tolist()

    serial = [work(b) for b in strengths]
    out = [None] * len(strengths)

    def run(i):
        for _ in range(5):
            r = work(strengths[i])
            assert out[i] is None or out[i] == r
            out[i] = r

    ts = [threading.Thread(target=run, args=(i,)) for i in range(len(strengths))]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    assert out == serial


def test_threads_share_one_design():
    d = somac.Design()
    ref = d.advance(1.0).sigma
    res = []

    def run():
        for _ in range(200):
            res.append(d.advance(1.0).sigma)
        d.set("field.strength", "40 mT")  # a change under other threads' feet

    ts = [threading.Thread(target=run) for _ in range(3)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    assert res == [ref] * 600


def test_junk_arguments_never_crash():
    # Every public callable with random junk: somac.Error or TypeError, or a
    # result; never another exception (and never a crash of the process).
    import random
    junk = [None, True, 0, -1, 1e308, float("nan"), float("inf"), -0.0, 3, 2**70, "", "x",
            "\0", "1e999 mT", b"x", [], [1], [[1, 2, 3]], np.zeros((2, 2, 2)),
            np.array([np.nan]), {}, object(), 1j, np.float32(1), np.int64(3), "35 mT",
            "/nonexistent", "/dev/null", ".", np.zeros(3), [0, 0, 0]]
    d = somac.Design()
    src = F.uniform(0.04)
    calls = [getattr(d, n) for n in dir(d)
             if not n.startswith("_") and callable(getattr(d, n))]
    calls += [getattr(d, "_sweep")]
    for mod in (somac, F):
        calls += [getattr(mod, n) for n in mod.__all__
                  if callable(getattr(mod, n)) and not isinstance(getattr(mod, n), type)]
    calls += [getattr(src, n) for n in ("B", "G", "eval", "currents")]
    rng = random.Random(13)
    odd = []
    for f in calls:
        for k in range(4):
            for _ in range(25 if k else 1):
                args = [rng.choice(junk) for _ in range(k)]
                try:
                    f(*args)
                except (somac.Error, TypeError):
                    pass
                except Exception as e:  # noqa: BLE001 (what the test looks for)
                    odd.append((getattr(f, "__name__", f), args, repr(e)))
    assert not odd, odd[:5]
