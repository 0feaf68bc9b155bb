#!/usr/bin/python3
"""Plots of one `chicane identify` run (DIR/report.json, DIR/samples.csv, DIR/curves.csv).

    /usr/bin/python3 experiments/plot_identification.py DIR [--format png|pdf]

writes DIR/fy_vs_slip.png (lateral force against slip angle per axle, coloured by speed, with the
small-slip linear fit, the identified and the prior tyre curve at the load of the data: the paper's
figure after Becker et al.), DIR/gg.png (the G-G diagram from the accelerometer's specific force)
and DIR/residuals.png (force residual against the identified curve, over slip angle and time).

The curves come from the C++ side (the shared tyre model), so no model equation is repeated here.
Needs Debian's python3-matplotlib and python3-numpy, which belong to the system interpreter
/usr/bin/python3 (a python3 earlier on PATH may not see them).
"""
import argparse
import json
import os
import sys

try:
    import numpy as np
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError as e:  # pragma: no cover
    sys.exit(f"plot_identification.py: cannot import {e.name}: run it with /usr/bin/python3 "
             "(Debian packages python3-matplotlib and python3-numpy)")


def read_csv(path):
    if not os.path.exists(path):
        sys.exit(f"plot_identification.py: {path} not found (run `chicane identify ... --out DIR` first)")
    data = np.genfromtxt(path, delimiter=",", names=True)
    if data.size == 0:
        sys.exit(f"plot_identification.py: {path} has no rows")
    return data


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir")
    ap.add_argument("--format", default="png", choices=["png", "pdf"])
    args = ap.parse_args()
    with open(os.path.join(args.dir, "report.json")) as f:
        report = json.load(f)
    s = read_csv(os.path.join(args.dir, "samples.csv"))
    c = read_csv(os.path.join(args.dir, "curves.csv"))
    used = s["usable"] > 0.5
    vmin, vmax = (np.min(s["vx_mps"][used]), np.max(s["vx_mps"][used])) if np.any(used) else (0, 1)

    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8))
    for ax, axle in zip(axes, ["front", "rear"]):
        a = report["axles"][axle]
        k = a["cornering_stiffness_N_per_rad"]
        sc = ax.scatter(s[f"alpha_{axle}_rad"][used], s[f"force_{axle}_N"][used] / 1e3, c=s["vx_mps"][used], s=2,
                        cmap="viridis", vmin=vmin, vmax=vmax, rasterized=True)
        lim = a["small_slip_limit_rad"]
        m = np.abs(c["alpha_rad"]) <= lim
        ax.plot(c["alpha_rad"][m], c[f"{axle}_linear_N"][m] / 1e3, "r-", lw=2,
                label=f"linear {k['value'] / 1e3:.0f} kN/rad [{k['ci95'][0] / 1e3:.0f}, {k['ci95'][1] / 1e3:.0f}]")
        ax.plot(c["alpha_rad"], c[f"{axle}_identified_N"] / 1e3, "k-", lw=1.5, label="identified curve")
        ax.plot(c["alpha_rad"], c[f"{axle}_prior_N"] / 1e3, "k--", lw=1, label="prior curve")
        amax = max(1.2 * float(np.max(np.abs(s[f"alpha_{axle}_rad"][used]))) if np.any(used) else 0.05, 1e-3)
        ax.set_xlim(-amax, amax)
        ax.set_xlabel(f"{axle} slip angle [rad]")
        ax.set_ylabel(f"{axle} axle lateral force [kN]")
        ident = "identifiable" if a["pacejka"]["identifiable"] else "Pacejka not identifiable"
        ax.set_title(f"{axle} axle at {a['load_of_data_N']:.0f} N ({ident})")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", fontsize=8)
    fig.colorbar(sc, ax=axes, label="vx [m/s]")
    fig.savefig(os.path.join(args.dir, f"fy_vs_slip.{args.format}"), dpi=130)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(5.5, 5.5))
    ax.scatter(s["ay_mps2"], s["ax_mps2"], c=s["vx_mps"], s=2, cmap="viridis", rasterized=True)
    ax.set_xlabel("lateral specific force ay [m/s²]")
    ax.set_ylabel("longitudinal specific force ax [m/s²]")
    ax.set_title("G-G diagram")
    ax.axis("equal")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(args.dir, f"gg.{args.format}"), dpi=130)
    plt.close(fig)

    fig, axes = plt.subplots(2, 2, figsize=(12, 6.5))
    for row, axle in enumerate(["front", "rear"]):
        r = s[f"residual_{axle}_N"]
        axes[row][0].scatter(s[f"alpha_{axle}_rad"][used], r[used], s=2, c="tab:blue", rasterized=True)
        axes[row][0].set_xlabel(f"{axle} slip angle [rad]")
        axes[row][0].set_ylabel(f"{axle} residual [N]")
        train = used & (s["training"] > 0.5)
        hold = used & (s["training"] < 0.5)
        axes[row][1].plot(s["t_s"][train], r[train], ".", ms=1, label="training")
        axes[row][1].plot(s["t_s"][hold], r[hold], ".", ms=1, label="held out")
        axes[row][1].set_xlabel("time [s]")
        axes[row][1].legend(loc="upper right", fontsize=8, markerscale=8)
        for ax in axes[row]:
            ax.grid(True, alpha=0.3)
    fig.suptitle("force residual against the identified curve")
    fig.tight_layout()
    fig.savefig(os.path.join(args.dir, f"residuals.{args.format}"), dpi=130)
    plt.close(fig)
    print(f"wrote {args.dir}/fy_vs_slip.{args.format}, gg.{args.format}, residuals.{args.format}")


if __name__ == "__main__":
    main()
