#include "core/randomize.h"

#include <Random123/philox.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/json_reader.h"
#include "core/scenario.h"

namespace sightline {
using namespace jsonio;
namespace {

constexpr double kPi = 3.14159265358979323846;

// Replaces every "$NAME" string below `v` (outside "parameters") by the parameter's value.
void substitute(json& v, const std::string& path, const ScenarioFamily& f, const Reader& r) {
  if (v.is_string()) {
    const std::string text = v.get<std::string>();
    if (text.empty() || text[0] != '$') return;
    for (const auto& [name, value] : f.parameters)
      if (text.substr(1) == name) {
        v = value;
        return;
      }
    std::string list;
    for (const auto& [name, value] : f.parameters) list += (list.empty() ? "" : ", ") + name;
    r.fail(path, concat("unknown parameter (declared in /randomize/parameters: ",
                        list.empty() ? "none" : list, ")"), v);
  }
  if (v.is_object())
    for (auto& [key, child] : v.items()) substitute(child, path + "/" + pointer_token(key), f, r);
  if (v.is_array())
    for (std::size_t i = 0; i < v.size(); ++i) substitute(v[i], concat(path, "/", i), f, r);
}

// A width: one number for every axis, or three (when `axes` is 3); each >= 0.
Vec3 read_width(const Reader& r, const json& v, const std::string& path, int axes) {
  if (axes == 3 && v.is_array()) {
    const Vec3 w = r.vec3(v, path);
    for (int i = 0; i < 3; ++i)
      if (!(w[i] >= 0)) r.fail(concat(path, "/", i), "must be >= 0", json(w[i]));
    return w;
  }
  return Vec3::Constant(r.non_negative(v, path));
}

Spread read_spread(const Reader& r, const json& v, const std::string& path, int axes) {
  r.object(v, path, {"uniform", "normal", "clip_sd"});
  const json* u = r.find(v, "uniform");
  const json* n = r.find(v, "normal");
  if ((u != nullptr) == (n != nullptr)) r.fail(path, "expected exactly one of 'uniform' and 'normal'", v);
  Spread s;
  s.kind = u ? Spread::Kind::kUniform : Spread::Kind::kNormal;
  s.width = read_width(r, u ? *u : *n, path + (u ? "/uniform" : "/normal"), axes);
  if (const json* c = r.find(v, "clip_sd")) {
    if (u) r.fail(path + "/clip_sd", "applies to a normal spread only", *c);
    s.clip_sd = r.positive(*c, path + "/clip_sd");
  }
  return s;
}

Range read_range(const Reader& r, const json& v, const std::string& path, bool positive) {
  if (!v.is_array() || v.size() != 2) r.fail(path, "expected [lo, hi]", v);
  Range out{r.number(v[0], path + "/0"), r.number(v[1], path + "/1")};
  if (positive ? !(out.lo > 0) : !(out.lo >= 0)) r.fail(path + "/0", positive ? "must be > 0" : "must be >= 0", v[0]);
  if (!(out.lo <= out.hi)) r.fail(path, concat("lo must be <= hi (got [", show_number(out.lo), ", ",
                                                show_number(out.hi), "])"));
  return out;
}

// Spheres per generated tree: stacked every radius from r above the ground to its height - r.
int spheres_per_tree(double height, double radius) {
  return std::max(1, static_cast<int>(std::floor((height - 2 * radius) / radius)) + 1);
}

// A generated tree at (x, y): its trunk from the ground to its canopy's centre, its top at `height`.
Shape tree_shape(const ObstacleGenerator& g, double x, double y, double trunk_radius, double height, double canopy) {
  Shape t;
  t.type = ShapeType::kTree;
  const double ground = g.region_min.z();
  const double centre = ground + height - kCanopyAspect * canopy;
  t.capsule = {Vec3(x, y, ground), Vec3(x, y, centre), trunk_radius};
  t.canopy = {Vec3(x, y, centre), Vec3(canopy, canopy, kCanopyAspect * canopy)};
  return t;
}

// A street building: frontage from x0, on side +1 (y above the street) or -1.
Shape building(const StreetGenerator& g, double x0, double side, double width, double length, double depth, double height) {
  Shape b;
  b.type = ShapeType::kBox;
  b.box.center = Vec3(x0 + 0.5 * length, g.y_m + side * (0.5 * width + 0.5 * depth), 0.5 * height);
  b.box.half_extents_m = Vec3(0.5 * length, 0.5 * depth, 0.5 * height);
  return b;
}

StreetGenerator read_street(const Reader& r, const json& v, const std::string& path, const Scenario& s) {
  r.object(v, path, {"x_m", "y_m", "width_m", "height_m", "length_m", "depth_m", "gap_m"});
  StreetGenerator g;
  g.x_m = read_range(r, r.require(v, path, "x_m"), path + "/x_m", false);
  if (!(g.x_m.hi > g.x_m.lo)) r.fail(path + "/x_m/1", "must be greater than x_m/0", json(g.x_m.hi));
  g.y_m = r.number(r.require(v, path, "y_m"), path + "/y_m");
  g.width_m = read_range(r, r.require(v, path, "width_m"), path + "/width_m", true);
  g.height_m = read_range(r, r.require(v, path, "height_m"), path + "/height_m", true);
  g.length_m = read_range(r, r.require(v, path, "length_m"), path + "/length_m", true);
  g.depth_m = read_range(r, r.require(v, path, "depth_m"), path + "/depth_m", true);
  g.gap_m = read_range(r, r.require(v, path, "gap_m"), path + "/gap_m", false);
  // At most this many buildings a row, each covered by at most about the largest one's spheres.
  const long long per_row = static_cast<long long>(std::floor((g.x_m.hi - g.x_m.lo) / (g.length_m.lo + g.gap_m.lo))) + 1;
  const long long largest = checked_sphere_count(building(g, 0, 1, g.width_m.lo, g.length_m.hi, g.depth_m.hi, g.height_m.hi),
                                                 s.sphere_tolerance_m, concat(one_line(s.source), ": ", path, " (its largest building)"));
  if (2 * per_row * largest + static_cast<long long>(s.obstacles.size() + s.shape_spheres.size()) > kMaxSceneSpheres)
    r.fail(path, concat("cannot fit: up to ", 2 * per_row, " buildings of up to ", largest, " covering spheres each at sphere_tolerance_m ",
                        show_number(s.sphere_tolerance_m), " exceed ", kMaxSceneSpheres, " spheres"));
  return g;
}

ObstacleGenerator read_generator(const Reader& r, const json& g, const std::string& path, const Scenario& s) {
  r.object(g, path, {"count", "density_per_m3", "region", "radius_m", "height_m", "trees", "canopy_m"});
  ObstacleGenerator out;
  const json& region = r.require(g, path, "region");
  r.object(region, path + "/region", {"min", "max"});
  out.region_min = r.vec3(r.require(region, path + "/region", "min"), path + "/region/min");
  out.region_max = r.vec3(r.require(region, path + "/region", "max"), path + "/region/max");
  for (int i = 0; i < 3; ++i)
    if (!(out.region_max[i] > out.region_min[i]))
      r.fail(concat(path, "/region/max/", i), concat("must be greater than region/min/", i, " = ",
                                                     show_number(out.region_min[i])), json(out.region_max[i]));
  out.radius_m = read_range(r, r.require(g, path, "radius_m"), path + "/radius_m", true);
  if (const json* t = r.find(g, "trees")) {
    if (!t->is_boolean()) r.fail(path + "/trees", "expected true or false", *t);
    out.trees = t->get<bool>();
  }
  if (const json* h = r.find(g, "height_m")) out.height_m = read_range(r, *h, path + "/height_m", out.trees);
  else if (out.trees) r.fail(path, "missing required key 'height_m' (the trees' heights)");
  else out.height_m = {out.region_min.z(), out.region_max.z()};
  if (const json* c = r.find(g, "canopy_m")) {
    if (!out.trees) r.fail(path + "/canopy_m", "applies to trees only (trees: true)", *c);
    out.tree_shapes = true;
    out.canopy_m = read_range(r, *c, path + "/canopy_m", true);
    // The canopy's centre, where the trunk ends, must stand above the ground.
    if (!(out.height_m.lo > kCanopyAspect * out.canopy_m.hi))
      r.fail(path + "/height_m/0", concat("must exceed ", kCanopyAspect, " x canopy_m's largest (",
                                         show_number(kCanopyAspect * out.canopy_m.hi), ")"), json(out.height_m.lo));
  }

  const json* count = r.find(g, "count");
  const json* density = r.find(g, "density_per_m3");
  if ((count != nullptr) == (density != nullptr)) r.fail(path, "expected exactly one of 'count' and 'density_per_m3'", g);
  const double volume = (out.region_max - out.region_min).prod();
  const int listed = static_cast<int>(s.obstacles.size());
  const int per = out.tree_shapes ? 0 : out.trees ? spheres_per_tree(out.height_m.hi, out.radius_m.lo) : 1;
  const std::string where = count ? path + "/count" : path + "/density_per_m3";
  if (count) {
    out.count = r.integer(*count, where, 0, kMaxObstacles);
  } else {
    const double d = r.non_negative(*density, where);
    const double n = std::floor(d * volume + 0.5);
    if (n > kMaxObstacles) r.fail(where, concat("gives ", show_number(n), " obstacles in the region, more than ", kMaxObstacles), *density);
    out.count = static_cast<int>(n);
  }
  const json& shown = count ? *count : *density;
  if (out.tree_shapes) {
    // The tallest, thinnest-trunked, widest tree bounds a tree's covering set.
    const long long largest = checked_sphere_count(tree_shape(out, 0, 0, out.radius_m.lo, out.height_m.hi, out.canopy_m.hi),
                                                   s.sphere_tolerance_m, concat(one_line(s.source), ": ", path, " (its largest tree)"));
    const long long spheres = static_cast<long long>(s.obstacles.size() + s.shape_spheres.size()) + out.count * largest;
    if (spheres > kMaxSceneSpheres)
      r.fail(where, concat("cannot fit: up to ", out.count, " trees of up to ", largest, " covering spheres each at sphere_tolerance_m ",
                           show_number(s.sphere_tolerance_m), " exceed ", kMaxSceneSpheres, " spheres"), shown);
    return out;
  }
  if (static_cast<long long>(out.count) * per + listed > kMaxObstacles)
    r.fail(where, concat("cannot fit: up to ", static_cast<long long>(out.count) * per,
                         " spheres plus ", listed, " listed obstacles exceed ", kMaxObstacles), shown);
  // The spheres' mean volume against the region's: past kMaxFillFraction no valid layout is likely.
  const double r_lo = out.radius_m.lo, r_hi = out.radius_m.hi;
  const double mean_r3 = (std::pow(r_hi, 4) - std::pow(r_lo, 4)) / (4 * std::max(r_hi - r_lo, 1e-300));
  const double sphere = 4.0 / 3.0 * kPi * (r_hi > r_lo ? mean_r3 : r_lo * r_lo * r_lo);
  const double mean_h = 0.5 * (out.height_m.lo + out.height_m.hi);
  const double spheres = out.count * (out.trees ? spheres_per_tree(mean_h, 0.5 * (r_lo + r_hi)) : 1.0);
  if (spheres * sphere > kMaxFillFraction * volume)
    r.fail(where, concat("cannot fit: the spheres would fill ", show_number(std::round(100 * spheres * sphere / volume)),
                         "% of the region's ", show_number(volume), " m^3 (at most ", 100 * kMaxFillFraction, "%)"), shown);
  return out;
}

// Draws for one attempt: Philox4x64 keyed by (seed, "instance"), the attempt and a running
// index in the counter, so an instance depends on nothing but its seed.
class DrawStream {
 public:
  DrawStream(std::uint64_t seed, std::uint64_t attempt) : key_{{seed, 0x696e7374616e6365ull /* "instance" */}}, attempt_(attempt) {}

