#include "core/scenario.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"

namespace sightline {
namespace {

using json = nlohmann::json;

constexpr double kPi = 3.14159265358979323846;
constexpr std::size_t kMaxShownChars = 80;

// Makes any text safe for a one-line message: control characters escaped, long text cut.
std::string one_line(const std::string& text) {
  std::string out;
  for (unsigned char c : text) {
    if (c < 0x20 || c == 0x7f) {
      static const char* hex = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    } else {
      out += static_cast<char>(c);
    }
  }
  if (out.size() > kMaxShownChars) out = out.substr(0, kMaxShownChars) + "...";
  return out;
}

std::string show_number(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  if (x == std::floor(x) && std::fabs(x) < 1e15) return std::to_string(static_cast<long long>(x));
  return json(x).dump();  // shortest round-trip form
}

std::string show(const json& v) {
  if (v.is_number_float()) return show_number(v.get<double>());
  return one_line(v.dump());
}

std::string show(const Vec3& p) {
  return concat("[", show_number(p.x()), ", ", show_number(p.y()), ", ", show_number(p.z()), "]");
}

// RFC 6901 escaping of one reference token.
std::string pointer_token(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// Follows the parser's events to know the JSON pointer of the value being read, so that errors
// raised during parsing (duplicate keys, number overflow, nesting) can name it.
class PathTracker {
 public:
  explicit PathTracker(const std::string& source) : source_(source) {}

  bool on_event(json::parse_event_t event, const json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start:
        if (static_cast<int>(levels_.size()) >= kMaxJsonDepth) {
          throw InputError(concat(source_, ": ", pointer(), ": nesting deeper than ", kMaxJsonDepth,
                                  " levels"));
        }
        levels_.push_back({event == json::parse_event_t::array_start, 0, {}, {}});
        break;
      case json::parse_event_t::key: {
        Level& top = levels_.back();
        top.key = parsed.get<std::string>();
        if (std::find(top.seen.begin(), top.seen.end(), top.key) != top.seen.end()) {
          throw InputError(concat(source_, ": ", pointer(), ": duplicate key (got ", show(parsed), ")"));
        }
        top.seen.push_back(top.key);
        break;
      }
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        levels_.pop_back();
        element_done();
        break;
      case json::parse_event_t::value:
        element_done();
        break;
    }
    return true;
  }

  std::string pointer() const {
    std::string out;
    for (const Level& level : levels_) {
      out += "/";
      out += level.is_array ? std::to_string(level.index) : pointer_token(level.key);
    }
    return out.empty() ? "/" : one_line(out);
  }

 private:
  struct Level {
    bool is_array;
    std::size_t index;
    std::string key;
    std::vector<std::string> seen;  // objects here are small: a linear scan is enough
  };
  void element_done() {
    if (!levels_.empty() && levels_.back().is_array) ++levels_.back().index;
  }
  std::string source_;
  std::vector<Level> levels_;
};

// Typed access to the parsed document; every failure names the source, the path and the value.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& problem) const {
    throw InputError(concat(source_, ": ", path.empty() ? "/" : one_line(path), ": ", problem));
  }
  [[noreturn]] void fail(const std::string& path, const std::string& problem, const json& got) const {
    fail(path, concat(problem, " (got ", show(got), ")"));
  }

  // Rejects keys not in `known`, suggesting the closest known one.
  void object(const json& v, const std::string& path, std::initializer_list<const char*> known) const {
    if (!v.is_object()) fail(path, "expected an object", v);
    for (const auto& [key, value] : v.items()) {
      const char* best = nullptr;
      std::size_t best_d = 0;
      bool found = false;
      for (const char* k : known) {
        if (key == k) found = true;
        const std::size_t d = edit_distance(key, k);
        if (best == nullptr || d < best_d) best = k, best_d = d;
      }
      if (found) continue;
      const std::string where = path + "/" + pointer_token(key);
      const std::string shown = one_line(key);
      // Close enough to be a typo: up to half the longer name (at least 2) edits away.
      if (best != nullptr && best_d <= std::max<std::size_t>(2, std::max(key.size(), std::strlen(best)) / 2)) {
        fail(where, concat("unknown key '", shown, "' (did you mean '", best, "'?)"));
      }
      std::string list;
      for (const char* k : known) list += (list.empty() ? "" : ", ") + std::string(k);
      fail(where, concat("unknown key '", shown, "' (known keys: ", list, ")"));
    }
  }

