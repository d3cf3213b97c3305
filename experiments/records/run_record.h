// One line of runs.jsonl: a run's key, what identifies its inputs, and its flat metrics: every
// row of the metric table (experiments/records/metric_table.h), a UAV's prefixed by its name
// ("aux1_path_length_m").
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>


namespace sightline {

struct RunRecord {
  std::string scenario;
  std::string variant = "full";  ///< a built-in variant's name or a study's own
  std::uint64_t seed = 1;
  std::string git_revision;
  std::string base_config_hash;  ///< the sweep's configuration, before the variant's override
  std::string config_hash;       ///< the effective configuration
  std::string scenario_hash;
  std::string study_hash;        ///< the study the run belongs to ("" for a sweep without one)
  /// A random family's run (its instance drawn by seed), written as `random_family`; records
  /// written before the field existed are a family's when they hold instance_redraws.
  bool random_family = false;
  /// A random family's run: the draws rejected before its instance; empty for a fixed scenario.
  std::optional<int> instance_redraws;
  /// The run's metrics of the metric table (experiments/records/metric_table.h) by name: the
  /// run-level ones, and each UAV's (the main UAV first; aux-only metrics on aux UAVs alone).
  std::map<std::string, double> run;
  std::vector<std::map<std::string, double>> uavs;
  nlohmann::json sampler;
  double control_step_ms_mean = 0;
  double control_step_ms_max = 0;
  double wall_s = 0;

  /// A table metric: `uav` "" (the whole run: run_metrics()), "main", "aux1", ... (uav_metrics()).
  /// Empty where the run has no such UAV or the UAV no such metric (the main UAV has no
  /// distance error).
  std::optional<double> metric(const std::string& uav, const std::string& metric) const;
  /// The metric table's names: of the whole run, of one UAV (the aux UAVs have all), and of
  /// every UAV (the main UAV's).
  static const std::vector<std::string>& run_metrics();
  static const std::vector<std::string>& uav_metrics();
  static const std::vector<std::string>& every_uav_metrics();

  nlohmann::json to_json() const;
  /// Reads a record; a missing or mistyped field is an InputError "<where>: <path>: ...".
  /// The hashes may be missing (records written before runs carried them; RecordCheck names that).
  static RunRecord from_json(const nlohmann::json& doc, const std::string& where);
};

/// A UAV's name in records and files: "main" for index 0, "aux1", "aux2", ... after it.
std::string uav_name(int index);

}  // namespace sightline
