#include "experiments/config/controller_config.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <fstream>
#include <map>
#include <limits>
#include <numbers>
#include <sstream>
#include <tuple>

#include "core/error.h"
#include "core/json_reader.h"
#include "core/scenario.h"

namespace sightline {
namespace {

using nlohmann::json;
using jsonio::Reader;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kHalfPi = std::numbers::pi / 2;
constexpr long long kMaxConfigFileBytes = 1 << 20;

using Kind = ConfigKey::Kind;

ConfigKey number(const char* section, const char* key, double lo, double hi, bool lo_open, bool hi_open,
                 const char* what, Kind kind = Kind::kNumber) {
  ConfigKey k;
  k.section = section;
  k.key = key;
  k.kind = kind;
  k.lo = lo;
  k.hi = hi;
  k.lo_open = lo_open;
  k.hi_open = hi_open;
  k.what = what;
  return k;
}
ConfigKey non_negative(const char* section, const char* key, const char* what) {
  return number(section, key, 0, kInf, false, true, what);
}
// A non-negative perception value up to 1e6 (s, m, sds): beyond it a filter's variance overflows.
ConfigKey bounded(const char* section, const char* key, const char* what) {
  return number(section, key, 0, 1e6, false, false, what);
}
ConfigKey positive(const char* section, const char* key, const char* what) {
  return number(section, key, 0, kInf, true, true, what);
}
ConfigKey integer(const char* section, const char* key, double lo, double hi, const char* what) {
  return number(section, key, lo, hi, false, false, what, Kind::kInteger);
}
ConfigKey choice(const char* section, const char* key, std::vector<std::string> choices, const char* what) {
  ConfigKey k;
  k.section = section;
  k.key = key;
  k.kind = Kind::kChoice;
  k.choices = std::move(choices);
  k.what = what;
  return k;
}

// The keys that are not one number are described here and read and written by their rows below.
ConfigKey with_kind(ConfigKey k, Kind kind) {
  k.kind = kind;
  return k;
}

void read_key(const Reader& r, const json& v, const ConfigKey& k, double& out);
thc::LosMargin parse_margin(const Reader& r, const json& v, const std::string& path);
thc::TaskStack parse_task_order(const Reader& r, const json& v, const std::string& path);

// One key of the file: its description, and how it is written from and read into a
// configuration. The reader, the writer, the known-key lists and the docs' table all follow
// the one list of rows (key_rows), in file order.
struct KeyRow {
  ConfigKey key;
  std::function<json(const RunConfig&)> get;
  std::function<void(const Reader&, const json&, RunConfig&)> set;
};

// A numeric key bound to its field (a double, or an int for an integer key): `field` gives it.
template <class Field>
KeyRow numeric(ConfigKey k, Field field) {
  return {k,
          [k, field](const RunConfig& c) -> json {
            const auto x = field(const_cast<RunConfig&>(c));
            if (k.kind == Kind::kInteger) return static_cast<long long>(x);
            if (k.kind == Kind::kNumberOrNull && std::isinf(static_cast<double>(x))) return nullptr;
            return static_cast<double>(x);
          },
          [k, field](const Reader& r, const json& v, RunConfig& c) {
            double x = 0;
            read_key(r, v, k, x);
            auto& to = field(c);
            to = static_cast<std::remove_reference_t<decltype(to)>>(x);
          }};
}

// A key of named values: `name` writes the field's, `parse` reads one (nullopt: not a name).
template <class T>
KeyRow named(ConfigKey k, std::function<T&(RunConfig&)> field, std::function<const char*(T)> name,
             std::function<std::optional<T>(const std::string&)> parse, std::string unknown) {
  return {k, [field, name](const RunConfig& c) -> json { return name(field(const_cast<RunConfig&>(c))); },
          [k, field, parse, unknown](const Reader& r, const json& v, RunConfig& c) {
            const std::optional<T> x = parse(r.string(v, k.path()));
            if (!x) r.fail(k.path(), unknown, v);
            field(c) = *x;
          }};
}

// A key whose values are the names of `all` (each to_string'ed); "unknown <noun> (expected one of ...)" otherwise.
template <class T, class List>
KeyRow one_of(const char* section, const char* key, const List& all, const char* noun, const char* what,
              std::function<T&(RunConfig&)> field, std::function<std::optional<T>(const std::string&)> parse) {
  std::vector<std::string> names;
  for (T x : all) names.push_back(pic::to_string(x));
  const ConfigKey k = choice(section, key, names, what);
  return named<T>(k, field, [](T x) { return pic::to_string(x); }, parse, concat("unknown ", noun, " (expected one of ", k.range(), ")"));
}

// A weight key per term of the UAV model's table (pic/cost_terms.h), bound to its weight.
void add_weights(std::vector<KeyRow>& out, const char* section, pic::CostWeights& (*weights)(RunConfig&)) {
  const std::vector<ConfigKey> keys = cost_weight_keys(section, pic::UavCostTerms::kTable);
  for (std::size_t t = 0; t < keys.size(); ++t)
    out.push_back(numeric(keys[t], [weights, t](RunConfig& c) -> double& { return weights(c)[static_cast<int>(t)]; }));
}

// Every key, in file order: the one list the reader, the writer and the docs' table follow.
const std::vector<KeyRow>& key_rows() {
  static const std::vector<KeyRow> rows = [] {
    std::vector<KeyRow> out;
    const auto add = [&](ConfigKey k, auto field) { out.push_back(numeric(std::move(k), field)); };
    using C = RunConfig;
    add(integer("sampler", "samples", 1, pic::PicConfig::kMaxSamples, "K, sampled sequences"), [](C& c) -> int& { return c.pic.samples; });
    add(integer("sampler", "horizon", 1, pic::PicConfig::kMaxHorizon, "H, steps planned"), [](C& c) -> int& { return c.pic.horizon; });
    add(positive("sampler", "lambda", "fixed softmax temperature (used when ess_target is 0)"), [](C& c) -> double& { return c.pic.lambda; });
    add(number("sampler", "ess_target", 0, 1, false, false, "> 0: adapt the temperature to hold ESS at this fraction of K; 0: fixed lambda"),
        [](C& c) -> double& { return c.pic.adaptive_ess_fraction; });
    add(non_negative("sampler", "importance_sampling_scale", "gamma of the importance-sampling term"),
        [](C& c) -> double& { return c.pic.importance_sampling_scale; });
    add(number("sampler", "smoothing", 0, 1, false, true, "exponential smoothing of the nominal update"),
        [](C& c) -> double& { return c.pic.smoothing; });
    out.push_back(one_of<pic::SamplingStrategy>(
        "sampler", "strategy", pic::kSamplingStrategies, "strategy",
        "how the noise is drawn over the horizon: white, smooth (on the rate), kernel (interpolated), colored (low-passed)",
        [](C& c) -> pic::SamplingStrategy& { return c.pic.strategy; }, pic::parse_sampling_strategy));
    add(positive("sampler", "rate_dt_s", "smooth: the sampled action is a + rate_dt_s (rate + noise)"), [](C& c) -> double& { return c.pic.rate_dt_s; });
    add(non_negative("sampler", "smoothness_weight", "smooth: w of w sum_t |a_{t+1} - a_t|^2 in every sample's cost"),
        [](C& c) -> double& { return c.pic.smoothness_weight; });
    add(integer("sampler", "support_points", 2, pic::PicConfig::kMaxSupportPoints, "kernel: M noise draws spread over the horizon and interpolated (at most H)"),
        [](C& c) -> int& { return c.pic.support_points; });
    add(number("sampler", "kernel_width_steps", pic::PicConfig::kMinKernelWidthSteps, pic::PicConfig::kMaxKernelWidthSteps, false, false,
               "kernel: the RBF interpolation's sigma"),
        [](C& c) -> double& { return c.pic.kernel_width_steps; });
    add(positive("sampler", "cutoff_hz", "colored: cutoff of the first-order low-pass over the horizon"), [](C& c) -> double& { return c.pic.cutoff_hz; });
    add(non_negative("sampler", "obstacle_margin_m", "inflation of every obstacle in the cost"), [](C& c) -> double& { return c.uav_model.obstacle_margin_m; });
    {
      const ConfigKey k = with_kind(positive("sampler", "sigma_mps2", "noise std per axis (one number sets all three)"), Kind::kVector3);
      out.push_back({k, [](const C& c) -> json { return c.pic.sigma; },
                     [k](const Reader& r, const json& v, C& c) {
                       if (v.is_number()) {
                         c.pic.sigma.assign(3, r.positive(v, k.path()));
                         return;
                       }
                       const Vec3 axes = r.vec3(v, k.path());
                       c.pic.sigma = {axes.x(), axes.y(), axes.z()};
                       for (int i = 0; i < 3; ++i)
                         if (!(c.pic.sigma[i] > 0)) r.fail(concat(k.path(), "/", i), "must be > 0", v[i]);
                     }});
    }
    out.push_back(named<pic::Precision>(
        choice("sampler", "precision", {pic::to_string(pic::Precision::kDouble), pic::to_string(pic::Precision::kFloat)},
               "arithmetic of the samplers' rollouts: double, or float32 (float)"),
        [](C& c) -> pic::Precision& { return c.pic.precision; }, [](pic::Precision x) { return pic::to_string(x); }, pic::parse_precision,
        "unknown precision (expected \"double\" or \"float\")"));
    out.push_back(one_of<pic::UavModel>(
        "sampler", "model", pic::kUavModels, "model",
        "the rollout model every UAV's sampler plans with: the paper's double integrator, or the same with quadratic drag "
        "drag_per_m",
        [](C& c) -> pic::UavModel& { return c.uav_model.model; }, pic::parse_uav_model));
    add(non_negative("sampler", "drag_per_m",
                     "quadratic drag c of double_integrator_drag's rollouts, v' = u - c |v| v (0 for double_integrator)"),
        [](C& c) -> double& { return c.uav_model.drag_per_m; });
    add_weights(out, "aux_weights", [](C& c) -> pic::CostWeights& { return c.uav_model.weights; });
    add_weights(out, "main_weights", [](C& c) -> pic::CostWeights& { return c.main_weights; });
    add(non_negative("plant", "drag_per_m", "quadratic drag c of every simulated UAV, the main one included: v' = u - c |v| v"),
        [](C& c) -> double& { return c.plant.drag_per_m; });
    add(non_negative("thc", "collision_kp_per_s2", "Task 1 spring"), [](C& c) -> double& { return c.thc.collision_kp; });
    add(non_negative("thc", "collision_kd_per_s", "Task 1 damping"), [](C& c) -> double& { return c.thc.collision_kd; });
    add(positive("thc", "collision_buffer_m", "Task 1 activation zone"), [](C& c) -> double& { return c.thc.collision_buffer_m; });
    add(non_negative("thc", "uav_separation_m", "Task 1 between UAVs: centers this far apart"), [](C& c) -> double& { return c.thc.uav_separation_m; });
    add(non_negative("thc", "distance_kp_per_s2", "Task 2 spring"), [](C& c) -> double& { return c.thc.distance_kp; });
    add(non_negative("thc", "distance_kd_per_s", "Task 2 damping"), [](C& c) -> double& { return c.thc.distance_kd; });
    add(non_negative("thc", "los_kp_per_s2", "Task 3 spring"), [](C& c) -> double& { return c.thc.los_kp; });
    add(non_negative("thc", "los_kd_per_s", "Task 3 damping"), [](C& c) -> double& { return c.thc.los_kd; });
    add(non_negative("thc", "los_ki_per_s3", "Task 3 integral term (the paper's u_3)"), [](C& c) -> double& { return c.thc.los_ki; });
    add(non_negative("thc", "los_integral_limit_m_s", "Task 3 anti-windup clamp"), [](C& c) -> double& { return c.thc.los_integral_limit; });
    add(non_negative("thc", "los_prediction_s", "predictive_los: Task 3 looks this far ahead"), [](C& c) -> double& { return c.thc.los_prediction_s; });
    add(positive("thc", "los_buffer_m", "Task 3 activation zone (cone_safe)"), [](C& c) -> double& { return c.thc.los_buffer_m; });
    {
      const ConfigKey k = choice("thc", "los_margin", {thc::to_string(thc::LosMargin::kConeSafe), thc::to_string(thc::LosMargin::kPaper)},
                                 "Task 3's margin: the whole cone's (cone_safe, ours) or p2's alone (paper)");
      out.push_back({k, [](const C& c) -> json { return thc::to_string(c.thc.los_margin); },
                     [k](const Reader& r, const json& v, C& c) { c.thc.los_margin = parse_margin(r, v, k.path()); }});
    }
    {
      const ConfigKey k = with_kind(choice("thc", "task_order", thc::task_name_list(),
                                           "the tasks' priority order, highest first, each once; a variant drops its task"),
                                    Kind::kChoiceList);
      out.push_back({k,
                     [](const C& c) -> json {
                       json order = json::array();
                       for (thc::TaskId t : c.thc.task_order) order.push_back(thc::to_string(t));
                       return order;
                     },
                     [k](const Reader& r, const json& v, C& c) { c.thc.task_order = parse_task_order(r, v, k.path()); }});
    }
    add(positive("damping", "damping", "lambda^2 floor of the damped pseudo-inverses"), [](C& c) -> double& { return c.thc.damping.damping; });
    add(non_negative("damping", "singular_threshold", "variable damping starts below this singular value"),
        [](C& c) -> double& { return c.thc.damping.singular_threshold; });
    add(non_negative("damping", "max_damping", "added lambda^2 at a singularity"), [](C& c) -> double& { return c.thc.damping.max_damping; });
    add(non_negative("damping", "projector_regularization", "mu^2 of the null-space projector"),
        [](C& c) -> double& { return c.thc.damping.projector_regularization; });
    add(non_negative("pid", "kp_per_s2", "PID baseline: proportional gain"), [](C& c) -> double& { return c.pid.kp; });
    add(non_negative("pid", "ki_per_s3", "integral gain"), [](C& c) -> double& { return c.pid.ki; });
    add(non_negative("pid", "kd_per_s", "derivative gain"), [](C& c) -> double& { return c.pid.kd; });
    add(non_negative("pid", "integral_limit_m_s", "anti-windup clamp per axis"), [](C& c) -> double& { return c.pid.integral_limit; });
    add(non_negative("pid", "integral_zone_m", "integrate an axis only inside this error"), [](C& c) -> double& { return c.pid.integral_zone_m; });
    for (auto [key, field] : {std::pair{"front_elevation_rad", &thc::ViewpointParams::front_elevation_rad},
                              std::pair{"right_elevation_rad", &thc::ViewpointParams::right_elevation_rad},
                              std::pair{"top_elevation_rad", &thc::ViewpointParams::top_elevation_rad}})
      add(number("viewpoints", key, -kHalfPi, kHalfPi, false, false, "elevation of the view"),
          [field](C& c) -> double& { return c.viewpoints.*field; });
    add(with_kind(positive("perception", "range_m", "an aux UAV sees an obstacle whose surface is this close (null: unlimited)"),
                  Kind::kNumberOrNull),
        [](C& c) -> double& { return c.perception.range_m; });
    add(number("perception", "detection_probability", 0, 1, false, false, "each obstacle in range is detected with this probability each step"),
        [](C& c) -> double& { return c.perception.detection_probability; });
    add(bounded("perception", "miss_burst_s", "mean length of a miss burst (a two-state Markov miss process); 0: independent misses"),
        [](C& c) -> double& { return c.perception.miss_burst_s; });
    add(bounded("perception", "position_sd_m", "sd a of a detected center's error per axis, a + b distance"),
        [](C& c) -> double& { return c.perception.position_sd_m; });
    {
      ConfigKey growth = bounded("perception", "position_sd_per_m", "its growth b with the distance to the surface");
      growth.unit_text = "m/m";  // b multiplies a distance: no unit, whatever the suffix says
      add(growth, [](C& c) -> double& { return c.perception.position_sd_per_m; });
    }
    add(bounded("perception", "radius_sd_m", "sd of a detected radius's error"), [](C& c) -> double& { return c.perception.radius_sd_m; });
    add(bounded("perception", "track_memory_s", "a track not re-detected is kept this long, predicted at its estimated velocity"),
        [](C& c) -> double& { return c.perception.track_memory_s; });
    add(bounded("perception", "inflation_sd", "the aux UAVs' tasks and samplers inflate a believed radius by this many posterior sds"),
        [](C& c) -> double& { return c.perception.inflation_sd; });
    add(bounded("perception", "accel_sd_mps2", "the tracks' constant-velocity Kalman filter: white acceleration sd (process noise)"),
        [](C& c) -> double& { return c.perception.accel_sd_mps2; });
    {
      ConfigKey k;
      k.section = "perception";
      k.key = "shared";
      k.kind = Kind::kBoolean;
      k.what = "the aux UAVs pool their detections into one team map (inverse-variance fusion)";
      out.push_back({k, [](const C& c) -> json { return c.perception.shared; },
                     [k](const Reader& r, const json& v, C& c) {
                       if (!v.is_boolean()) r.fail(k.path(), "expected true or false", v);
                       c.perception.shared = v.get<bool>();
                     }});
    }
    add(positive("", "uav_radius_m",
                 "a UAV is a ball of this radius: it collides where a body's surface is closer than this "
                 "(another UAV's, closer than twice this), may not start so, and walls are this far in"),
        [](C& c) -> double& { return c.uav_radius_m; });
    return out;
  }();
  return rows;
}

thc::LosMargin parse_margin(const Reader& r, const json& v, const std::string& path) {
  const std::string name = r.string(v, path);
  for (thc::LosMargin m : {thc::LosMargin::kConeSafe, thc::LosMargin::kPaper})
    if (name == thc::to_string(m)) return m;
  r.fail(path, concat("unknown margin mode (expected \"", thc::to_string(thc::LosMargin::kConeSafe), "\" or \"",
                      thc::to_string(thc::LosMargin::kPaper), "\")"),
         v);
}

// thc/task_order: task names, each once.
thc::TaskStack parse_task_order(const Reader& r, const json& v, const std::string& path) {
  if (!v.is_array()) r.fail(path, "expected a list of task names", v);
  thc::TaskStack stack;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string at = concat(path, "/", i);
    const std::optional<thc::TaskId> task = thc::parse_task(r.string(v[i], at));
    if (!task) r.fail(at, concat("unknown task (expected one of ", thc::task_names(), ")"), v[i]);
    if (thc::contains(stack, *task)) r.fail(at, "task given twice", v[i]);
    stack.push_back(*task);
  }
  // An order, not a selection: dropping tasks is the variants' (an ablation must say so).
  for (const thc::TaskInfo& t : thc::kTaskTable)
    if (!thc::contains(stack, t.id))
      r.fail(path, concat("must name every task once (", t.name, " is missing; the tasks: ", thc::task_names(), ")"), v);
  return stack;
}

std::string path_of(const std::string& section, const std::string& key) {
  return section.empty() ? "/" + key : "/" + section + "/" + key;
}

void read_key(const Reader& r, const json& v, const ConfigKey& k, double& out) {
  const std::string path = path_of(k.section, k.key);
  if (k.kind == Kind::kNumberOrNull && v.is_null()) {
    out = kInf;
    return;
  }
  const double x = r.number(v, path);
  if (k.kind == Kind::kInteger && x != std::floor(x)) r.fail(path, "must be an integer", v);
  const bool above = k.lo_open ? x > k.lo : x >= k.lo;
  const bool below = k.hi_open ? x < k.hi : x <= k.hi;
  if (!above || !below) {
    const std::string lo = jsonio::show_number(k.lo), hi = jsonio::show_number(k.hi);
    if (k.hi == kInf) r.fail(path, concat("must be ", k.lo_open ? "> " : ">= ", lo), v);
    r.fail(path, concat("must be in ", k.lo_open ? "(" : "[", lo, ", ", hi, k.hi_open ? ")" : "]"), v);
  }
  out = x;
}

}  // namespace

