#include "core/scenario.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <optional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/json_reader.h"
#include "core/randomize.h"

namespace sightline {
using namespace jsonio;
namespace {

using json = nlohmann::json;

constexpr double kPi = 3.14159265358979323846;

MainTask parse_task(const Reader& r, const json& v, const std::string& path) {
  const std::string name = r.string(v, path);
  if (name == "reachability") return MainTask::kReachability;
  if (name == "manipulability") return MainTask::kManipulability;
  r.fail(path, "unknown task (expected \"reachability\" or \"manipulability\")", v);
}

bool inside_world(const Scenario& s, const Vec3& p) {
  return (p.array() >= s.world_min.array()).all() && (p.array() <= s.world_max.array()).all();
}

void read_main(const Reader& r, const json& m, const std::string& path, Scenario& s) {
  r.object(m, path,
           {"start", "waypoints", "task_schedule", "max_accel_mps2", "max_speed_mps",
            "operator_noise_mps2", "waypoint_tolerance_m"});
  MainUavSpec& spec = s.main;
  spec.start = r.vec3(r.require(m, path, "start"), path + "/start");
  const json& wps = r.array(r.require(m, path, "waypoints"), path + "/waypoints", kMaxWaypoints);
  for (std::size_t i = 0; i < wps.size(); ++i) {
    spec.waypoints.push_back(r.vec3(wps[i], concat(path, "/waypoints/", i)));
  }
  read_if(r, m, path, "max_accel_mps2", spec.bounds.max_accel, &Reader::positive);
  read_if(r, m, path, "max_speed_mps", spec.bounds.max_speed, &Reader::positive);
  read_if(r, m, path, "operator_noise_mps2", spec.operator_noise_mps2, &Reader::non_negative);
  read_if(r, m, path, "waypoint_tolerance_m", spec.waypoint_tolerance_m, &Reader::positive);
  if (const json* sched = r.find(m, "task_schedule")) {
    const std::string sp = path + "/task_schedule";
    // Steps are strictly increasing and at most `steps`, so `steps` + 1 bounds the length too.
    r.array(*sched, sp, static_cast<std::size_t>(s.steps) + 1);
    spec.task_schedule.clear();
    for (std::size_t i = 0; i < sched->size(); ++i) {
      const json& e = (*sched)[i];
      const std::string ep = concat(sp, "/", i);
      r.object(e, ep, {"step", "task"});
      TaskSwitch sw;
      const json& step = r.require(e, ep, "step");
      sw.step = r.integer(step, ep + "/step", 0, kMaxSteps);
      if (i == 0 && sw.step != 0) r.fail(ep + "/step", "the first task switch must be at step 0", step);
      if (i > 0 && sw.step <= spec.task_schedule.back().step) {
        r.fail(ep + "/step", concat("must be greater than the previous switch's step ",
                                    spec.task_schedule.back().step), step);
      }
      // A switch at step == steps never takes effect but is harmless (cut-down copies of a
      // scenario clamp their switches to the new length); beyond that it is a mistake.
      if (sw.step > s.steps) r.fail(ep + "/step", concat("must be <= steps = ", s.steps), step);
      sw.task = parse_task(r, r.require(e, ep, "task"), ep + "/task");
      spec.task_schedule.push_back(sw);
    }
  }
}

void read_obstacles(const Reader& r, const json& v, Scenario& s) {
  if (!v.is_array()) r.fail("/obstacles", "expected an array", v);
  if (v.size() > static_cast<std::size_t>(kMaxObstacles)) {
    r.fail("/obstacles", concat("more than ", kMaxObstacles, " entries (got ", v.size(), ")"));
  }
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string p = concat("/obstacles/", i);
    r.object(v[i], p, {"center", "radius", "velocity"});
    Obstacle o;
    o.center = r.vec3(r.require(v[i], p, "center"), p + "/center");
    o.radius = r.positive(r.require(v[i], p, "radius"), p + "/radius");
    if (const json* vel = r.find(v[i], "velocity")) o.velocity = r.vec3(*vel, p + "/velocity");
    s.obstacles.push_back(o);
  }
}

Capsule read_capsule(const Reader& r, const json& v, const std::string& p) {
  Capsule c;
  c.a = r.vec3(r.require(v, p, "a"), p + "/a");
  const json& b = r.require(v, p, "b");
  c.b = r.vec3(b, p + "/b");
  c.radius_m = r.positive(r.require(v, p, "radius_m"), p + "/radius_m");
  // A degenerate axis has no direction: a point is a sphere, listed under `obstacles`.
  if (!((c.b - c.a).norm() > 1e-9)) r.fail(p + "/b", concat("must differ from a = ", show(c.a), " (a sphere is an obstacle)"), b);
  return c;
}

Vec3 positive_vec3(const Reader& r, const json& v, const std::string& p) {
  const Vec3 x = r.vec3(v, p);
  for (int i = 0; i < 3; ++i)
    if (!(x[i] > 0)) r.fail(concat(p, "/", i), "must be > 0", json(x[i]));
  return x;
}

Shape read_shape(const Reader& r, const json& v, const std::string& p) {
  if (!v.is_object()) r.fail(p, "expected an object", v);
  const json& type = r.require(v, p, "type");
  const std::string name = r.string(type, p + "/type");
  Shape shape;
  if (name == "capsule") {
    r.object(v, p, {"type", "a", "b", "radius_m", "velocity"});
    shape.type = ShapeType::kCapsule;
    shape.capsule = read_capsule(r, v, p);
  } else if (name == "box") {
    r.object(v, p, {"type", "center", "half_extents_m", "yaw_deg", "velocity"});
    shape.type = ShapeType::kBox;
    shape.box.center = r.vec3(r.require(v, p, "center"), p + "/center");
    shape.box.half_extents_m = positive_vec3(r, r.require(v, p, "half_extents_m"), p + "/half_extents_m");
    read_if(r, v, p, "yaw_deg", shape.box.yaw_deg, &Reader::number);
  } else if (name == "tree") {
    r.object(v, p, {"type", "trunk", "canopy", "velocity"});
    shape.type = ShapeType::kTree;
    const json& trunk = r.require(v, p, "trunk");
    r.object(trunk, p + "/trunk", {"a", "b", "radius_m"});
    shape.capsule = read_capsule(r, trunk, p + "/trunk");
    const json& canopy = r.require(v, p, "canopy");
    const std::string cp = p + "/canopy";
    r.object(canopy, cp, {"center", "semi_axes_m"});
    shape.canopy.center = r.vec3(r.require(canopy, cp, "center"), cp + "/center");
    shape.canopy.semi_axes_m = positive_vec3(r, r.require(canopy, cp, "semi_axes_m"), cp + "/semi_axes_m");
  } else {
    r.fail(p + "/type", "unknown shape type (expected \"capsule\", \"box\" or \"tree\")", type);
  }
  if (const json* vel = r.find(v, "velocity")) shape.velocity = r.vec3(*vel, p + "/velocity");
  return shape;
}

void read_shapes(const Reader& r, const json& v, Scenario& s) {
  if (!v.is_array()) r.fail("/shapes", "expected an array", v);
  if (v.size() > static_cast<std::size_t>(kMaxShapes)) {
    r.fail("/shapes", concat("more than ", kMaxShapes, " entries (got ", v.size(), ")"));
  }
  for (std::size_t i = 0; i < v.size(); ++i) s.shapes.push_back(read_shape(r, v[i], concat("/shapes/", i)));
}

// The first body whose surface a UAV of radius r at p reaches at t = 0, as a message ("" if none):
// one rule for spheres and shapes, a surface closer than r (0: p strictly inside the body).
std::string body_within(const Scenario& s, const Vec3& p, double r) {
  const auto problem = [&](const std::string& body, double surface_m) {
    if (r == 0) return concat("inside ", body, " at t = 0");
    return concat("within uav_radius_m ", show_number(r), " of ", body, " at t = 0 (its surface ",
                  show_number(std::round(surface_m * 1e6) / 1e6), " m away)");
  };
  for (std::size_t k = 0; k < s.obstacles.size(); ++k) {
    const Obstacle& o = s.obstacles[k];
    const double surface = (p - o.center).norm() - o.radius;
    if (surface < r)
      return problem(concat("obstacle /obstacles/", k, " (center ", show(o.center), ", radius ", show_number(o.radius), ")"),
                     surface);
  }
  for (std::size_t k = 0; k < s.shapes.size(); ++k) {
    const double surface = signed_distance_to_shape(s.shapes[k], p);
    if (surface < r) return problem(concat("shape /shapes/", k, " (a ", to_string(s.shapes[k].type), ")"), surface);
  }
  return "";
}

// The UAV starts with the JSON path of each.
std::vector<std::pair<std::string, Vec3>> uav_starts(const Scenario& s) {
  std::vector<std::pair<std::string, Vec3>> starts{{"/main/start", s.main.start}};
  for (std::size_t i = 0; i < s.aux.size(); ++i) starts.emplace_back(concat("/aux/", i, "/start"), s.aux[i].start);
  return starts;
}

// Checks that need several fields: world extent, starts and waypoints against the world and the
// obstacles, and the size of a recorded run.
void cross_check(const Reader& r, const Scenario& s) {
  for (int i = 0; i < 3; ++i) {
    if (!(s.world_max[i] > s.world_min[i])) {
      r.fail(concat("/world/max/", i),
             concat("must be greater than /world/min/", i, " = ", show_number(s.world_min[i])),
             json(s.world_max[i]));
    }
  }
  const std::string world = concat("the world ", show(s.world_min), "..", show(s.world_max));
  const std::vector<std::pair<std::string, Vec3>> starts = uav_starts(s);
  for (std::size_t a = 0; a < starts.size(); ++a) {
    const auto& [path, p] = starts[a];
    if (!inside_world(s, p)) r.fail(path, concat("outside ", world, " (got ", show(p), ")"));
    if (const std::string body = body_within(s, p, 0.0); !body.empty())
      r.fail(path, concat(body, " (got ", show(p), ")"));
    for (std::size_t b = 0; b < a; ++b) {
      // Coincident UAVs leave the inter-UAV repulsion without a direction.
      if ((p - starts[b].second).norm() <= 1e-6) {
        r.fail(path, concat("coincides with ", starts[b].first, " (got ", show(p), ")"));
      }
    }
  }
  if (const auto beyond = beyond_reach(s)) r.fail(beyond->first, beyond->second);
  for (std::size_t i = 0; i < s.main.waypoints.size(); ++i) {
    const Vec3& w = s.main.waypoints[i];
    if (!inside_world(s, w)) {
      r.fail(concat("/main/waypoints/", i), concat("outside ", world, " (got ", show(w), ")"));
    }
  }
  const long long states = (static_cast<long long>(s.steps) + 1) *
                           static_cast<long long>(1 + s.aux.size() + s.obstacles.size());
  if (states > kMaxRecordedStates) {
    r.fail("/steps", concat("(steps + 1) * (1 + aux UAVs + obstacles) exceeds ", kMaxRecordedStates),
           json(s.steps));
  }
}

// `doc` with its "extends" resolved: the named paper scenario's document merge-patched by `doc`.
json resolve_extends(json doc, const std::string& source);

bool valid_name(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-' || c == '.';
  });
}


}  // namespace