  // Uniform in [0, 1).
  double uniform() {
    if (used_ == 4) {
      block_ = r123::Philox4x64()({{attempt_, index_++, 0, 0}}, key_);
      used_ = 0;
    }
    return static_cast<double>(block_[used_++] >> 11) * 0x1.0p-53;
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]: log is finite
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * kPi * u2);
  }
  double offset(const Spread& s, int axis) {
    if (s.kind == Spread::Kind::kUniform) return uniform(-s.width[axis], s.width[axis]);
    // Truncated: redrawn while beyond clip_sd (4.6% of draws at 2 sd); a bounded loop, clamped.
    double z = normal();
    for (int i = 0; i < 64 && std::fabs(z) > s.clip_sd; ++i) z = normal();
    return s.width[axis] * std::clamp(z, -s.clip_sd, s.clip_sd);
  }
  Vec3 offset3(const Spread& s) {
    if (!s.active()) return Vec3::Zero();
    Vec3 d;
    for (int i = 0; i < 3; ++i) d[i] = offset(s, i);
    return d;
  }

 private:
  r123::Philox4x64::key_type key_;
  std::uint64_t attempt_, index_ = 0;
  r123::Philox4x64::ctr_type block_{};
  int used_ = 4;
};

Scenario draw_once(const Scenario& family, const ScenarioFamily& f, std::uint64_t seed, int attempt) {
  DrawStream d(seed, static_cast<std::uint64_t>(attempt));
  Scenario s = family;
  s.family = nullptr;
  for (Obstacle& o : s.obstacles) {
    o.center += d.offset3(f.obstacle_center);
    if (f.obstacle_radius.active()) o.radius += d.offset(f.obstacle_radius, 0);
    o.velocity += d.offset3(f.obstacle_velocity);
  }
  if (f.generates) {
    const ObstacleGenerator& g = f.generate;
    for (int n = 0; n < g.count; ++n) {
      const double x = d.uniform(g.region_min.x(), g.region_max.x());
      const double y = d.uniform(g.region_min.y(), g.region_max.y());
      const double radius = d.uniform(g.radius_m.lo, g.radius_m.hi);
      const double h = d.uniform(g.height_m.lo, g.height_m.hi);
      if (!g.trees) {
        s.obstacles.push_back({Vec3(x, y, h), radius, Vec3::Zero()});
        continue;
      }
      if (g.tree_shapes) {
        s.shapes.push_back(tree_shape(g, x, y, radius, h, d.uniform(g.canopy_m.lo, g.canopy_m.hi)));
        continue;
      }
      const int stack = spheres_per_tree(h, radius);
      for (int k = 0; k < stack; ++k)
        s.obstacles.push_back({Vec3(x, y, g.region_min.z() + radius * (1 + k)), radius, Vec3::Zero()});
    }
  }
  if (f.street) {
    const StreetGenerator& g = f.streets;
    const double width = d.uniform(g.width_m.lo, g.width_m.hi);
    for (const double side : {-1.0, 1.0}) {
      double x = g.x_m.lo;
      while (true) {
        const double length = d.uniform(g.length_m.lo, g.length_m.hi);
        if (x + length > g.x_m.hi) break;
        const double depth = d.uniform(g.depth_m.lo, g.depth_m.hi);
        const double height = d.uniform(g.height_m.lo, g.height_m.hi);
        s.shapes.push_back(building(g, x, side, width, length, depth, height));
        x += length + d.uniform(g.gap_m.lo, g.gap_m.hi);
      }
    }
  }
  if (f.generates || f.street) cover_shapes(s, jsonio::one_line(family.source));
  s.main.start += d.offset3(f.main_start);
  for (Vec3& w : s.main.waypoints) w += d.offset3(f.waypoints);
  for (AuxUavSpec& a : s.aux) a.start += d.offset3(f.aux_start);
  if (f.operator_noise_random) s.main.operator_noise_mps2 = d.uniform(f.operator_noise_mps2.lo, f.operator_noise_mps2.hi);
  return s;
}