  double number(const json& v, const std::string& path) const {
    if (!v.is_number()) fail(path, "expected a number", v);
    const double x = v.get<double>();
    if (!std::isfinite(x)) fail(path, "must be a finite number", v);
    return x;
  }
  double positive(const json& v, const std::string& path) const {
    const double x = number(v, path);
    if (!(x > 0)) fail(path, "must be > 0", v);
    return x;
  }
  double non_negative(const json& v, const std::string& path) const {
    const double x = number(v, path);
    if (!(x >= 0)) fail(path, "must be >= 0", v);
    return x;
  }
  // An integer in [lo, hi]; 4e2 counts as an integer, 1.5 does not.
  int integer(const json& v, const std::string& path, long long lo, long long hi) const {
    const double x = number(v, path);
    if (x != std::floor(x)) fail(path, "must be an integer", v);
    if (x < static_cast<double>(lo) || x > static_cast<double>(hi)) {
      fail(path, concat("must be in [", lo, ", ", hi, "]"), v);
    }
    return static_cast<int>(x);
  }
  std::string string(const json& v, const std::string& path) const {
    if (!v.is_string()) fail(path, "expected a string", v);
    return v.get<std::string>();
  }
  Vec3 vec3(const json& v, const std::string& path) const {
    if (!v.is_array()) fail(path, "expected an array of 3 numbers", v);
    if (v.size() != 3) fail(path, concat("expected 3 numbers, not ", v.size()), v);
    Vec3 out;
    for (int i = 0; i < 3; ++i) out[i] = number(v[i], concat(path, "/", i));
    return out;
  }
  // A non-empty array of at most `cap` elements.
  const json& array(const json& v, const std::string& path, std::size_t cap) const {
    if (!v.is_array()) fail(path, "expected an array", v);
    if (v.empty()) fail(path, "must not be empty", v);
    if (v.size() > cap) fail(path, concat("more than ", cap, " entries (got ", v.size(), ")"));
    return v;
  }

  const json* find(const json& obj, const char* key) const {
    auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
  }
  const json& require(const json& obj, const std::string& path, const char* key) const {
    const json* v = find(obj, key);
    if (v == nullptr) fail(path.empty() ? "/" : path, concat("missing required key '", key, "'"));
    return *v;
  }

 private:
  std::string source_;
};

void read_if(const Reader& r, const json& obj, const std::string& path, const char* key, double& out,
             double (Reader::*read)(const json&, const std::string&) const) {
  if (const json* v = r.find(obj, key)) out = (r.*read)(*v, path + "/" + key);
}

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
  std::vector<std::pair<std::string, Vec3>> starts{{"/main/start", s.main.start}};
  for (std::size_t i = 0; i < s.aux.size(); ++i) starts.emplace_back(concat("/aux/", i, "/start"), s.aux[i].start);
  for (std::size_t a = 0; a < starts.size(); ++a) {
    const auto& [path, p] = starts[a];
    if (!inside_world(s, p)) r.fail(path, concat("outside ", world, " (got ", show(p), ")"));
    for (std::size_t k = 0; k < s.obstacles.size(); ++k) {
      const Obstacle& o = s.obstacles[k];
      if ((p - o.center).norm() < o.radius) {
        r.fail(path, concat("inside obstacle /obstacles/", k, " (center ", show(o.center), ", radius ",
                            show_number(o.radius), ") at t = 0 (got ", show(p), ")"));
      }
    }
    for (std::size_t b = 0; b < a; ++b) {
      // Coincident UAVs leave the inter-UAV repulsion without a direction.
      if ((p - starts[b].second).norm() <= 1e-6) {
        r.fail(path, concat("coincides with ", starts[b].first, " (got ", show(p), ")"));
      }
    }
  }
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

