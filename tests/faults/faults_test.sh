#!/usr/bin/env bash
# Fault injection for `sightline sweep` and `sightline merge` (docs/usage.md, "Files": "nothing
# lost"):
#   1. SIGKILL a sweep mid-run, tear its last line, resume: tables byte-identical to an
#      uninterrupted sweep's, runs.jsonl holds every run once, no torn line.
#   2. The same for one shard of a two-shard sweep, then merge.
#   3. An output directory that cannot be written (a read-only bind mount, which stops root
#      too; else chattr +i), a regular file where the directory should be, a parent that is a
#      file, a path under /proc: one-line error naming the path, exit 2, files already there
#      unchanged.
#   4. A corrupt line in the middle of runs.jsonl: sweep and merge exit 2 with an error naming
#      the file and the line, and leave the file as it was.
#   5. A second sweep on a runs file another sweep is writing: exit 2, no record twice; a
#      record repeated by hand is counted once.
#   6. Never mixed: resuming with another configuration, or merging a shard run with another
#      configuration: exit 2 naming the file, the line and the hash; the runs file unchanged.
#
# Usage: tests/faults/faults_test.sh [path/to/sightline]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bin="${1:-$root/build/bin/sightline}"
started=$SECONDS
[[ -x "$bin" ]] || { echo "faults_test: no sightline binary at $bin" >&2; exit 1; }
command -v python3 >/dev/null || { echo "faults_test: python3 not found" >&2; exit 1; }
while read -r v; do unset "$v"; done < <(compgen -e | grep '^SLURM_' || true)

