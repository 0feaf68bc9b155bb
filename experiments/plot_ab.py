#!/usr/bin/python3
"""Overlay plots of one `chicane ab` comparison (DIR/ab.json, DIR/a/seed_K, DIR/b/seed_K).

    /usr/bin/python3 experiments/plot_ab.py DIR [--seed K] [--format png|pdf]

writes DIR/ab_trajectory.png (both cars of one seed, default the first, on the track map) and
DIR/ab_errors.png (cross-track error and speed error of A and B against distance along the
raceline, laps unwrapped), and prints the paths. The logs are the sim's log.csv
(docs/log_schema.md).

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
    sys.exit(f"plot_ab.py: cannot import {e.name}: run it with /usr/bin/python3 "
             "(Debian packages python3-matplotlib and python3-numpy)")

COLORS = {"a": "#1f77b4", "b": "#d62728"}


def load_log(path):
    if not os.path.exists(path):
        return None
    data = np.genfromtxt(path, delimiter=",", names=True)
    return data if data.size > 1 else None


def track_bounds(track_file):
    """Left and right boundaries of a centre-line track CSV x_m,y_m,w_tr_right_m,w_tr_left_m."""
    try:
        pts = np.loadtxt(track_file, delimiter=",", comments="#")
    except (OSError, ValueError):
        return None
    if pts.ndim != 2 or pts.shape[1] < 4:
        return None
    x, y, wr, wl = pts[:, 0], pts[:, 1], pts[:, 2], pts[:, 3]
    tx = np.gradient(np.r_[x[-1], x, x[0]])[1:-1]
    ty = np.gradient(np.r_[y[-1], y, y[0]])[1:-1]
    n = np.hypot(tx, ty)
    nx, ny = -ty / n, tx / n
    left = np.c_[x + wl * nx, y + wl * ny]
    right = np.c_[x - wr * nx, y - wr * ny]
    return np.vstack([left, left[:1]]), np.vstack([right, right[:1]])


def raceline_length(raceline_file):
    try:
        r = np.genfromtxt(raceline_file, delimiter=",", names=True)
        return float(r["s_m"][-1] + np.hypot(r["x_m"][0] - r["x_m"][-1], r["y_m"][0] - r["y_m"][-1]))
    except (OSError, ValueError, KeyError, IndexError):
        return None


def distance_along(d, length):
    """Arc length on the raceline, unwrapped over laps (s_m restarts at the start line)."""
    s = np.array(d["s_m"], dtype=float)
    jumps = np.r_[0.0, np.diff(s)]
    wrap = length if length else max(s.max(), 1.0)
    offset = np.cumsum(np.where(jumps < -0.5 * wrap, wrap, 0.0))
    return s + offset


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("dir")
    p.add_argument("--seed", type=int, default=None, help="seed to plot (default: the first of ab.json)")
    p.add_argument("--format", default="png", choices=["png", "pdf"])
    args = p.parse_args()
    ab_path = os.path.join(args.dir, "ab.json")
    if not os.path.exists(ab_path):
        sys.exit(f"plot_ab.py: {ab_path} not found (run `chicane ab ... --out {args.dir}` first)")
    with open(ab_path) as f:
        ab = json.load(f)
    seed = args.seed if args.seed is not None else ab["seeds"][0]
    label = {"a": f"A: {ab['a']['controller']}", "b": f"B: {ab['b']['controller']}"}
    logs, summaries = {}, {}
    for side in ("a", "b"):
        run_dir = os.path.join(args.dir, side, f"seed_{seed}")
        logs[side] = load_log(os.path.join(run_dir, "log.csv"))
        sp = os.path.join(run_dir, "summary.json")
        summaries[side] = json.load(open(sp)) if os.path.exists(sp) else None
        if logs[side] is None:
            print(f"plot_ab.py: no log for side {side} seed {seed} ({run_dir}): that run failed, see ab.json",
                  file=sys.stderr)
    if all(v is None for v in logs.values()):
        sys.exit("plot_ab.py: no logs to plot")
    ref = next(s for s in summaries.values() if s is not None)
    length = raceline_length(ref.get("raceline_file", ""))

    fig, ax = plt.subplots(figsize=(8, 8))
    bounds = track_bounds(ref.get("track_file", ""))
    if bounds is not None:
        for b in bounds:
            ax.plot(b[:, 0], b[:, 1], color="0.4", lw=0.8)
    for side, d in logs.items():
        if d is not None:
            ax.plot(d["x_m"], d["y_m"], color=COLORS[side], lw=1.0, label=label[side])
            ax.plot(d["x_m"][0], d["y_m"][0], "o", color=COLORS[side], ms=4)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"A/B trajectories, seed {seed}")
    ax.legend()
    out_traj = os.path.join(args.dir, f"ab_trajectory.{args.format}")
    fig.savefig(out_traj, dpi=150, bbox_inches="tight")
    plt.close(fig)

    fig, axs = plt.subplots(2, 1, figsize=(11, 6), sharex=True)
    for side, d in logs.items():
        if d is None:
            continue
        dist = distance_along(d, length)
        axs[0].plot(dist, d["cross_track_error_m"], color=COLORS[side], lw=0.8, label=label[side])
        axs[1].plot(dist, d["speed_error_mps"], color=COLORS[side], lw=0.8, label=label[side])
    axs[0].set_ylabel("cross-track error [m]\n(left +)")
    axs[1].set_ylabel("speed error [m/s]\n(v_ref - v)")
    axs[1].set_xlabel("distance along the raceline [m]")
    for a in axs:
        a.grid(alpha=0.3)
        a.axhline(0.0, color="0.5", lw=0.5)
    axs[0].legend(loc="upper right")
    axs[0].set_title(f"A/B tracking errors, seed {seed}")
    out_err = os.path.join(args.dir, f"ab_errors.{args.format}")
    fig.savefig(out_err, dpi=150, bbox_inches="tight")
    plt.close(fig)
    print(f"wrote {out_traj} and {out_err}")


if __name__ == "__main__":
    main()
