// libFuzzer target for the scenario parser (built with -DSIGHTLINE_FUZZ=ON, clang only):
//   build-fuzz/bin/sightline_scenario_fuzz -dict=tests/fuzz/scenario.dict CORPUS_DIR
// seeded with experiments/scenarios. parse_scenario must either return a scenario that keeps
// the loader's documented promises or throw InputError with a one-line message that names the
// source. Any other exception, a crash, a hang or a sanitizer report is a finding.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "core/error.h"
#include "core/scenario.h"

namespace {

constexpr const char* kSource = "fuzz.json";

[[noreturn]] void finding(const char* what, const std::string& detail) {
  std::fprintf(stderr, "scenario_fuzz: %s: %s\n", what, detail.c_str());
  std::abort();
}

bool finite(const sightline::Vec3& v) { return v.allFinite(); }

bool inside(const sightline::Scenario& s, const sightline::Vec3& p) {
  return (p.array() >= s.world_min.array()).all() && (p.array() <= s.world_max.array()).all();
}

// The promises of core/scenario.h for a document it accepted.
void check_valid(const sightline::Scenario& s) {
  if (!(s.dt > 0 && std::isfinite(s.dt))) finding("accepted bad dt", std::to_string(s.dt));
  if (s.steps < 1 || s.steps > sightline::kMaxSteps) finding("accepted bad steps", std::to_string(s.steps));
  if (!(s.fov_deg > 0 && s.fov_deg < 180)) finding("accepted bad fov_deg", std::to_string(s.fov_deg));
  if (!(s.viewpoint_distance_m > 0 && std::isfinite(s.viewpoint_distance_m)))
    finding("accepted bad viewpoint_distance_m", std::to_string(s.viewpoint_distance_m));
  if (!finite(s.world_min) || !finite(s.world_max) || !(s.world_min.array() < s.world_max.array()).all())
    finding("accepted a bad world", "min/max");
  if (s.aux.empty() || s.aux.size() > static_cast<std::size_t>(sightline::kMaxAuxUavs))
    finding("accepted a bad aux count", std::to_string(s.aux.size()));
  if (s.obstacles.size() > static_cast<std::size_t>(sightline::kMaxObstacles))
    finding("accepted too many obstacles", std::to_string(s.obstacles.size()));
  if (s.main.waypoints.empty() || s.main.waypoints.size() > static_cast<std::size_t>(sightline::kMaxWaypoints))
    finding("accepted a bad waypoint count", std::to_string(s.main.waypoints.size()));
  if (!inside(s, s.main.start)) finding("accepted a main start outside the world", "");
  for (const auto& a : s.aux)
    if (!inside(s, a.start)) finding("accepted an aux start outside the world", "");
  for (const auto& w : s.main.waypoints)
    if (!inside(s, w)) finding("accepted a waypoint outside the world", "");
  for (const auto& o : s.obstacles)
    if (!(o.radius > 0 && std::isfinite(o.radius)) || !finite(o.center) || !finite(o.velocity))
      finding("accepted a bad obstacle", std::to_string(o.radius));
  if (s.main.task_schedule.empty() || s.main.task_schedule.front().step != 0)
    finding("accepted a task schedule not starting at step 0", "");
  for (std::size_t i = 1; i < s.main.task_schedule.size(); ++i)
    if (s.main.task_schedule[i].step <= s.main.task_schedule[i - 1].step ||
        s.main.task_schedule[i].step > s.steps)
      finding("accepted an unordered task schedule", std::to_string(i));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    check_valid(sightline::parse_scenario(text, kSource));
  } catch (const sightline::InputError& e) {
    const std::string msg = e.what();
    if (msg.rfind(std::string(kSource) + ": ", 0) != 0) finding("error does not name the source", msg);
    if (msg.find('\n') != std::string::npos || msg.find('\r') != std::string::npos)
      finding("error is not one line", msg);
  } catch (const std::exception& e) {
    finding("exception other than InputError", e.what());
  }
  return 0;
}
