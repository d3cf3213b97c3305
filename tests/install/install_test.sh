#!/usr/bin/env bash
# Installs a build into a temporary prefix and moves the prefix (so nothing may depend on where
# it was installed, nor point into the source or build tree). Then, against the moved prefix:
# builds and runs examples/consumer (find_package(sightline CONFIG)); runs the installed CLI on a
# built-in scenario; with the viewer built, writes a replay page with the installed CLI while the
# build tree's bundle is moved aside; with a Python interpreter given, imports the installed
# module and simulates.
#
# Usage: tests/install/install_test.sh BUILD_DIR VIEWER(1|0) [PYTHON PYTHON_INSTALL_DIR]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="$(cd "$1" && pwd)"
viewer="${2:-0}"
python="${3:-}"
python_dir="${4:-}"
tmp="$(mktemp -d)"
build_bundle="$build/share/sightline/viewer/replay.js"
restore() {
  if [[ -f "$tmp/build-bundle.js" ]]; then mv "$tmp/build-bundle.js" "$build_bundle"; fi
  rm -rf "$tmp"
}
trap restore EXIT
fail() { echo "install: FAIL: $*" >&2; exit 1; }
unset SIGHTLINE_SCENARIO_DIR

cmake --install "$build" --prefix "$tmp/installed" >/dev/null
mv "$tmp/installed" "$tmp/prefix"
prefix="$tmp/prefix"

config="$(find "$prefix" -name sightlineConfig.cmake)"
[[ -n "$config" ]] || fail "no sightlineConfig.cmake under the prefix"
[[ -f "$(dirname "$config")/sightlineConfigVersion.cmake" ]] || fail "no version file"
[[ -f "$prefix/include/sightline/pic/sampler.h" ]] || fail "headers not under include/sightline"
[[ -f "$prefix/share/sightline/scenarios/s1_trees.json" ]] || fail "built-in scenarios not installed"
if grep -rlF -e "$root" -e "$build" -e "$tmp/installed" "$(dirname "$config")"; then
  fail "the package files name the source tree, the build tree or the first prefix"
fi

# A consumer project, configured with nothing but the prefix.
consumer="$tmp/consumer"
cmake -S "$root/examples/consumer" -B "$consumer" -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_EXPORT_COMPILE_COMMANDS=ON >"$tmp/configure.log" 2>&1 || { cat "$tmp/configure.log" >&2; fail "configure"; }
if grep -F -e "$root" -e "$build" "$consumer/compile_commands.json" | grep -vF "$root/examples/consumer"; then
  fail "the consumer's compile line reaches into the source or build tree"
fi
cmake --build "$consumer" -j 2 >"$tmp/build.log" 2>&1 || { cat "$tmp/build.log" >&2; fail "build"; }
out="$("$consumer/consumer")" || fail "consumer exited $?"
echo "$out"
grep -q "^pic: K 1024, H 40: min cost [0-9]" <<<"$out" || fail "no PIC iteration in: $out"
grep -q "^closed loop: s1_trees, 20 steps: main at .*collisions 0$" <<<"$out" || fail "no closed loop in: $out"

# The installed CLI finds the built-in scenarios in the moved prefix.
"$prefix/bin/sightline" validate --scenario s1_trees >/dev/null || fail "installed CLI cannot read s1_trees"
if [[ "$viewer" == 1 ]]; then
  # The installed replay reads the installed bundle: the build tree's is moved aside meanwhile.
  [[ -f "$prefix/share/sightline/viewer/replay.js" ]] || fail "viewer bundle not installed"
  mv "$build_bundle" "$tmp/build-bundle.js"
  "$prefix/bin/sightline" run --scenario s1_trees --seed 1 --samples 64 --threads 2 --out "$tmp/run" 2>/dev/null \
    || fail "installed CLI cannot run s1_trees"
  "$prefix/bin/sightline" replay "$tmp/run" --out "$tmp/page.html" || fail "installed replay"
  grep -qF "sightline.replay/1" "$tmp/page.html" || fail "the replay page holds no run"
  python3 -c 'import sys; sys.exit(open(sys.argv[1]).read() not in open(sys.argv[2]).read())' \
    "$prefix/share/sightline/viewer/replay.js" "$tmp/page.html" || fail "the page does not inline the installed bundle"
  rm "$prefix/share/sightline/viewer/replay.js"
  msg="$("$prefix/bin/sightline" replay "$tmp/run" --out "$tmp/page2.html" 2>&1)" && fail "replay without a bundle succeeded"
  [[ "$msg" == *"viewer bundle missing: $prefix/share/sightline/viewer/replay.js"* ]] || fail "unexpected: $msg"
  [[ ! -e "$tmp/page2.html" ]] || fail "a page was written without a bundle"
  mv "$tmp/build-bundle.js" "$build_bundle"
fi
if [[ -n "$python" ]]; then
  PYTHONPATH="$prefix/$python_dir" "$python" - "$prefix" <<'PY' || fail "installed Python module"
import os, sys
prefix = sys.argv[1]
import sightline
assert sightline.__file__.startswith(prefix + "/"), sightline.__file__
assert sightline.builtin_scenario_dir() == prefix + "/share/sightline/scenarios", sightline.builtin_scenario_dir()
run = sightline.simulate("s1_trees", seed=2, config={"sampler": {"samples": 64}})
assert run.positions.shape == (401, 3, 3)
print(f"python: {sightline.__file__}: s1_trees occluded {run.metrics['occluded_percent']}%")
PY
fi
# ... and reads them from there, not from any other copy: a file removed there is missing.
rm "$prefix/share/sightline/scenarios/s5_figure_eight.json"
msg="$("$prefix/bin/sightline" validate --scenario s5_figure_eight 2>&1)" && fail "s5 still found after removal"
[[ "$msg" == "$prefix/share/sightline/scenarios/s5_figure_eight.json: cannot read file" ]] || fail "unexpected: $msg"
echo "install: package, consumer, CLI${python:+, Python module}$([[ "$viewer" == 1 ]] && echo ", replay") work from a moved prefix"
