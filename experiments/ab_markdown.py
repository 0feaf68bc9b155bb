#!/usr/bin/env python3
"""Markdown table of a `chicane ab` result: DIR/ab.json -> per-seed values of A and B, the paired
difference B - A with its confidence interval, for the chosen metrics.

  /usr/bin/python3 experiments/ab_markdown.py DIR/ab.json [--metrics xte_rms_m,speed_err_rms_mps,...]

Only the standard library (json). Missing values (a failed run, no lap) print as "-".
"""
import argparse
import json
import math
import sys

DEFAULT_METRICS = ("xte_rms_m,xte_max_abs_m,heading_err_rms_rad,speed_err_rms_mps,lap_time_mean_s,"
                   "ay_max_mps2,min_boundary_margin_m,left_track,laps_completed,cpu_time_s,"
                   "controller_time_p50_ms,controller_time_p99_ms")


def cell(v, digits=4):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    return f"{v:.{digits}g}"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("ab_json")
    ap.add_argument("--metrics", default=DEFAULT_METRICS, help="comma-separated metric names")
    args = ap.parse_args()
    try:
        with open(args.ab_json) as f:
            j = json.load(f)
    except (OSError, ValueError) as e:
        sys.exit(f"ab_markdown: {args.ab_json}: {e}")
    seeds = j.get("seeds", [])
    pct = round(100 * j.get("confidence", 0.95))
    a, b = j.get("a", {}), j.get("b", {})
    print(f"A = {a.get('controller')} (vehicle {a.get('vehicle_file') or 'sim default'}), "
          f"B = {b.get('controller')} (vehicle {b.get('vehicle_file') or 'sim default'}), "
          f"plant {j.get('conditions', {}).get('plant_vehicle_file') or 'each side''s vehicle'}; "
          f"seeds {seeds}; {j.get('status')}: {j.get('message')}")
    for side in ("a", "b"):
        outcomes = {}
        for r in j.get("runs", []):
            if r["side"] == side:
                k = r["status"] if r["completed"] else "FAILED"
                outcomes[k] = outcomes.get(k, 0) + 1
        print(f"{side.upper()} outcomes: " + ", ".join(f"{k} x{n}" for k, n in sorted(outcomes.items())))
    print()
    head = "| metric | " + " | ".join(f"A s{s}" for s in seeds) + " | " + " | ".join(f"B s{s}" for s in seeds)
    head += f" | mean A | mean B | B − A | {pct} % CI | sig. |"
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    metrics = j.get("metrics", {})
    for name in args.metrics.split(","):
        m = metrics.get(name)
        if m is None:
            continue
        ci = "-" if m.get("ci_low") is None else f"[{cell(m['ci_low'])}, {cell(m['ci_high'])}]"
        row = [name] + [cell(v) for v in m["a"]] + [cell(v) for v in m["b"]]
        row += [cell(m.get("mean_a")), cell(m.get("mean_b")), cell(m.get("mean_diff")), ci,
                "yes" if m.get("significant") else "no"]
        print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
