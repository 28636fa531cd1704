#!/usr/bin/env python3
"""loosepack against LAMMPS (Debian's `lammps` package, one core) on the same scenes.

  benchmarks/lammps_compare.py LOOSEPACK [--scenes DIR] [--out DIR] [--repeats 3] [--ftol 1e-10]

Both minimise the same configuration with the same harmonic contacts (LAMMPS: pair mie/cut
with exponents -2 and -1, epsilon = k_n d^2 / 2, sigma = 2 d, cut at d, shifted: exactly
k_n (d - r)^2 / 2) to a matched force criterion. LAMMPS stops on the 2-norm of the global
force vector, |F|_2 <= ftol; loosepack stops on the largest particle force, and is run to
max_i |F_i| <= ftol / sqrt(N), which implies |F|_2 <= ftol: the same criterion or stricter
for loosepack. FIRE runs with FIRE 2.0 settings on both sides (dt_0 = 0.05, dt_max 10 dt_0,
dt_min 0.02 dt_0, N_delay 20, half step back, dmax 0.1); CG is Polak-Ribiere on both. Times
are the minimiser's own (loosepack's wall_seconds, LAMMPS's "Loop time"), medians over
repeats run alternately in the same process, so the machine's load hits both alike.
Writes lammps.csv and prints the loosepack/LAMMPS time ratios. Exits 0 with a note when
`lmp` is not installed: LAMMPS is optional.
"""
import argparse
import json
import math
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile

FIRE = ("min_style fire\n"
        "min_modify integrator eulerimplicit tmax 10.0 tmin 0.02 delaystep 20 dtgrow 1.1 "
        "dtshrink 0.5 alpha0 0.25 alphashrink 0.99 halfstepback yes\n")
CG = "min_style cg\n"


def lammps_input(state, data_file, style, ftol):
    d = state["dim"]
    types = sorted(set(state["diameters"]))
    lines = ["units lj", f"dimension {d}", "boundary p p p", "atom_style atomic",
             f"read_data {data_file}", "mass * 1.0"]
    pairs = []
    for a, da in enumerate(types, 1):
        for b, db in enumerate(types, 1):
            if b < a:
                continue
            dij = 0.5 * (da + db)
            pairs.append(f"pair_coeff {a} {b} {dij * dij / 2!r} {2 * dij!r} -2.0 -1.0 {dij!r}")
    lines += [f"pair_style mie/cut {max(types)!r}", *pairs, "pair_modify shift yes",
              "neighbor 0.4 bin", "neigh_modify every 1 delay 0 check yes",
              "timestep 0.05", "thermo 100000", style.rstrip("\n"), "min_modify dmax 0.1",
              f"minimize 0.0 {ftol!r} 10000000 10000000"]
    return "\n".join(lines) + "\n"


def lammps_data(state):
    d = state["dim"]
    types = sorted(set(state["diameters"]))
    L = state["box"][0]
    out = ["loosepack scene", "", f"{len(state['positions'])} atoms", f"{len(types)} atom types", "",
           f"0.0 {L!r} xlo xhi", f"0.0 {L!r} ylo yhi",
           "0.0 %r zlo zhi" % L if d == 3 else "-0.5 0.5 zlo zhi", "", "Atoms # atomic", ""]
    for k, (p, dia) in enumerate(zip(state["positions"], state["diameters"]), 1):
        z = p[2] if d == 3 else 0.0
        out.append(f"{k} {types.index(dia) + 1} {p[0]!r} {p[1]!r} {z!r}")
    return "\n".join(out) + "\n"


