#!/usr/bin/env bash
# Issue 6's closed-loop check, end to end: identify the tyres of one plant from an excitation log,
# then A/B the same controller with the prior vehicle file against the identified one, on that plant.
#
#   1. excitation: `chicane maneuver` sine-sweep and ramp-steer at several speeds on the PLANT
#      vehicle (open loop, the plant's sensor noise), concatenated into one log (1 s gaps between
#      manoeuvres: `chicane identify` splits the log into segments there, it never interpolates across);
#   2. `chicane identify` with the PRIOR as the prior and the plant as --truth-vehicle
#      -> OUT/ident/report.json, OUT/ident/identified.yaml;
#   3. `chicane ab --a A --b B --a-vehicle PRIOR --b-vehicle OUT/ident/identified.yaml
#      --plant-vehicle PLANT` -> OUT/ab/ab.json and the table;
#   4. OUT/stiffness.json and a table: per axle the prior, the truth and the identified stiffness at
#      the load of the data.
#
# Usage: experiments/identify_then_ab.sh [options] [-- extra chicane ab arguments]
#   --chicane BIN    chicane binary (default: $CHICANE, else build/release/bin/chicane)
#   --out DIR        output directory (default out/identify_then_ab)
#   --plant FILE     vehicle of the simulated car (default config/av24_purdue_tyres.yaml)
#   --prior FILE     vehicle the stack believes before identification (default config/av24.yaml)
#   --a CTRL --b CTRL  controllers of the two sides (default mpc and mpc)
#   --seeds K        A/B noise seeds (default 2)      --laps N    laps per run (default 1)
#   --v-max V        speed cap [m/s] (default 56)     --max-time T  simulated time limit per run
#   --jobs J         parallel A/B processes (default 0 = cores)
#   --speeds "V..."  excitation speeds [m/s] (default "20 35 50")
#   --skip-ab        stop after the identification
# Exit code: 0 when the identification succeeded and every A/B run completed; else the failing
# step's code (identify 2 = a stiffness not identified, ab 2 = some run failed).
# Run from the repository root (relative paths are passed on as they are).
set -euo pipefail

chicane="${CHICANE:-build/release/bin/chicane}"
out=out/identify_then_ab
plant=config/av24_purdue_tyres.yaml
prior=config/av24.yaml
ctrl_a=mpc
ctrl_b=mpc
seeds=2
laps=1
v_max=56
max_time=""
jobs=0
speeds="20 35 50"
skip_ab=0
ab_extra=()

die() { echo "identify_then_ab: $*" >&2; exit 1; }
need_value() { [ $# -ge 2 ] || die "$1 needs a value"; }

while [ $# -gt 0 ]; do
  case "$1" in
    --chicane) need_value "$@"; chicane="$2"; shift 2 ;;
    --out) need_value "$@"; out="$2"; shift 2 ;;
    --plant) need_value "$@"; plant="$2"; shift 2 ;;
    --prior) need_value "$@"; prior="$2"; shift 2 ;;
    --a) need_value "$@"; ctrl_a="$2"; shift 2 ;;
    --b) need_value "$@"; ctrl_b="$2"; shift 2 ;;
    --seeds) need_value "$@"; seeds="$2"; shift 2 ;;
    --laps) need_value "$@"; laps="$2"; shift 2 ;;
    --v-max) need_value "$@"; v_max="$2"; shift 2 ;;
    --max-time) need_value "$@"; max_time="$2"; shift 2 ;;
    --jobs) need_value "$@"; jobs="$2"; shift 2 ;;
    --speeds) need_value "$@"; speeds="$2"; shift 2 ;;
    --skip-ab) skip_ab=1; shift ;;
    --) shift; ab_extra=("$@"); break ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) die "unknown option $1 (see --help)" ;;
  esac
done

[ -x "$chicane" ] || die "--chicane $chicane: not an executable (build it: cmake --build build/x --target chicane)"
[ -f "$plant" ] || die "--plant $plant: no such file"
[ -f "$prior" ] || die "--prior $prior: no such file"
[ -n "$speeds" ] || die "--speeds is empty"
for v in $speeds; do
  python3 -c "import sys; v = float(sys.argv[1]); sys.exit(0 if 10.0 <= v <= 80.0 else 1)" "$v" 2>/dev/null ||
    die "--speeds: $v is not a speed in [10, 80] m/s"
done

exc="$out/excitation"
mkdir -p "$exc"
echo "== 1. excitation on the plant $plant (speeds: $speeds m/s)"
# Steering scaled with 1/v^2 so every speed reaches a similar lateral acceleration: the sweep about
# 5 m/s^2 (0.02 rad at 30 m/s, 0.1-2 Hz, 40 s), the ramp-steer about 10 m/s^2 (0.04 rad at 30 m/s,
# reached in 10 s): front slip up to ~0.02-0.03 rad, well past the small-slip region the linear fit uses.
logs=()
seed=1
for v in $speeds; do
  amp=$(python3 -c "import sys; v = float(sys.argv[1]); print(round(0.02 * (30.0 / v) ** 2, 5))" "$v")
  steer=$(python3 -c "import sys; v = float(sys.argv[1]); print(round(0.04 * (30.0 / v) ** 2, 5))" "$v")
  rate=$(python3 -c "import sys; print(float(sys.argv[1]) / 10.0)" "$steer")
  "$chicane" maneuver sine-sweep --vehicle "$plant" --speed "$v" --amplitude "$amp" --f-start 0.1 --f-end 2 \
    --duration 40 --seed "$seed" --log "$exc/sweep_${v}.csv" > "$exc/sweep_${v}.json" ||
    die "sine-sweep at $v m/s failed (see $exc/sweep_${v}.json)"
  seed=$((seed + 1))
  "$chicane" maneuver ramp-steer --vehicle "$plant" --speed "$v" --steer "$steer" --ramp-rate "$rate" \
    --seed "$seed" --log "$exc/ramp_${v}.csv" > "$exc/ramp_${v}.json" ||
    die "ramp-steer at $v m/s failed (see $exc/ramp_${v}.json)"
  seed=$((seed + 1))
  logs+=("$exc/sweep_${v}.csv" "$exc/ramp_${v}.csv")
  echo "  $v m/s: sine-sweep amplitude $amp rad, ramp-steer to $steer rad"
