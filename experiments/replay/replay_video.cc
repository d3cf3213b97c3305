#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "core/data_dir.h"
#include "core/error.h"
#include "experiments/records/durable_file.h"
#include "experiments/sweep/progress.h"
#include "experiments/replay/replay.h"
#include "experiments/records/run_output.h"

#ifndef SIGHTLINE_BUILD_NODE_MODULES
#define SIGHTLINE_BUILD_NODE_MODULES ""
#endif

namespace sightline {
namespace {

namespace fs = std::filesystem;

// The first executable `name` on PATH, or empty.
fs::path on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const fs::path p = fs::path(dir.empty() ? "." : dir) / name;
    if (::access(p.c_str(), X_OK) == 0 && fs::is_regular_file(p)) return p;
  }
  return {};
}

// Where puppeteer-core is: $SIGHTLINE_NODE_MODULES when set (and only there), else the viewer's
// own node_modules or the build tree's (where CMake's npm ci put it).
fs::path node_modules(const fs::path& viewer_dir) {
  std::vector<fs::path> candidates;
  if (const char* env = std::getenv("SIGHTLINE_NODE_MODULES"); env && *env) {
    candidates.emplace_back(env);
  } else {
    candidates.push_back(viewer_dir / "node_modules");
    if (*SIGHTLINE_BUILD_NODE_MODULES) candidates.emplace_back(SIGHTLINE_BUILD_NODE_MODULES);
  }
  for (const fs::path& c : candidates)
    if (fs::is_regular_file(c / "puppeteer-core" / "package.json")) return c;
  std::string tried;
  for (const fs::path& c : candidates) tried += (tried.empty() ? "" : ", ") + c.string();
  throw InputError(concat("replay --video: puppeteer-core is missing (looked in ", tried,
                          "; set SIGHTLINE_NODE_MODULES to a node_modules holding it)"));
}

// Runs argv, feeding each stdout line to `line`; returns the exit status (-1 if it did not run).
template <class OnLine>
int run_child(const std::vector<std::string>& argv, OnLine line) {
  std::string command;
  for (const std::string& a : argv) {
    std::string quoted = "'";
    for (char c : a) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
    command += (command.empty() ? "" : " ") + quoted + "'";
  }
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return -1;
  char buffer[256];
  std::string pending;
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) {
    pending += buffer;
    if (!pending.empty() && pending.back() == '\n') {
      line(pending.substr(0, pending.size() - 1));
      pending.clear();
    }
  }
  const int status = ::pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

