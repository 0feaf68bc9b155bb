#!/usr/bin/env bash
# Slow checks, kept out of scripts/test.sh: the many-seed statistical tests (label `slow`), every
# Google Benchmark program, and a bounded libFuzzer run of the DBC parser.
#   scripts/slow-checks.sh [--fuzz-seconds N] [--skip-bench] [--skip-fuzz]
set -euo pipefail
cd "$(dirname "$0")/.."
fuzz_seconds=60
bench=1
fuzz=1
while [ $# -gt 0 ]; do
  case "$1" in
    --fuzz-seconds) fuzz_seconds="$2"; shift 2 ;;
    --skip-bench) bench=0; shift ;;
    --skip-fuzz) fuzz=0; shift ;;
    *) echo "slow-checks: unknown option $1" >&2; exit 1 ;;
  esac
done
bash scripts/install-deps.sh
jobs=$(nproc)

echo "== slow tests (ctest -L slow)"
cmake -S . -B build/slow -DCMAKE_BUILD_TYPE=Release -DCHICANE_WERROR=ON -DCHICANE_SLOW_TESTS=ON >/dev/null
cmake --build build/slow -j"$jobs"
ctest --test-dir build/slow --output-on-failure -L slow --timeout 3600

if [ "$bench" -eq 1 ]; then
  echo "== benchmarks (results in build/slow/bench/*.json)"
  for b in build/slow/bench/*; do
    [ -x "$b" ] && [ ! -d "$b" ] || continue
    case "$b" in *.json) continue ;; esac
    echo "-- $b"
    "$b" --benchmark_out="$b.json" --benchmark_out_format=json
  done
fi

if [ "$fuzz" -eq 1 ]; then
  echo "== libFuzzer: DBC parser for ${fuzz_seconds} s"
  cmake -S . -B build/fuzz -DCMAKE_CXX_COMPILER=clang++ -DCHICANE_BUILD_FUZZERS=ON \
    -DCHICANE_BUILD_TESTS=OFF -DCHICANE_BUILD_BENCHMARKS=OFF >/dev/null
  cmake --build build/fuzz -j"$jobs" --target dbc_parse_fuzzer
  mkdir -p build/fuzz/corpus
  build/fuzz/actuation/fuzz/dbc_parse_fuzzer -max_total_time="$fuzz_seconds" -max_len=4096 \
    build/fuzz/corpus data/dbc
fi
