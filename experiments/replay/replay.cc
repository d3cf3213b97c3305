#include "experiments/replay/replay.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "core/data_dir.h"
#include "core/error.h"
#include "core/json_reader.h"
#include "core/scenario.h"
#include "experiments/loop/diagnostics.h"
#include "experiments/records/run_output.h"

// The viewer's bundle is installed beside the scenarios (CMakeLists.txt sets both).
#ifndef SIGHTLINE_VIEWER_SUBDIR
#define SIGHTLINE_VIEWER_SUBDIR "share/sightline/viewer"
#endif
#ifndef SIGHTLINE_INSTALLED_VIEWER_DIR
#define SIGHTLINE_INSTALLED_VIEWER_DIR "/usr/local/share/sightline/viewer"
#endif

namespace sightline {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;
static_assert(std::endian::native == std::endian::little, "the page decodes little-endian float32");

constexpr const char* kTrajectorySchema = "sightline.trajectory/1";
// The weighted cost terms a diagnostics line carries: the UAV model's table, then importance.
const std::vector<std::string>& cost_term_names() {
  static const std::vector<std::string> names = sightline::cost_term_names(pic::UavCostTerms::kTable);
  return names;
}
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string base64(const void* data, std::size_t bytes) {
  static constexpr char kDigits[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* in = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((bytes + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes; i += 3) {
    const unsigned v =
        in[i] << 16 | (i + 1 < bytes ? in[i + 1] << 8 : 0) | (i + 2 < bytes ? in[i + 2] : 0);
    out += kDigits[v >> 18 & 63];
    out += kDigits[v >> 12 & 63];
    out += i + 1 < bytes ? kDigits[v >> 6 & 63] : '=';
    out += i + 2 < bytes ? kDigits[v & 63] : '=';
  }
  return out;
}

// Per-step arrays go to the page as base64 float32: a quarter of the JSON text's size.
json f32(const std::vector<double>& values) {
  std::vector<float> f(values.begin(), values.end());
  return base64(f.data(), f.size() * sizeof(float));
}

// Reads a run's files with the project's JSON reader (core/json_reader.h): every error is one
// line naming the file, the JSON pointer and the value. On top: members of objects, arrays of one
// entry per state, and arrays of points.
class Reader : public jsonio::Reader {
 public:
  using jsonio::Reader::Reader;
  using jsonio::Reader::array;
  const json& member(const json& object, const std::string& path, const char* key) const {
    if (!object.is_object()) fail(path, "expected an object", object);
    return require(object, path, key);
  }
  const json& array(const json& v, const std::string& path) const {
    if (!v.is_array()) fail(path, "expected an array", v);
    return v;
  }
  const json& array(const json& v, const std::string& path, std::size_t size) const {
    array(v, path);
    if (v.size() != size) fail(path, concat("must have ", size, " entries (one per state)"), json(v.size()));
    return v;
  }
  // An array of points; appends x, y, z to `out`.
  void points(const json& v, const std::string& path, std::size_t size, std::vector<double>& out) const {
    array(v, path, size);
    for (std::size_t k = 0; k < v.size(); ++k) {
      const std::string pk = concat(path, "/", k);
      if (!v[k].is_array() || v[k].size() != 3) fail(pk, "must be [x, y, z]", v[k]);
      for (int i = 0; i < 3; ++i) out.push_back(number(v[k][i], concat(pk, "/", i)));
    }
  }
};

// A run's files are the largest a user gives: a bound still, far above any run's.
constexpr std::uintmax_t kMaxRunFileBytes = std::uintmax_t{1} << 31;

std::string read_text(const fs::path& path) { return jsonio::read_text_file(path.string(), kMaxRunFileBytes); }

// The world box of a built-in scenario; for any other, the data's bounding box.
json world_box(const std::string& scenario, const std::vector<double>& points) {
  const auto names = builtin_scenario_names();
  if (std::find(names.begin(), names.end(), scenario) != names.end()) {
    const Scenario s = load_scenario(scenario);
    return {{"min", {s.world_min.x(), s.world_min.y(), s.world_min.z()}},
            {"max", {s.world_max.x(), s.world_max.y(), s.world_max.z()}},
            {"source", "scenario"}};
  }
  std::vector<double> lo(3, std::numeric_limits<double>::infinity()), hi(3, -lo[0]);
  for (std::size_t j = 0; j < points.size(); ++j) {
    lo[j % 3] = std::min(lo[j % 3], points[j]);
    hi[j % 3] = std::max(hi[j % 3], points[j]);
  }
  return {{"min", lo}, {"max", hi}, {"source", "data"}};
}

// A point [x, y, z] at `path`.
std::vector<double> point(const Reader& r, const json& v, const std::string& path) {
  if (!v.is_array() || v.size() != 3) r.fail(path, "must be [x, y, z]", v);
  std::vector<double> p;
  for (int i = 0; i < 3; ++i) p.push_back(r.number(v[i], concat(path, "/", i)));
  return p;
}

std::vector<double> positive_point(const Reader& r, const json& v, const std::string& path) {
  std::vector<double> p = point(r, v, path);
  for (int i = 0; i < 3; ++i) r.positive(v[i], concat(path, "/", i));
  return p;
}

// The axis-aligned box [lo, hi] of one shape at t = 0 (a yawed box by its turned extents).
struct Bounds {
  std::vector<double> lo = std::vector<double>(3, std::numeric_limits<double>::infinity());
  std::vector<double> hi = std::vector<double>(3, -std::numeric_limits<double>::infinity());
  void add(const std::vector<double>& c, const std::vector<double>& half) {
    for (int i = 0; i < 3; ++i) {
      lo[i] = std::min(lo[i], c[i] - half[i]);
      hi[i] = std::max(hi[i], c[i] + half[i]);
    }
  }
};

// A capsule's "a", "b" and "radius_m" at `path`, into the page's object and the bounds.
void capsule(const Reader& r, const json& v, const std::string& path, json& out, Bounds& bounds) {
  const std::vector<double> a = point(r, r.member(v, path, "a"), path + "/a");
  const std::vector<double> b = point(r, r.member(v, path, "b"), path + "/b");
  const double radius = r.positive(r.member(v, path, "radius_m"), path + "/radius_m");
  out["a"] = a;
  out["b"] = b;
  out["radius_m"] = radius;
  bounds.add(a, {radius, radius, radius});
  bounds.add(b, {radius, radius, radius});
}

// The optional shapes (capsules, boxes, trees at t = 0, each moving at its velocity) and their
// covering spheres; null when the file has none. Each shape's box at the first and last time
// joins `all_points`, which frames a scenario without a built-in world box.
json shapes_data(const Reader& r, const json& j, const std::vector<double>& times,
                 std::vector<double>& all_points) {
  const auto it = j.find("shapes");
  if (it == j.end()) return nullptr;
  const json& shapes = r.array(*it, "/shapes");
  const json& spheres = r.array(r.member(j, "", "shape_spheres"), "/shape_spheres");
  if (spheres.size() != shapes.size())
    r.fail("/shape_spheres", concat("must have ", shapes.size(), " entries (one per shape)"),
           spheres.size());
  json out = json::array();
  for (std::size_t s = 0; s < shapes.size(); ++s) {
    const std::string path = concat("/shapes/", s);
    const json& v = shapes[s];
    const std::string type = r.string(r.member(v, path, "type"), path + "/type");
    json shape = {{"type", type}};
    Bounds bounds;
    if (type == "capsule") {
      capsule(r, v, path, shape, bounds);
    } else if (type == "box") {
      const std::vector<double> c = point(r, r.member(v, path, "center"), path + "/center");
      const std::vector<double> h =
          positive_point(r, r.member(v, path, "half_extents_m"), path + "/half_extents_m");
      const double yaw = r.number(r.member(v, path, "yaw_deg"), path + "/yaw_deg");
      const double cy = std::abs(std::cos(yaw * M_PI / 180)), sy = std::abs(std::sin(yaw * M_PI / 180));
      bounds.add(c, {cy * h[0] + sy * h[1], sy * h[0] + cy * h[1], h[2]});
      shape["center"] = c;
      shape["half_extents_m"] = h;
      shape["yaw_deg"] = yaw;
    } else if (type == "tree") {
      json trunk;
      capsule(r, r.member(v, path, "trunk"), path + "/trunk", trunk, bounds);
      const std::string cp = path + "/canopy";
      const json& canopy = r.member(v, path, "canopy");
      const std::vector<double> c = point(r, r.member(canopy, cp, "center"), cp + "/center");
      const std::vector<double> axes =
          positive_point(r, r.member(canopy, cp, "semi_axes_m"), cp + "/semi_axes_m");
      bounds.add(c, axes);
      shape["trunk"] = trunk;
      shape["canopy"] = {{"center", c}, {"semi_axes_m", axes}};
    } else {
      r.fail(path + "/type", "must be capsule, box or tree", type);
    }
    const std::vector<double> velocity = point(r, r.member(v, path, "velocity"), path + "/velocity");
    shape["velocity"] = velocity;
    for (const double t : {times.front(), times.back()})
      for (const std::vector<double>* corner : {&bounds.lo, &bounds.hi})
        for (int i = 0; i < 3; ++i) all_points.push_back((*corner)[i] + velocity[i] * t);

    // Its covering spheres at t = 0: x, y, z, radius each.
    const std::string sp = concat("/shape_spheres/", s);
    const json& set = r.array(spheres[s], sp);
    std::vector<double> xyzr;
    for (std::size_t k = 0; k < set.size(); ++k) {
      const std::string pk = concat(sp, "/", k);
      if (!set[k].is_array() || set[k].size() != 4) r.fail(pk, "must be [x, y, z, r]", set[k]);
      for (int i = 0; i < 3; ++i) xyzr.push_back(r.number(set[k][i], concat(pk, "/", i)));
      xyzr.push_back(r.positive(set[k][3], pk + "/3"));
    }
    shape["spheres"] = f32(xyzr);
    out.push_back(std::move(shape));
  }
  return out;
}

json trajectory_data(const fs::path& file) {
  const std::string name = file.string();
  const Reader r(name);
  const json j = jsonio::parse_json(read_text(file), name);
  if (!j.is_object()) r.fail("", "must be an object", j);
  const std::string schema = r.string(r.member(j, "", "schema"), "/schema");
  if (schema != kTrajectorySchema)
    r.fail("/schema", concat("must be ", kTrajectorySchema), schema);
  json run;
  run["scenario"] = r.string(r.member(j, "", "scenario"), "/scenario");
  run["variant"] = r.string(r.member(j, "", "variant"), "/variant");
  run["seed"] = r.number(r.member(j, "", "seed"), "/seed");
  run["dt"] = r.positive(r.member(j, "", "dt"), "/dt");
  const double fov = r.positive(r.member(j, "", "fov_half_angle_rad"), "/fov_half_angle_rad");
  if (!(fov < M_PI / 2)) r.fail("/fov_half_angle_rad", "must be below pi/2", fov);
  run["fov_half_angle_rad"] = fov;
  const double alpha = r.number(r.member(j, "", "viewpoint_distance_m"), "/viewpoint_distance_m");
  if (alpha < 0) r.fail("/viewpoint_distance_m", "must be >= 0", alpha);
  run["viewpoint_distance_m"] = alpha;
  const json& t = r.array(r.member(j, "", "t"), "/t");
  if (t.empty()) r.fail("/t", "must hold at least one state", t);
  const std::size_t n = t.size();
  std::vector<double> times;
  for (std::size_t k = 0; k < n; ++k) times.push_back(r.number(t[k], concat("/t/", k)));
  run["states"] = n;
  run["t"] = f32(times);

  std::vector<double> all_points;
  const json& uavs = r.array(r.member(j, "", "uavs"), "/uavs");
  if (uavs.size() < 2)
    r.fail("/uavs", "must hold the main UAV and at least one aux UAV", uavs.size());
  run["uavs"] = json::array();
  for (std::size_t i = 0; i < uavs.size(); ++i) {
    const std::string path = concat("/uavs/", i);
    json u;
    u["name"] = r.string(r.member(uavs[i], path, "name"), path + "/name");
    const std::string role = r.string(r.member(uavs[i], path, "role"), path + "/role");
    if (role != (i == 0 ? "main" : "aux"))
      r.fail(path + "/role", i == 0 ? "must be main" : "must be aux", role);
    u["role"] = role;
    std::vector<double> p;
    r.points(r.member(uavs[i], path, "p"), path + "/p", n, p);
    all_points.insert(all_points.end(), p.begin(), p.end());
    u["p"] = f32(p);
    if (i > 0) {
      const json& occ = r.array(r.member(uavs[i], path, "occluded"), path + "/occluded", n);
      const json& vol = r.array(r.member(uavs[i], path, "intersection_volume_m3"),
                                path + "/intersection_volume_m3", n);
      std::vector<double> occluded, volume;
      for (std::size_t k = 0; k < n; ++k) {
        if (!occ[k].is_boolean())
          r.fail(concat(path, "/occluded/", k), "must be true or false", occ[k]);
        occluded.push_back(occ[k].get<bool>() ? 1.0 : 0.0);
        volume.push_back(r.number(vol[k], concat(path, "/intersection_volume_m3/", k)));
      }
      u["occluded"] = f32(occluded);
      u["volume_m3"] = f32(volume);
      // Its belief, when its sensing was not perfect: per state a count, then (id, x, y, z, radius)
      // of each believed obstacle, state after state.
      if (const auto it = uavs[i].find("believed_obstacles"); it != uavs[i].end()) {
        const json* believed = &*it;
        const std::string bp = path + "/believed_obstacles";
        r.array(*believed, bp, n);
        std::vector<double> counts, entries;
        for (std::size_t k = 0; k < n; ++k) {
          const std::string pk = concat(bp, "/", k);
          const json& seen = r.array((*believed)[k], pk);
          counts.push_back(static_cast<double>(seen.size()));
          for (std::size_t t = 0; t < seen.size(); ++t) {
            const std::string pt = concat(pk, "/", t);
            entries.push_back(r.number(r.member(seen[t], pt, "id"), pt + "/id"));
            r.points(json::array({r.member(seen[t], pt, "c")}), pt + "/c", 1, entries);
            entries.push_back(r.positive(r.member(seen[t], pt, "radius"), pt + "/radius"));
          }
        }
        u["believed_counts"] = f32(counts);
        u["believed"] = f32(entries);
      }
    }
    run["uavs"].push_back(std::move(u));
  }
  const json& obstacles = r.array(r.member(j, "", "obstacles"), "/obstacles");
  run["obstacles"] = json::array();
  for (std::size_t o = 0; o < obstacles.size(); ++o) {
    const std::string path = concat("/obstacles/", o);
    std::vector<double> c;
    r.points(r.member(obstacles[o], path, "c"), path + "/c", n, c);
    all_points.insert(all_points.end(), c.begin(), c.end());
    run["obstacles"].push_back(
        {{"radius", r.positive(r.member(obstacles[o], path, "radius"), path + "/radius")},
         {"c", f32(c)}});
  }
  if (const json shapes = shapes_data(r, j, times, all_points); !shapes.is_null()) {
    run["shapes"] = shapes;
    run["sphere_tolerance_m"] = r.positive(r.member(j, "", "sphere_tolerance_m"), "/sphere_tolerance_m");
  } else if (j.contains("sphere_tolerance_m") || j.contains("shape_spheres")) {
    r.fail("/shapes", "missing (sphere_tolerance_m and shape_spheres come with it)");
  }
  run["world"] = world_box(run["scenario"].get<std::string>(), all_points);
  return run;
}

// The per-step arrays of one UAV's diagnostics, `steps` entries each (NaN where absent).
struct UavDiagnostics {
  std::vector<bool> seen;
  std::vector<double> goal, ess, lambda, min_cost, weighted_cost, clamped, terms, activation,
      residual;
  json stack;  // the UAV's task stack, names highest first
  std::vector<double> rollout_p, rollout_w;
  int rollouts = -1, points = -1;  // per line, fixed over the run
};

// One line of diagnostics.jsonl into its UAV's arrays.
void read_diagnostics_line(const Reader& r, const json& j, const std::string& where, int steps,
                           std::map<std::string, UavDiagnostics>& uavs) {
  if (!j.is_object()) r.fail(where, "must be an object", j);
  const std::string schema = r.string(r.member(j, where, "schema"), where + "/schema");
  if (schema != kDiagnosticsSchema)
    r.fail(where + "/schema", concat("must be ", kDiagnosticsSchema), schema);
  const json& step_json = r.member(j, where, "step");
  if (!step_json.is_number_integer() || step_json.get<long long>() < 0 ||
      step_json.get<long long>() >= steps)
    r.fail(where + "/step", concat("must be a step in [0, ", steps, ")"), step_json);
  const int k = step_json.get<int>();
  const std::string name = r.string(r.member(j, where, "uav"), where + "/uav");
  const auto it = uavs.find(name);
  if (it == uavs.end()) r.fail(where + "/uav", "must name a UAV of trajectory.json", name);
  UavDiagnostics& d = it->second;
  if (d.seen[k]) r.fail(where, concat("a second line for step ", k, " of ", name));
  d.seen[k] = true;

  std::vector<double> goal;
  r.points(json::array({r.member(j, where, "goal")}), where + "/goal", 1, goal);
  std::copy(goal.begin(), goal.end(), d.goal.begin() + 3 * k);
  const json& sampler = r.member(j, where, "sampler");
  if (!sampler.is_null()) {
    const std::string sp = where + "/sampler";
    d.ess[k] = r.number(r.member(sampler, sp, "ess"), sp + "/ess");
    d.lambda[k] = r.number(r.member(sampler, sp, "lambda"), sp + "/lambda");
    d.min_cost[k] = r.number(r.member(sampler, sp, "min_cost"), sp + "/min_cost");
    d.weighted_cost[k] = r.number(r.member(sampler, sp, "weighted_cost"), sp + "/weighted_cost");
    d.clamped[k] = r.number(r.member(sampler, sp, "clamped_fraction"), sp + "/clamped_fraction");
    const json& terms = r.member(sampler, sp, "weighted_terms");
    const std::vector<std::string>& names = cost_term_names();
    for (std::size_t i = 0; i < names.size(); ++i)
      d.terms[names.size() * k + i] =
          r.number(r.member(terms, sp + "/weighted_terms", names[i].c_str()), sp + "/weighted_terms/" + names[i]);
  }
  const std::string tp = where + "/thc";
  const json& thc = r.member(j, where, "thc");
  // Per task of the table (thc/task_stack.h): its largest row's activation and its residual.
  const json& act = r.member(thc, tp, "activation");
  const json& res = r.member(thc, tp, "residual");
  for (const thc::TaskInfo& t : thc::kTaskTable) {
    const std::string ap = concat(tp, "/activation/", t.name);
    const json& a = r.member(act, tp + "/activation", t.name);
    double h = 0;
    if (a.is_array()) {
      for (std::size_t i = 0; i < a.size(); ++i) h = std::max(h, r.number(a[i], concat(ap, "/", i)));
    } else {
      h = r.number(a, ap);
    }
    d.activation[thc::kTaskCount * k + thc::index(t.id)] = h;
    d.residual[thc::kTaskCount * k + thc::index(t.id)] =
        r.number(r.member(res, tp + "/residual", t.name), concat(tp, "/residual/", t.name));
  }
  // The stack's order, the same on every line of a UAV.
  json stack = json::array();
  const json& tasks = r.array(r.member(thc, tp, "tasks"), tp + "/tasks");
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const std::string name = r.string(tasks[i], concat(tp, "/tasks/", i));
    if (!thc::parse_task(name)) r.fail(concat(tp, "/tasks/", i), concat("unknown task (expected one of ", thc::task_names(), ")"), tasks[i]);
    stack.push_back(name);
  }
  if (d.stack.is_null()) d.stack = stack;
  if (stack != d.stack) r.fail(tp + "/tasks", "must be the stack of the UAV's earlier lines", tasks);

  const json& rollouts = r.array(r.member(j, where, "rollouts"), where + "/rollouts");
  if (d.rollouts < 0) d.rollouts = static_cast<int>(rollouts.size());
  if (static_cast<int>(rollouts.size()) != d.rollouts)
    r.fail(where + "/rollouts",
           concat("must hold ", d.rollouts, " rollouts like the earlier lines"), rollouts.size());
  for (std::size_t i = 0; i < rollouts.size(); ++i) {
    const std::string rp = concat(where, "/rollouts/", i);
    const json& p = r.array(r.member(rollouts[i], rp, "p"), rp + "/p");
    if (d.points < 0) d.points = static_cast<int>(p.size());
    if (d.points < 1 || static_cast<int>(p.size()) != d.points)
      r.fail(rp + "/p", concat("must hold ", d.points, " points like the earlier rollouts"),
             p.size());
    std::vector<double> xyz;
    r.points(p, rp + "/p", p.size(), xyz);
    if (d.rollout_p.empty()) {
      d.rollout_p.assign(static_cast<std::size_t>(steps) * d.rollouts * d.points * 3, kNaN);
      d.rollout_w.assign(static_cast<std::size_t>(steps) * d.rollouts, kNaN);
    }
    std::copy(
        xyz.begin(), xyz.end(),
        d.rollout_p.begin() + ((static_cast<std::size_t>(k) * d.rollouts + i) * d.points * 3));
    d.rollout_w[static_cast<std::size_t>(k) * d.rollouts + i] =
        r.number(r.member(rollouts[i], rp, "weight"), rp + "/weight");
  }
}

// diagnostics.jsonl: one line per step and UAV for steps 0 .. states - 2.
json diagnostics_data(const fs::path& file, const json& run) {
  const std::string name = file.string();
  const Reader r(name);
  const int steps = run["states"].get<int>() - 1;
  std::map<std::string, UavDiagnostics> uavs;
  for (const json& u : run["uavs"]) {
    UavDiagnostics& d = uavs[u["name"].get<std::string>()];
    d.seen.assign(steps, false);
    for (auto* v : {&d.ess, &d.lambda, &d.min_cost, &d.weighted_cost, &d.clamped})
      v->assign(steps, kNaN);
    d.goal.assign(3 * steps, kNaN);
    d.terms.assign(cost_term_names().size() * steps, kNaN);
    d.activation.assign(thc::kTaskCount * steps, kNaN);
    d.residual.assign(thc::kTaskCount * steps, kNaN);
  }
  std::istringstream in(read_text(file));
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    // A line is a document of its own: its errors name the file and the line, as runs.jsonl's do.
    const std::string at = concat(name, ":", number);
    read_diagnostics_line(Reader(at), jsonio::parse_json(line, at), "", steps, uavs);
  }
  json out = json::array();
  for (const json& u : run["uavs"]) {
    const std::string uav = u["name"].get<std::string>();
    UavDiagnostics& d = uavs[uav];
    const auto missing = std::find(d.seen.begin(), d.seen.end(), false);
    if (missing != d.seen.end())
      r.fail("",
             concat("no line for step ", missing - d.seen.begin(), " of ", uav, " (truncated?)"));
    json j = {{"goal", f32(d.goal)},
              {"ess", f32(d.ess)},
              {"lambda", f32(d.lambda)},
              {"min_cost", f32(d.min_cost)},
              {"weighted_cost", f32(d.weighted_cost)},
              {"clamped_fraction", f32(d.clamped)},
              {"terms", f32(d.terms)},
              {"tasks", d.stack},
              {"activation", f32(d.activation)},
              {"residual", f32(d.residual)},
              {"rollouts", std::max(d.rollouts, 0)},
              {"rollout_points", std::max(d.points, 0)}};
    if (!d.rollout_p.empty()) {
      j["rollout_p"] = f32(d.rollout_p);
      j["rollout_w"] = f32(d.rollout_w);
    }
    out.push_back(std::move(j));
  }
  return {{"steps", steps}, {"term_names", cost_term_names()}, {"task_names", thc::task_name_list()}, {"uavs", std::move(out)}};
}

std::string json_for_script(const json& j) {
  // Inside <script>, "</" would end the element early; "<\/" is the same JSON string.
  std::string text = j.dump();
  for (std::size_t at = text.find("</"); at != std::string::npos; at = text.find("</", at + 3))
    text.replace(at, 2, "<\\/");
  return text;
}

std::string lowercase(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

}  // namespace

nlohmann::json replay_run_data(const fs::path& run_dir) {
  json run = trajectory_data(run_dir / "trajectory.json");
  run["label"] = concat(run["scenario"].get<std::string>(), " ", run["variant"].get<std::string>(),
                        " seed ", run["seed"].get<double>());
  const fs::path diagnostics = run_dir / "diagnostics.jsonl";
  run["diagnostics"] = fs::exists(diagnostics) ? diagnostics_data(diagnostics, run) : json(nullptr);
  return run;
}

std::string replay_html(const json& runs, const std::string& bundle_js) {
  std::string title = "sightline replay:";
  for (const json& run : runs) {
    title += ' ';
    title += run["label"].get<std::string>();
  }
  std::erase_if(title, [](char c) { return c == '<' || c == '>' || c == '&'; });
  // No request may leave the page: the policy allows only what is inline.
  std::string html =
      "<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; "
      "script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data: blob:\">\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>";
  html += title;
  html += "</title>\n</head>\n<body>\n<script type=\"application/json\" id=\"sightline-data\">";
  html += json_for_script({{"schema", "sightline.replay/1"}, {"runs", runs}});
  html += "</script>\n<script>";
  html += bundle_js;
  html += "</script>\n</body>\n</html>\n";
  return html;
}

fs::path viewer_bundle_path() {
  const std::string found = data_dir_above_binary(SIGHTLINE_VIEWER_SUBDIR);
  return fs::path(found.empty() ? SIGHTLINE_INSTALLED_VIEWER_DIR : found) / "replay.js";
}

void write_replay(const fs::path& run_dir, const fs::path& compare_dir, const fs::path& out) {
  json runs = json::array({replay_run_data(run_dir)});
  if (!compare_dir.empty()) runs.push_back(replay_run_data(compare_dir));
  const fs::path bundle = viewer_bundle_path();
  std::ifstream in(bundle, std::ios::binary);
  if (!in)
    throw std::runtime_error(
        concat("viewer bundle missing: ", bundle.string(),
               " (configure with -DSIGHTLINE_BUILD_VIEWER=ON, which needs node and npm, and build)"));
  std::ostringstream js;
  js << in.rdbuf();
  if (lowercase(js.str()).find("</script") != std::string::npos)
    throw std::runtime_error(concat(bundle.string(), ": contains </script and cannot be inlined"));
  if (out.has_parent_path()) prepare_output_dir(out.parent_path(), "--out");
  write_file_atomic(out, replay_html(runs, js.str()));
}

}  // namespace sightline
