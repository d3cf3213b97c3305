#!/usr/bin/env bash
# End-to-end test of `sightline replay` and the page it writes:
#   1. bad input (no trajectory.json, a wrong schema, a truncated trajectory.json or
#      diagnostics.jsonl): exit 2, one line naming the file, nothing written;
#   2. a replay of s1_trees no_los (seed 1, with diagnostics and rollouts) opened in headless
#      Chromium (replay_test.mjs): cones red at an occluded step and not at a clear one, the
#      slider on the step asked for, the panel's active tasks in each UAV's stack order as the
#      file names them, no console error, no request leaving the page; the same
#      for a --compare page of full against no_los;
#   3. a 900-step run with three aux UAVs, --rollouts 4 and noisy sensing gives a page under 20 MB;
#   4. a run with noisy sensing: each aux UAV's believed obstacles drawn where trajectory.json
#      puts them, hidden by their toggle (believed_test.mjs).
# Screenshots and pages stay in ARTIFACT_DIR.
#
# Usage: tests/viewer/replay_test.sh SIGHTLINE_BINARY VIEWER_BUILD_DIR ARTIFACT_DIR
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bin="$1" viewer="$2" art="$3"
[[ -x "$bin" ]] || { echo "replay_test: no sightline binary at $bin" >&2; exit 1; }
[[ -d "$viewer/node_modules/puppeteer-core" ]] || { echo "replay_test: no puppeteer-core in $viewer/node_modules" >&2; exit 1; }
rm -rf "$art"
mkdir -p "$art"

passed=0 failed=0
ok() { echo "replay_test: ok: $*" >&2; passed=$((passed + 1)); }
bad() { echo "replay_test: FAIL: $*" >&2; failed=$((failed + 1)); }

run="$art/s1_no_los" full="$art/s1_full"
"$bin" run --scenario s1_trees --variant no_los --seed 1 --threads 2 --rollouts 3 --out "$run" 2>/dev/null
"$bin" run --scenario s1_trees --variant full --seed 1 --threads 2 --out "$full" 2>/dev/null

# 1. Bad input: exit 2, one stderr line naming the file, no page.
expect_bad_input() {  # description, run dir, file the message must name
  local what="$1" dir="$2" file="$3" out="$art/bad.html" rc=0
  rm -f "$out"
  "$bin" replay "$dir" --out "$out" 2>"$art/bad.err" || rc=$?
  local lines
  lines=$(wc -l <"$art/bad.err")
  if [[ $rc == 2 && $lines == 1 && ! -e "$out" ]] && grep -qF "$file" "$art/bad.err"; then
    ok "$what: exit 2, '$(cat "$art/bad.err")'"
  else
    bad "$what: exit $rc, $lines stderr lines, page written: $([[ -e $out ]] && echo yes || echo no): $(cat "$art/bad.err")"
  fi
}
mkdir -p "$art/bad_missing" "$art/bad_schema" "$art/bad_truncated" "$art/bad_diagnostics"
expect_bad_input "no trajectory.json" "$art/bad_missing" "$art/bad_missing/trajectory.json"
sed 's/sightline.trajectory\/1/sightline.trajectory\/9/' "$run/trajectory.json" >"$art/bad_schema/trajectory.json"
expect_bad_input "wrong schema" "$art/bad_schema" "$art/bad_schema/trajectory.json"
head -c 5000 "$run/trajectory.json" >"$art/bad_truncated/trajectory.json"
expect_bad_input "truncated trajectory.json" "$art/bad_truncated" "$art/bad_truncated/trajectory.json"
cp "$run/trajectory.json" "$art/bad_diagnostics/"
head -c 300000 "$run/diagnostics.jsonl" >"$art/bad_diagnostics/diagnostics.jsonl"
expect_bad_input "truncated diagnostics.jsonl" "$art/bad_diagnostics" "$art/bad_diagnostics/diagnostics.jsonl"
rc=0
"$bin" replay "$run" --compare "$art/bad_missing" --out "$art/bad.html" 2>"$art/bad.err" || rc=$?
if [[ $rc == 2 && ! -e "$art/bad.html" ]]; then ok "bad --compare run: exit 2, no page"; else bad "bad --compare run: exit $rc"; fi

# 2. The pages in a real browser.
"$bin" replay "$run" --out "$art/replay.html"
"$bin" replay "$full" --compare "$run" --out "$art/compare.html"
if grep -Eiq '(src|href)[[:space:]]*=[[:space:]]*["'\'']?[a-z][a-z0-9+.-]*://' "$art/replay.html" "$art/compare.html"; then
  bad "a page has a src or href with a URL"
else
  ok "no src or href with a URL in the pages"
fi
if node "$root/tests/viewer/replay_test.mjs" "$viewer/node_modules" "$art" "$run/trajectory.json" \
    "$art/replay.html" "$art/compare.html" "$full/trajectory.json"; then
  ok "browser checks (screenshots in $art)"
else
  bad "browser checks"
fi

# 3. Size of a long run's page: s5's 900 steps with a third aux UAV, four rollouts per UAV and
# step. The page's size does not depend on the sample count, so a small K keeps this quick.
node -e '
  const fs = require("fs");
  const s = JSON.parse(fs.readFileSync(process.argv[1], "utf8"));
  s.name = "s5_three_aux";
  s.aux.push({ start: [8, 12, 9] });
  fs.writeFileSync(process.argv[2], JSON.stringify(s));
' "$root/experiments/scenarios/s5_figure_eight.json" "$art/s5_three_aux.json"
sensed="$art/sensed.json"
echo '{"schema": "sightline.controller/1", "perception": {"position_sd_m": 0.5, "detection_probability": 0.8, "range_m": 12}}' >"$sensed"
"$bin" run --scenario "$art/s5_three_aux.json" --variant full --seed 1 --threads 2 --samples 256 \
  --rollouts 4 --config "$sensed" --out "$art/s5_three_aux" 2>/dev/null
"$bin" replay "$art/s5_three_aux" --out "$art/s5_three_aux.html"
size=$(stat -c %s "$art/s5_three_aux.html")
states=$(grep -o '"states":[0-9]*' "$art/s5_three_aux.html" | head -1)
if ((size < 20 * 1024 * 1024)) && [[ "$states" == '"states":901' ]]; then
  ok "900 steps, 3 aux UAVs, 4 rollouts: page of $size bytes"
else
  bad "900-step page: $size bytes, $states"
fi

# 4. Believed obstacles of a sensed run.
"$bin" run --scenario s2_flying_obstacles --variant full --seed 1 --threads 2 --config "$sensed" \
  --out "$art/s2_sensed" 2>/dev/null
"$bin" replay "$art/s2_sensed" --out "$art/s2_sensed.html"
if node "$root/tests/viewer/believed_test.mjs" "$viewer/node_modules" "$art" "$art/s2_sensed/trajectory.json" \
    "$art/s2_sensed.html"; then
  ok "believed obstacles drawn (screenshot in $art/believed.png)"
else
  bad "believed obstacles"
fi

echo "replay_test: $passed passed, $failed failed" >&2
((failed == 0))
