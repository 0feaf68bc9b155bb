#!/usr/bin/python3
"""Plots of one `chicane sim` run (DIR/summary.json and DIR/log.csv, columns in docs/log_schema.md).

    /usr/bin/python3 experiments/plot_sim.py DIR [--track FILE] [--format png|pdf]

writes DIR/trajectory.png (the car on the track map, stops and events marked), DIR/tracking.png
(cross-track error, heading error, speed with its reference and throttle against time, laps shaded
as in the paper's tracking figure, supervisor states and safety events marked) and DIR/gg.png (the
G-G diagram from the accelerometer's specific force).

Needs Debian's python3-matplotlib and python3-numpy, which belong to the system interpreter
/usr/bin/python3 (a python3 earlier on PATH may not see them).
"""
import argparse
import json
import math
import os
import sys

try:
    import numpy as np
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError as e:  # pragma: no cover
    sys.exit(f"plot_sim.py: cannot import {e.name}: run it with /usr/bin/python3 "
             "(Debian packages python3-matplotlib and python3-numpy)")

STATE_NAMES = {9: "nominal", 8: "caution", 10: "coordinated stop", 11: "controlled shutdown", 12: "emergency"}
STATE_COLORS = {8: "#f3d36b", 10: "#f0a35e", 11: "#9ecae1", 12: "#e06666"}
LAP_COLORS = ["#f2f2f2", "#e3ecf7", "#eaf4e4", "#f7ece3"]


def load_log(path):
    data = np.genfromtxt(path, delimiter=",", names=True)
    if data.size == 0:
        sys.exit(f"plot_sim.py: {path} has no rows")
    return data


def track_bounds(track_file):
    """Left and right boundaries of a centre-line track file x_m,y_m,w_tr_right_m,w_tr_left_m."""
    pts = np.loadtxt(track_file, delimiter=",", comments="#")
    x, y, wr, wl = pts[:, 0], pts[:, 1], pts[:, 2], pts[:, 3]
    tx = np.gradient(np.r_[x[-1], x, x[0]])[1:-1]
    ty = np.gradient(np.r_[y[-1], y, y[0]])[1:-1]
    n = np.hypot(tx, ty)
    nx, ny = -ty / n, tx / n
    left = np.c_[x + wl * nx, y + wl * ny]
    right = np.c_[x - wr * nx, y - wr * ny]
    return np.vstack([left, left[:1]]), np.vstack([right, right[:1]])


def shade_laps(ax, d):
    laps = d["lap"].astype(int)
    t = d["time_s"]
    for lap in np.unique(laps):
        m = laps == lap
        ax.axvspan(t[m][0], t[m][-1], color=LAP_COLORS[(lap - 1) % len(LAP_COLORS)], zorder=0, lw=0)


def shade_states(ax, d):
    st = d["supervisor_state"].astype(int)
    t = d["time_s"]
    start = 0
    for i in range(1, len(st) + 1):
        if i == len(st) or st[i] != st[start]:
            s = st[start]
            if s in STATE_COLORS:
                ax.axvspan(t[start], t[i - 1], color=STATE_COLORS[s], alpha=0.35, zorder=0, lw=0)
            start = i


def mark_events(ax, summary, label=False):
    for k, e in enumerate(summary.get("safety_events", [])):
        ax.axvline(e["t_s"], color="#c0392b", ls="--", lw=0.8)
        if label:
            ax.annotate(f"{e['kind']}\n-> {e['action']}", (e["t_s"], 1.0), xycoords=("data", "axes fraction"),
                        xytext=(3, -3 - 22 * (k % 3)), textcoords="offset points", fontsize=7, va="top",
                        color="#c0392b")


def plot_trajectory(d, summary, track_file, out):
    fig, ax = plt.subplots(figsize=(8, 8))
    if track_file and os.path.exists(track_file) and not track_file.endswith(".kml"):
        left, right = track_bounds(track_file)
        ax.plot(left[:, 0], left[:, 1], color="k", lw=0.8)
        ax.plot(right[:, 0], right[:, 1], color="k", lw=0.8, label="track boundaries")
    rl = summary.get("raceline_file")
    if rl and os.path.exists(rl):
        r = np.genfromtxt(rl, delimiter=",", names=True)
        ax.plot(r["x_m"], r["y_m"], color="#7f8c8d", lw=0.6, ls=":", label="raceline")
    sc = ax.scatter(d["x_m"], d["y_m"], c=d["vx_mps"], s=1.5, cmap="viridis", label="car (true)")
    fig.colorbar(sc, ax=ax, shrink=0.7, label="speed [m/s]")
    for e in summary.get("safety_events", []):
        i = min(np.searchsorted(d["time_s"], e["t_s"]), len(d) - 1)
        ax.plot(d["x_m"][i], d["y_m"][i], "o", mfc="none", mec="#c0392b", ms=9)
        ax.annotate(e["kind"], (d["x_m"][i], d["y_m"][i]), xytext=(8, 8), textcoords="offset points", fontsize=8,
                    color="#c0392b")
    ax.plot(d["x_m"][-1], d["y_m"][-1], "s", color="#c0392b" if summary.get("left_track") else "k", ms=6,
            label="end" + (" (left the track)" if summary.get("left_track") else ""))
    ax.set_aspect("equal")
    ax.set_xlabel("x (east) [m]")
    ax.set_ylabel("y (north) [m]")
    ax.set_title(f"{summary.get('controller', '?')}: {summary.get('status')} - {summary.get('message', '')}", fontsize=9)
    handles, labels = ax.get_legend_handles_labels()
    leg = ax.legend(handles, labels, loc="upper right", fontsize=8)
    for h in leg.legend_handles if hasattr(leg, "legend_handles") else leg.legendHandles:
        if hasattr(h, "set_sizes"):
            h.set_sizes([20])
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)


