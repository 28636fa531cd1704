#!/usr/bin/env python3
"""Makes the near-jamming and frictional benchmark scenes of data/scenes/ from fixed seeds.

  benchmarks/make_scenes.py LOOSEPACK OUT_DIR [WORK_DIR]

nj{2,3}d_1e-{4,6}: the last jammed state of a frictionless decompression (N = 1024, seed 1)
scaled affinely to phi_c + 1e-4 and phi_c + 1e-6 (phi_c from its fit): the start of a strain
step just above jamming. f3d_mu{0.01,0.1,0.2,1,10} and f2d_mu1: a frictional decompression
(N = 1024, seed 1) read from its checkpoint after accepted step 3, its springs kept, scaled to
the next step's phi (the start of the 4th step's relaxation). f2d_mu0.5: the last jammed state of a 2D N = 64,
mu = 0.5 decompression (seed 1) compressed by 2e-3 (a small scene for the quick suite).
Scenes are fixed inputs: a scene file that exists is kept, never made again.
"""
import json
import math
import os
import subprocess
import sys
import time


def scaled(state, phi_new):
    d = state["dim"]
    vol = sum((math.pi * x * x / 4) if d == 2 else (math.pi * x ** 3 / 6) for x in state["diameters"])
    phi_old = vol / state["box"][0] ** d
    s = (phi_old / phi_new) ** (1.0 / d)
    out = {k: state[k] for k in ("format", "dim", "mu", "kn", "kt", "diameters")}
    out["box"] = [b * s for b in state["box"]]
    out["positions"] = [[c * s for c in p] for p in state["positions"]]
    out["phi"] = phi_new
    # Springs are kept (the affine motion is normal at every contact) where the contact
    # still overlaps; those the strain opened are dropped, as at a commit. Forces are
    # recomputed on reading.
    L = out["box"][0]

    def overlaps(i, j):
        r2 = 0.0
        for a, b in zip(out["positions"][i], out["positions"][j]):
            dx = (a - b) - L * round((a - b) / L)
            r2 += dx * dx
        return math.sqrt(r2) < 0.5 * (state["diameters"][i] + state["diameters"][j])

    out["contacts"] = [{"i": c["i"], "j": c["j"], "spring": c["spring"]}
                       for c in state.get("contacts", [])
                       if "spring" in c and state["mu"] > 0 and overlaps(c["i"], c["j"])]
    return out


def write(path, state):
    with open(path, "w") as f:
        json.dump(state, f, separators=(",", ":"))  # Python writes doubles round-trip exact
        f.write("\n")


def main():
    exe, out_dir = sys.argv[1], sys.argv[2]
    work = sys.argv[3] if len(sys.argv) > 3 else "scene_work"
    os.makedirs(work, exist_ok=True)
    def exists(name):
        return os.path.exists(os.path.join(out_dir, name + ".json"))

    for dim in (2, 3):
        if exists(f"nj{dim}d_1e-4") and exists(f"nj{dim}d_1e-6"):
            continue
        run = os.path.join(work, f"j{dim}d")
        if not os.path.exists(os.path.join(run, "summary.json")):
            subprocess.run([exe, "decompress", "--dim", str(dim), "--n", "1024", "--mu", "0",
                            "--seed", "1", "--out", run, "--quiet"], check=True)
        phi_c = json.load(open(os.path.join(run, "summary.json")))["phi_c"]
        jammed = json.load(open(os.path.join(run, "jammed.json")))
        for tag, dphi in (("1e-4", 1e-4), ("1e-6", 1e-6)):
            write(os.path.join(out_dir, f"nj{dim}d_{tag}.json"), scaled(jammed, phi_c + dphi))
    for dim, mu in ((3, "0.01"), (3, "0.1"), (3, "0.2"), (3, "1"), (3, "10"), (2, "1")):
        name = f"f{dim}d_mu{mu}"
        if exists(name):
            continue
        run = os.path.join(work, name)
        proc = subprocess.Popen([exe, "decompress", "--dim", str(dim), "--n", "1024", "--mu", mu,
                                 "--seed", "1", "--out", run, "--quiet"])
        ckpt = None
        while proc.poll() is None:
            time.sleep(0.2)
            try:
                c = json.load(open(os.path.join(run, "checkpoint.json")))
            except (OSError, ValueError):
                continue
            if len(c["progress"]["trace"]) >= 4:
                ckpt = c
                break
        proc.kill()
        proc.wait()
        if ckpt is None or ckpt["progress"]["trace"][-1]["step"] != 3:
            sys.exit(f"mu = {mu}: checkpoint after step 3 not caught")
        state = ckpt["state"]
        write(os.path.join(out_dir, name + ".json"),
              scaled(state, state["phi"] - ckpt["progress"]["step_size"]))
    if exists("f2d_mu0.5"):
        return
    run = os.path.join(work, "f2d_mu0.5")
    if not os.path.exists(os.path.join(run, "summary.json")):
        subprocess.run([exe, "decompress", "--dim", "2", "--n", "64", "--mu", "0.5", "--seed", "1",
                        "--out", run, "--quiet"], check=True)
    jammed = json.load(open(os.path.join(run, "jammed.json")))
    write(os.path.join(out_dir, "f2d_mu0.5.json"), scaled(jammed, jammed["phi"] + 2e-3))


if __name__ == "__main__":
    main()
