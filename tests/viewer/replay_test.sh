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
#      puts them, hidden by their toggle (believed_test.mjs);
#   5. the camera panes tested by pixels against the occlusion flags, failing when misaimed, and
#      at least 240 px square for four aux UAVs (panes_test.mjs);
#   6. replay --video and --frames: the frame count ffprobe reads, frames.json's times, and a
#      missing node, puppeteer-core, Chromium or ffmpeg, a bad --fps or --size: one line, exit 2,
#      nothing written;
#   7. obstacle shapes, a real run of tests/viewer/shapes_scene.json (a capsule, a tree and a box,
#      no spheres; each aux camera occluded by a shape at some states): the camera panes tested by
#      pixels against the run's occlusion flags at every state, failing when misaimed; meshes drawn
#      where their velocity takes them, in the panes too; the 'sphere sets' toggle
#      (shapes_test.mjs); a bad shape value in a copy of the run's trajectory.json
#      (shapes_fixture.mjs): one line naming the JSON path, exit 2, nothing written.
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

# A built-in scenario edited by a JavaScript statement on its document `s`, written to a file.
derive_scenario() {  # built-in name, output file, statement
  node -e '
    const fs = require("fs");
    const s = JSON.parse(fs.readFileSync(process.argv[1], "utf8"));
    new Function("s", process.argv[3])(s);
    fs.writeFileSync(process.argv[2], JSON.stringify(s));
  ' "$root/experiments/scenarios/$1.json" "$2" "$3"
}

# 3. Size of a long run's page: s5's 900 steps with a third aux UAV, four rollouts per UAV and
# step. The page's size does not depend on the sample count, so a small K keeps this quick.
derive_scenario s5_figure_eight "$art/s5_three_aux.json" 's.name = "s5_three_aux"; s.aux.push({ start: [8, 12, 9] });'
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

# 5. Camera panes. Pages with four panes: s1 with four aux UAVs, and full against no_los.
derive_scenario s1_trees "$art/s1_four_aux.json" \
  's.name = "s1_four_aux"; s.steps = 40; s.aux.push({ start: [2, 12, 6] }, { start: [2, 16, 6] });'
"$bin" run --scenario "$art/s1_four_aux.json" --variant full --seed 1 --threads 2 --samples 256 \
  --out "$art/s1_four_aux" 2>/dev/null
"$bin" replay "$art/s1_four_aux" --out "$art/s1_four_aux.html"
if node "$root/tests/viewer/panes_test.mjs" "$viewer/node_modules" "$art" "$run/trajectory.json" "$art/replay.html" \
    "$art/s1_four_aux.html" "$art/compare.html"; then
  ok "camera panes agree with the occlusion flags by pixels (screenshots in $art)"
else
  bad "camera panes"
fi

# 6. Video and frames of a 2 s run: 2 s at 30 frames per second is 61 frames, at t = i / 30.
derive_scenario s1_trees "$art/s1_short.json" \
  's.name = "s1_short"; s.steps = 20; for (const sw of s.main.task_schedule || []) sw.step = Math.min(sw.step, 20);'
short="$art/s1_short_run"
"$bin" run --scenario "$art/s1_short.json" --variant full --seed 1 --threads 2 --samples 256 --out "$short" 2>/dev/null
"$bin" replay "$short" --video "$art/short.mp4" --quiet
frames=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames,codec_name,width,height \
  -of csv=p=0 "$art/short.mp4" 2>&1 || true)
if [[ "$frames" == "h264,1280,720,61" ]]; then ok "replay --video: ffprobe reads $frames"; else bad "replay --video: ffprobe reads '$frames'"; fi
"$bin" replay "$short" --frames "$art/short_frames" --fps 10 --size 640x360 --quiet
"$bin" replay "$short" --frames "$art/short_frames_again/" --fps 10 --size 640x360 --quiet  # DIR/ is DIR
pngs=$(find "$art/short_frames" -name 'frame_*.png' | wc -l)
times=$(node -e 'const f = require(process.argv[1]); console.log(f.frames.map((x) => x.t).join(","), f.fps, f.width, f.height)' \
  "$art/short_frames/frames.json")
