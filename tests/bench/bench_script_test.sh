#!/usr/bin/env bash
# scripts/bench on two small benchmarks: it writes Google Benchmark JSON with the context and
# every repetition, compares a second run against the first with compare.py's U test, and
# rejects bad arguments with exit 2 without writing anything.
#   bench_script_test.sh BUILD_DIR
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
export SIGHTLINE_BUILD_DIR="$1"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
filter='BM_LosPoints|BM_PicIteration/K:256/H:20/threads:1/'
bench() { "$root/scripts/bench" "$@"; }
check() {
  if ! eval "$1"; then
    echo "FAILED: $2" >&2
    exit 1
  fi
}

bench --repetitions 2 --filter "$filter" --out "$tmp/a.json" >"$tmp/a.log"
/usr/bin/python3 - "$tmp/a.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert {"date", "host_name", "num_cpus", "mhz_per_cpu", "caches"} <= d["context"].keys(), d["context"]
runs = [b for b in d["benchmarks"] if b["run_type"] == "iteration"]
medians = [b for b in d["benchmarks"] if b.get("aggregate_name") == "median"]
assert len(runs) == 4 and len(medians) == 2, (len(runs), len(medians))
assert all(b["items_per_second"] > 0 for b in runs if "BM_PicIteration" in b["name"])
PY
bench --repetitions 2 --filter "$filter" --out "$tmp/b.json" --against "$tmp/a.json" >"$tmp/b.log"
check 'grep -q "BM_PicIteration/K:256/H:20/threads:1/real_time_pvalue" "$tmp/b.log"' "no U test row: $(cat "$tmp/b.log")"
check 'grep -q "OVERALL_GEOMEAN" "$tmp/b.log"' "no compare.py table"

for bad in "--repetitions 1" "--repetitions x" "--out /nonexistent/dir/x.json" "--against $tmp/missing.json" "--frobnicate"; do
  out=(--out "$tmp/bad.json")
  [[ "$bad" == --out* ]] && out=()
  rc=0
  # shellcheck disable=SC2086
  bench --filter "$filter" "${out[@]}" $bad >/dev/null 2>"$tmp/err" || rc=$?
  check '[ "$rc" -eq 2 ]' "$bad: exit $rc, expected 2"
  check '[ "$(wc -l <"$tmp/err")" -eq 1 ] && grep -q "^scripts/bench: " "$tmp/err"' "$bad: not one error line: $(cat "$tmp/err")"
  check '[ ! -e "$tmp/bad.json" ]' "$bad: wrote a record"
done
# scripts/bench_ab: a binary against itself gives one row per benchmark with a ratio.
bin="$SIGHTLINE_BUILD_DIR/bin/sightline_bench"
"$root/scripts/bench_ab" "$bin" "$bin" --filter "$filter" --rounds 2 --min-time 0.05 >"$tmp/ab.log"
check 'grep -Eq "^BM_PicIteration/K:256/H:20/threads:1/real_time +[0-9.e+]+ +[0-9.e+]+ +[0-9]+\.[0-9]{3}$" "$tmp/ab.log"' \
  "bench_ab: no ratio row: $(cat "$tmp/ab.log")"
for bad in "--rounds 0" "--filter NoSuchBenchmark"; do
  rc=0
  # shellcheck disable=SC2086
  "$root/scripts/bench_ab" "$bin" "$bin" --filter "$filter" $bad >/dev/null 2>"$tmp/err" || rc=$?
  check '[ "$rc" -eq 2 ] && [ "$(wc -l <"$tmp/err")" -eq 1 ]' "bench_ab $bad: exit $rc, $(cat "$tmp/err")"
done
echo "bench script: ok"
