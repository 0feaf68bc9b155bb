#!/usr/bin/env bash
# The main job on the embedded defaults: installs what is missing, builds Release, runs chicane.
# Extra arguments replace the default subcommand, e.g. scripts/run.sh maneuver step-steer --speed 40
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh >&2
cmake -S . -B build/release -DCMAKE_BUILD_TYPE=Release -DCHICANE_WERROR=ON >/dev/null
cmake --build build/release -j"$(nproc)" --target chicane >&2
if [ $# -eq 0 ]; then
  set -- maneuver steady-state --speed 50 --steer 0.01
fi
exec build/release/bin/chicane "$@"
