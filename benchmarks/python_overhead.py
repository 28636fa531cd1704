#!/usr/bin/python3
"""The cost of driving loosepack from Python: the time to import the module, and a relaxation
of a shared scene from Python against `loosepack minimise` on the same state (the same
evaluations; the difference is the overhead of each route).

Usage: benchmarks/python_overhead.py [--scene data/scenes/s3d_065.json] [--repeats 5]
       [--minimiser fire] [--bin build/loosepack]
Prints a Markdown table; best of the repeats, all measured in this one run.
"""
import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def best_of(repeats, f):
    return min(f() for _ in range(repeats))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scene", default=str(ROOT / "data/scenes/s3d_065.json"))
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--minimiser", default="fire")
    ap.add_argument("--bin", default=str(ROOT / "build/loosepack"))
    a = ap.parse_args()

    def wall(*cmd):
        t = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        return time.perf_counter() - t

    bare = best_of(a.repeats, lambda: wall(sys.executable, "-c", "pass"))
    numpy = best_of(a.repeats, lambda: wall(sys.executable, "-c", "import numpy"))
    module = best_of(a.repeats, lambda: wall(sys.executable, "-c", "import loosepack"))

    import loosepack  # noqa: E402 (measured above in fresh interpreters)

    with tempfile.TemporaryDirectory() as tmp:
        out, report = Path(tmp) / "o.json", Path(tmp) / "r.json"
        cli_runs = []
        for _ in range(a.repeats):
            t = wall(a.bin, "minimise", a.scene, "--minimiser", a.minimiser, "--out", out,
                     "--report", report, "--quiet")
            cli_runs.append((t, json.loads(report.read_text())))
        cli_wall, cli_report = min(cli_runs, key=lambda r: r[0])

    py_runs = []
    for _ in range(a.repeats):
        t = time.perf_counter()
        state = loosepack.State.read(a.scene)
        relaxed, rep = loosepack.relax(state, minimiser=a.minimiser)
        py_runs.append((time.perf_counter() - t, rep))
    py_wall, py_report = min(py_runs, key=lambda r: r[0])

    same = py_report["force_evaluations"] == cli_report["force_evaluations"]
    print(f"| measure ({Path(a.scene).stem}, {a.minimiser}, best of {a.repeats}) | ms |")
    print("|---|---|")
    print(f"| python3 -c pass | {1e3 * bare:.1f} |")
    print(f"| import numpy, over that | {1e3 * (numpy - bare):.1f} |")
    print(f"| import loosepack, over that (numpy is loaded on first use) | {1e3 * (module - bare):.1f} |")
    print(f"| CLI minimise, process wall | {1e3 * cli_wall:.1f} |")
    print(f"| CLI minimise, solver (report wall_seconds) | {1e3 * cli_report['wall_seconds']:.1f} |")
    print(f"| Python read + relax, wall | {1e3 * py_wall:.1f} |")
    print(f"| Python relax, solver (report wall_seconds) | {1e3 * py_report['wall_seconds']:.1f} |")
    print(f"| Python overhead: wall - solver | {1e3 * (py_wall - py_report['wall_seconds']):.1f} |")
    print(f"| CLI overhead: wall - solver | {1e3 * (cli_wall - cli_report['wall_seconds']):.1f} |")
    print(f"\nforce evaluations: CLI {cli_report['force_evaluations']}, Python "
          f"{py_report['force_evaluations']} ({'the same' if same else 'DIFFERENT'})")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