tmp="$(mktemp -d /tmp/sightline-faults.XXXXXX)"
victim=""
cleanup() {
  [[ -z "$victim" ]] || kill -KILL "$victim" 2>/dev/null || true
  [[ ! -d "$tmp/immutable" ]] || chattr -R -i "$tmp/immutable" 2>/dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT

passed=0 failed=0
ok() { echo "faults_test: ok: $*" >&2; passed=$((passed + 1)); }
bad() { echo "faults_test: FAIL: $*" >&2; failed=$((failed + 1)); }

# Big enough to take several seconds on 2 cores, so a kill lands mid-run.
flags=(--scenarios s1_trees,s2_flying_obstacles --variants full,pid --seeds 8 --threads 2 --quiet)
total=32
# What the uninterrupted sweep of full and pid writes: Table IV (full against pid) alone, since a
# plain sweep's tables are the paper's comparisons whose variants ran.
tables=(table_pic.json table_robustness.json report.md)

lines() { [[ -f "$1" ]] && wc -l < "$1" || echo 0; }

# Checks a runs file: every line a complete record, no (scenario, variant, seed) twice, and
# exactly `want` records.
check_runs() {
  python3 - "$@" <<'PY'
import json, sys
want = int(sys.argv[1])
seen, n = set(), 0
for path in sys.argv[2:]:
    data = open(path, "rb").read()
    if data and not data.endswith(b"\n"):
        sys.exit(f"{path}: last line has no newline")
    for i, line in enumerate(data.decode().splitlines(), 1):
        r = json.loads(line)
        key = (r["scenario"], r["variant"], r["seed"])
        if key in seen:
            sys.exit(f"{path}:{i}: duplicate record {key}")
        seen.add(key)
        n += 1
if n != want:
    sys.exit(f"{n} records, want {want}")
PY
}

same_tables() {  # same_tables REF DIR WHAT
  local f
  # The same table files, no more (a table of comparisons that did not run would be one).
  if [[ "$(cd "$1" && ls table_*.json)" != "$(cd "$2" && ls table_*.json)" ]]; then
    bad "$3: its table files differ from the uninterrupted sweep's: $(cd "$2" && ls table_*.json | tr '\n' ' ')"; return
  fi
  for f in "${tables[@]}"; do
    if ! cmp -s "$1/$f" "$2/$f"; then bad "$3: $f differs from the uninterrupted sweep's"; return; fi
  done
  ok "$3: tables and report.md identical to the uninterrupted sweep's"
}

# Starts `sightline sweep ARGS...` and SIGKILLs it once `file` holds at least `at` records.
kill_mid_run() {
  local file="$1" at="$2"; shift 2
  "$bin" sweep "$@" &
  victim=$!
  local deadline=$((SECONDS + 120))
  while (($(lines "$file") < at)) && kill -0 "$victim" 2>/dev/null && ((SECONDS < deadline)); do
    sleep 0.05
  done
  kill -KILL "$victim" 2>/dev/null || true
  wait "$victim" 2>/dev/null || true
  victim=""
}

# --- the reference: one uninterrupted sweep --------------------------------------------------
"$bin" sweep "${flags[@]}" --out "$tmp/ref"
check_runs "$total" "$tmp/ref/runs.jsonl" && ok "reference sweep: $total records" || bad "reference runs.jsonl"

# --- 1. SIGKILL a sweep, tear the last line, resume -------------------------------------------
kill_mid_run "$tmp/killed/runs.jsonl" 4 "${flags[@]}" --out "$tmp/killed"
n="$(lines "$tmp/killed/runs.jsonl")"
if ((n >= 1 && n < total)) && [[ ! -f "$tmp/killed/table_pic.json" ]]; then
  ok "sweep killed mid-run with $n/$total runs recorded"
else
  bad "the kill did not land mid-run ($n/$total records)"
fi
# What a kill during a write leaves: half a record without its newline.
head -n 1 "$tmp/killed/runs.jsonl" | head -c 150 >> "$tmp/killed/runs.jsonl"
"$bin" sweep "${flags[@]}" --out "$tmp/killed" && ok "resumed sweep exit 0" || bad "resumed sweep failed"
check_runs "$total" "$tmp/killed/runs.jsonl" && ok "resumed runs.jsonl: $total records, none twice, none torn" ||
  bad "resumed runs.jsonl"
same_tables "$tmp/ref" "$tmp/killed" "killed and resumed sweep"
# Killed twice in a row, early and late, still converges to the same tables.
kill_mid_run "$tmp/twice/runs.jsonl" 2 "${flags[@]}" --out "$tmp/twice"
kill_mid_run "$tmp/twice/runs.jsonl" $((total - 4)) "${flags[@]}" --out "$tmp/twice"
"$bin" sweep "${flags[@]}" --out "$tmp/twice" || bad "sweep after two kills failed"
check_runs "$total" "$tmp/twice/runs.jsonl" && same_tables "$tmp/ref" "$tmp/twice" "sweep killed twice" ||
  bad "runs.jsonl after two kills"

# --- 2. SIGKILL one shard of two, resume it, merge -------------------------------------------
"$bin" sweep "${flags[@]}" --shard 0 --num-shards 2 --out "$tmp/shards"
kill_mid_run "$tmp/shards/runs-shard-1.jsonl" 3 "${flags[@]}" --shard 1 --num-shards 2 --out "$tmp/shards"
n="$(lines "$tmp/shards/runs-shard-1.jsonl")"
((n >= 1 && n < total / 2)) && ok "shard 1 killed mid-run with $n/$((total / 2)) runs recorded" ||
  bad "the shard kill did not land mid-run ($n/$((total / 2)))"
SLURM_ARRAY_TASK_ID=1 SLURM_ARRAY_TASK_COUNT=2 "$bin" sweep "${flags[@]}" --out "$tmp/shards" ||
  bad "resumed shard (from SLURM_ARRAY_TASK_ID/COUNT) failed"
check_runs $((total / 2)) "$tmp/shards/runs-shard-1.jsonl" || bad "resumed shard's runs file"
check_runs "$total" "$tmp/shards"/runs-shard-*.jsonl && ok "shards hold every run once" || bad "shard files"
"$bin" merge "$tmp/shards" --out "$tmp/merged" 2>/dev/null || bad "merge failed"
same_tables "$tmp/ref" "$tmp/merged" "killed shard, resumed, merged"

# --- 3. output that cannot be written --------------------------------------------------------
# expect_exit2 WHAT WANT_IN_MESSAGE COMMAND...: exit 2, one stderr line containing WANT.
expect_exit2() {
  local what="$1" want="$2"; shift 2
  local rc=0
  "$@" 2>"$tmp/stderr" >/dev/null || rc=$?
  local msg; msg="$(cat "$tmp/stderr")"
  if ((rc == 2)) && [[ "$(wc -l < "$tmp/stderr")" -eq 1 && "$msg" == *"$want"* ]]; then
    ok "$what: exit 2: $msg"
  else
    bad "$what: want exit 2 and one line naming '$want'; got exit $rc: $msg"
  fi
}
snapshot() { (cd "$1" && find . -type f -print0 | sort -z | xargs -0 sha256sum); }

more=(--scenarios s1_trees,s2_flying_obstacles --variants full,pid --seeds 9 --threads 2 --quiet)
cp -a "$tmp/ref" "$tmp/ro"
before="$(snapshot "$tmp/ro")"
# A read-only bind mount in a private mount namespace: root cannot write there either, and the
# mount vanishes with the namespace.
ro_run() {
  unshare --mount --propagation private sh -c \
    'mount --bind "$1" "$1" && mount -o remount,bind,ro "$1" "$1" && shift && exec "$@"' sh "$@"
}
if ro_run "$tmp/ro" true 2>/dev/null; then
  expect_exit2 "sweep into a read-only directory" "$tmp/ro" ro_run "$tmp/ro" "$bin" sweep "${more[@]}" --out "$tmp/ro"
  expect_exit2 "merge into a read-only directory" "$tmp/ro" ro_run "$tmp/ro" "$bin" merge "$tmp/ref" --out "$tmp/ro"
  expect_exit2 "sweep into a new folder in a read-only directory" "$tmp/ro/sub" \
    ro_run "$tmp/ro" "$bin" sweep "${more[@]}" --out "$tmp/ro/sub"
  [[ "$(snapshot "$tmp/ro")" == "$before" ]] && ok "read-only directory: files unchanged" ||
    bad "read-only directory: files changed"
elif mkdir -p "$tmp/immutable" && cp -a "$tmp/ref/." "$tmp/immutable/" && chattr +i "$tmp/immutable" 2>/dev/null; then
  before="$(snapshot "$tmp/immutable")"
  expect_exit2 "sweep into an immutable directory" "$tmp/immutable" "$bin" sweep "${more[@]}" --out "$tmp/immutable"
  expect_exit2 "merge into an immutable directory" "$tmp/immutable" "$bin" merge "$tmp/ref" --out "$tmp/immutable"
  chattr -i "$tmp/immutable"
  [[ "$(snapshot "$tmp/immutable")" == "$before" ]] && ok "immutable directory: files unchanged" ||
    bad "immutable directory: files changed"
else
  bad "cannot make a directory read-only for root here (no mount namespace, no chattr +i)"
fi
printf 'not a directory\n' > "$tmp/afile"
expect_exit2 "--out is a regular file" "$tmp/afile" "$bin" sweep "${more[@]}" --out "$tmp/afile"
expect_exit2 "--out under a regular file" "$tmp/afile/sub" "$bin" sweep "${more[@]}" --out "$tmp/afile/sub"
expect_exit2 "merge --out under a regular file" "$tmp/afile/sub" "$bin" merge "$tmp/ref" --out "$tmp/afile/sub"
expect_exit2 "--out under /proc" "/proc/sightline-no-such/out" "$bin" sweep "${more[@]}" --out /proc/sightline-no-such/out
[[ "$(cat "$tmp/afile")" == "not a directory" ]] && ok "the file in the way is unchanged" || bad "the file in the way changed"
expect_exit2 "merge of a missing directory" "$tmp/no-such-dir" "$bin" merge "$tmp/no-such-dir" --out "$tmp/m2"

# --- 4. a corrupt line in the middle of runs.jsonl ---------------------------------------------
cp -a "$tmp/ref" "$tmp/corrupt"
python3 - "$tmp/corrupt/runs.jsonl" <<'PY'
import sys
path = sys.argv[1]
lines = open(path).read().splitlines(True)
lines[6] = lines[6][: len(lines[6]) // 2] + "\n"   # line 7 cut in half, newline kept
open(path, "w").write("".join(lines))
PY
before="$(sha256sum < "$tmp/corrupt/runs.jsonl")"
expect_exit2 "sweep over a corrupt runs.jsonl" "$tmp/corrupt/runs.jsonl:7:" "$bin" sweep "${flags[@]}" --out "$tmp/corrupt"
expect_exit2 "merge of a corrupt runs.jsonl" "$tmp/corrupt/runs.jsonl:7:" "$bin" merge "$tmp/corrupt" --out "$tmp/m3"
[[ "$(sha256sum < "$tmp/corrupt/runs.jsonl")" == "$before" ]] && ok "the corrupt runs.jsonl is left as it was" ||
  bad "the corrupt runs.jsonl was changed"

# --- 5. two sweeps on one runs file ----------------------------------------------------------
"$bin" sweep "${flags[@]}" --out "$tmp/two" &
victim=$!
deadline=$((SECONDS + 120))
while (($(lines "$tmp/two/runs.jsonl") < 1)) && ((SECONDS < deadline)); do sleep 0.05; done
expect_exit2 "a second sweep on the same runs file" "$tmp/two/runs.jsonl: another sweep is writing" \
  "$bin" sweep "${flags[@]}" --out "$tmp/two"
wait "$victim" || bad "the first sweep failed"
victim=""
check_runs "$total" "$tmp/two/runs.jsonl" && same_tables "$tmp/ref" "$tmp/two" "first of two concurrent sweeps" ||
  bad "runs.jsonl of two concurrent sweeps"
cp -a "$tmp/ref" "$tmp/dup"
head -n 3 "$tmp/ref/runs.jsonl" >> "$tmp/dup/runs.jsonl"
rm "$tmp/dup/table_pic.json"
"$bin" sweep "${flags[@]}" --out "$tmp/dup" && same_tables "$tmp/ref" "$tmp/dup" "runs.jsonl with records repeated" ||
  bad "sweep over repeated records failed"

# --- 6. never mixed ---------------------------------------------------------------------------
cp -a "$tmp/ref" "$tmp/mixed"
before="$(sha256sum < "$tmp/mixed/runs.jsonl")"
expect_exit2 "resume with another configuration" "$tmp/mixed/runs.jsonl:1: base_config_hash: differs from this sweep" \
  "$bin" sweep "${flags[@]}" --samples 64 --out "$tmp/mixed"
[[ "$(sha256sum < "$tmp/mixed/runs.jsonl")" == "$before" ]] && ok "refused resume left runs.jsonl unchanged" ||
  bad "refused resume changed runs.jsonl"
"$bin" sweep --scenarios s1_trees --variants full --seeds 1 --samples 64 --threads 2 --quiet --out "$tmp/other"
expect_exit2 "merge with a shard of another configuration" "$tmp/other/runs.jsonl:1: base_config_hash: differs from" \
  "$bin" merge "$tmp/ref" "$tmp/other" --out "$tmp/mixed-merge"
[[ ! -e "$tmp/mixed-merge" ]] && ok "refused merge wrote nothing" || bad "refused merge wrote $tmp/mixed-merge"

echo "faults_test: $passed passed, $failed failed ($((SECONDS - started)) s)"
((failed == 0))
