#include "experiments/sweep/tune.h"

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <map>
#include <utility>

#include "core/error.h"
#include "core/json_reader.h"
#include "core/randomize.h"
#include "core/scenario.h"
#include "experiments/config/controller_config.h"
#include "experiments/records/run_identity.h"
#include "experiments/analysis/pooled.h"
#include "experiments/analysis/tables.h"
#include "experiments/records/run_output.h"

namespace sightline {
namespace {

using nlohmann::json;

const char* const kMetrics[] = {"path_length_m", "occluded_percent", "mean_ess", "temperature", "control_step_ms"};

json summary_json(const std::vector<double>& xs) {
  const Summary s = summarize(xs);
  return {{"mean", s.mean}, {"ci95_low", s.ci95_low}, {"ci95_high", s.ci95_high}, {"n", s.n}};
}

// An integral value is written as an integer, so K and H read as they were given.
json number_json(double x) {
  if (x == std::floor(x) && std::abs(x) < 9.0e15) return static_cast<long long>(x);
  return x;
}

bool is_temperature(const std::string& key) { return key == "sampler/lambda" || key == "sampler/ess_target"; }

// Every combination of the axes' values (the last axis varies fastest), as flat {key: value}.
std::vector<json> grid_points(const std::vector<TuneAxis>& axes) {
  std::vector<json> points{json::object()};
  for (const TuneAxis& axis : axes) {
    std::vector<json> next;
    for (const json& p : points)
      for (double v : axis.values) {
        json q = p;
        q[axis.key] = number_json(v);
        next.push_back(std::move(q));
      }
    points = std::move(next);
  }
  return points;
}

struct Cell {
  json values;  // the axes' values, flat {key: value}; empty for an added reference cell
  RunConfig config;
  std::string hash;
  bool reference = false;
  std::map<std::string, std::vector<double>> per_seed;  // metric -> one value per seed
  long long sample_steps = 0;  // K * H * PIC UAVs: the sampler's work per control step
};

std::vector<Cell> build_cells(const TuneSpec& spec) {
  SIGHTLINE_CHECK(spec.seeds >= 1, "--seeds: must be at least 1 (got ", spec.seeds, ")");
  std::map<std::string, std::string> seen;  // key -> flag
  for (const TuneAxis& a : spec.axes) {
    SIGHTLINE_CHECK(!a.values.empty(), a.flag, ": empty list");
    const std::string key = is_temperature(a.key) ? std::string("temperature") : a.key;
    if (auto it = seen.find(key); it != seen.end())
      throw InputError(key == "temperature"
                           ? concat(a.flag, ": a second temperature axis (already given by ", it->second,
                                    "; a cell has a fixed lambda or an ESS target)")
                           : concat(a.flag, ": a second axis for ", a.key, " (already given by ", it->second, ")"));
    seen[key] = a.flag;
  }
  // A cell's configuration is the base with each axis' value applied under that axis' flag.
  std::vector<Cell> cells;
  const std::string base_hash = config_hash(spec.config);
  bool reference_in_grid = false;
  for (const json& point : grid_points(spec.axes)) {
    Cell cell;
    cell.values = point;
    cell.config = spec.config;
    for (const TuneAxis& a : spec.axes)
      cell.config = tune_cell_config(cell.config, json{{a.key, point.at(a.key)}}, a.flag);
    cell.hash = config_hash(cell.config);
    cell.reference = !reference_in_grid && cell.hash == base_hash;
    reference_in_grid = reference_in_grid || cell.reference;
    cells.push_back(std::move(cell));
  }
  if (!reference_in_grid) {
    Cell reference;
    reference.values = json::object();
    reference.config = spec.config;
    reference.hash = base_hash;
    reference.reference = true;
    cells.insert(cells.begin(), std::move(reference));
  }
  return cells;
}

void run_cell(const Scenario& scenario, const TuneSpec& spec, Cell& cell) {
  for (int seed = 1; seed <= spec.seeds; ++seed) {
    const RunResult r = simulate(scenario, parse_builtin_variant("full"), seed, spec.threads, cell.config, nullptr, nullptr, /*shape_volumes=*/false);
    // The aux UAVs' mean path, reduced as a pooled block reduces it.
    PooledMetric aux_path;
    aux_path.metric = "path_length_m";
    aux_path.uavs = "aux";
    aux_path.reduce = "mean";
    cell.per_seed["path_length_m"].push_back(*pooled_value(make_run_record(scenario, "full", static_cast<std::uint64_t>(seed), cell.config, r), aux_path));
    cell.per_seed["occluded_percent"].push_back(r.metrics.occluded_percent);
    cell.per_seed["mean_ess"].push_back(r.sampler.ess_mean);
    cell.per_seed["temperature"].push_back(r.sampler.temperature_mean);
    cell.per_seed["control_step_ms"].push_back(r.timings.control_step_ms_mean);
    // Every UAV (the main one too) plans with the sampler in the full variant.
    cell.sample_steps = static_cast<long long>(cell.config.pic.samples) * cell.config.pic.horizon *
                        static_cast<long long>(r.metrics.path_length_m.size());
  }
}

json cell_json(const Cell& cell, const Cell& reference) {
  const pic::PicConfig& p = cell.config.pic;
  json out = {{"reference", cell.reference}, {"values", cell.values}, {"samples", p.samples},
              {"horizon", p.horizon}, {"sigma", p.sigma[0]}};
  if (p.adaptive_ess_fraction > 0) out["ess_target"] = p.adaptive_ess_fraction;
  else out["lambda"] = p.lambda;
  out["config_hash"] = cell.hash;
  out["sample_steps_per_control_step"] = cell.sample_steps;
  json paired = json::object();
  for (const char* m : kMetrics) {
    const std::vector<double>& xs = cell.per_seed.at(m);
    const std::vector<double>& ref = reference.per_seed.at(m);
    std::vector<double> diff(xs.size());
    for (std::size_t i = 0; i < xs.size(); ++i) diff[i] = xs[i] - ref[i];  // the same seed in both
    out[m] = summary_json(xs);
    paired[m] = summary_json(diff);
  }
  out["paired_difference"] = paired;
  return out;
}

}  // namespace

TuneAxis parse_tune_axis(const std::string& flag, const std::string& key, const std::string& text) {
  TuneAxis axis{flag, key, {}};
  if (text.empty()) throw InputError(concat(flag, ": empty list"));
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    char* end = nullptr;
    const double v = item.empty() ? 0 : std::strtod(item.c_str(), &end);
    if (item.empty() || end != item.c_str() + item.size() || !std::isfinite(v) || std::isspace(item[0]))
      throw InputError(concat(flag, ": not a finite number (got '", jsonio::one_line(item), "' in '",
                              jsonio::one_line(text), "')"));
    axis.values.push_back(v);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return axis;
}

TuneAxis parse_set_axis(const std::string& text) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(concat("--set: expected key=v1,v2,... (got '", jsonio::one_line(text), "')"));
  const std::string key = text.substr(0, eq);
  TuneAxis axis = parse_tune_axis("--set " + jsonio::one_line(key), key, text.substr(eq + 1));
  // The key must name a number of sightline.controller/1: the reader says which keys exist.
  const RunConfig defaults;
  tune_cell_config(defaults, json{{key, number_json(axis.values.front())}}, axis.flag);
  return axis;
}