std::vector<ConfigKey> cost_weight_keys(const std::string& section, std::span<const pic::CostTermInfo> table) {
  std::vector<ConfigKey> keys;
  for (const pic::CostTermInfo& t : table) {
    ConfigKey k = non_negative("", t.name, t.what);
    k.section = section;
    keys.push_back(std::move(k));
  }
  return keys;
}

std::string ConfigKey::path() const { return path_of(section, key); }

std::string ConfigKey::range() const {
  if (kind == Kind::kChoice || kind == Kind::kChoiceList) {
    std::string out;
    for (const std::string& c : choices) out += (out.empty() ? "" : ", ") + c;
    return kind == Kind::kChoice ? out : "each of " + out + " once";
  }
  const std::string l = jsonio::show_number(lo), h = jsonio::show_number(hi);
  if (kind == Kind::kBoolean) return "true, false";
  std::string out = hi == kInf ? concat(lo_open ? "> " : ">= ", l)
                               : concat(lo_open ? "(" : "[", l, ", ", h, hi_open ? ")" : "]");
  if (kind == Kind::kInteger) out += " integer";
  if (kind == Kind::kNumberOrNull) out += ", or null";
  if (kind == Kind::kVector3) out = "each " + out;
  return out;
}

std::string ConfigKey::unit() const {
  if (!unit_text.empty()) return unit_text;
  // The key names its unit (STYLE: units in names); longest suffixes first.
  static const std::pair<const char*, const char*> kSuffixes[] = {
      {"_per_s3", "1/s^3"}, {"_per_s2", "1/s^2"}, {"_per_s", "1/s"}, {"_mps2", "m/s^2"},
      {"_m_s", "m s"},      {"_per_m", "1/m"},    {"_rad", "rad"},   {"_steps", "steps"},
      {"_hz", "Hz"},        {"_m", "m"},          {"_s", "s"}};
  for (const auto& [suffix, unit] : kSuffixes) {
    const std::size_t n = std::strlen(suffix);
    if (key.size() > n && key.compare(key.size() - n, n, suffix) == 0) return unit;
  }
  return "";
}

