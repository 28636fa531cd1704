"""The Python module against the CLI: the same seeds give the same numbers, to the last bit.

Run by ctest (python_module) with PYTHONPATH at the built package and LOOSEPACK_BIN at the
CLI; by hand: PYTHONPATH=build/python /usr/bin/python3 -m pytest tests/python
"""
import csv
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

loosepack = pytest.importorskip("loosepack")

ROOT = Path(__file__).resolve().parents[2]
BIN = os.environ.get("LOOSEPACK_BIN", str(ROOT / "build" / "loosepack"))
TRACE_COLUMNS = ["step", "phi", "pressure", "energy_per_particle", "z", "contacts", "rattlers",
                 "sliding_fraction", "max_residual", "iterations", "force_evals", "seconds"]


def cli(*args):
    subprocess.run([BIN, *map(str, args)], check=True, capture_output=True, text=True)


def bits(a):
    """The exact bits of a float64 array, for comparisons to the last bit (NaN included)."""
    return np.ascontiguousarray(a, dtype=np.float64).view(np.uint64)


def same_bits(a, b):
    return a.shape == b.shape and np.array_equal(bits(a), bits(b))


def without_timings(d):
    if isinstance(d, dict):
        return {k: without_timings(v) for k, v in d.items()
                if k not in ("wall_seconds", "seconds", "timings", "state")}
    return d


def read_trace_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {c: np.array([float(r[c]) for r in rows]) for c in TRACE_COLUMNS}


def test_random_state_equals_cli(tmp_path):
    f = tmp_path / "r.json"
    cli("random", "--dim", 2, "--n", 48, "--seed", 7, "--out", f)
    s = loosepack.random_state(2, 48, seed=7)
    c = loosepack.State.read(str(f))
    assert (s.dim, s.n) == (2, 48) and s.phi == c.phi
    assert same_bits(s.positions, c.positions) and same_bits(s.diameters, c.diameters)
    assert s.box == c.box
    s.write(str(tmp_path / "py.json"))
    assert (tmp_path / "py.json").read_bytes() == f.read_bytes()


def test_size_distributions_equal_cli(tmp_path):
    # A drawn distribution and a file of diameters: the CLI's start bit for bit; an array of
    # the same diameters places them as the file does.
    f, g = tmp_path / "u.json", tmp_path / "f.json"
    cli("random", "--dim", 3, "--n", 40, "--seed", 3, "--dist", "lognormal:1:0.2", "--out", f)
    s = loosepack.random_state(3, 40, seed=3, dist="lognormal:1:0.2")
    s.write(str(tmp_path / "py.json"))
    assert (tmp_path / "py.json").read_bytes() == f.read_bytes()
    listed = tmp_path / "d.txt"
    listed.write_text("".join(f"{d!r}\n" for d in np.linspace(0.8, 1.3, 40)))
    cli("random", "--dim", 2, "--diameters", listed, "--seed", 5, "--out", g)
    from_file = loosepack.random_state(2, seed=5, diameters=listed)
    from_array = loosepack.random_state(2, seed=5, diameters=np.linspace(0.8, 1.3, 40))
    c = loosepack.State.read(str(g))
    for t in (from_file, from_array):
        assert same_bits(t.positions, c.positions) and same_bits(t.diameters, c.diameters)
    summary, _ = loosepack.decompress(dim=2, n=40, dist="uniform:0.9:1.2")
    assert summary["size_distribution"] == "uniform:0.9:1.2" and summary["converged"]
    given, _ = loosepack.decompress(start=loosepack.random_state(2, 40, dist="uniform:0.9:1.2"))
    assert given["size_distribution"] == "given" and given["phi_c"] == summary["phi_c"]


def test_state_views_and_arrays():
    s = loosepack.random_state(3, 16, seed=2)
    p = s.positions
    assert p.shape == (16, 3) and not p.flags.owndata and p.base is not None
    assert s.positions.__array_interface__["data"][0] == p.__array_interface__["data"][0]
    assert not s.diameters.flags.writeable
    t = loosepack.State(p.copy(), s.diameters.copy(), s.box)
    assert same_bits(t.positions, s.positions) and t.phi == s.phi
    assert t.springs.shape == (0, 3) and t.spring_pairs.shape == (0, 2)
    del s
    assert p.shape == (16, 3) and np.isfinite(p).all()  # the view keeps its state alive