bool valid_name(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-' || c == '.';
  });
}

json parse_json(const std::string& text, const std::string& source) {
  PathTracker tracker(source);
  try {
    return json::parse(
        text, [&tracker](int, json::parse_event_t event, json& parsed) { return tracker.on_event(event, parsed); },
        /*allow_exceptions=*/true, /*ignore_comments=*/false);
  } catch (const json::parse_error& e) {
    // e.what() is "[json.exception.parse_error.N] parse error at line L, column C: <what>".
    std::string what = e.what();
    if (auto pos = what.find("]: "); pos != std::string::npos) what = what.substr(pos + 3);
    if (auto pos = what.find("] "); pos != std::string::npos) what = what.substr(pos + 2);
    if (what.rfind("parse error", 0) == 0) {
      if (auto pos = what.find(": "); pos != std::string::npos) what = what.substr(pos + 2);
    }
    const std::size_t end = std::min<std::size_t>(e.byte == 0 ? 0 : e.byte - 1, text.size());
    const long line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(end), '\n');
    std::string msg = what;
    for (char& c : msg) {
      if (static_cast<unsigned char>(c) < 0x20) c = ' ';
    }
    throw InputError(concat(source, ": invalid JSON: ", msg, " (line ", line, ")"));
  } catch (const json::out_of_range& e) {
    // The only out_of_range the parser raises: a number beyond double range, such as 1e999;
    // e.what() ends with "number overflow parsing '<token>'".
    const std::string what = e.what();
    const auto open = what.find('\'');
    const auto close = what.rfind('\'');
    const std::string token =
        open != std::string::npos && close > open ? what.substr(open + 1, close - open - 1) : "?";
    throw InputError(concat(source, ": ", tracker.pointer(),
                            ": number outside the finite double range (got ", one_line(token), ")"));
  }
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

const char* to_string(MainTask task) {
  switch (task) {
    case MainTask::kReachability:
      return "reachability";
    case MainTask::kManipulability:
      return "manipulability";
  }
  return "unknown";
}

Scenario parse_scenario(const std::string& text, const std::string& source) {
  const json doc = parse_json(text, source);
  const Reader r(source);
  r.object(doc, "",
           {"schema", "name", "description", "dt", "steps", "world", "camera", "viewpoint_distance_m",
            "safety_margin_m", "los_margin_m", "limits", "main", "aux", "obstacles"});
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
  cross_check(r, s);
  return s;
}

std::vector<std::string> builtin_scenario_names() {
  return {"s1_trees", "s2_flying_obstacles", "s3_tall_trees", "s4_task_switch", "s5_figure_eight"};
}

Scenario load_scenario(const std::string& name_or_path) {
  const auto names = builtin_scenario_names();
  const bool builtin = std::find(names.begin(), names.end(), name_or_path) != names.end();
  const std::string path = builtin ? builtin_scenario_dir() + "/" + name_or_path + ".json" : name_or_path;
  const std::string shown = one_line(path);
  std::error_code ec;
  const bool exists = std::filesystem::exists(path, ec);
  if (!exists && !builtin) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw InputError(concat(shown, ": cannot read file (no such file, and not a built-in scenario: ", list, ")"));
  }
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(concat(shown, ": cannot read file"));
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(concat(shown, ": cannot read file"));
  if (size > static_cast<std::uintmax_t>(kMaxScenarioFileBytes)) {
    throw InputError(concat(shown, ": file larger than ", kMaxScenarioFileBytes, " bytes (got ", size, ")"));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in.is_open()) throw InputError(concat(shown, ": cannot read file"));
  std::ostringstream text;
  text << in.rdbuf();
  if (!in || in.bad()) throw InputError(concat(shown, ": cannot read file"));
  return parse_scenario(text.str(), shown);
}

}  // namespace sightline