double Scenario::fov_half_angle_rad() const { return fov_deg * kPi / 360.0; }

MainTask Scenario::main_task_at(int step) const {
  MainTask task = MainTask::kReachability;
  for (const TaskSwitch& sw : main.task_schedule) {
    if (sw.step > step) break;
    task = sw.task;
  }
  return task;
}

std::vector<Obstacle> Scenario::all_spheres() const {
  std::vector<Obstacle> all = obstacles;
  all.insert(all.end(), shape_spheres.begin(), shape_spheres.end());
  return all;
}

namespace {

// The diameter of a ball holding the shape: its capsule's length and width, its box's diagonal,
// its canopy's longest axis.
double shape_extent(const Shape& shape) {
  const double capsule = (shape.capsule.b - shape.capsule.a).norm() + 2 * shape.capsule.radius_m;
  switch (shape.type) {
    case ShapeType::kCapsule: return capsule;
    case ShapeType::kBox: return 2 * shape.box.half_extents_m.norm();
    case ShapeType::kTree: return capsule + 2 * shape.canopy.semi_axes_m.maxCoeff();
  }
  return 0;
}

}  // namespace

namespace {

bool within_magnitude(const Vec3& p) { return (p.array().abs() <= kMaxScenarioMagnitude).all(); }

// The points that place a shape: its axis's ends, its box's center, its canopy's center.
std::vector<Vec3> shape_points(const Shape& shape) {
  switch (shape.type) {
    case ShapeType::kCapsule: return {shape.capsule.a, shape.capsule.b};
    case ShapeType::kBox: return {shape.box.center};
    case ShapeType::kTree: return {shape.capsule.a, shape.capsule.b, shape.canopy.center};
  }
  return {};
}

}  // namespace