std::vector<ConfigKey> controller_config_keys() {
  std::vector<ConfigKey> out;
  for (const KeyRow& row : key_rows()) out.push_back(row.key);
  return out;
}

std::string controller_config_keys_markdown() {
  const RunConfig default_config;
  const json defaults = controller_config_json(default_config);
  std::ostringstream md;
  md << "| key | unit | default | range | meaning |\n|---|---|---|---|---|\n";
  for (const ConfigKey& k : controller_config_keys()) {
    const json& value = defaults.at(json::json_pointer(k.path()));
    const std::string unit = k.unit();
    std::string what;  // a '|' in a meaning (|u|^2) would end its cell
    for (const char* c = k.what; *c != '\0'; ++c) what += *c == '|' ? std::string("\\|") : std::string(1, *c);
    md << "| `" << k.path().substr(1) << "` | " << (unit.empty() ? "-" : unit) << " | `" << value.dump() << "` | "
       << k.range() << " | " << what << " |\n";
  }
  return md.str();
}

json controller_config_json(const RunConfig& config) {
  json doc = {{"schema", kControllerSchema}};
  for (const KeyRow& row : key_rows()) (row.key.section.empty() ? doc : doc[row.key.section])[row.key.key] = row.get(config);
  return doc;
}

RunConfig apply_controller_config(const json& doc, const std::string& source, RunConfig base,
                                         bool require_schema, const std::string& path_prefix) {
  const Reader r(source, path_prefix);
  RunConfig c = base;
  // The known keys of each object (its sections at the top), for the unknown-key check with its did-you-mean.
  std::map<std::string, std::vector<std::string>> known;
  std::vector<std::string> sections;
  known[""] = {"schema"};
  for (const KeyRow& row : key_rows())
    if (!row.key.section.empty() && std::find(sections.begin(), sections.end(), row.key.section) == sections.end()) {
      sections.push_back(row.key.section);
      known[""].push_back(row.key.section);
    }
  for (const KeyRow& row : key_rows()) known[row.key.section].push_back(row.key.key);
  const auto check_object = [&](const json& v, const std::string& section) {
    r.object(v, section.empty() ? "" : "/" + section, known[section]);
  };
  check_object(doc, "");
  if (const json* schema = r.find(doc, "schema")) {
    if (r.string(*schema, "/schema") != kControllerSchema)
      r.fail("/schema", concat("unsupported schema (expected \"", kControllerSchema, "\")"), *schema);
  } else if (require_schema) {
    r.require(doc, "", "schema");
  }
  for (const std::string& s : sections)
    if (const json* v = r.find(doc, s.c_str())) check_object(*v, s);
  for (const KeyRow& row : key_rows()) {
    const json* section = row.key.section.empty() ? &doc : r.find(doc, row.key.section.c_str());
    if (section == nullptr) continue;
    if (const json* v = r.find(*section, row.key.key.c_str())) {
      row.set(r, *v, c);
      c.key_sources[row.key.path()] = concat(source, ": ", path_prefix, row.key.path());
    }
  }
  if (const json* s = r.find(doc, "sampler")) {
    // A temperature given alone is used as given, as --lambda does.
    if (r.find(*s, "lambda") != nullptr && r.find(*s, "ess_target") == nullptr) c.pic.adaptive_ess_fraction = 0.0;
    // A drag given to the model without drag is refused, not ignored.
    if (c.uav_model.model != pic::UavModel::kDoubleIntegratorDrag && c.uav_model.drag_per_m != 0.0)
      r.fail("/sampler/drag_per_m",
             concat("is the drag of ", pic::to_string(pic::UavModel::kDoubleIntegratorDrag), ", but sampler/model is ",
                    pic::to_string(c.uav_model.model)),
             json(c.uav_model.drag_per_m));
  }
  // Combinations the single keys cannot catch (K * H too large), under the section's path.
  for (const auto& [section, prefix, validate] :
       {std::tuple{"/sampler: ", "pic config: ", std::function<void()>([&] { c.pic.validate(); })},
        std::tuple{"/sampler: ", "uav model: ", std::function<void()>([&] { c.uav_model.validate(); })},
        std::tuple{"/thc: ", "ThcParams: ", std::function<void()>([&] { c.thc.validate(); })}}) {
    try {
      validate();
    } catch (const InputError& e) {
      std::string what = e.what();
      if (what.rfind(prefix, 0) == 0) what = what.substr(std::strlen(prefix));
      throw InputError(concat(source, ": ", path_prefix, section, what));
    }
  }
  return c;
}

