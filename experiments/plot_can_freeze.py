#!/usr/bin/python3
"""The paper's CAN figure of its crash, from `chicane sim --candump` logs: the ct_report rolling
counter, the Raptor's sys_state, throttle, brake pressure and engine speed against time, one
column per run (e.g. a stack freeze with the CAN writer on and off):

    chicane sim ... --fault stack-freeze@8+2 --can-writer off --candump A/can.log --out A
    chicane sim ... --fault stack-freeze@8+2 --can-writer on  --candump B/can.log --out B
    /usr/bin/python3 experiments/plot_can_freeze.py OUT.png A B --labels "writer off" "writer on" \\
        [--dbc data/dbc/CAN1-INDY-V14.dbc] [--chicane build/release/bin/chicane] [--from 7 --to 20]

The frames are decoded by `chicane can decode` (one JSON object per frame). Times are the run's
simulated time (the log's time minus the summary's pre-roll, 15 s). Needs Debian's
python3-matplotlib (system interpreter /usr/bin/python3).
"""
import argparse
import json
import os
import shutil
import subprocess
import sys

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError as e:  # pragma: no cover
    sys.exit(f"plot_can_freeze.py: cannot import {e.name}: run it with /usr/bin/python3 "
             "(Debian package python3-matplotlib)")

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
PRE_ROLL_S = 15.0  # sim::ClosedLoopOptions::raptor_pre_roll_s: candump time = sim time + pre-roll

# (message, signal, axis label)
SERIES = [
    ("ct_report", "ct_state_rolling_counter", "ct_report counter"),
    ("misc_report", "sys_state", "Raptor sys_state"),
    ("accelerator_cmd", "acc_pedal_cmd", "throttle cmd [%]"),
    ("brake_pressure_report", "brake_pressure_fdbk_front", "brake front [kPa]"),
    ("pt_report_1", "engine_speed_rpm", "engine speed [rpm]"),
]


def find_chicane(explicit):
    if explicit:
        return explicit
    for c in ["build/release/bin/chicane", "build/bin/chicane", "build/can/bin/chicane"]:
        p = os.path.join(ROOT, c)
        if os.path.exists(p):
            return p
    p = shutil.which("chicane")
    if p:
        return p
    sys.exit("plot_can_freeze.py: no chicane executable found (give --chicane)")


def decode(chicane, dbc, log):
    out = subprocess.run([chicane, "can", "decode", "--dbc", dbc, "--skip-unknown", log],
                         check=True, capture_output=True, text=True).stdout
    series = {(m, s): ([], []) for m, s, _ in SERIES}
    for line in out.splitlines():
        j = json.loads(line)
        for (m, s), (ts, vs) in series.items():
            if j.get("name") == m and s in j.get("signals", {}):
                ts.append(j["t_s"] - PRE_ROLL_S)
                vs.append(j["signals"][s])
    return series


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("dirs", nargs="+", help="`chicane sim` output directories holding can.log")
    ap.add_argument("--labels", nargs="*")
    ap.add_argument("--log-name", default="can.log")
    ap.add_argument("--dbc", default=os.path.join(ROOT, "data/dbc/CAN1-INDY-V14.dbc"))
    ap.add_argument("--chicane")
    ap.add_argument("--from", dest="t0", type=float, default=None, help="start of the time axis [s]")
    ap.add_argument("--to", dest="t1", type=float, default=None, help="end of the time axis [s]")
    a = ap.parse_args()
    labels = a.labels or [os.path.basename(os.path.normpath(d)) for d in a.dirs]
    if len(labels) != len(a.dirs):
        sys.exit("plot_can_freeze.py: one label per directory")
    chicane = find_chicane(a.chicane)
    fig, axes = plt.subplots(len(SERIES), len(a.dirs), figsize=(6.5 * len(a.dirs), 9), sharex=True, squeeze=False)
    for col, (d, label) in enumerate(zip(a.dirs, labels)):
        series = decode(chicane, a.dbc, os.path.join(d, a.log_name))
        summary = {}
        sp = os.path.join(d, "summary.json")
        if os.path.exists(sp):
            with open(sp) as f:
                summary = json.load(f)
        for row, (m, s, ylabel) in enumerate(SERIES):
            ax = axes[row][col]
            ts, vs = series[(m, s)]
            if a.t0 is not None or a.t1 is not None:
                keep = [i for i, t in enumerate(ts) if (a.t0 is None or t >= a.t0) and (a.t1 is None or t <= a.t1)]
                ts, vs = [ts[i] for i in keep], [vs[i] for i in keep]
            ax.step(ts, vs, where="post", lw=1.0)
            for f in summary.get("faults", []):
                if "@" in f:
                    kind, rest = f.split("@", 1)
                    start = float(rest.split("+")[0])
                    ax.axvline(start, color="tab:red", ls="--", lw=0.8)
                    if "+" in rest:
                        ax.axvline(start + float(rest.split("+")[1]), color="tab:green", ls="--", lw=0.8)
            if summary.get("raptor_emergency_t_s") is not None:
                ax.axvline(summary["raptor_emergency_t_s"], color="black", lw=0.8)
            if summary.get("can_writer_stop_t_s") is not None:
                ax.axvline(summary["can_writer_stop_t_s"], color="tab:purple", lw=0.8)
            if col == 0:
                ax.set_ylabel(ylabel)
            if row == 0:
                status = summary.get("status", "")
                ax.set_title(f"{label} ({status})" if status else label, fontsize=10)
        axes[-1][col].set_xlabel("time [s] (red dashed: freeze, green: freeze ends, black: Raptor emergency, "
                                 "purple: CAN writer's stop)", fontsize=8)
    fig.tight_layout()
    fig.savefig(a.out, dpi=130)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