want=$(node -e 'console.log(Array.from({ length: 21 }, (_, i) => i / 10).join(","), 10, 640, 360)')
if [[ $pngs == 21 && "$times" == "$want" ]] && cmp -s "$art/short_frames/frames.json" "$art/short_frames_again/frames.json"; then
  ok "replay --frames: 21 PNGs at t = i / 10, the same frames.json twice"
else
  bad "replay --frames: $pngs PNGs, times '$times' (want '$want')"
fi
# Refused before any frame is rendered: one line naming what is wrong, exit 2, no video, no
# scratch folder left.
expect_refused() {  # description, the words the message must hold, then the command (env first)
  local what="$1" word="$2" rc=0
  shift 2
  rm -f "$art/refused.mp4"
  env "$@" --quiet 2>"$art/refused.err" || rc=$?
  local lines leftovers
  lines=$(wc -l <"$art/refused.err")
  leftovers=$(find "$art" -maxdepth 1 -name '.sightline-video-*' | wc -l)
  if [[ $rc == 2 && $lines == 1 && ! -e "$art/refused.mp4" && $leftovers == 0 ]] && grep -qF -- "$word" "$art/refused.err"; then
    ok "$what: exit 2, '$(cat "$art/refused.err")'"
  else
    bad "$what: exit $rc, $lines lines, $leftovers scratch folders: $(cat "$art/refused.err")"
  fi
}
nodeonly="$art/bin_node_only"
mkdir -p "$nodeonly"
ln -sf "$(command -v node)" "$nodeonly/node"
video=(--video "$art/refused.mp4")
expect_refused "no node" "node is missing" PATH=/nonexistent "$bin" replay "$short" "${video[@]}"
expect_refused "no ffmpeg" "ffmpeg is missing" PATH="$nodeonly" "$bin" replay "$short" "${video[@]}"
expect_refused "no puppeteer-core" "puppeteer-core is missing" SIGHTLINE_NODE_MODULES="$nodeonly" "$bin" replay "$short" "${video[@]}"
expect_refused "no Chromium" "Chromium is missing" SIGHTLINE_CHROMIUM=/nonexistent/chromium "$bin" replay "$short" "${video[@]}"
expect_refused "bad --fps" "--fps" "$bin" replay "$short" "${video[@]}" --fps 0
expect_refused "bad --size" "--size" "$bin" replay "$short" "${video[@]}" --size 1281x720
expect_refused "--frames into a folder with files" "exists and is not an empty folder" "$bin" replay "$short" \
  --frames "$art/short_frames"
expect_refused "--video onto a folder" "is a folder" "$bin" replay "$short" --video "$art/short_frames"

# 7. Obstacle shapes: a 200-step run of a scene of shapes, its page against its own occlusion
# flags; section 2's page is one without shapes.
shapes="$art/shapes_run"
"$bin" run --scenario "$root/tests/viewer/shapes_scene.json" --variant no_los --seed 1 --threads 2 --samples 256 \
  --out "$shapes" 2>/dev/null
"$bin" replay "$shapes" --out "$art/shapes.html"
if node "$root/tests/viewer/shapes_test.mjs" "$viewer/node_modules" "$art" "$shapes/trajectory.json" \
    "$art/shapes.html" "$art/replay.html"; then
  ok "shapes: camera panes agree with the occlusion flags by pixels, meshes and sphere sets drawn (screenshots in $art)"
else
  bad "shapes"
fi
node "$root/tests/viewer/shapes_fixture.mjs" "$shapes/trajectory.json" "$art/shapes_fixture"
while IFS=$'\t' read -r dir where; do
  expect_bad_input "$dir ($where)" "$art/shapes_fixture/$dir" "$art/shapes_fixture/$dir/trajectory.json: $where:"
done < <(node -e 'const f = require(process.argv[1]); for (const [d, p] of Object.entries(f.bad)) console.log(`${d}\t${p}`)' \
  "$art/shapes_fixture/fixture.json")

echo "replay_test: $passed passed, $failed failed" >&2
((failed == 0))