@pytest.mark.parametrize("dim", [2, 3])
def test_sheared_state_survives_every_format(tmp_path, dim):
    s = loosepack.random_state(dim, 16, seed=4)
    assert s.shear == 0.0 and "shear" not in s.to_json()
    t = loosepack.State(s.positions.copy(), s.diameters.copy(), s.box, shear=0.1 + 0.2)
    assert t.shear == 0.1 + 0.2 and t.to_json()["shear"] == t.shear
    x, y = t.positions[:, 0], t.positions[:, 1]
    assert ((y >= 0) & (y < t.box) & (x - t.shear * y >= 0) & (x - t.shear * y < t.box)).all()
    for name in ("t.json", "t.data", "t.xyz"):
        t.write(str(tmp_path / name))
        u = loosepack.State.read(str(tmp_path / name))
        assert same_bits(np.array([u.shear, u.box]), np.array([t.shear, t.box])), name
        assert same_bits(u.positions, t.positions) and same_bits(u.diameters, t.diameters), name
    assert '"shear": 0.30000000000000004,' in (tmp_path / "t.json").read_text()
    t.write(str(tmp_path / "t.dump"))
    assert "ITEM: BOX BOUNDS xy xz yz pp pp pp" in (tmp_path / "t.dump").read_text()
    s.write(str(tmp_path / "s.json"))
    assert "shear" not in (tmp_path / "s.json").read_text()


def test_relax_equals_cli_minimise(tmp_path):
    f, out, report = tmp_path / "r.json", tmp_path / "o.json", tmp_path / "rep.json"
    cli("random", "--dim", 2, "--n", 40, "--seed", 3, "--out", f)
    cli("minimise", f, "--out", out, "--report", report, "--quiet")
    start = loosepack.State.read(str(f))
    before = start.positions.copy()
    relaxed, rep = loosepack.relax(start)
    assert same_bits(start.positions, before)  # the argument is left as it was
    assert same_bits(relaxed.positions, loosepack.State.read(str(out)).positions)
    assert without_timings(rep) == without_timings(json.loads(report.read_text()))
    assert rep["converged"] and rep["force_evaluations"] > 0
    relaxed.write(str(tmp_path / "py.json"))
    assert (tmp_path / "py.json").read_bytes() == out.read_bytes()


def test_threads_change_nothing_but_speed(tmp_path):
    # 6,000 particles: enough candidates and coordinates for the threaded loops.
    start = loosepack.random_state(dim=3, n=6000, phi=0.66, seed=4)
    saved = loosepack.threads()
    results = []
    try:
        for count in (1, 2):
            loosepack.set_threads(count)
            assert loosepack.threads() == count
            results.append(loosepack.relax(start, minimiser="fire", max_evals=300))
    finally:
        loosepack.set_threads(saved)
    (a, rep_a), (b, rep_b) = results
    assert rep_a["force_evaluations"] == 300
    assert same_bits(a.positions, b.positions)
    assert without_timings(rep_a) == without_timings(rep_b)
    with pytest.raises(ValueError, match="threads"):
        loosepack.set_threads(0)


def test_relax_friction_keeps_springs(tmp_path):
    s = loosepack.random_state(2, 32, seed=5, mu=0.5)
    relaxed, rep = loosepack.relax(s, minimiser="cg")
    assert rep["converged"] and rep["outer_passes"] > 0
    m = relaxed.springs.shape[0]
    assert m > 0 and relaxed.spring_pairs.shape == (m, 2)
    assert (relaxed.spring_pairs[:, 0] < relaxed.spring_pairs[:, 1]).all()


def test_decompress_equals_cli(tmp_path):
    cli_dir, py_dir = tmp_path / "cli", tmp_path / "py"
    cli("decompress", "--dim", 2, "--n", 32, "--seed", 1, "--out", cli_dir, "--quiet")
    steps = []
    summary, trace = loosepack.decompress(dim=2, n=32, seed=1, out=str(py_dir), progress=steps.append)
    expected = json.loads((cli_dir / "summary.json").read_text())
    assert same_bits(np.array([summary["phi_c"]]), np.array([expected["phi_c"]]))
    assert without_timings(summary) == without_timings(expected)
    cli_trace = read_trace_csv(cli_dir / "trace.csv")
    for c in TRACE_COLUMNS[:-1]:
        assert same_bits(np.asarray(trace[c], dtype=np.float64), cli_trace[c]), c
    assert [s["step"] for s in steps] == list(trace["step"])
    # The files of out= are the CLI's, byte for byte (timings apart).
    assert (py_dir / "jammed.json").read_bytes() == (cli_dir / "jammed.json").read_bytes()
    assert (py_dir / "run.json").read_bytes() == (cli_dir / "run.json").read_bytes()
    py_trace = read_trace_csv(py_dir / "trace.csv")
    for c in TRACE_COLUMNS[:-1]:
        assert same_bits(py_trace[c], cli_trace[c]), c
    assert without_timings(json.loads((py_dir / "summary.json").read_text())) == without_timings(expected)