double segment_distance(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((c - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - c).norm();
}

// A lower bound of the leg a-b's distance to the shape: the distance is 1-Lipschitz along the
// leg, so samples `step` apart bound it to within step / 2.
double leg_clearance(const Vec3& a, const Vec3& b, const Shape& shape) {
  constexpr double kStep = 0.05;
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / kStep)));
  double least = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= n; ++i) least = std::min(least, signed_distance_to_shape(shape, a + (b - a) * (double(i) / n)));
  return least - 0.5 * (b - a).norm() / n;
}

}  // namespace

ScenarioFamily parse_family(const json& block_in, const Scenario& s,
                            const std::vector<std::pair<std::string, double>>& overrides) {
  const Reader r(jsonio::one_line(s.source), "", kMaxScenarioMagnitude);
  const std::string root = "/randomize";
  r.object(block_in, root, {"parameters", "obstacles", "main", "aux", "generate", "street", "max_redraws"});
  ScenarioFamily f;
  if (const json* p = r.find(block_in, "parameters")) {
    if (!p->is_object()) r.fail(root + "/parameters", "expected an object", *p);
    for (const auto& [name, value] : p->items())
      f.parameters.emplace_back(name, r.number(value, root + "/parameters/" + pointer_token(name)));
  }
  for (const auto& [name, value] : overrides) {
    auto it = f.parameters.begin();
    while (it != f.parameters.end() && it->first != name) ++it;
    if (it == f.parameters.end()) {
      std::string list;
      for (const auto& p : f.parameters) list += (list.empty() ? "" : ", ") + p.first;
      r.fail(root + "/parameters/" + pointer_token(name),
             concat("not a parameter of this family (declared: ", list.empty() ? "none" : list, ")"));
    }
    if (!std::isfinite(value)) r.fail(root + "/parameters/" + pointer_token(name), "must be a finite number", json(value));
    it->second = value;
  }
  f.block = block_in;
  f.block.erase("parameters");
  substitute(f.block, root, f, r);
  if (!f.parameters.empty()) {
    json params = json::object();
    for (const auto& [name, value] : f.parameters) params[name] = value;
    f.block["parameters"] = params;
  }
  const json& b = f.block;
  if (const json* o = r.find(b, "obstacles")) {
    const std::string p = root + "/obstacles";
    r.object(*o, p, {"center", "radius", "velocity"});
    if (const json* v = r.find(*o, "center")) f.obstacle_center = read_spread(r, *v, p + "/center", 3);
    if (const json* v = r.find(*o, "velocity")) f.obstacle_velocity = read_spread(r, *v, p + "/velocity", 3);
    if (const json* v = r.find(*o, "radius")) {
      f.obstacle_radius = read_spread(r, *v, p + "/radius", 1);
      for (std::size_t k = 0; k < s.obstacles.size(); ++k)
        if (!(s.obstacles[k].radius - f.obstacle_radius.max_offset(0) > 0))
          r.fail(p + "/radius", concat("can make /obstacles/", k, "/radius (", show_number(s.obstacles[k].radius),
                                       ") <= 0: the spread reaches ", show_number(f.obstacle_radius.max_offset(0))));
    }
  }
  if (const json* m = r.find(b, "main")) {
    const std::string p = root + "/main";
    r.object(*m, p, {"start", "waypoints", "operator_noise_mps2"});
    if (const json* v = r.find(*m, "start")) f.main_start = read_spread(r, *v, p + "/start", 3);
    if (const json* v = r.find(*m, "waypoints")) f.waypoints = read_spread(r, *v, p + "/waypoints", 3);
    if (const json* v = r.find(*m, "operator_noise_mps2")) {
      f.operator_noise_random = true;
      f.operator_noise_mps2 = read_range(r, *v, p + "/operator_noise_mps2", false);
    }
  }
  if (const json* a = r.find(b, "aux")) {
    r.object(*a, root + "/aux", {"start"});
    if (const json* v = r.find(*a, "start")) f.aux_start = read_spread(r, *v, root + "/aux/start", 3);
  }
  if (const json* g = r.find(b, "generate")) {
    f.generates = true;
    f.generate = read_generator(r, *g, root + "/generate", s);
  }
  if (const json* st = r.find(b, "street")) {
    f.street = true;
    f.streets = read_street(r, *st, root + "/street", s);
  }
  if (const json* m = r.find(b, "max_redraws")) f.max_redraws = r.integer(*m, root + "/max_redraws", 0, kMaxRedraws);
  return f;
}