std::optional<std::pair<std::string, std::string>> beyond_reach(const Scenario& s) {
  // Linear motion: a body's coordinates over the run are bounded by their values at its ends.
  const double end_s = s.steps * s.dt;
  const auto problem = [&](const Vec3& p, const std::string& path, double t) -> std::optional<std::pair<std::string, std::string>> {
    if (within_magnitude(p)) return std::nullopt;
    return std::pair{path, concat("reaches ", show(p), " at t = ", show_number(t), " s, beyond +-", show_number(kMaxScenarioMagnitude),
                                  " m")};
  };
  for (const double t : {0.0, end_s}) {
    for (std::size_t k = 0; k < s.obstacles.size(); ++k)
      if (auto p = problem(s.obstacles[k].center_at(t), concat("/obstacles/", k, t > 0 ? "/velocity" : "/center"), t)) return p;
    for (std::size_t k = 0; k < s.shapes.size(); ++k)
      for (const Vec3& x : shape_points(s.shapes[k].at(t)))
        if (auto p = problem(x, concat("/shapes/", k, t > 0 ? "/velocity" : ""), t)) return p;
  }
  return std::nullopt;
}

void check_starts_clear(const Scenario& s, double uav_radius_m) {
  if (s.family) return;  // its instances are checked as they are drawn
  const Reader r(one_line(s.source.empty() ? s.name : s.source));
  for (const auto& [path, p] : uav_starts(s))
    if (const std::string body = body_within(s, p, uav_radius_m); !body.empty())
      r.fail(path, concat(body, " (got ", show(p), ")"));
}

