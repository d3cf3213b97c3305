#include "experiments/records/run_identity.h"

#include <cstdint>
#include <cstdio>

#include "core/randomize.h"
#include "experiments/config/controller_config.h"

namespace sightline {
namespace {

nlohmann::json vec(const Vec3& x) { return nlohmann::json::array({x.x(), x.y(), x.z()}); }

nlohmann::json bounds(const MotionBounds& b) {
  return {{"max_accel_mps2", b.max_accel}, {"max_speed_mps", b.max_speed}};
}

}  // namespace

std::string content_hash(const nlohmann::json& doc) {
  std::uint64_t h = 14695981039346656037ULL;  // FNV-1a offset basis
  for (unsigned char c : doc.dump()) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
  return out;
}

std::string config_hash(const RunConfig& config) { return content_hash(controller_config_json(config)); }

nlohmann::json scenario_content_json(const Scenario& s) {
  nlohmann::json j = {{"dt", s.dt},
                      {"steps", s.steps},
                      {"world", {{"min", vec(s.world_min)}, {"max", vec(s.world_max)}}},
                      {"fov_deg", s.fov_deg},
                      {"viewpoint_distance_m", s.viewpoint_distance_m},
                      {"safety_margin_m", s.safety_margin_m},
                      {"los_margin_m", s.los_margin_m},
                      {"limits", bounds(s.aux_bounds)}};
  nlohmann::json main = {{"start", vec(s.main.start)},
                         {"bounds", bounds(s.main.bounds)},
                         {"operator_noise_mps2", s.main.operator_noise_mps2},
                         {"waypoint_tolerance_m", s.main.waypoint_tolerance_m}};
  for (const Vec3& w : s.main.waypoints) main["waypoints"].push_back(vec(w));
  for (const TaskSwitch& sw : s.main.task_schedule)
    main["task_schedule"].push_back({{"step", sw.step}, {"task", to_string(sw.task)}});
  j["main"] = std::move(main);
  for (const AuxUavSpec& a : s.aux) j["aux"].push_back(vec(a.start));
  j["obstacles"] = nlohmann::json::array();
  for (const Obstacle& o : s.obstacles)
    j["obstacles"].push_back({{"center", vec(o.center)}, {"radius", o.radius}, {"velocity", vec(o.velocity)}});
  // Shapes and their tolerance join only when there are shapes: a scene of spheres keeps its hash.
  if (!s.shapes.empty()) {
    for (const Shape& shape : s.shapes) j["shapes"].push_back(shape_json(shape));
    j["sphere_tolerance_m"] = s.sphere_tolerance_m;
  }
  if (s.family) j["randomize"] = s.family->block;  // parameters substituted: one hash per setting
  return j;
}

std::string scenario_hash(const Scenario& scenario) { return content_hash(scenario_content_json(scenario)); }

}  // namespace sightline
