#!/usr/bin/env python3
"""Figures of a `loosepack aggregate` folder (PNG and SVG).

  benchmarks/plot_sweep.py DIR

Reads DIR/jamming_points.csv, states.csv and distributions.csv and writes:
  jamming_points_<D>d   phi_c and z_c against mu (log axis; mu = 0 at the left edge),
                        with an inset of phi_c against z_c
  collapse_<D>d         p and z - z_c against phi - phi_c, every mu
  power_laws_<D>d       Delta phi_c,0 and Delta z_c,0 against mu; Delta phi_c against
                        Delta z_c towards mu = 0 and towards the largest mu
  force_distributions_<D>d   P(f_n/<f_n>) and P(f_t/<f_t>) at the last jammed state
  zeta_<D>d             P(zeta), zeta = |f_t| / (mu f_n)
  sliding_fraction      n_s against mu, per dimension and preparation
  z_phi_mu1_<D>d        z against phi at mu = 1 for each history, with mu = 0
  moduli_<D>d           G/B against z - z_c of every state of the frictionless runs with
                        moduli (moduli.csv), each run's own z_c, with the fitted power law
Figures whose data the aggregate does not hold are skipped.
"""
import math
import operator
import os
import re
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import FuncFormatter, LogLocator, MaxNLocator, NullFormatter  # noqa: E402

from plot_common import rows, save  # noqa: E402  (beside this script)


def errors(group, column):
    """Error bars of a column; a row of one run has none (nan), drawn as no bar."""
    return [e if math.isfinite(e) else 0.0 for e in (float(r[column]) for r in group)]


def rows_if_present(path):
    return rows(path) if os.path.exists(path) else []


def series_key(r):
    return (r["prep"], r["history"])


def mu_axis(mus):
    """Positions on a log axis: mu = 0 drawn one decade below the smallest mu > 0."""
    positive = [m for m in mus if m > 0]
    zero_at = min(positive) / 10 if positive else 1e-3
    return [m if m > 0 else zero_at for m in mus], zero_at


def label_zero(ax, zero_at, mus):
    """Decade ticks, and "0" at the position standing in for mu = 0."""
    if 0.0 not in mus:
        return
    # (A set of mu = 0 runs alone still gets a decade to the right.)
    top = max([m for m in mus if m > 0], default=10 * zero_at)
    ticks = [10.0 ** k for k in range(math.floor(math.log10(zero_at)) + 1, math.ceil(math.log10(top)) + 1)]
    ticks = [t for t in ticks if t > 1.5 * zero_at]
    ax.set_xticks([zero_at] + ticks)
    ax.set_xticklabels(["0"] + [f"{t:g}" for t in ticks])
    ax.minorticks_off()


def jamming_points(out, points):
    for dim in sorted({r["dim"] for r in points}):
        sel = [r for r in points if r["dim"] == dim]
        fig, (ax_phi, ax_z) = plt.subplots(1, 2, figsize=(10, 4))
        groups = defaultdict(list)
        for r in sel:
            groups[series_key(r)].append(r)
        for (prep, history), g in sorted(groups.items()):
            g.sort(key=lambda r: float(r["mu"]))
            mus = [float(r["mu"]) for r in g]
            xs, zero_at = mu_axis(mus)
            label = f"{prep}, {history}"
            ax_phi.errorbar(xs, [float(r["phi_c"]) for r in g], yerr=errors(g, "phi_c_sem"),
                            marker="o", capsize=3, label=label)
            ax_z.errorbar(xs, [float(r["z_c"]) for r in g], yerr=errors(g, "z_c_sem"),
                          marker="o", capsize=3, label=label)
        all_mus = sorted({float(r["mu"]) for r in sel})
        _, zero_at = mu_axis(all_mus)
        for ax, name in ((ax_phi, "phi_c"), (ax_z, "z_c")):
            ax.set_xscale("log")
            ax.set_xlabel("mu")
            ax.set_ylabel(name)
            ax.grid(True, which="both", alpha=0.3)
            label_zero(ax, zero_at, all_mus)
        # The lower half of the phi_c panel is kept free of data for the legend and the
        # inset, wherever the points fall.
        values = [float(r["phi_c"]) for r in sel]
        lo, hi = min(values), max(values)
        span = hi - lo if hi > lo else 0.01
        ax_phi.set_ylim(lo - 1.1 * span, hi + 0.08 * span)
        ax_phi.legend(fontsize=7, loc="lower left")
        inset = ax_phi.inset_axes([0.5, 0.07, 0.47, 0.36])
        for (prep, history), g in sorted(groups.items()):
            inset.plot([float(r["z_c"]) for r in g], [float(r["phi_c"]) for r in g], "o-", ms=3)
        inset.set_xlabel("z_c", fontsize=7)
        inset.set_ylabel("phi_c", fontsize=7)
        inset.tick_params(labelsize=6)
        fig.suptitle(f"{dim}D: jamming point against friction (mean and standard error over seeds)")
        save(fig, out, f"jamming_points_{dim}d")