RunConfig tune_cell_config(const RunConfig& base, const json& values, const std::string& source) {
  json doc = json::object();
  for (const auto& [key, value] : values.items()) {
    // "sampler/samples" -> {"sampler": {"samples": ...}}; a key with "~" is unknown anyway.
    json::json_pointer ptr;
    std::size_t start = 0;
    while (true) {
      const std::size_t slash = key.find('/', start);
      ptr /= key.substr(start, slash == std::string::npos ? std::string::npos : slash - start);
      if (slash == std::string::npos) break;
      start = slash + 1;
    }
    doc[ptr] = value;
  }
  return apply_controller_config(doc, source, base, false);
}

void check_tune_spec(const TuneSpec& spec) {
  const std::vector<Cell> cells = build_cells(spec);
  const Scenario scenario = load_scenario(spec.scenario);
  for (const Cell& cell : cells) check_flyable(cell.config, scenario);
  // A family's instances, one per seed the cells fly, against every cell's UAV radius.
  if (scenario.family)
    for (int seed = 1; seed <= spec.seeds; ++seed) {
      const Scenario instance = draw_instance(scenario, static_cast<std::uint64_t>(seed));
      for (const Cell& cell : cells) check_flyable(cell.config, instance);
    }
}

nlohmann::json run_tune(const TuneSpec& spec) {
  std::vector<Cell> cells = build_cells(spec);
  const Scenario scenario = load_scenario(spec.scenario);
  std::size_t done = 0;
  for (Cell& cell : cells) {
    run_cell(scenario, spec, cell);
    if (spec.progress)
      std::cerr << "tune: " << ++done << "/" << cells.size() << " cells (" << (cell.reference ? "reference " : "")
                << cell.values.dump() << ")\n";
  }
  const Cell* reference = nullptr;
  for (const Cell& c : cells)
    if (c.reference) reference = &c;
  SIGHTLINE_ASSERT(reference != nullptr, "a tune grid has a reference cell");
  json out_cells = json::array();
  for (const Cell& c : cells) out_cells.push_back(cell_json(c, *reference));
  json axes = json::array();
  for (const TuneAxis& a : spec.axes) {
    json values = json::array();
    for (double v : a.values) values.push_back(number_json(v));
    axes.push_back({{"flag", a.flag}, {"key", a.key}, {"values", values}});
  }
  return {{"schema", "sightline.tune/2"}, {"scenario", scenario.name}, {"seeds", spec.seeds},
          {"horizon", spec.config.pic.horizon}, {"threads", spec.threads}, {"axes", axes},
          {"base_config_hash", config_hash(spec.config)}, {"scenario_hash", scenario_hash(scenario)},
          {"cells", out_cells}};
}

RunConfig best_tune_config(const nlohmann::json& tune, const RunConfig& base) {
  const nlohmann::json* best = nullptr;
  const auto key = [](const nlohmann::json& cell) {
    return std::pair{cell.at("occluded_percent").at("mean").get<double>(),
                     cell.at("path_length_m").at("mean").get<double>()};
  };
  for (const auto& cell : tune.at("cells"))
    if (best == nullptr || key(cell) < key(*best)) best = &cell;
  SIGHTLINE_ASSERT(best != nullptr, "a tune grid has at least one cell");
  // Axis by axis in grid order, as the cell was built.
  RunConfig config = base;
  for (const auto& axis : tune.at("axes")) {
    const std::string k = axis.at("key").get<std::string>();
    if (const auto& values = best->at("values"); values.contains(k))  // absent: an added reference cell
      config = tune_cell_config(config, json{{k, values.at(k)}}, axis.at("flag").get<std::string>());
  }
  return config;
}

}  // namespace sightline