done
# One log: time of each manoeuvre shifted to start 1 s after the previous one ended.
awk -F, 'BEGIN { OFS = ","; off = 0; last = 0 }
         FNR == 1 { if (NR == 1) print; else off = last + 1.0; next }
         { t = $1 + off; last = t; $1 = sprintf("%.6f", t); print }' "${logs[@]}" > "$exc/excitation.csv"
echo "  $(($(wc -l < "$exc/excitation.csv") - 1)) rows in $exc/excitation.csv"

echo "== 2. identification (prior $prior, truth $plant)"
rc=0
"$chicane" identify "$exc/excitation.csv" --map config/log_maps/chicane_maneuver.yaml --vehicle "$prior" \
  --truth-vehicle "$plant" --out "$out/ident" || rc=$?
[ "$rc" -eq 0 ] || die "chicane identify exited $rc (see $out/ident/report.json)"
identified="$out/ident/identified.yaml"
[ -f "$identified" ] || die "$identified was not written"

# Prior, truth and identified stiffness per axle (all at the load of the data used).
python3 - "$out/ident/report.json" "$out/stiffness.json" <<'EOF'
import json, sys
r = json.load(open(sys.argv[1]))
rows = {}
print("  axle    load [N]  prior [N/rad]  truth [N/rad]  identified [N/rad] (95 % CI)          error vs truth  prior vs truth")
for axle in ("front", "rear"):
    a = r["axles"][axle]
    c = a["cornering_stiffness_N_per_rad"]
    t = a["truth"]["cornering_stiffness_N_per_rad"]
    p = a["prior_stiffness_at_load_N_per_rad"]
    rows[axle] = {"load_of_data_N": a["load_of_data_N"], "prior_N_per_rad": p, "truth_N_per_rad": t,
                  "identified_N_per_rad": c["value"], "identified_ci95_N_per_rad": c["ci95"],
                  "identified_error_rel": c["value"] / t - 1.0, "prior_error_rel": p / t - 1.0,
                  "ci95_covers_truth": a["truth"]["ci95_covers_truth"],
                  "identified_per_load_per_rad": a["cornering_stiffness_per_load_per_rad"]["value"],
                  "truth_per_load_per_rad": a["truth"]["cornering_stiffness_per_load_per_rad"]}
    print(f"  {axle:6s} {a['load_of_data_N']:9.0f} {p:14.0f} {t:14.0f} {c['value']:12.0f} "
          f"[{c['ci95'][0]:.0f}, {c['ci95'][1]:.0f}]  {100 * (c['value'] / t - 1):+12.2f} % {100 * (p / t - 1):+12.1f} %")
v = r["validation"]
rows["validation"] = {"yaw_rate_rmse_radps": v["yaw_rate_rmse_radps"], "vy_rmse_mps": v["vy_rmse_mps"]}
rows["warnings"] = r.get("warnings", [])
print(f"  held-out yaw-rate RMSE: prior {v['yaw_rate_rmse_radps']['prior']:.4f}, identified "
      f"{v['yaw_rate_rmse_radps']['identified']:.4f} rad/s; vy RMSE prior {v['vy_rmse_mps']['prior']:.4f}, "
      f"identified {v['vy_rmse_mps']['identified']:.4f} m/s")
json.dump(rows, open(sys.argv[2], "w"), indent=2)
EOF
grep -A9 '^  front:' "$identified" | sed 's/^/  identified.yaml /' | grep -E 'pacejka_|cornering' || true

if [ "$skip_ab" -eq 1 ]; then
  echo "done (--skip-ab): $out/stiffness.json, $identified"
  exit 0
fi

echo "== 3. A/B: $ctrl_a with $prior against $ctrl_b with $identified, plant $plant"
ab_args=(ab --a "$ctrl_a" --b "$ctrl_b" --a-vehicle "$prior" --b-vehicle "$identified" --plant-vehicle "$plant"
         --laps "$laps" --seeds "$seeds" --v-max "$v_max" --jobs "$jobs" --out "$out/ab")
[ -n "$max_time" ] && ab_args+=(--max-time "$max_time")
rc=0
"$chicane" "${ab_args[@]}" "${ab_extra[@]}" || rc=$?
echo "stiffness: $out/stiffness.json; A/B: $out/ab/ab.json; plots: /usr/bin/python3 experiments/plot_ab.py $out/ab"
exit "$rc"