def test_decompress_moduli_equals_cli(tmp_path):
    cli_dir, py_dir = tmp_path / "cli", tmp_path / "py"
    cli("decompress", "--dim", 2, "--n", 32, "--seed", 1, "--moduli", "--out", cli_dir, "--quiet")
    _, trace = loosepack.decompress(dim=2, n=32, seed=1, moduli=True, out=str(py_dir))
    timeless = lambda f: [line.rsplit(",", 1)[0] for line in f.read_text().splitlines()]
    assert timeless(py_dir / "moduli.csv") == timeless(cli_dir / "moduli.csv")
    rows = (cli_dir / "moduli.csv").read_text().splitlines()[1:]
    assert len(trace["bulk_modulus"]) == len(rows) == len(trace["step"])
    for k, row in enumerate(rows):
        cells = row.split(",")
        assert cells[4] == "" or float(cells[4]) == trace["bulk_modulus"][k]
        assert cells[5] == "" or float(cells[5]) == trace["shear_modulus"][k]


def test_decompress_from_start():
    start = loosepack.random_state(2, 32, seed=1)
    a, ta = loosepack.decompress(dim=2, n=32, seed=1)
    b, tb = loosepack.decompress(start=start)
    assert a["phi_c"] == b["phi_c"] and same_bits(ta["phi"], tb["phi"])


def test_analyse_equals_cli(tmp_path):
    f, out, rep = tmp_path / "r.json", tmp_path / "o.json", tmp_path / "a.json"
    cli("random", "--dim", 2, "--n", 64, "--seed", 4, "--out", f)
    cli("minimise", f, "--out", out, "--quiet")
    cli("analyse", out, "--json", rep, "--quiet")
    report = loosepack.analyse(loosepack.State.read(str(out)))
    assert without_timings(report) == without_timings(json.loads(rep.read_text()))
    assert report["verdict"]


@pytest.mark.parametrize("call, message", [
    (lambda: loosepack.random_state(2, 0), "--n must be at least 2, got 0"),
    (lambda: loosepack.random_state(2, 32, phi=1.5), "--phi must lie in (0, 1), got 1.5"),
    (lambda: loosepack.random_state(2, 32, mu=-1), "--mu must be >= 0, got -1"),
    (lambda: loosepack.random_state(2, 32, phi=math.nan), "--phi must lie in (0, 1), got nan"),
    (lambda: loosepack.random_state(4, 32), "--dim must be 2 or 3, got 4"),
    (lambda: loosepack.random_state(2, 32, seed=-1), "--seed: expected a whole number"),
    (lambda: loosepack.decompress(dim=2, n=0), "n must be at least 2, got 0"),
    (lambda: loosepack.decompress(dim=2, n=32, mu=-1), "mu must be >= 0, got -1"),
    (lambda: loosepack.decompress(dim=2, n=32, phi_init=1.5), "phi-init must lie in (0, 1), got 1.5"),
    (lambda: loosepack.decompress(dim=2, n=32, minimiser="newt"), "--minimiser must be fire, cg, lbfgs, lbfgs-lean or newton"),
    (lambda: loosepack.decompress(dim=2, n=32, mu=0.5, moduli=True), "--moduli needs a frictionless run"),
    (lambda: loosepack.relax(loosepack.random_state(2, 8), tol=math.nan), "tol"),
    (lambda: loosepack.relax(loosepack.random_state(2, 8), minimiser="bfgs"), "--minimiser must be"),
    (lambda: loosepack.State(np.full((4, 2), math.nan), np.ones(4), 4.0), "nan"),
    (lambda: loosepack.State(np.zeros((4, 2)), np.ones(3), 4.0), "diameters"),
    (lambda: loosepack.State(np.zeros((4, 2)), np.ones(4), 4.0, shear=0.6),
     "shear is 0.6, expected a finite number in [-0.5, 0.5]"),
    (lambda: loosepack.State(np.zeros((4, 3)), np.ones(4), 4.0, shear=math.nan), "shear is nan"),
    (lambda: loosepack.State(np.zeros((4, 2)), np.ones(4), 4.0, shear=-math.inf), "shear is -inf"),
    (lambda: loosepack.State.read("/nonexistent/x.json"), "/nonexistent/x.json"),
    (lambda: loosepack.State.read("x.pdb"), "unknown extension '.pdb'"),
    (lambda: loosepack.random_state(2, 32, dist="bidisperse:0.5"), "RATIO (large over small diameter) must be >= 1, got 0.5"),
    (lambda: loosepack.random_state(2, 32, dist="uniform:1:nan"), "MAX must be a finite number, got 'nan'"),
    (lambda: loosepack.random_state(2, 3, diameters=[1.0, 1.0]), "diameters holds 2 diameters, but n is 3"),
    (lambda: loosepack.random_state(2, diameters=[1.0, -1.0]), "diameters[1] is -1, expected a finite number > 0"),
    (lambda: loosepack.random_state(3, 8, dist="bidisperse:10:0.9"), "the largest diameter 10 is not below half the box side"),
    (lambda: loosepack.decompress(dim=2, n=32, dist="lognormal:0:1"), "MEAN must be > 0, got 0"),
    (lambda: loosepack.decompress(dim=2, n=32, diameters=np.ones(32)), "give the path of a file of diameters"),
    (lambda: loosepack.decompress(dim=2, diameters="/nonexistent/d.txt"), "/nonexistent/d.txt: no such file"),
    (lambda: loosepack.decompress(start=loosepack.random_state(2, 8), dist="mono"), "a start brings its own diameters"),
])
def test_bad_arguments_raise_value_error(call, message):
    with pytest.raises(ValueError) as e:
        call()
    assert message in str(e.value)


