#!/usr/bin/env python3
"""loosepack against LAMMPS (Debian's `lammps` package, one core) on the same scenes.

  benchmarks/lammps_compare.py LOOSEPACK [--scenes DIR] [--scene LIST] [--methods LIST]
      [--out DIR] [--repeats 3] [--big-repeats 1] [--ftol 1e-10]

Both minimise the same configuration with the same harmonic contacts (LAMMPS: pair mie/cut
with exponents -2 and -1, epsilon = k_n d^2 / 2, sigma = 2 d, cut at d, shifted: exactly
k_n (d - r)^2 / 2) to a matched force criterion. LAMMPS stops on the 2-norm of the global
force vector, |F|_2 <= ftol; loosepack stops on the largest particle force, and is run to
max_i |F_i| <= ftol / sqrt(N), which implies |F|_2 <= ftol: the same criterion or stricter
for loosepack. FIRE runs with FIRE 2.0 settings on both sides (dt_0 = 0.05, dt_max 10 dt_0,
dt_min 0.02 dt_0, N_delay 20, half step back, dmax 0.1); CG is Polak-Ribiere on both. Times
are the minimiser's own (loosepack's wall_seconds, LAMMPS's "Loop time"), medians over
repeats run alternately in the same process, so the machine's load hits both alike.
Writes lammps.csv (one row per scene, side and method) and lammps_table.md (per scene
the time and evaluations of each, the fastest LAMMPS over the fastest loosepack, and
LAMMPS FIRE over loosepack FIRE). Exits 0 with a note when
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


def run_loosepack(exe, work, scene_file, method, n, ftol, threads):
    out, rep = os.path.join(work, "out.json"), os.path.join(work, "rep.json")
    subprocess.run([exe, "minimise", scene_file, "--out", out, "--minimiser", method,
                    "--tol", "1e-300", "--abs-tol", repr(ftol / math.sqrt(n)),
                    "--threads", str(threads), "--report", rep, "--quiet"], check=False)
    r = json.load(open(rep))
    return {"seconds": r["wall_seconds"], "evals": r["force_evaluations"],
            "max_force": r["max_force"], "energy_per_particle": r["energy"] / n,
            "stop": r["termination"]}


# Scenes made by `loosepack random` where they are not in --scenes (too large to store).
GENERATED = {
    "s2d_086_big": ["--dim", "2", "--n", "16384", "--phi", "0.86", "--seed", "1"],
    "s3d_065_n65536": ["--dim", "3", "--n", "65536", "--phi", "0.65", "--seed", "1"],
    "s2d_086_n65536": ["--dim", "2", "--n", "65536", "--phi", "0.86", "--seed", "1"],
}
LAMMPS_STYLES = {"fire": FIRE, "cg": CG}


def scene_file(name, scenes, work, exe):
    path = os.path.join(scenes, name + ".json")
    if os.path.exists(path):
        return path
    if name not in GENERATED:
        sys.exit(f"lammps_compare: no scene {path}, and {name} is not one of {', '.join(GENERATED)}")
    path = os.path.join(work, name + ".json")
    subprocess.run([exe, "random", *GENERATED[name], "--out", path], check=True)
    return path


def cell(rows, side, method):
    r = rows.get((side, method))
    return "-" if r is None else f"{r['seconds']:.3g} s ({r['evals']:,} evals)"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("loosepack")
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--scenes", default=os.path.join(here, "..", "data", "scenes"))
    ap.add_argument("--scene", default="s3d_065,s2d_086,s3d_065_big,s2d_086_big",
                    help="scenes, comma separated: files of --scenes or " + ", ".join(GENERATED))
    ap.add_argument("--methods", default="fire,fire2006,cg,lbfgs-lean", help="loosepack's minimisers")
    ap.add_argument("--lammps", default="fire,cg", help="LAMMPS's minimisers (fire, cg)")
    ap.add_argument("--out", default="lammps_compare")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--big-repeats", type=int, default=1, help="repeats on scenes of N > 4096")
    ap.add_argument("--ftol", type=float, default=1e-10)
    ap.add_argument("--threads", type=int, default=1, help="loosepack's threads (LAMMPS runs on one)")
    a = ap.parse_args()
    lmp = shutil.which("lmp") or shutil.which("lmp_serial")
    if not lmp:
        print("lammps_compare: lmp not installed (apt-get install lammps); nothing compared")
        return 0
    os.makedirs(a.out, exist_ok=True)
    header = ("scene,n,side,method,seconds,evals,ns_per_particle_eval,stop,final_force,energy_per_particle")
    csv_path = os.path.join(a.out, "lammps.csv")
    table = ["| scene | LAMMPS FIRE | LAMMPS CG | " +
             " | ".join(f"loosepack {m}" for m in a.methods.split(",")) +
             " | best vs best | fire vs fire |", "|---" * (5 + len(a.methods.split(","))) + "|"]
    with tempfile.TemporaryDirectory() as work, open(csv_path, "w") as out:
        out.write(header + "\n")
        for scene in a.scene.split(","):
            path = scene_file(scene, a.scenes, work, a.loosepack)
            state = json.load(open(path))
            n = len(state["positions"])
            repeats = a.repeats if n <= 4096 else a.big_repeats
            runs = {}
            # Alternately, so that the machine's load hits both sides alike.
            for _ in range(repeats):
                for method in a.methods.split(","):
                    runs.setdefault(("loosepack", method), []).append(
                        run_loosepack(a.loosepack, work, path, method, n, a.ftol, a.threads))
                for method in a.lammps.split(","):
                    style = LAMMPS_STYLES[method]
                    runs.setdefault(("LAMMPS", method), []).append(run_lammps(lmp, work, state, style, a.ftol))
            rows = {}
            for (side, method), rs in runs.items():
                r = dict(rs[0], seconds=statistics.median(x["seconds"] for x in rs))
                rows[(side, method)] = r
                final = r.get("max_force", r.get("f2"))
                out.write(f"{scene},{n},{side},{method},{r['seconds']!r},{r['evals']},"
                          f"{1e9 * r['seconds'] / (r['evals'] * n):.4g},{r['stop']},{final!r},"
                          f"{r['energy_per_particle']!r}\n")
                out.flush()
                print(f"{scene} {side} {method}: {r['seconds']:.3g} s, {r['evals']} evals, {r['stop']}",
                      file=sys.stderr)
            best_lm = min(rows[("LAMMPS", m)]["seconds"] for m in a.lammps.split(","))
            best_lp = min(rows[("loosepack", m)]["seconds"] for m in a.methods.split(","))
            fire = (f"{rows[('LAMMPS', 'fire')]['seconds'] / rows[('loosepack', 'fire')]['seconds']:.1f}x"
                    if ("loosepack", "fire") in rows and ("LAMMPS", "fire") in rows else "-")
            table.append(f"| {scene} (N = {n:,}) | {cell(rows, 'LAMMPS', 'fire')} | {cell(rows, 'LAMMPS', 'cg')} | " +
                         " | ".join(cell(rows, "loosepack", m) for m in a.methods.split(",")) +
                         f" | {best_lm / best_lp:.1f}x | {fire} |")
    with open(os.path.join(a.out, "lammps_table.md"), "w") as f:
        f.write("\n".join(table) + "\n")
    print("\n".join(table))
    return 0


if __name__ == "__main__":
    sys.exit(main())
