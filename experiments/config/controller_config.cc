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
const char* const kSections[] = {"sampler", "aux_weights", "main_weights", "plant", "thc", "damping", "pid", "viewpoints", "perception"};

// A key bound to the field it sets in one configuration.
struct BoundKey {
  ConfigKey key;
  double* value;
};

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

// The keys that are not one number (read and written by name below), each placed after the
// numeric key it follows in the file.
ConfigKey with_kind(ConfigKey k, Kind kind) {
  k.kind = kind;
  return k;
}
const ConfigKey& sigma_key() {
  static const ConfigKey k =
      with_kind(positive("sampler", "sigma_mps2", "noise std per axis (one number sets all three)"), Kind::kVector3);
  return k;
}
const ConfigKey& precision_key() {
  static const ConfigKey k = choice("sampler", "precision",
                                    {pic::to_string(pic::Precision::kDouble), pic::to_string(pic::Precision::kFloat)},
                                    "arithmetic of the samplers' rollouts: double, or float32 (float)");
  return k;
}
const ConfigKey& strategy_key() {
  static const ConfigKey k = [] {
    std::vector<std::string> names;
    for (pic::SamplingStrategy s : pic::kSamplingStrategies) names.push_back(pic::to_string(s));
    return choice("sampler", "strategy", std::move(names),
                  "how the noise is drawn over the horizon: white, smooth (on the rate), kernel (interpolated), colored "
                  "(low-passed)");
  }();
  return k;
}
const ConfigKey& model_key() {
  static const ConfigKey k = [] {
    std::vector<std::string> names;
    for (pic::UavModel m : pic::kUavModels) names.push_back(pic::to_string(m));
    return choice("sampler", "model", std::move(names),
                  "the rollout model every UAV's sampler plans with: the paper's double integrator, or the same "
                  "with quadratic drag drag_per_m");
  }();
  return k;
}
const ConfigKey& task_order_key() {
  static const ConfigKey k = with_kind(choice("thc", "task_order", thc::task_name_list(),
                                              "the tasks' priority order, highest first, each once; a variant drops its task"),
                                       Kind::kChoiceList);
  return k;
}
const ConfigKey& los_margin_key() {
  static const ConfigKey k = choice("thc", "los_margin",
                                    {thc::to_string(thc::LosMargin::kConeSafe), thc::to_string(thc::LosMargin::kPaper)},
                                    "Task 3's margin: the whole cone's (cone_safe, ours) or p2's alone (paper)");
  return k;
}

const ConfigKey& shared_key() {
  static const ConfigKey k = [] {
    ConfigKey b;
    b.section = "perception";
    b.key = "shared";
    b.kind = Kind::kBoolean;
    b.what = "the aux UAVs pool their detections into one team map (inverse-variance fusion)";
    return b;
  }();
  return k;
}

// A weight key per term of the UAV model's table (pic/cost_terms.h), bound to its weight.
void add_weights(std::vector<BoundKey>& out, const char* section, pic::CostWeights& w) {
  const std::vector<ConfigKey> keys = cost_weight_keys(section, pic::UavCostTerms::kTable);
  for (std::size_t t = 0; t < keys.size(); ++t) out.push_back({keys[t], &w[static_cast<int>(t)]});
}

// The integer keys stored as int (K, H, support points): bound through an array of doubles.
constexpr int kIntKeys = 3;