def run_lammps(lmp, work, state, style, ftol):
    data = os.path.join(work, "scene.data")
    with open(data, "w") as f:
        f.write(lammps_data(state))
    inp = os.path.join(work, "in.min")
    with open(inp, "w") as f:
        f.write(lammps_input(state, data, style, ftol))
    env = dict(os.environ, OMP_NUM_THREADS="1")
    log = subprocess.run([lmp, "-in", inp, "-log", "none", "-echo", "none"], cwd=work, env=env,
                         capture_output=True, text=True, check=True).stdout
    loop = float(re.search(r"Loop time of ([0-9.eE+-]+)", log).group(1))
    evals = int(re.search(r"Iterations, force evaluations\s*=\s*\d+\s+(\d+)", log).group(1))
    f2 = float(re.search(r"Force two-norm initial, final\s*=\s*\S+\s+(\S+)", log).group(1))
    fmax = float(re.search(r"Force max component initial, final\s*=\s*\S+\s+(\S+)", log).group(1))
    energy = float(re.search(r"Energy initial, next-to-last, final\s*=\s*\n\s*\S+\s+\S+\s+(\S+)", log).group(1))
    # E_pair is per atom in LAMMPS's lj units (thermo_modify norm yes by default).
    stop = re.search(r"Stopping criterion\s*=\s*(.+)", log).group(1).strip()
    return {"seconds": loop, "evals": evals, "f2": f2, "fmax_component": fmax,
            "energy_per_particle": energy, "stop": stop}


def run_loosepack(exe, work, scene_file, method, n, ftol):
    out, rep = os.path.join(work, "out.json"), os.path.join(work, "rep.json")
    subprocess.run([exe, "minimise", scene_file, "--out", out, "--minimiser", method,
                    "--tol", "1e-300", "--abs-tol", repr(ftol / math.sqrt(n)),
                    "--report", rep, "--quiet"], check=False)
    r = json.load(open(rep))
    return {"seconds": r["wall_seconds"], "evals": r["force_evaluations"],
            "max_force": r["max_force"], "energy_per_particle": r["energy"] / n,
            "stop": r["termination"]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("loosepack")
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--scenes", default=os.path.join(here, "..", "data", "scenes"))
    ap.add_argument("--out", default="lammps_compare")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--ftol", type=float, default=1e-10)
    a = ap.parse_args()
    lmp = shutil.which("lmp") or shutil.which("lmp_serial")
    if not lmp:
        print("lammps_compare: lmp not installed (apt-get install lammps); nothing compared")
        return 0
    os.makedirs(a.out, exist_ok=True)
    rows = []
    with tempfile.TemporaryDirectory() as work:
        for scene in ("s3d_065", "s2d_086"):
            path = os.path.join(a.scenes, scene + ".json")
            state = json.load(open(path))
            n = len(state["positions"])
            for method, style in (("fire", FIRE), ("cg", CG)):
                lp, lm = [], []
                for _ in range(a.repeats):
                    lp.append(run_loosepack(a.loosepack, work, path, method, n, a.ftol))
                    lm.append(run_lammps(lmp, work, state, style, a.ftol))
                t_lp = statistics.median(r["seconds"] for r in lp)
                t_lm = statistics.median(r["seconds"] for r in lm)
                rows.append((scene, method, t_lp, lp[0]["evals"], lp[0]["stop"], lp[0]["max_force"],
                             lp[0]["energy_per_particle"], t_lm, lm[0]["evals"], lm[0]["stop"],
                             lm[0]["f2"], lm[0]["energy_per_particle"], t_lm / t_lp))
    header = ("scene,method,loosepack_seconds,loosepack_evals,loosepack_stop,loosepack_max_force,"
              "loosepack_energy_per_particle,lammps_seconds,lammps_evals,lammps_stop,lammps_f2,"
              "lammps_energy_per_particle,lammps_over_loosepack")
    with open(os.path.join(a.out, "lammps.csv"), "w") as f:
        f.write(header + "\n")
        for r in rows:
            f.write(",".join(str(x) for x in r) + "\n")
    print(header.replace(",", " | "))
    for r in rows:
        print(" | ".join(f"{x:.4g}" if isinstance(x, float) else str(x) for x in r))
    for scene in ("s3d_065", "s2d_086"):
        sub = [r for r in rows if r[0] == scene]
        best_lp = min(r[2] for r in sub)
        best_lm = min(r[7] for r in sub)
        print(f"{scene}: fastest LAMMPS / fastest loosepack = {best_lm / best_lp:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