std::string instance_problem(const Scenario& s) {
  auto inside_world = [&](const Vec3& p) {
    return (p.array() >= s.world_min.array()).all() && (p.array() <= s.world_max.array()).all();
  };
  std::vector<std::pair<std::string, Vec3>> starts{{"the main UAV's start", s.main.start}};
  for (std::size_t i = 0; i < s.aux.size(); ++i) starts.emplace_back(concat("aux", i + 1, "'s start"), s.aux[i].start);
  for (std::size_t a = 0; a < starts.size(); ++a) {
    const auto& [what, p] = starts[a];
    if (!inside_world(p)) return what + " outside the world";
    for (std::size_t k = 0; k < s.obstacles.size(); ++k)
      if ((p - s.obstacles[k].center).norm() < s.obstacles[k].radius + s.safety_margin_m)
        return concat(what, " within the safety margin of obstacle ", k);
    for (std::size_t k = 0; k < s.shapes.size(); ++k)
      if (signed_distance_to_shape(s.shapes[k], p) < s.safety_margin_m)
        return concat(what, " within the safety margin of shape ", k);
    for (std::size_t b = 0; b < a; ++b)
      if ((p - starts[b].second).norm() <= 1e-6) return what + " coincides with " + starts[b].first;
  }
  if (const auto beyond = beyond_reach(s)) return concat(beyond->first, " ", beyond->second);
  Vec3 from = s.main.start;
  for (std::size_t i = 0; i < s.main.waypoints.size(); ++i) {
    const Vec3& to = s.main.waypoints[i];
    if (!inside_world(to)) return concat("waypoint ", i, " outside the world");
    for (std::size_t k = 0; k < s.obstacles.size(); ++k) {
      const Obstacle& o = s.obstacles[k];
      if (o.velocity.isZero() && segment_distance(from, to, o.center) < o.radius + s.safety_margin_m)
        return concat("the main route's leg to waypoint ", i, " passes within the safety margin of obstacle ", k);
    }
    for (std::size_t k = 0; k < s.shapes.size(); ++k)
      if (s.shapes[k].velocity.isZero() && leg_clearance(from, to, s.shapes[k]) < s.safety_margin_m)
        return concat("the main route's leg to waypoint ", i, " passes within the safety margin of shape ", k);
    from = to;
  }
  return "";
}

Scenario draw_instance(const Scenario& family, std::uint64_t seed, int* redraws) {
  if (redraws != nullptr) *redraws = 0;
  if (!family.family) return family;
  const ScenarioFamily& f = *family.family;
  std::string problem;
  for (int attempt = 0; attempt <= f.max_redraws; ++attempt) {
    Scenario s = draw_once(family, f, seed, attempt);
    problem = instance_problem(s);
    if (problem.empty()) {
      if (redraws != nullptr) *redraws = attempt;
      return s;
    }
  }
  throw InputError(concat(jsonio::one_line(family.source), ": scenario ", family.name, ", seed ", seed, ": no valid instance in ",
                          f.max_redraws + 1, " draws (max_redraws ", f.max_redraws, "; the last had ", problem, ")"));
}

}  // namespace sightline
