#include "experiments/records/run_record.h"

#include <limits>

#include "core/error.h"
#include "core/json_reader.h"
#include "experiments/records/metric_table.h"
#include "experiments/records/run_identity.h"
#include "experiments/records/run_output.h"

namespace sightline {

std::string uav_name(int index) { return index == 0 ? "main" : "aux" + std::to_string(index); }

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

// The metric table's names of one scope: the whole run's, or a UAV's (`aux`: the aux-only ones too).
std::vector<std::string> metric_names(bool per_uav, bool aux) {
  std::vector<std::string> out;
  for (const MetricRow& row : metric_table())
    if (per_uav ? row.scope == MetricScope::kEveryUav || (aux && row.scope == MetricScope::kAuxUav) : row.scope == MetricScope::kRun)
      out.push_back(row.name);
  return out;
}

bool has_row(const MetricRow& row, std::size_t uav) {
  return row.scope == MetricScope::kEveryUav || (row.scope == MetricScope::kAuxUav && uav > 0);
}

void put(json& r, const std::string& key, const MetricRow& row, double x) {
  if (row.integer) r[key] = static_cast<long long>(x);
  else r[key] = x;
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
  r["random_family"] = random_family;
  if (instance_redraws) r["instance_redraws"] = *instance_redraws;
  // A metric a record built in code leaves unset is 0, as a value-initialised field would be.
  const auto at = [](const std::map<std::string, double>& values, const char* name) {
    const auto it = values.find(name);
    return it == values.end() ? 0.0 : it->second;
  };
  for (const MetricRow& row : metric_table()) {
    if (row.scope == MetricScope::kRun) {
      put(r, row.name, row, at(run, row.name));
      continue;
    }
    for (std::size_t i = 0; i < uavs.size(); ++i)
      if (has_row(row, i)) put(r, uav_name(static_cast<int>(i)) + "_" + row.name, row, at(uavs[i], row.name));
  }
  r["sampler"] = sampler;
  r["control_step_ms_mean"] = control_step_ms_mean;
  r["control_step_ms_max"] = control_step_ms_max;
  r["wall_s"] = wall_s;
  return r;
}

const std::vector<std::string>& RunRecord::run_metrics() {
  static const std::vector<std::string> names = metric_names(false, false);
  return names;
}

const std::vector<std::string>& RunRecord::uav_metrics() {
  static const std::vector<std::string> names = metric_names(true, true);
  return names;
}

const std::vector<std::string>& RunRecord::every_uav_metrics() {
  static const std::vector<std::string> names = metric_names(true, false);
  return names;
}

std::optional<double> RunRecord::metric(const std::string& uav, const std::string& name) const {
  const std::map<std::string, double>* values = uav.empty() ? &run : nullptr;
  for (std::size_t i = 0; i < uavs.size() && values == nullptr; ++i)
    if (uav_name(static_cast<int>(i)) == uav) values = &uavs[i];
  if (values == nullptr) return std::nullopt;
  const auto it = values->find(name);
  if (it == values->end()) return std::nullopt;
  return it->second;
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
  if (doc.contains("instance_redraws")) out.instance_redraws = count("instance_redraws");
  out.random_family = out.instance_redraws.has_value();
  if (const json* family = r.find(doc, "random_family")) {
    if (!family->is_boolean()) r.fail("/random_family", "expected true or false", *family);
    out.random_family = family->get<bool>();
  }
  const auto value = [&](const MetricRow& row, const std::string& key) -> double {
    if (row.added_later && !doc.contains(key)) return 0;
    return row.integer ? count(key.c_str()) : number(key);
  };
  for (const MetricRow& row : metric_table())
    if (row.scope == MetricScope::kRun) out.run[row.name] = value(row, row.name);
  for (int i = 0; doc.contains(uav_name(i) + "_path_length_m"); ++i) {
    std::map<std::string, double> uav;
    for (const MetricRow& row : metric_table())
      if (has_row(row, static_cast<std::size_t>(i))) uav[row.name] = value(row, uav_name(i) + "_" + row.name);
    out.uavs.push_back(std::move(uav));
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
                          const RunConfig& base, const RunResult& run) {
  const RunMetrics& m = run.metrics;
  RunRecord r;
  r.scenario = scenario.name;
  r.variant = variant;
  r.seed = seed;
  r.git_revision = git_revision();
  r.base_config_hash = config_hash(base);
  r.config_hash = config_hash(run.config);
  r.scenario_hash = scenario_hash(scenario);
  r.random_family = scenario.family != nullptr;
  r.instance_redraws = run.instance_redraws;
  r.uavs.resize(m.path_length_m.size());
  for (const MetricRow& row : metric_table()) {
    if (row.scope == MetricScope::kRun) r.run[row.name] = row.of(m, 0);
    for (std::size_t i = 0; i < r.uavs.size(); ++i)
      if (has_row(row, i)) r.uavs[i][row.name] = row.of(m, i);
  }
  r.sampler = sampler_summary_json(run.sampler);
  r.control_step_ms_mean = run.timings.control_step_ms_mean;
  r.control_step_ms_max = run.timings.control_step_ms_max;
  r.wall_s = run.timings.wall_s;
  return r;
}

}  // namespace sightline