void write_replay_video(const fs::path& run_dir, const fs::path& compare_dir, const VideoOptions& o) {
  SIGHTLINE_CHECK(o.video.empty() != o.frames.empty(), "replay: give one of --video and --frames");
  SIGHTLINE_CHECK(o.fps >= 1 && o.fps <= 240, "replay: --fps: must be in [1, 240] (got ", o.fps, ")");
  // H.264 in yuv420p needs even sides.
  SIGHTLINE_CHECK(o.width >= 320 && o.width <= 3840 && o.height >= 240 && o.height <= 2160 && o.width % 2 == 0 &&
                      o.height % 2 == 0,
                  "replay: --size: must be WIDTHxHEIGHT, even, from 320x240 to 3840x2160 (got ", o.width, "x", o.height, ")");
  const fs::path node = on_path("node");
  SIGHTLINE_CHECK(!node.empty(), "replay --video: node is missing (not on PATH; scripts/setup installs nodejs)");
  const fs::path viewer = viewer_bundle_path().parent_path();
  const fs::path script = viewer / "video.mjs";
  SIGHTLINE_CHECK(fs::is_regular_file(script), "replay --video: ", script.string(), " is missing (build with the viewer)");
  const fs::path modules = node_modules(viewer);
  const char* chromium_env = std::getenv("SIGHTLINE_CHROMIUM");
  const fs::path chromium = chromium_env && *chromium_env ? fs::path(chromium_env) : fs::path("/usr/bin/chromium");
  SIGHTLINE_CHECK(::access(chromium.c_str(), X_OK) == 0, "replay --video: Chromium is missing (", chromium.string(),
                  "; scripts/setup installs chromium, SIGHTLINE_CHROMIUM names another)");
  const fs::path ffmpeg = o.video.empty() ? fs::path() : on_path("ffmpeg");
  SIGHTLINE_CHECK(o.video.empty() || !ffmpeg.empty(),
                  "replay --video: ffmpeg is missing (not on PATH; scripts/setup installs it; --frames DIR needs none)");

  // Where the output goes, checked before minutes of rendering: "DIR/" is DIR.
  fs::path target = (o.video.empty() ? o.frames : o.video).lexically_normal();
  if (!target.has_filename()) target = target.parent_path();
  const char* flag = o.video.empty() ? "--frames" : "--video";
  if (o.video.empty())
    SIGHTLINE_CHECK(!fs::exists(target) || (fs::is_directory(target) && fs::is_empty(target)), "replay: --frames: ",
                    target.string(), " exists and is not an empty folder");
  else
    SIGHTLINE_CHECK(!fs::is_directory(target), "replay: --video: ", target.string(), " is a folder");
  // The page first (it validates the runs), in a scratch folder beside the output, so that the
  // result is renamed into place.
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  prepare_output_dir(parent, flag);
  std::string pattern = (parent / ".sightline-video-XXXXXX").string();
  SIGHTLINE_CHECK(::mkdtemp(pattern.data()) != nullptr, "replay: cannot create a scratch folder in ", parent.string());
  const fs::path scratch(pattern);
  struct Cleanup {
    fs::path dir;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{scratch};
  write_replay(run_dir, compare_dir, scratch / "page.html");
  const fs::path frames = o.video.empty() ? scratch / "frames" : scratch;
  fs::create_directories(frames);

  std::unique_ptr<Progress> bar;
  const int status = run_child(
      {node.string(), script.string(), modules.string(), (scratch / "page.html").string(), frames.string(),
       std::to_string(o.fps), std::to_string(o.width), std::to_string(o.height)},
      [&](const std::string& line) {
        std::size_t done = 0, total = 0;
        if (std::sscanf(line.c_str(), "frame %zu %zu", &done, &total) != 2) return;
        if (!bar) bar = std::make_unique<Progress>(total, o.progress, "replay", "frames", true);
        bar->done_one();
      });
  SIGHTLINE_CHECK(status == 0, "replay: rendering the frames failed (node ", script.string(), " exited ", status, ")");

  if (o.video.empty()) {
    // The frames go where asked, whole: rendered into a fresh folder, renamed into place.
    std::error_code ec;
    if (fs::exists(target)) fs::remove(target, ec);  // an empty folder (checked above)
    fs::rename(frames, target, ec);
    SIGHTLINE_CHECK(!ec, "replay: --frames: cannot move the frames to ", target.string(), " (", ec.message(), ")");
    return;
  }
  const fs::path encoded = scratch / "video.mp4";
  const int ff = run_child({ffmpeg.string(), "-nostdin", "-loglevel", "error", "-y", "-framerate", std::to_string(o.fps),
                            "-i", (frames / "frame_%06d.png").string(), "-c:v", "libx264", "-pix_fmt", "yuv420p",
                            "-r", std::to_string(o.fps), encoded.string()},
                           [](const std::string&) {});
  SIGHTLINE_CHECK(ff == 0 && fs::is_regular_file(encoded), "replay: ffmpeg failed to encode ", o.video.string(),
                  " (exit ", ff, ")");
  std::error_code ec;
  fs::rename(encoded, target, ec);  // the scratch folder is beside it: one file system
  SIGHTLINE_CHECK(!ec, "replay: --video: cannot write ", target.string(), " (", ec.message(), ")");
}

}  // namespace sightline