def test_progress_exception_stops_the_run(tmp_path):
    calls = []

    def progress(step):
        calls.append(step["step"])
        if len(calls) == 3:
            raise KeyError("stop here")

    with pytest.raises(KeyError, match="stop here"):
        loosepack.decompress(dim=2, n=32, seed=1, out=str(tmp_path / "run"), progress=progress)
    assert calls == [0, 1, 2]
    # Nothing half-written: the files of the accepted steps, no summary, no temporaries.
    names = sorted(p.name for p in (tmp_path / "run").iterdir())
    assert names == ["checkpoint.json", "jammed.json", "run.json", "trace.csv"]
    assert len(read_trace_csv(tmp_path / "run" / "trace.csv")["step"]) == 3
    # ... and the CLI continues it.
    cli("decompress", "--resume", tmp_path / "run", "--quiet")
    assert (tmp_path / "run" / "summary.json").exists()


INTERRUPTED_CHILD = r"""
import sys, loosepack
mode, out = sys.argv[1], sys.argv[2]
try:
    if mode == "relax":
        state = loosepack.random_state(3, 16384, seed=1)
        print("started", flush=True)
        loosepack.relax(state, tol=1e-13, max_evals=10**8)
    else:
        def progress(step):
            if step["step"] == 0:
                print("started", flush=True)
        loosepack.decompress(dim=2, n=1024, seed=1, out=out, progress=progress)
    print("finished", flush=True)
except KeyboardInterrupt:
    print("interrupted", flush=True)
"""


@pytest.mark.parametrize("mode", ["relax", "decompress"])
def test_ctrl_c_stops_a_long_call(tmp_path, mode):
    # A real SIGINT, as Ctrl-C sends it, while the call runs without the GIL.
    out = tmp_path / "run"
    child = subprocess.Popen([sys.executable, "-c", INTERRUPTED_CHILD, mode, str(out)],
                             stdout=subprocess.PIPE, text=True)
    assert child.stdout.readline().strip() == "started"
    time.sleep(0.2)
    child.send_signal(signal.SIGINT)
    rest, _ = child.communicate(timeout=120)
    assert rest.strip() == "interrupted" and child.returncode == 0
    if mode == "decompress":
        # Whole files only: those of the accepted steps, no summary, no temporaries.
        names = sorted(p.name for p in out.iterdir())
        assert names == ["checkpoint.json", "jammed.json", "run.json", "trace.csv"]
        checkpoint = json.loads((out / "checkpoint.json").read_text())
        assert len(checkpoint["progress"]["trace"]) == len(read_trace_csv(out / "trace.csv")["step"])
        cli("decompress", "--resume", out, "--quiet")
        assert json.loads((out / "summary.json").read_text())["converged"]


def test_docstrings():
    for f in (loosepack.relax, loosepack.decompress, loosepack.analyse, loosepack.random_state,
              loosepack.State.read, loosepack.State.write):
        assert f.__doc__ and len(f.__doc__) > 80
    assert "friction_solver" in loosepack.relax.__doc__
    assert "shear=0.0" in loosepack.State.__doc__
    assert "Lees-Edwards shear, tilt xy over L" in loosepack.State.shear.__doc__
