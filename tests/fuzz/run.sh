#!/usr/bin/env bash
# Builds the libFuzzer target for the scenario parser with clang (-DSIGHTLINE_FUZZ=ON:
# -fsanitize=fuzzer,address,undefined) and runs it for a fixed time, seeded with
# experiments/scenarios and examples/scenarios (a scene of shapes). Non-zero when the fuzzer finds a crash, a leak, a hang, a sanitizer
# report or a parser promise broken (see scenario_fuzz.cc); the input is kept and printed.
#
# Usage: tests/fuzz/run.sh [BUILD_DIR (default build-fuzz)] [SECONDS (default 60)]
# Replay a finding: BUILD_DIR/bin/sightline_scenario_fuzz BUILD_DIR/fuzz-artifacts/crash-...
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$root/build-fuzz}"
seconds="${2:-60}"
command -v clang++ >/dev/null || { echo "fuzz: clang++ not found (scripts/setup installs clang)" >&2; exit 1; }

CXX=clang++ cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSIGHTLINE_FUZZ=ON \
  -DSIGHTLINE_BUILD_TESTS=OFF -DSIGHTLINE_BUILD_BENCH=OFF >/dev/null
cmake --build "$build" --target sightline_scenario_fuzz -j "$(nproc)"

# A fresh working corpus each run (libFuzzer adds what it finds to the first directory); the
# seeds directory is only read.
corpus="$build/fuzz-corpus"
artifacts="$build/fuzz-artifacts"
rm -rf "$corpus" "$artifacts"
mkdir -p "$corpus" "$artifacts"
log="$build/fuzz.log"
rc=0
timeout $((seconds + 120)) "$build/bin/sightline_scenario_fuzz" \
  -max_total_time="$seconds" -timeout=10 -rss_limit_mb=4096 -max_len=16384 \
  -dict="$root/tests/fuzz/scenario.dict" -print_final_stats=1 -artifact_prefix="$artifacts/" \
  "$corpus" "$root/experiments/scenarios" "$root/examples/scenarios" >"$log" 2>&1 || rc=$?
runs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")"
per_s="$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log")"
cov="$(grep -o 'cov: [0-9]*' "$log" | tail -1 || true)"
if ((rc != 0)) || [[ -n "$(ls -A "$artifacts")" ]]; then
  tail -n 60 "$log" >&2
  for f in "$artifacts"/*; do
    [[ -f "$f" ]] || continue
    echo "fuzz: finding $f:" >&2
    head -c 2000 "$f" | od -c | head -n 40 >&2
  done
  echo "fuzz: FAIL: scenario parser: exit $rc after ${runs:-?} executions; see $log" >&2
  exit 1
fi
echo "fuzz: scenario parser: ${runs:-?} executions in ${seconds} s (${per_s:-?}/s), $cov, corpus $(ls "$corpus" | wc -l) inputs, no findings" >&2