void apply_sampler_overrides(const SamplerOverrides& o, pic::PicConfig& pic,
                             const std::function<std::string(const std::string& key)>& source) {
  json sampler = json::object();
  if (o.samples) sampler["samples"] = *o.samples;
  if (o.horizon) sampler["horizon"] = *o.horizon;
  if (o.lambda) sampler["lambda"] = *o.lambda;
  if (o.ess_target) sampler["ess_target"] = *o.ess_target;
  if (o.sigma) sampler["sigma_mps2"] = *o.sigma;
  if (o.smoothing) sampler["smoothing"] = *o.smoothing;
  if (o.precision) sampler["precision"] = *o.precision;
  // Each value alone first, on a base with K = H = 1, so that its error names it; then all of
  // them at once, so that K * H is judged on the final pair and a lambda with an ess_target keeps
  // the adaptive temperature, as in a file.
  RunConfig probe;
  probe.pic = pic;
  probe.pic.samples = probe.pic.horizon = 1;
  for (const auto& [key, value] : sampler.items())
    apply_controller_config({{"sampler", {{key, value}}}}, source(key), probe, false);
  RunConfig c;
  c.pic = pic;
  const std::string product = o.samples ? "samples" : "horizon";  // names K * H's failure
  pic = apply_controller_config({{"sampler", sampler}}, source(product), c, false).pic;
}

RunConfig load_controller_config(const std::string& path) {
  const std::string shown = jsonio::one_line(path);
  const RunConfig defaults;
  return apply_controller_config(jsonio::parse_json(jsonio::read_text_file(path, kMaxConfigFileBytes), shown), shown, defaults, true);
}

RunConfig effective_config(const RunConfig& config, const VariantSpec& variant) {
  // A study checked the overrides when it was loaded; a variant built in code is checked here.
  RunConfig c = variant.config.empty() ? config
                       : variant.source.empty()
                           ? apply_controller_config(variant.config, concat("variant ", variant.name, ": config"), config, false)
                           : apply_controller_config(variant.config, variant.source, config, false, variant.path + "/config");
  if (variant.los_margin) c.thc.los_margin = *variant.los_margin;
  if (variant.los_predictive) c.thc.los_predictive = true;
  return c;
}

}  // namespace sightline
