#!/usr/bin/env bash
# The main job on the embedded defaults: installs what is missing, builds Release, runs chicane.
# Default: an A/B comparison of two tunings of the paper's baseline (the two readings of its PID
# integral bound) on the embedded IMS track and raceline, 4 seeds, one lap at 56 m/s, with a plant
# whose tyres differ from what the controller believes; prints the paired table, writes out/ab/.
# Extra arguments replace the default subcommand, e.g. scripts/run.sh maneuver step-steer --speed 40
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh >&2
cmake -S . -B build/release -DCMAKE_BUILD_TYPE=Release -DCHICANE_WERROR=ON >/dev/null
cmake --build build/release -j"$(nproc)" --target chicane >&2
if [ $# -eq 0 ]; then
  set -- ab --a pp --b pp_integral_state_limit --laps 1 --seeds 4 --v-max 56 \
    --plant-vehicle config/av24_purdue_tyres.yaml --out out/ab
fi
exec build/release/bin/chicane "$@"