def collapse(out, states):
    for dim in sorted({r["dim"] for r in states}):
        sel = [r for r in states if r["dim"] == dim]
        fig, (ax_p, ax_z) = plt.subplots(1, 2, figsize=(10, 4))
        mus = sorted({float(r["mu"]) for r in sel})
        cmap = plt.get_cmap("viridis")
        for k, mu in enumerate(mus):
            pts = [r for r in sel if float(r["mu"]) == mu and float(r["phi"]) > float(r["phi_c"])]
            x = [float(r["phi"]) - float(r["phi_c"]) for r in pts]
            colour = cmap(k / max(1, len(mus) - 1))
            ax_p.loglog(x, [float(r["pressure"]) for r in pts], ".", ms=3, color=colour, label=f"mu = {mu:g}")
            dz = [(xx, float(r["z"]) - float(r["z_c"])) for xx, r in zip(x, pts) if float(r["z"]) > float(r["z_c"])]
            ax_z.loglog([a for a, _ in dz], [b for _, b in dz], ".", ms=3, color=colour)
        ax_p.set_xlabel("phi - phi_c")
        ax_p.set_ylabel("p")
        ax_z.set_xlabel("phi - phi_c")
        ax_z.set_ylabel("z - z_c")
        ax_p.legend(fontsize=7, markerscale=3)
        for ax in (ax_p, ax_z):
            ax.grid(True, which="both", alpha=0.3)
        fig.suptitle(f"{dim}D: scaling above the jamming point of each run")
        save(fig, out, f"collapse_{dim}d")


def plain_log_ticks(ax):
    """Decade ticks, 1, 2 and 5 per decade on short spans or a few plain ticks on spans under
    threefold, labelled plainly: spans under a decade otherwise get minor labels in
    scientific notation that overlap."""
    for axis, limits in ((ax.xaxis, ax.get_xlim()), (ax.yaxis, ax.get_ylim())):
        lo, hi = sorted(limits)
        if lo > 0 and hi / lo < 3:
            axis.set_major_locator(MaxNLocator(nbins=4))
        else:
            subs = (1.0, 2.0, 5.0) if lo > 0 and hi / lo < 30 else (1.0,)
            axis.set_major_locator(LogLocator(base=10, subs=subs))
        axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        axis.set_minor_formatter(NullFormatter())


def in_fit_range(law, mu):
    """Whether mu lies in the range a law of power_laws.csv was fitted over ("0 < mu <= 0.1")."""
    m = re.match(r"\s*([-+.\deE]+) (<=?) mu (<=?) ([-+.\deE]+)", law["range"])
    if not m:
        return True
    below = {"<": operator.lt, "<=": operator.le}
    return below[m.group(2)](float(m.group(1)), mu) and below[m.group(3)](mu, float(m.group(4)))


def draw_fit(ax, laws, key, name, points):
    """The fitted law of power_laws.csv over its points (mu, x) in its range, with its exponent."""
    law = laws.get(key + (name,))
    if not law or int(law["points"]) < 2:
        return
    xs = [x for mu, x in points if in_fit_range(law, mu)]
    if len(xs) < 2:
        return
    a, c = float(law["exponent"]), float(law["prefactor"])
    lo, hi = min(xs), max(xs)
    err = float(law["exponent_err"])
    error = f" ± {err:.2f}" if math.isfinite(err) else " (2 points)"
    ax.loglog([lo, hi], [c * lo ** a, c * hi ** a], "k:", lw=1, label=f"fit {name}: {a:.2f}{error}")


