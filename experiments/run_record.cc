#include "experiments/run_record.h"

#include <limits>

#include "core/error.h"
#include "core/json_reader.h"
#include "experiments/run_identity.h"
#include "experiments/run_output.h"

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
    r[u + "_path_length_m"] = uavs[i].path_length_m;
    r[u + "_min_clearance_m"] = uavs[i].min_clearance_m;
    if (i > 0) {
      r[u + "_occluded_percent"] = uavs[i].occluded_percent;
      r[u + "_distance_error_max_m"] = uavs[i].distance_error_max_m;
      r[u + "_distance_error_mean_m"] = uavs[i].distance_error_mean_m;
      r[u + "_believed_clear_occluded_percent"] = uavs[i].believed_clear_occluded_percent;
      r[u + "_missed_obstacle_steps"] = uavs[i].missed_obstacle_steps;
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
  static const std::vector<std::string> names = {"path_length_m",        "min_clearance_m",
                                                 "occluded_percent",     "distance_error_max_m",
                                                 "distance_error_mean_m", "believed_clear_occluded_percent",
                                                 "missed_obstacle_steps"};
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
    const Uav& u = uavs[i];
    if (name == "path_length_m") return u.path_length_m;
    if (name == "min_clearance_m") return u.min_clearance_m;
    if (i == 0) return std::nullopt;
    if (name == "occluded_percent") return u.occluded_percent;
    if (name == "distance_error_max_m") return u.distance_error_max_m;
    if (name == "distance_error_mean_m") return u.distance_error_mean_m;
    if (name == "believed_clear_occluded_percent") return u.believed_clear_occluded_percent;
    if (name == "missed_obstacle_steps") return u.missed_obstacle_steps;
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
    uav.path_length_m = number(u + "_path_length_m");
    uav.min_clearance_m = number(u + "_min_clearance_m");
    if (i > 0) {
      uav.occluded_percent = number(u + "_occluded_percent");
      uav.distance_error_max_m = number(u + "_distance_error_max_m");
      uav.distance_error_mean_m = number(u + "_distance_error_mean_m");
      // Records written before sensed obstacles flew with perfect sensing: both were 0.
      if (doc.contains(u + "_believed_clear_occluded_percent"))
        uav.believed_clear_occluded_percent = number(u + "_believed_clear_occluded_percent");
      if (doc.contains(u + "_missed_obstacle_steps")) uav.missed_obstacle_steps = count((u + "_missed_obstacle_steps").c_str());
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
    if (i > 0) {
      u.occluded_percent = m.aux[i - 1].occluded_percent;
      u.distance_error_max_m = m.aux[i - 1].distance_error_max_m;
      u.distance_error_mean_m = m.aux[i - 1].distance_error_mean_m;
      u.believed_clear_occluded_percent = m.aux[i - 1].believed_clear_occluded_percent;
      u.missed_obstacle_steps = m.aux[i - 1].missed_obstacle_steps;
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