// Every numeric key of `c`, bound to its field: the one list the reader, the writer and the
// docs' table follow. K and H are integers stored as int: they are bound through `ints`.
std::vector<BoundKey> bound_keys(RunConfig& c, double (&ints)[kIntKeys]) {
  pic::PicConfig& p = c.pic;
  thc::ThcParams& t = c.thc;
  std::vector<BoundKey> out;
  out.push_back({integer("sampler", "samples", 1, pic::PicConfig::kMaxSamples, "K, sampled sequences"), &ints[0]});
  out.push_back({integer("sampler", "horizon", 1, pic::PicConfig::kMaxHorizon, "H, steps planned"), &ints[1]});
  out.push_back({positive("sampler", "lambda", "fixed softmax temperature (used when ess_target is 0)"), &p.lambda});
  out.push_back({number("sampler", "ess_target", 0, 1, false, false,
                        "> 0: adapt the temperature to hold ESS at this fraction of K; 0: fixed lambda"),
                 &p.adaptive_ess_fraction});
  out.push_back({non_negative("sampler", "importance_sampling_scale", "gamma of the importance-sampling term"),
                 &p.importance_sampling_scale});
  out.push_back({number("sampler", "smoothing", 0, 1, false, true, "exponential smoothing of the nominal update"),
                 &p.smoothing});
  out.push_back({positive("sampler", "rate_dt_s", "smooth: the sampled action is a + rate_dt_s (rate + noise)"),
                 &p.rate_dt_s});
  out.push_back({non_negative("sampler", "smoothness_weight", "smooth: w of w sum_t |a_{t+1} - a_t|^2 in every sample's cost"),
                 &p.smoothness_weight});
  out.push_back({integer("sampler", "support_points", 2, pic::PicConfig::kMaxSupportPoints,
                         "kernel: M noise draws spread over the horizon and interpolated (at most H)"),
                 &ints[2]});
  out.push_back({number("sampler", "kernel_width_steps", pic::PicConfig::kMinKernelWidthSteps,
                        pic::PicConfig::kMaxKernelWidthSteps, false, false, "kernel: the RBF interpolation's sigma"),
                 &p.kernel_width_steps});
  out.push_back({positive("sampler", "cutoff_hz", "colored: cutoff of the first-order low-pass over the horizon"),
                 &p.cutoff_hz});
  out.push_back({non_negative("sampler", "obstacle_margin_m", "inflation of every obstacle in the cost"),
                 &c.uav_model.obstacle_margin_m});
  out.push_back({non_negative("sampler", "drag_per_m",
                              "quadratic drag c of double_integrator_drag's rollouts, v' = u - c |v| v (0 for "
                              "double_integrator)"),
                 &c.uav_model.drag_per_m});
  add_weights(out, "aux_weights", c.uav_model.weights);
  add_weights(out, "main_weights", c.main_weights);
  out.push_back({non_negative("plant", "drag_per_m",
                              "quadratic drag c of every simulated UAV, the main one included: v' = u - c |v| v"),
                 &c.plant.drag_per_m});
  out.push_back({non_negative("thc", "collision_kp_per_s2", "Task 1 spring"), &t.collision_kp});
  out.push_back({non_negative("thc", "collision_kd_per_s", "Task 1 damping"), &t.collision_kd});
  out.push_back({positive("thc", "collision_buffer_m", "Task 1 activation zone"), &t.collision_buffer_m});
  out.push_back({non_negative("thc", "uav_separation_m", "Task 1 between UAVs: centers this far apart"),
                 &t.uav_separation_m});
  out.push_back({non_negative("thc", "distance_kp_per_s2", "Task 2 spring"), &t.distance_kp});
  out.push_back({non_negative("thc", "distance_kd_per_s", "Task 2 damping"), &t.distance_kd});
  out.push_back({non_negative("thc", "los_kp_per_s2", "Task 3 spring"), &t.los_kp});
  out.push_back({non_negative("thc", "los_kd_per_s", "Task 3 damping"), &t.los_kd});
  out.push_back({non_negative("thc", "los_ki_per_s3", "Task 3 integral term (the paper's u_3)"), &t.los_ki});
  out.push_back({non_negative("thc", "los_integral_limit_m_s", "Task 3 anti-windup clamp"), &t.los_integral_limit});
  out.push_back({non_negative("thc", "los_prediction_s", "predictive_los: Task 3 looks this far ahead"),
                 &t.los_prediction_s});
  out.push_back({positive("thc", "los_buffer_m", "Task 3 activation zone (cone_safe)"), &t.los_buffer_m});
  out.push_back({positive("damping", "damping", "lambda^2 floor of the damped pseudo-inverses"), &t.damping.damping});
  out.push_back({non_negative("damping", "singular_threshold", "variable damping starts below this singular value"),
                 &t.damping.singular_threshold});
  out.push_back({non_negative("damping", "max_damping", "added lambda^2 at a singularity"), &t.damping.max_damping});
  out.push_back({non_negative("damping", "projector_regularization", "mu^2 of the null-space projector"),
                 &t.damping.projector_regularization});
  out.push_back({non_negative("pid", "kp_per_s2", "PID baseline: proportional gain"), &c.pid.kp});
  out.push_back({non_negative("pid", "ki_per_s3", "integral gain"), &c.pid.ki});
  out.push_back({non_negative("pid", "kd_per_s", "derivative gain"), &c.pid.kd});
  out.push_back({non_negative("pid", "integral_limit_m_s", "anti-windup clamp per axis"), &c.pid.integral_limit});
  out.push_back({non_negative("pid", "integral_zone_m", "integrate an axis only inside this error"),
                 &c.pid.integral_zone_m});
  for (auto [key, field] : {std::pair{"front_elevation_rad", &c.viewpoints.front_elevation_rad},
                            std::pair{"right_elevation_rad", &c.viewpoints.right_elevation_rad},
                            std::pair{"top_elevation_rad", &c.viewpoints.top_elevation_rad}})
    out.push_back({number("viewpoints", key, -kHalfPi, kHalfPi, false, false, "elevation of the view"), field});
  PerceptionParams& s = c.perception;
  out.push_back({with_kind(positive("perception", "range_m",
                                    "an aux UAV sees an obstacle whose surface is this close (null: unlimited)"),
                           Kind::kNumberOrNull),
                 &s.range_m});
  out.push_back({number("perception", "detection_probability", 0, 1, false, false,
                        "each obstacle in range is detected with this probability each step"),
                 &s.detection_probability});
  out.push_back({bounded("perception", "miss_burst_s",
                              "mean length of a miss burst (a two-state Markov miss process); 0: independent misses"),
                 &s.miss_burst_s});
  out.push_back({bounded("perception", "position_sd_m", "sd a of a detected center's error per axis, a + b distance"),
                 &s.position_sd_m});
  ConfigKey growth = bounded("perception", "position_sd_per_m", "its growth b with the distance to the surface");
  growth.unit_text = "m/m";  // b multiplies a distance: no unit, whatever the suffix says
  out.push_back({growth, &s.position_sd_per_m});
  out.push_back({bounded("perception", "radius_sd_m", "sd of a detected radius's error"), &s.radius_sd_m});
  out.push_back({bounded("perception", "track_memory_s",
                              "a track not re-detected is kept this long, predicted at its estimated velocity"),
                 &s.track_memory_s});
  out.push_back({bounded("perception", "inflation_sd",
                              "the aux UAVs' tasks and samplers inflate a believed radius by this many posterior sds"),
                 &s.inflation_sd});
  out.push_back({bounded("perception", "accel_sd_mps2",
                              "the tracks' constant-velocity Kalman filter: white acceleration sd (process noise)"),
                 &s.accel_sd_mps2});
  out.push_back({positive("", "uav_radius_m",
                          "a UAV is a ball of this radius: it collides where a body's surface is closer than this "
                          "(another UAV's, closer than twice this), may not start so, and walls are this far in"),
                 &c.uav_radius_m});
  return out;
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
thc::TaskStack parse_task_order(const Reader& r, const json& v) {
  const std::string path = task_order_key().path();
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
  RunConfig c;
  double ints[kIntKeys];
  std::vector<ConfigKey> out;
  for (const BoundKey& b : bound_keys(c, ints)) {
    out.push_back(b.key);
    if (b.key.path() == "/sampler/smoothing") out.push_back(strategy_key());
    if (b.key.path() == "/sampler/obstacle_margin_m") {
      out.push_back(sigma_key());
      out.push_back(precision_key());
      out.push_back(model_key());
    }
    if (b.key.path() == "/perception/accel_sd_mps2") out.push_back(shared_key());
    if (b.key.path() == "/thc/los_buffer_m") {
      out.push_back(los_margin_key());
      out.push_back(task_order_key());
    }
  }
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
  RunConfig c = config;
  double ints[kIntKeys] = {static_cast<double>(c.pic.samples), static_cast<double>(c.pic.horizon),
                           static_cast<double>(c.pic.support_points)};
  json doc = {{"schema", kControllerSchema}};
  for (const BoundKey& b : bound_keys(c, ints)) {
    json& at = b.key.section.empty() ? doc : doc[b.key.section];
    if (b.key.kind == Kind::kInteger) at[b.key.key] = static_cast<long long>(*b.value);
    else if (b.key.kind == Kind::kNumberOrNull && std::isinf(*b.value)) at[b.key.key] = nullptr;
    else at[b.key.key] = *b.value;
  }
  doc[sigma_key().section][sigma_key().key] = c.pic.sigma;
  doc[precision_key().section][precision_key().key] = pic::to_string(c.pic.precision);
  doc[model_key().section][model_key().key] = pic::to_string(c.uav_model.model);
  doc[strategy_key().section][strategy_key().key] = pic::to_string(c.pic.strategy);
  doc[los_margin_key().section][los_margin_key().key] = thc::to_string(c.thc.los_margin);
  json order = json::array();
  for (thc::TaskId t : c.thc.task_order) order.push_back(thc::to_string(t));
  doc[task_order_key().section][task_order_key().key] = std::move(order);
  doc[shared_key().section][shared_key().key] = c.perception.shared;
  return doc;
}

RunConfig apply_controller_config(const json& doc, const std::string& source, RunConfig base,
                                         bool require_schema, const std::string& path_prefix) {
  const Reader r(source, path_prefix);
  RunConfig c = base;
  double ints[kIntKeys] = {static_cast<double>(c.pic.samples), static_cast<double>(c.pic.horizon),
                           static_cast<double>(c.pic.support_points)};
  const std::vector<BoundKey> keys = bound_keys(c, ints);
  // The known keys of each object, for the unknown-key check with its did-you-mean.
  std::map<std::string, std::vector<std::string>> known;
  known[""] = {"schema"};
  for (const char* s : kSections) known[""].push_back(s);
  for (const ConfigKey& k : controller_config_keys()) known[k.section].push_back(k.key);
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
  for (const char* s : kSections)
    if (const json* v = r.find(doc, s)) check_object(*v, s);
  for (const BoundKey& b : keys) {
    const json* section = b.key.section.empty() ? &doc : r.find(doc, b.key.section.c_str());
    if (section == nullptr) continue;
    if (const json* v = r.find(*section, b.key.key.c_str())) {
      read_key(r, *v, b.key, *b.value);
      c.key_sources[b.key.path()] = concat(source, ": ", path_prefix, b.key.path());
    }
  }
  c.pic.samples = static_cast<int>(ints[0]);
  c.pic.horizon = static_cast<int>(ints[1]);
  c.pic.support_points = static_cast<int>(ints[2]);
  if (const json* s = r.find(doc, "sampler")) {
    // A temperature given alone is used as given, as --lambda does.
    if (r.find(*s, "lambda") != nullptr && r.find(*s, "ess_target") == nullptr) c.pic.adaptive_ess_fraction = 0.0;
    const ConfigKey& sigma = sigma_key();
    if (const json* v = r.find(*s, sigma.key.c_str())) {
      if (v->is_number()) {
        c.pic.sigma.assign(3, r.positive(*v, sigma.path()));
      } else {
        const Vec3 axes = r.vec3(*v, sigma.path());
        c.pic.sigma = {axes.x(), axes.y(), axes.z()};
        for (int i = 0; i < 3; ++i)
          if (!(c.pic.sigma[i] > 0)) r.fail(concat(sigma.path(), "/", i), "must be > 0", (*v)[i]);
      }
    }
    const ConfigKey& precision = precision_key();
    if (const json* v = r.find(*s, precision.key.c_str())) {
      const std::optional<pic::Precision> p = pic::parse_precision(r.string(*v, precision.path()));
      if (!p) r.fail(precision.path(), "unknown precision (expected \"double\" or \"float\")", *v);
      c.pic.precision = *p;
    }
    const ConfigKey& strategy = strategy_key();
    if (const json* v = r.find(*s, strategy.key.c_str())) {
      const std::optional<pic::SamplingStrategy> st = pic::parse_sampling_strategy(r.string(*v, strategy.path()));
      if (!st) r.fail(strategy.path(), concat("unknown strategy (expected one of ", strategy.range(), ")"), *v);
      c.pic.strategy = *st;
    }
    const ConfigKey& model = model_key();
    if (const json* v = r.find(*s, model.key.c_str())) {
      const std::optional<pic::UavModel> m = pic::parse_uav_model(r.string(*v, model.path()));
      if (!m) r.fail(model.path(), concat("unknown model (expected one of ", model.range(), ")"), *v);
      c.uav_model.model = *m;
    }
    // A drag given to the model without drag is refused, not ignored.
    if (c.uav_model.model != pic::UavModel::kDoubleIntegratorDrag && c.uav_model.drag_per_m != 0.0)
      r.fail("/sampler/drag_per_m",
             concat("is the drag of ", pic::to_string(pic::UavModel::kDoubleIntegratorDrag), ", but sampler/model is ",
                    pic::to_string(c.uav_model.model)),
             json(c.uav_model.drag_per_m));
  }
  if (const json* t = r.find(doc, "thc")) {
    if (const json* v = r.find(*t, los_margin_key().key.c_str()))
      c.thc.los_margin = parse_margin(r, *v, los_margin_key().path());
    if (const json* v = r.find(*t, task_order_key().key.c_str())) c.thc.task_order = parse_task_order(r, *v);
  }
  if (const json* p = r.find(doc, "perception")) {
    if (const json* v = r.find(*p, shared_key().key.c_str())) {
      if (!v->is_boolean()) r.fail(shared_key().path(), "expected true or false", *v);
      c.perception.shared = v->get<bool>();
    }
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
  if (o.sigma) sampler[sigma_key().key] = *o.sigma;
  if (o.smoothing) sampler["smoothing"] = *o.smoothing;
  if (o.precision) sampler[precision_key().key] = *o.precision;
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
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(concat(shown, ": cannot read file"));
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(concat(shown, ": cannot read file"));
  if (size > static_cast<std::uintmax_t>(kMaxConfigFileBytes))
    throw InputError(concat(shown, ": file larger than ", kMaxConfigFileBytes, " bytes (got ", size, ")"));
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in.is_open() || in.bad()) throw InputError(concat(shown, ": cannot read file"));
  const RunConfig defaults;
  return apply_controller_config(jsonio::parse_json(text.str(), shown), shown, defaults, true);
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
