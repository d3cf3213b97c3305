// `sightline replay`: one self-contained HTML page that replays a run (and optionally a second
// one, side by side) in 3-D. The page inlines the viewer's bundled JavaScript (viewer/, built by
// CMake) and the runs' data, with the per-step arrays as base64 little-endian float32, and loads
// nothing over the network (its Content-Security-Policy forbids it).
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace sightline {

/// What the page shows of one run directory: trajectory.json (`sightline.trajectory/1`,
/// required) and diagnostics.jsonl (`sightline.diagnostics/2`, when present), validated and
/// encoded. Throws InputError naming the file, the JSON path (or line) and the value on a
/// missing, malformed, truncated or inconsistent file.
nlohmann::json replay_run_data(const std::filesystem::path& run_dir);

/// The whole page for `runs` (one or two replay_run_data objects) around `bundle_js`.
std::string replay_html(const nlohmann::json& runs, const std::string& bundle_js);

/// Reads and validates the run (and `compare_dir` unless empty), then writes the page to `out`
/// atomically. Nothing is written when any input is bad.
void write_replay(const std::filesystem::path& run_dir, const std::filesystem::path& compare_dir,
                  const std::filesystem::path& out);

/// The viewer's bundle: share/sightline/viewer/replay.js in the nearest prefix above the binary
/// (an installed prefix, moved or not, or the build tree), else the configured install prefix's.
std::filesystem::path viewer_bundle_path();

}  // namespace sightline

namespace sightline {

/// `sightline replay --video` / `--frames`: the page rendered frame by frame in headless Chromium
/// (viewer/video.mjs, installed beside the bundle), frame i at time i / fps from the run's start
/// to its end, so the frame count is floor(duration fps) + 1 and the times are fixed.
struct VideoOptions {
  std::filesystem::path video;   ///< an H.264 MP4 encoded by ffmpeg (empty: none)
  std::filesystem::path frames;  ///< the PNG frames and frames.json instead (empty: none)
  int fps = 30;
  int width = 1280, height = 720;
  bool progress = true;  ///< a bar on a terminal
};

/// Reads and validates the run(s), finds node, puppeteer-core, Chromium and (for a video) ffmpeg,
/// and writes the video or the frames. A missing tool, a bad fps or size, or a bad run is an
/// InputError of one line naming it, before anything is written; the video or the frames appear
/// whole (made in a scratch folder beside them, then renamed) or not at all. A render stopped by
/// a signal leaves its scratch folder (.sightline-video-*) behind.
void write_replay_video(const std::filesystem::path& run_dir, const std::filesystem::path& compare_dir,
                        const VideoOptions& options);

}  // namespace sightline