def power_laws(out, points, law_rows):
    laws = {(r["dim"], r["prep"], r["history"], r["law"]): r for r in law_rows}
    for dim in sorted({r["dim"] for r in points}):
        groups = defaultdict(list)
        for r in points:
            if r["dim"] == dim:
                groups[series_key(r)].append(r)
        fig, axes = plt.subplots(1, 3, figsize=(15, 4), gridspec_kw={"wspace": 0.35})
        drawn = False
        for (prep, history), g in sorted(groups.items()):
            g.sort(key=lambda r: float(r["mu"]))
            if float(g[0]["mu"]) != 0.0 or len(g) < 3:
                continue
            phi0, z0 = float(g[0]["phi_c"]), float(g[0]["z_c"])
            phi_inf, z_inf = float(g[-1]["phi_c"]), float(g[-1]["z_c"])
            label = f"{prep}, {history}"
            mus = [float(r["mu"]) for r in g[1:]]
            dphi0 = [phi0 - float(r["phi_c"]) for r in g[1:]]
            dz0 = [z0 - float(r["z_c"]) for r in g[1:]]
            keep = [(m, a, b) for m, a, b in zip(mus, dphi0, dz0) if a > 0 and b > 0]
            key = (dim, prep, history)
            if keep:
                axes[0].loglog([k[0] for k in keep], [k[1] for k in keep], "o-", label=f"dphi_c,0 {label}")
                axes[0].loglog([k[0] for k in keep], [k[2] for k in keep], "s--", label=f"dz_c,0 {label}")
                axes[1].loglog([k[2] for k in keep], [k[1] for k in keep], "o-", label=label)
                draw_fit(axes[0], laws, key, "dphi_c0_vs_mu", [(k[0], k[0]) for k in keep])
                draw_fit(axes[0], laws, key, "dz_c0_vs_mu", [(k[0], k[0]) for k in keep])
                draw_fit(axes[1], laws, key, "dphi_c0_vs_dz_c0", [(k[0], k[2]) for k in keep])
                drawn = True
            dinf = [(float(r["mu"]), float(r["z_c"]) - z_inf, float(r["phi_c"]) - phi_inf) for r in g[:-1]]
            dinf = [d for d in dinf if d[1] > 0 and d[2] > 0]
            if dinf:
                axes[2].loglog([d[1] for d in dinf], [d[2] for d in dinf], "o-", label=label)
                draw_fit(axes[2], laws, key, "dphi_cinf_vs_dz_cinf", [(d[0], d[1]) for d in dinf])
                drawn = True
        if not drawn:
            plt.close(fig)
            continue
        axes[0].set_xlabel("mu")
        axes[0].set_ylabel("distance from mu = 0")
        axes[1].set_xlabel("Delta z_c,0")
        axes[1].set_ylabel("Delta phi_c,0")
        axes[2].set_xlabel("Delta z_c,inf")
        axes[2].set_ylabel("Delta phi_c,inf")
        for ax in axes:
            plain_log_ticks(ax)
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=7)
        fig.suptitle(f"{dim}D: power laws in mu (fitted exponents in power_laws.csv)")
        save(fig, out, f"power_laws_{dim}d")


def distributions(out, dist):
    for dim in sorted({r["dim"] for r in dist}):
        sel = [r for r in dist if r["dim"] == dim and r["history"] == "static"]
        preps = sorted({r["prep"] for r in sel})
        # The study's preparation first (the quench, the sweep's default), then the others.
        prep = next((p for p in ("quench", "frictional") if p in preps), preps[0] if preps else None)
        sel = [r for r in sel if r["prep"] == prep]
        mus = sorted({float(r["mu"]) for r in sel})
        for quantities, name in ((("force_fn", "force_ft"), "force_distributions"), (("zeta",), "zeta")):
            present = [q for q in quantities if any(r["quantity"] == q for r in sel)]
            if not present:
                continue
            fig, axes = plt.subplots(1, len(present), figsize=(5 * len(present), 4), squeeze=False)
            for ax, q in zip(axes[0], present):
                for mu in mus:
                    pts = [r for r in sel if r["quantity"] == q and float(r["mu"]) == mu]
                    if not pts or (q != "force_fn" and mu == 0):
                        continue
                    pts = sorted((r for r in pts if math.isfinite(float(r["bin_high"]))),
                                 key=lambda r: float(r["bin_low"]))
                    x = [0.5 * (float(r["bin_low"]) + float(r["bin_high"])) for r in pts]
                    # One colour per mu in every panel (f_t has no mu = 0 curve).
                    ax.semilogy(x, [float(r["density"]) or math.nan for r in pts], "o-", ms=3,
                                color=f"C{mus.index(mu) % 10}", label=f"mu = {mu:g}")
                ax.set_xlabel({"force_fn": "f_n / <f_n>", "force_ft": "f_t / <f_t>", "zeta": "zeta = |f_t| / (mu f_n)"}[q])
                ax.set_ylabel("probability density")
                ax.grid(True, which="both", alpha=0.3)
                ax.legend(fontsize=7)
            fig.suptitle(f"{dim}D, {prep} preparation: last jammed state, pooled over seeds")
            save(fig, out, f"{name}_{dim}d")


