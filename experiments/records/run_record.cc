#include "experiments/records/run_record.h"

#include <limits>

#include "core/error.h"
#include "core/json_reader.h"
#include "experiments/records/run_identity.h"
#include "experiments/records/run_output.h"

namespace sightline {
namespace {

using nlohmann::json;

constexpr const char* kHashes[] = {"git_revision", "base_config_hash", "config_hash", "scenario_hash", "study_hash"};

std::string* hash_field(RunRecord& r, const std::string& name) {
  if (name == "git_revision") return &r.git_revision;
  if (name == "base_config_hash") return &r.base_config_hash;
  if (name == "config_hash") return &r.config_hash;
  if (name == "study_hash") return &r.study_hash;
  return &r.scenario_hash;
}

// Every UAV metric: its record field (auxN_<name>), where it lives, and whether only aux UAVs
// have it. `added_later`: records written before it existed lack it, and flew where it is 0
// (perfect sensing; no shapes).
struct UavField {
  const char* name;
  double RunRecord::Uav::*value;
  bool aux_only = false;
  bool integer = false;
  bool added_later = false;
};
using U = RunRecord::Uav;
const UavField kUavFields[] = {
    {"path_length_m", &U::path_length_m},
    {"min_clearance_m", &U::min_clearance_m},
    {"jerk_squared_mean_m2_per_s6", &U::jerk_squared_mean_m2_per_s6},
    {"control_change_mean_mps2", &U::control_change_mean_mps2},
    {"occluded_percent", &U::occluded_percent, true},
    {"distance_error_max_m", &U::distance_error_max_m, true},
    {"distance_error_mean_m", &U::distance_error_mean_m, true},
    {"believed_clear_occluded_percent", &U::believed_clear_occluded_percent, true, false, true},
    {"missed_obstacle_steps", &U::missed_obstacle_steps, true, true, true},
    {"sphere_set_disagreement_steps", &U::sphere_set_disagreement_steps, true, true, true},
};

std::vector<std::string> uav_field_names(bool aux) {
  std::vector<std::string> out;
  for (const UavField& f : kUavFields)
    if (aux || !f.aux_only) out.push_back(f.name);
  return out;
}

}  // namespace

json RunRecord::to_json() const {
  json r;
  r["scenario"] = scenario;
  r["variant"] = variant;
  r["seed"] = seed;
  RunRecord copy = *this;
  for (const char* h : kHashes)
    if (std::string(h) != "study_hash" || !study_hash.empty()) r[h] = *hash_field(copy, h);
  r["occluded_percent"] = occluded_percent;
  r["collisions"] = collisions;
  r["steps_outside_world"] = steps_outside_world;
  if (instance_redraws) r["instance_redraws"] = *instance_redraws;
  for (std::size_t i = 0; i < uavs.size(); ++i) {
    const std::string u = uav_name(static_cast<int>(i));
    for (const UavField& f : kUavFields) {
      if (i == 0 && f.aux_only) continue;
      const double x = uavs[i].*f.value;
      if (f.integer) r[u + "_" + f.name] = static_cast<long long>(x);
      else r[u + "_" + f.name] = x;
    }
  }
  r["sampler"] = sampler;
  r["control_step_ms_mean"] = control_step_ms_mean;
  r["control_step_ms_max"] = control_step_ms_max;
  r["wall_s"] = wall_s;
  return r;
}

const std::vector<std::string>& RunRecord::run_metrics() {
  static const std::vector<std::string> names = {"occluded_percent", "collisions", "steps_outside_world"};
  return names;
}

const std::vector<std::string>& RunRecord::uav_metrics() {
  static const std::vector<std::string> names = uav_field_names(true);
  return names;
}

const std::vector<std::string>& RunRecord::every_uav_metrics() {
  static const std::vector<std::string> names = uav_field_names(false);
  return names;
}

std::optional<double> RunRecord::metric(const std::string& uav, const std::string& name) const {
  if (uav.empty()) {
    if (name == "occluded_percent") return occluded_percent;
    if (name == "collisions") return collisions;
    if (name == "steps_outside_world") return steps_outside_world;
    return std::nullopt;
  }
  for (std::size_t i = 0; i < uavs.size(); ++i) {
    if (uav_name(static_cast<int>(i)) != uav) continue;
    for (const UavField& f : kUavFields)
      if (name == f.name && (i > 0 || !f.aux_only)) return uavs[i].*f.value;
    return std::nullopt;
  }
  return std::nullopt;
}

RunRecord RunRecord::from_json(const json& doc, const std::string& where) {
  const jsonio::Reader r(where);
  if (!doc.is_object()) r.fail("", "expected an object", doc);
  RunRecord out;
  out.scenario = r.string(r.require(doc, "", "scenario"), "/scenario");
  const json& variant = r.require(doc, "", "variant");
  out.variant = r.string(variant, "/variant");
  if (out.variant.empty()) r.fail("/variant", "must not be empty", variant);
  const json& seed = r.require(doc, "", "seed");
  if (!seed.is_number_unsigned()) r.fail("/seed", "expected a non-negative integer", seed);
  out.seed = seed.get<std::uint64_t>();
  for (const char* h : kHashes)
    if (const json* v = r.find(doc, h)) *hash_field(out, h) = r.string(*v, std::string("/") + h);
  const auto number = [&](const std::string& key) { return r.number(r.require(doc, "", key.c_str()), "/" + key); };
  const auto count = [&](const char* key) {
    return r.integer(r.require(doc, "", key), std::string("/") + key, 0, std::numeric_limits<int>::max());
  };
  out.occluded_percent = number("occluded_percent");
  out.collisions = count("collisions");
  out.steps_outside_world = count("steps_outside_world");
  if (doc.contains("instance_redraws")) out.instance_redraws = count("instance_redraws");
  for (int i = 0; doc.contains(uav_name(i) + "_path_length_m"); ++i) {
    const std::string u = uav_name(i);
    Uav uav;
    for (const UavField& f : kUavFields) {
      const std::string key = u + "_" + f.name;
      if ((i == 0 && f.aux_only) || (f.added_later && !doc.contains(key))) continue;
      uav.*f.value = f.integer ? count(key.c_str()) : number(key);
    }
    out.uavs.push_back(uav);
  }
  if (out.uavs.size() < 2) r.fail("", "expected main_* and aux1_* metrics", json(out.uavs.size()));
  out.sampler = r.require(doc, "", "sampler");
  if (!out.sampler.is_object()) r.fail("/sampler", "expected an object", out.sampler);
  out.control_step_ms_mean = number("control_step_ms_mean");
  out.control_step_ms_max = number("control_step_ms_max");
  out.wall_s = number("wall_s");
  return out;
}

RunRecord make_run_record(const Scenario& scenario, const std::string& variant, std::uint64_t seed,
                          const ControllerConfig& base, const RunResult& run) {
  const RunMetrics& m = run.metrics;
  RunRecord r;
  r.scenario = scenario.name;
  r.variant = variant;
  r.seed = seed;
  r.git_revision = git_revision();
  r.base_config_hash = config_hash(base);
  r.config_hash = config_hash(run.config);
  r.scenario_hash = scenario_hash(scenario);
  r.occluded_percent = m.occluded_percent;
  r.collisions = m.collisions;
  r.steps_outside_world = m.steps_outside_world;
  r.instance_redraws = run.instance_redraws;
  for (std::size_t i = 0; i < m.path_length_m.size(); ++i) {
    RunRecord::Uav u;
    u.path_length_m = m.path_length_m[i];
    u.min_clearance_m = m.min_clearance_m[i];
    u.jerk_squared_mean_m2_per_s6 = m.jerk_squared_mean_m2_per_s6[i];
    u.control_change_mean_mps2 = m.control_change_mean_mps2[i];
    if (i > 0) {
      u.occluded_percent = m.aux[i - 1].occluded_percent;
      u.distance_error_max_m = m.aux[i - 1].distance_error_max_m;
      u.distance_error_mean_m = m.aux[i - 1].distance_error_mean_m;
      u.believed_clear_occluded_percent = m.aux[i - 1].believed_clear_occluded_percent;
      u.missed_obstacle_steps = m.aux[i - 1].missed_obstacle_steps;
      u.sphere_set_disagreement_steps = static_cast<double>(m.aux[i - 1].sphere_set_disagreements.size());
    }
    r.uavs.push_back(u);
  }
  r.sampler = sampler_summary_json(run.sampler);
  r.control_step_ms_mean = run.timings.control_step_ms_mean;
  r.control_step_ms_max = run.timings.control_step_ms_max;
  r.wall_s = run.timings.wall_s;
  return r;
}

}  // namespace sightline