long long checked_sphere_count(const Shape& shape, double tolerance_m, const std::string& where) {
  // Far past any set within the cap, and too costly even to count: refused outright.
  const double extent = shape_extent(shape);
  if (!(extent <= kMaxShapeExtentTolerances * tolerance_m))
    throw InputError(concat(where, ": ", show_number(extent), " m across, more than ", show_number(kMaxShapeExtentTolerances),
                            " times sphere_tolerance_m ", show_number(tolerance_m), " (raise the tolerance or split the shape)"));
  return covering_sphere_count(shape, tolerance_m);
}

void cover_shapes(Scenario& s, const std::string& source) {
  s.shape_spheres.clear();
  long long total = static_cast<long long>(s.obstacles.size());
  for (std::size_t k = 0; k < s.shapes.size(); ++k) {
    const long long n = checked_sphere_count(s.shapes[k], s.sphere_tolerance_m, concat(source, ": /shapes/", k));
    if (total + n > kMaxSceneSpheres)
      throw InputError(concat(source, ": /shapes/", k, ": its covering set of ", n, " spheres at sphere_tolerance_m ",
                              show_number(s.sphere_tolerance_m), " brings the scene to ", total + n,
                              " spheres, more than ", kMaxSceneSpheres, " (raise the tolerance or split the shape)"));
    total += n;
  }
  s.shape_spheres.reserve(static_cast<std::size_t>(total) - s.obstacles.size());
  for (std::size_t k = 0; k < s.shapes.size(); ++k)
    for (const Sphere& sphere : covering_spheres(s.shapes[k], s.sphere_tolerance_m)) {
      // Bounded inputs give finite sets; checked, since the controllers divide by these radii.
      if (!sphere.center.allFinite() || !(std::isfinite(sphere.radius) && sphere.radius > 0))
        throw InputError(concat(source, ": /shapes/", k, ": a covering sphere is not finite (center ", show(sphere.center),
                                ", radius ", show_number(sphere.radius), ")"));
      s.shape_spheres.push_back({sphere.center, sphere.radius, s.shapes[k].velocity, static_cast<int>(k)});
    }
}

const char* to_string(MainTask task) {
  switch (task) {
    case MainTask::kReachability:
      return "reachability";
    case MainTask::kManipulability:
      return "manipulability";
  }
  return "unknown";
}