def plot_tracking(d, summary, out):
    t = d["time_s"]
    fig, axs = plt.subplots(4, 1, figsize=(12, 10), sharex=True)
    panels = [
        (d["cross_track_error_m"], "cross-track error [m]"),
        (np.degrees(d["heading_error_rad"]), "heading error [deg]"),
    ]
    for ax, (y, lab) in zip(axs[:2], panels):
        shade_laps(ax, d)
        shade_states(ax, d)
        ax.plot(t, y, lw=0.8, color="#1f77b4")
        ax.axhline(0, color="k", lw=0.5)
        ax.set_ylabel(lab)
    ax = axs[2]
    shade_laps(ax, d)
    shade_states(ax, d)
    ax.plot(t, d["v_ref_mps"], lw=0.9, color="#d62728", label="target (v_ref)")
    ax.plot(t, d["vx_mps"], lw=0.9, color="#2ca02c", label="actual")
    ax.set_ylabel("speed [m/s]")
    ax.legend(loc="lower right", fontsize=8)
    ax = axs[3]
    shade_laps(ax, d)
    shade_states(ax, d)
    ax.plot(t, d["throttle_cmd_pct"], lw=0.8, color="#9467bd", label="throttle cmd [%]")
    ax.plot(t, d["brake_cmd_kPa"] / 20.0, lw=0.8, color="#8c564b", label="brake cmd [kPa / 20]")
    ax.set_ylabel("throttle, brake")
    ax.legend(loc="upper right", fontsize=8)
    ax.set_xlabel("time [s]")
    for k, ax in enumerate(axs):
        mark_events(ax, summary, label=(k == 0))
    laps = summary.get("laps", [])
    title = "; ".join(f"lap {l['lap']}: {l['time_s']:.1f} s, xte [{l['xte_min_m']:.2f}, {l['xte_max_m']:.2f}] m"
                      for l in laps) or summary.get("message", "")
    states = sorted({int(s) for s in d["supervisor_state"]} - {9})
    if states:
        title += " | shaded: " + ", ".join(STATE_NAMES.get(s, str(s)) for s in states)
    axs[0].set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)


def plot_gg(d, summary, out):
    fig, ax = plt.subplots(figsize=(6, 6))
    sc = ax.scatter(d["ay_mps2"], d["ax_mps2"], c=d["vx_mps"], s=2, cmap="viridis")
    fig.colorbar(sc, ax=ax, label="speed [m/s]")
    ay_max = summary.get("ay_max_mps2")
    lim = max(20.0, float(np.nanmax(np.abs(np.r_[d["ax_mps2"], d["ay_mps2"]]))) * 1.1)
    ax.add_patch(plt.Circle((0, 0), 18.0, fill=False, ls="--", color="grey", lw=0.8))
    ax.annotate("18 m/s² (paper's measured ay max)", (0, 18.0), ha="center", va="bottom", fontsize=7, color="grey")
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.axhline(0, color="k", lw=0.5)
    ax.axvline(0, color="k", lw=0.5)
    ax.set_xlabel("lateral specific force ay [m/s²]")
    ax.set_ylabel("longitudinal specific force ax [m/s²]")
    ax.set_title(f"G-G diagram (ay max while nominal {ay_max:.1f} m/s²)" if ay_max else "G-G diagram", fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir", help="output directory of `chicane sim`")
    ap.add_argument("--track", help="centre-line track CSV (default: the summary's track_file)")
    ap.add_argument("--format", default="png", choices=["png", "pdf", "svg"])
    a = ap.parse_args()
    summary_path = os.path.join(a.dir, "summary.json")
    log_path = os.path.join(a.dir, "log.csv")
    for p in (summary_path, log_path):
        if not os.path.exists(p):
            sys.exit(f"plot_sim.py: {p} not found (run `chicane sim --out {a.dir}` first)")
    with open(summary_path) as f:
        summary = json.load(f)
    d = load_log(log_path)
    track = a.track or summary.get("track_file")
    outs = [os.path.join(a.dir, f"{n}.{a.format}") for n in ("trajectory", "tracking", "gg")]
    plot_trajectory(d, summary, track, outs[0])
    plot_tracking(d, summary, outs[1])
    plot_gg(d, summary, outs[2])
    print("wrote " + " ".join(outs))


if __name__ == "__main__":
    main()
