#!/usr/bin/env bash
# The main job on the embedded defaults: installs what is missing, builds Release, runs chicane.
# Default: the A/B comparison of the paper's baseline (pure pursuit + PID, config/controllers/pp.yaml)
# against the offset-free NMPC (config/controllers/mpc.yaml) on the embedded IMS track and raceline,
# 3 noise seeds, one lap at 56 m/s, on a plant whose tyres are 10 % below what both controllers
# believe (config/av24_tyres_minus10.yaml); prints the paired table, writes out/ab/. The MPC costs
# about 2.5 min CPU per lap on a 2.1 GHz core: about 6.5 min on a 2-core machine, build included.
# Extra arguments replace the default subcommand, e.g. scripts/run.sh maneuver step-steer --speed 40
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh >&2
cmake -S . -B build/release -DCMAKE_BUILD_TYPE=Release -DCHICANE_WERROR=ON >/dev/null
cmake --build build/release -j"$(nproc)" --target chicane >&2
if [ $# -eq 0 ]; then
  set -- ab --a pp --b mpc --laps 1 --seeds 3 --v-max 56 \
    --plant-vehicle config/av24_tyres_minus10.yaml --out out/ab
fi
exec build/release/bin/chicane "$@"