Scenario parse_scenario(const std::string& text, const std::string& source, const ScenarioParams& params) {
  // Messages show the source cut to one line; the scenario keeps it as given, to be read back.
  const std::string shown = one_line(source);
  const json doc = resolve_extends(parse_json(text, shown), shown);
  const Reader r(shown, "", kMaxScenarioMagnitude);
  r.object(doc, "",
           {"schema", "name", "description", "dt", "steps", "world", "camera", "viewpoint_distance_m",
            "safety_margin_m", "los_margin_m", "limits", "main", "aux", "obstacles", "shapes",
            "sphere_tolerance_m", "randomize"});
  Scenario s;
  s.source = source;

  const json& schema = r.require(doc, "", "schema");
  if (r.string(schema, "/schema") != kScenarioSchema) {
    r.fail("/schema", concat("unsupported schema (expected \"", kScenarioSchema, "\")"), schema);
  }
  const json& name = r.require(doc, "", "name");
  s.name = r.string(name, "/name");
  if (!valid_name(s.name)) r.fail("/name", "must be 1-64 characters of [A-Za-z0-9_.-]", name);
  if (const json* d = r.find(doc, "description")) s.description = r.string(*d, "/description");
  read_if(r, doc, "", "dt", s.dt, &Reader::positive);
  if (const json* st = r.find(doc, "steps")) s.steps = r.integer(*st, "/steps", 1, kMaxSteps);
  if (const json* w = r.find(doc, "world")) {
    r.object(*w, "/world", {"min", "max"});
    if (const json* v = r.find(*w, "min")) s.world_min = r.vec3(*v, "/world/min");
    if (const json* v = r.find(*w, "max")) s.world_max = r.vec3(*v, "/world/max");
  }
  if (const json* c = r.find(doc, "camera")) {
    r.object(*c, "/camera", {"fov_deg"});
    if (const json* f = r.find(*c, "fov_deg")) {
      s.fov_deg = r.number(*f, "/camera/fov_deg");
      if (!(s.fov_deg > 0 && s.fov_deg < 180)) r.fail("/camera/fov_deg", "must be in (0, 180)", *f);
    }
  }
  read_if(r, doc, "", "viewpoint_distance_m", s.viewpoint_distance_m, &Reader::positive);
  read_if(r, doc, "", "safety_margin_m", s.safety_margin_m, &Reader::positive);
  read_if(r, doc, "", "los_margin_m", s.los_margin_m, &Reader::positive);
  if (const json* l = r.find(doc, "limits")) {
    r.object(*l, "/limits", {"max_accel_mps2", "max_speed_mps"});
    read_if(r, *l, "/limits", "max_accel_mps2", s.aux_bounds.max_accel, &Reader::positive);
    read_if(r, *l, "/limits", "max_speed_mps", s.aux_bounds.max_speed, &Reader::positive);
  }
  read_main(r, r.require(doc, "", "main"), "/main", s);
  const json& aux = r.array(r.require(doc, "", "aux"), "/aux", kMaxAuxUavs);
  for (std::size_t i = 0; i < aux.size(); ++i) {
    const std::string p = concat("/aux/", i);
    r.object(aux[i], p, {"start"});
    s.aux.push_back({r.vec3(r.require(aux[i], p, "start"), p + "/start")});
  }
  if (const json* o = r.find(doc, "obstacles")) read_obstacles(r, *o, s);
  if (const json* sh = r.find(doc, "shapes")) read_shapes(r, *sh, s);
  read_if(r, doc, "", "sphere_tolerance_m", s.sphere_tolerance_m, &Reader::positive);
  cross_check(r, s);
  cover_shapes(s, shown);
  if (const json* b = r.find(doc, "randomize")) {
    s.family = std::make_shared<const ScenarioFamily>(parse_family(*b, s, params));
    s.name = scenario_with_params(s.name, params);
  } else if (!params.empty()) {
    r.fail("/randomize", concat("missing: a fixed scenario has no parameters (got '", one_line(params.front().first), "')"));
  }
  return s;
}