def sliding_fraction(out, points):
    if not points:
        return
    fig, ax = plt.subplots(figsize=(6, 4))
    groups = defaultdict(list)
    for r in points:
        if r["history"] == "static" and float(r["mu"]) > 0:
            groups[(r["dim"], r["prep"])].append(r)
    if not groups:
        plt.close(fig)
        return
    for (dim, prep), g in sorted(groups.items()):
        g.sort(key=lambda r: float(r["mu"]))
        ax.errorbar([float(r["mu"]) for r in g], [float(r["sliding_fraction"]) for r in g],
                    yerr=errors(g, "sliding_fraction_sem"), marker="o", capsize=3,
                    label=f"{dim}D, {prep}")
    ax.set_xscale("log")
    ax.set_xlabel("mu")
    ax.set_ylabel("n_s (share of contacts with zeta >= 0.95)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    save(fig, out, "sliding_fraction")


def z_phi_histories(out, states):
    for dim in sorted({r["dim"] for r in states}):
        sel = [r for r in states if r["dim"] == dim]
        at_one = [r for r in sel if float(r["mu"]) == 1.0]
        if not at_one:
            continue
        fig, ax = plt.subplots(figsize=(6, 4))
        curves = defaultdict(list)
        for r in at_one:
            curves[(f"mu = 1, {r['prep']}, history {r['history']}", r["seed"])].append(r)
        for r in sel:
            if float(r["mu"]) == 0.0:
                curves[(f"mu = 0, {r['prep']}", r["seed"])].append(r)
        colours = {}
        for (label, seed), pts in sorted(curves.items()):
            pts.sort(key=lambda r: float(r["phi"]))
            colour = colours.setdefault(label, f"C{len(colours) % 10}")
            first = all(k[0] != label for k in list(curves)[: list(curves).index((label, seed))])
            ax.plot([float(r["phi"]) for r in pts], [float(r["z"]) for r in pts], ".-", ms=2, lw=0.8,
                    color=colour, label=label if first else None)
        ax.set_xlabel("phi")
        ax.set_ylabel("z (non-rattlers)")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
        fig.suptitle(f"{dim}D: z against phi during the decompression")
        save(fig, out, f"z_phi_mu1_{dim}d")


def moduli(out, points, law_rows):
    """G/B against z - z_c on log-log axes, one series per run, with the G_over_B_vs_dz law."""
    laws = {(r["dim"], r["n"], r["prep"], r["history"]): r for r in law_rows if r["law"] == "G_over_B_vs_dz"}
    for dim in sorted({r["dim"] for r in points}):
        # The points of the fit: z > z_c and G > 0 (a fixed box leaves some states unstable to shear).
        sel = [r for r in points
               if r["dim"] == dim and float(r["z"]) > float(r["z_c"]) and float(r["shear_over_bulk"]) > 0]
        if not sel:
            continue
        fig, ax = plt.subplots(figsize=(6, 4.5))
        runs = defaultdict(list)
        for r in sel:
            runs[(r["n"], r["prep"], r["history"], r["seed"])].append(r)
        for k, (key, pts) in enumerate(sorted(runs.items())):
            n, prep, history, seed = key
            x = [float(r["z"]) - float(r["z_c"]) for r in pts]
            ax.loglog(x, [float(r["shear_over_bulk"]) for r in pts], ".", ms=4, color=f"C{k % 10}",
                      label=f"N = {n}, {prep}, seed {seed}")
        for (law_dim, n, prep, history), law in sorted(laws.items()):
            if law_dim != dim or int(law["points"]) < 2:
                continue
            xs = [float(r["z"]) - float(r["z_c"]) for r in sel if (r["n"], r["prep"], r["history"]) == (n, prep, history)]
            lo, hi = min(xs), max(xs)
            a, c = float(law["exponent"]), float(law["prefactor"])
            err = float(law["exponent_err"])
            error = f" ± {err:.2f}" if math.isfinite(err) else " (2 points)"
            ax.loglog([lo, hi], [c * lo ** a, c * hi ** a], "k-", lw=1,
                      label=f"fit: G/B = {c:.2g} (z - z_c)^{a:.2f}{error}")
        ax.set_xlabel("z - z_c")
        ax.set_ylabel("G / B")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
        fig.suptitle(f"{dim}D, mu = 0: G/B against z - z_c (z_c of each run)")
        save(fig, out, f"moduli_{dim}d")


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    points = rows_if_present(os.path.join(out, "jamming_points.csv"))
    states = rows_if_present(os.path.join(out, "states.csv"))
    dist = rows_if_present(os.path.join(out, "distributions.csv"))
    if not points:
        sys.exit(f"{out}: no jamming_points.csv (run loosepack aggregate first)")
    jamming_points(out, points)
    collapse(out, states)
    power_laws(out, points, rows_if_present(os.path.join(out, "power_laws.csv")))
    distributions(out, dist)
    sliding_fraction(out, points)
    z_phi_histories(out, states)
    moduli(out, rows_if_present(os.path.join(out, "moduli.csv")),
           rows_if_present(os.path.join(out, "power_laws.csv")))


if __name__ == "__main__":
    main()
