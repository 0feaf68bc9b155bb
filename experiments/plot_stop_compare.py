#!/usr/bin/python3
"""Overlay of several `chicane sim` runs around their first safety event, e.g. the paper's
localization-loss behaviour (brake hard, hold steering) against the default controlled stop:

    /usr/bin/python3 experiments/plot_stop_compare.py OUT.png DIR_A DIR_B [...] [--labels A B ...]

Left: the cars on the track map near the event; right: speed, cross-track error, heading error and
yaw rate against the time since the event. Needs Debian's python3-matplotlib and python3-numpy
(system interpreter /usr/bin/python3).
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
    sys.exit(f"plot_stop_compare.py: cannot import {e.name}: run it with /usr/bin/python3 "
             "(Debian packages python3-matplotlib and python3-numpy)")

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_sim import track_bounds, load_log  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("dirs", nargs="+")
    ap.add_argument("--labels", nargs="*")
    ap.add_argument("--window-m", type=float, default=160.0, help="half-width of the map around the event [m]")
    a = ap.parse_args()
    labels = a.labels or [os.path.basename(os.path.normpath(d)) for d in a.dirs]
    if len(labels) != len(a.dirs):
        sys.exit("plot_stop_compare.py: one label per directory")
    runs = []
    for d in a.dirs:
        with open(os.path.join(d, "summary.json")) as f:
            s = json.load(f)
        runs.append((s, load_log(os.path.join(d, "log.csv"))))

    fig = plt.figure(figsize=(14, 8))
    gs = fig.add_gridspec(4, 2, width_ratios=[1.1, 1.4])
    ax_map = fig.add_subplot(gs[:, 0])
    axs = [fig.add_subplot(gs[i, 1]) for i in range(4)]
    track = runs[0][0].get("track_file")
    if track and os.path.exists(track) and not track.endswith(".kml"):
        left, right = track_bounds(track)
        ax_map.plot(left[:, 0], left[:, 1], "k", lw=1.0)
        ax_map.plot(right[:, 0], right[:, 1], "k", lw=1.0)
    rl = runs[0][0].get("raceline_file")
    if rl and os.path.exists(rl):
        r = np.genfromtxt(rl, delimiter=",", names=True)
        ax_map.plot(r["x_m"], r["y_m"], color="grey", ls=":", lw=0.8, label="raceline")
    centre = None
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, ((s, d), lab) in enumerate(zip(runs, labels)):
        c = colors[k % len(colors)]
        # The first safety event; without one (e.g. a stack freeze: the supervisor never runs), the
        # first injected fault ("kind@T[+D]"); else the start.
        ev = s.get("safety_events") or []
        faults = [float(f.split("@")[1].split("+")[0]) for f in s.get("faults", []) if "@" in f]
        t0 = ev[0]["t_s"] if ev else (min(faults) if faults else 0.0)
        i0 = min(np.searchsorted(d["time_s"], t0), len(d) - 1)
        if centre is None:
            centre = (d["x_m"][i0], d["y_m"][i0])
        m = d["time_s"] >= t0 - 1.0
        extra = f" - {s['status']}, stop {s['stop_distance_m']:.0f} m" if s.get("stop_distance_m") else f" - {s['status']}"
        ax_map.plot(d["x_m"][m], d["y_m"][m], color=c, lw=1.5, label=lab + extra)
        ax_map.plot(d["x_m"][i0], d["y_m"][i0], "o", color=c, mfc="none", ms=9)
        ax_map.plot(d["x_m"][-1], d["y_m"][-1], "s", color=c, ms=6)
        tt = d["time_s"][m] - t0
        axs[0].plot(tt, d["vx_mps"][m], color=c, label=lab)
        axs[1].plot(tt, d["cross_track_error_m"][m], color=c)
        axs[2].plot(tt, np.degrees(d["heading_error_rad"][m]), color=c)
        axs[3].plot(tt, d["yaw_rate_radps"][m], color=c)
    w = a.window_m
    ax_map.set_xlim(centre[0] - w, centre[0] + w)
    ax_map.set_ylim(centre[1] - w, centre[1] + w)
    ax_map.set_aspect("equal")
    ax_map.set_xlabel("x (east) [m]")
    ax_map.set_ylabel("y (north) [m]")
    ax_map.legend(fontsize=8, loc="best")
    ax_map.set_title("from 1 s before the first safety event or fault (circle) to the end (square)", fontsize=9)
    for ax, lab in zip(axs, ["speed [m/s]", "cross-track error [m]", "heading error [deg]", "yaw rate [rad/s]"]):
        ax.set_ylabel(lab)
        ax.axvline(0, color="#c0392b", ls="--", lw=0.8)
        ax.axhline(0, color="k", lw=0.4)
    axs[0].legend(fontsize=8)
    axs[-1].set_xlabel("time since the first safety event or fault [s]")
    fig.tight_layout()
    fig.savefig(a.out, dpi=130)
    print("wrote " + a.out)


if __name__ == "__main__":
    main()