std::pair<std::string, ScenarioParams> split_scenario_params(const std::string& arg, const std::string& flag) {
  const std::size_t open = arg.find('[');
  if (open == std::string::npos) return {arg, {}};
  auto bad = [&](const std::string& problem) -> InputError {
    return InputError(concat(flag, ": ", problem, " (got '", one_line(arg), "'; expected NAME[key=value,...])"));
  };
  if (arg.back() != ']' || open == 0) throw bad("malformed parameter list");
  ScenarioParams params;
  const std::string list = arg.substr(open + 1, arg.size() - open - 2);
  std::size_t pos = 0;
  while (pos <= list.size()) {
    const std::size_t comma = std::min(list.find(',', pos), list.size());
    const std::string item = list.substr(pos, comma - pos);
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0) throw bad(concat("'", one_line(item), "' is not key=value"));
    const std::string key = item.substr(0, eq), text = item.substr(eq + 1);
    char* end = nullptr;
    const double value = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !std::isfinite(value))
      throw bad(concat("parameter ", one_line(key), ": not a finite number '", one_line(text), "'"));
    for (const auto& [k, v] : params)
      if (k == key) throw bad(concat("parameter ", one_line(key), " given twice"));
    params.emplace_back(key, value);
    pos = comma + 1;
  }
  return {arg.substr(0, open), params};
}

std::string scenario_with_params(const std::string& name, const ScenarioParams& params) {
  if (params.empty()) return name;
  std::string out = name + "[";
  for (std::size_t i = 0; i < params.size(); ++i)
    out += (i ? "," : "") + params[i].first + "=" + show_number(params[i].second);
  return out + "]";
}

std::vector<std::string> paper_scenario_names() {
  return {"s1_trees", "s2_flying_obstacles", "s3_tall_trees", "s4_task_switch", "s5_figure_eight"};
}

std::vector<std::string> builtin_scenario_names() {
  // The folder's files, as built-in studies are found: the paper's five first, the rest by name.
  const std::vector<std::string> paper = paper_scenario_names();
  std::vector<std::string> rest;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(builtin_scenario_dir(), ec))
    if (e.path().extension() == ".json" && std::find(paper.begin(), paper.end(), e.path().stem().string()) == paper.end())
      rest.push_back(e.path().stem().string());
  std::sort(rest.begin(), rest.end());
  std::vector<std::string> names = paper;
  names.insert(names.end(), rest.begin(), rest.end());
  return names;
}

namespace {

// The text of a built-in scenario or a file; `path` receives the file's path, as given.
std::string read_scenario_text(const std::string& name_or_path, std::string& path) {
  const auto names = builtin_scenario_names();
  const bool builtin = std::find(names.begin(), names.end(), name_or_path) != names.end();
  path = builtin ? builtin_scenario_dir() + "/" + name_or_path + ".json" : name_or_path;
  const std::string shown = one_line(path);
  std::error_code ec;
  const bool exists = std::filesystem::exists(path, ec);
  if (!exists && !builtin) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw InputError(concat(shown, ": cannot read file (no such file, and not a built-in scenario: ", list, ")"));
  }
  return read_text_file(path, static_cast<std::uintmax_t>(kMaxScenarioFileBytes));
}

}  // namespace

namespace {

json resolve_extends(json doc, const std::string& source) {
  const json* base = doc.is_object() ? Reader(source).find(doc, "extends") : nullptr;
  if (base == nullptr) return doc;
  const Reader r(source);
  const std::string name = r.string(*base, "/extends");
  const auto paper = paper_scenario_names();
  if (std::find(paper.begin(), paper.end(), name) == paper.end()) {
    std::string list;
    for (const auto& n : paper) list += (list.empty() ? "" : ", ") + n;
    r.fail("/extends", concat("not one of the paper's scenarios (", list, ")"), *base);
  }
  // The paper's scenarios extend nothing, so one level is all there is.
  std::string path;
  const std::string text = read_scenario_text(name, path);
  json merged = parse_json(text, one_line(path));
  doc.erase("extends");
  merged.merge_patch(doc);  // RFC 7386: this file's keys replace the base's, arrays whole
  return merged;
}

}  // namespace

Scenario load_scenario(const std::string& arg) {
  const auto [name_or_path, params] = split_scenario_params(arg, "scenario");
  std::string path;
  const std::string text = read_scenario_text(name_or_path, path);
  return parse_scenario(text, path, params);
}

}  // namespace sightline
