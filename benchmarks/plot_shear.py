"""Stress-strain curves of `loosepack shear` runs: sigma_xy against strain, plastic events
marked, one curve per run folder, with the stress ratio sigma_xy / p and the pressure below.

Usage: plot_shear.py OUT_DIR NAME RUN_DIR[=LABEL] ...
"""
import json
import os
import sys

from plot_common import plt, rows, save


def main():
    out, name, runs = sys.argv[1], sys.argv[2], sys.argv[3:]
    fig, (top, middle, bottom) = plt.subplots(3, 1, figsize=(7, 7.5), sharex=True,
                                              gridspec_kw={"height_ratios": [2, 1, 1]})
    for run in runs:
        folder, _, label = run.partition("=")
        r = rows(os.path.join(folder, "stress_strain.csv"))
        summary = json.load(open(os.path.join(folder, "summary.json")))
        strain = [float(x["strain"]) for x in r]
        stress = [float(x["shear_stress"]) for x in r]
        pressure = [float(x["pressure"]) for x in r]
        line, = top.plot(strain, stress, lw=1.0, label=f"{label or folder} ({summary['events']} events)")
        events = [k for k, x in enumerate(r) if x["event"] == "1"]
        top.plot([strain[k] for k in events], [stress[k] for k in events], ".", ms=3, color=line.get_color())
        middle.plot(strain, [t / p for t, p in zip(stress, pressure)], lw=1.0, color=line.get_color())
        bottom.plot(strain, pressure, lw=1.0, color=line.get_color())
    top.set_ylabel("shear stress sigma_xy (k_n / d)")
    top.axhline(0.0, color="0.7", lw=0.5)
    top.legend(frameon=False)
    middle.set_ylabel("sigma_xy / p")
    middle.axhline(0.0, color="0.7", lw=0.5)
    bottom.set_ylabel("pressure p")
    bottom.set_xlabel("shear strain gamma")
    fig.suptitle("Athermal quasistatic shear, 3D N = 1024 (dots: plastic events)", fontsize=10)
    save(fig, out, name)


if __name__ == "__main__":
    main()
