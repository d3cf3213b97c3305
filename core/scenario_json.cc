// The scenario as a sightline.scenario/1 document: what `sightline sample` writes.
#include <nlohmann/json.hpp>

#include "core/randomize.h"
#include "core/scenario.h"

namespace sightline {
namespace {

nlohmann::json vec(const Vec3& x) { return nlohmann::json::array({x.x(), x.y(), x.z()}); }

}  // namespace

nlohmann::json shape_json(const Shape& shape) {
  using nlohmann::json;
  json j = {{"type", to_string(shape.type)}};
  switch (shape.type) {
    case ShapeType::kCapsule:
      j["a"] = vec(shape.capsule.a);
      j["b"] = vec(shape.capsule.b);
      j["radius_m"] = shape.capsule.radius_m;
      break;
    case ShapeType::kBox:
      j["center"] = vec(shape.box.center);
      j["half_extents_m"] = vec(shape.box.half_extents_m);
      j["yaw_deg"] = shape.box.yaw_deg;
      break;
    case ShapeType::kTree:
      j["trunk"] = {{"a", vec(shape.capsule.a)}, {"b", vec(shape.capsule.b)}, {"radius_m", shape.capsule.radius_m}};
      j["canopy"] = {{"center", vec(shape.canopy.center)}, {"semi_axes_m", vec(shape.canopy.semi_axes_m)}};
      break;
  }
  j["velocity"] = vec(shape.velocity);
  return j;
}

nlohmann::json scenario_json(const Scenario& s) {
  using nlohmann::json;
  json j = {{"schema", kScenarioSchema}, {"name", s.name}};
  if (!s.description.empty()) j["description"] = s.description;
  j["dt"] = s.dt;
  j["steps"] = s.steps;
  j["world"] = {{"min", vec(s.world_min)}, {"max", vec(s.world_max)}};
  j["camera"] = {{"fov_deg", s.fov_deg}};
  j["viewpoint_distance_m"] = s.viewpoint_distance_m;
  j["safety_margin_m"] = s.safety_margin_m;
  j["los_margin_m"] = s.los_margin_m;
  j["limits"] = {{"max_accel_mps2", s.aux_bounds.max_accel}, {"max_speed_mps", s.aux_bounds.max_speed}};
  json main = {{"start", vec(s.main.start)}, {"waypoints", json::array()}, {"task_schedule", json::array()}};
  for (const Vec3& w : s.main.waypoints) main["waypoints"].push_back(vec(w));
  for (const TaskSwitch& sw : s.main.task_schedule)
    main["task_schedule"].push_back({{"step", sw.step}, {"task", to_string(sw.task)}});
  main["max_accel_mps2"] = s.main.bounds.max_accel;
  main["max_speed_mps"] = s.main.bounds.max_speed;
  main["operator_noise_mps2"] = s.main.operator_noise_mps2;
  main["waypoint_tolerance_m"] = s.main.waypoint_tolerance_m;
  j["main"] = std::move(main);
  j["aux"] = json::array();
  for (const AuxUavSpec& a : s.aux) j["aux"].push_back({{"start", vec(a.start)}});
  j["obstacles"] = json::array();
  for (const Obstacle& o : s.obstacles)
    j["obstacles"].push_back({{"center", vec(o.center)}, {"radius", o.radius}, {"velocity", vec(o.velocity)}});
  // Written only when they say something: a scene of spheres keeps its document (and its hash).
  if (!s.shapes.empty()) {
    j["shapes"] = json::array();
    for (const Shape& shape : s.shapes) j["shapes"].push_back(shape_json(shape));
  }
  if (!s.shapes.empty() || s.sphere_tolerance_m != Scenario{}.sphere_tolerance_m)
    j["sphere_tolerance_m"] = s.sphere_tolerance_m;
  if (s.family) j["randomize"] = s.family->block;
  return j;
}

}  // namespace sightline
