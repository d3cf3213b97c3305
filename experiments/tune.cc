#include "experiments/tune.h"

#include <cmath>
#include <iostream>
#include <utility>

#include "core/error.h"
#include "core/scenario.h"
#include "experiments/run_identity.h"
#include "experiments/tables.h"

namespace sightline {
namespace {

nlohmann::json summary_json(const std::vector<double>& xs) {
  const Summary s = summarize(xs);
  return {{"mean", s.mean}, {"ci95_low", s.ci95_low}, {"ci95_high", s.ci95_high}, {"n", s.n}};
}

}  // namespace

ControllerConfig tune_cell_config(const ControllerConfig& base, int samples, double lambda, double sigma) {
  ControllerConfig config = base;
  config.pic.samples = samples;
  config.pic.lambda = lambda;
  config.pic.adaptive_ess_fraction = 0.0;  // the grid's temperature, not an adapted one
  config.pic.sigma = Vec3::Constant(sigma);
  return config;
}

ControllerConfig best_tune_config(const nlohmann::json& tune, const ControllerConfig& base) {
  const nlohmann::json* best = nullptr;
  const auto key = [](const nlohmann::json& cell) {
    return std::pair{cell.at("occluded_percent").at("mean").get<double>(),
                     cell.at("path_length_m").at("mean").get<double>()};
  };
  for (const auto& cell : tune.at("cells"))
    if (best == nullptr || key(cell) < key(*best)) best = &cell;
  SIGHTLINE_ASSERT(best != nullptr, "a tune grid has at least one cell");
  return tune_cell_config(base, best->at("samples").get<int>(), best->at("lambda").get<double>(),
                          best->at("sigma").get<double>());
}

nlohmann::json run_tune(const TuneSpec& spec) {
  SIGHTLINE_CHECK(!spec.samples.empty(), "--samples: empty list");
  SIGHTLINE_CHECK(!spec.lambdas.empty(), "--lambda: empty list");
  SIGHTLINE_CHECK(!spec.sigmas.empty(), "--sigma: empty list");
  SIGHTLINE_CHECK(spec.seeds >= 1, "--seeds: must be at least 1 (got ", spec.seeds, ")");
  const Scenario scenario = load_scenario(spec.scenario);
  // Validate every cell before running any, so a bad value fails fast with its flag's name.
  for (int k : spec.samples) SIGHTLINE_CHECK(k >= 1 && k <= 1'000'000, "--samples: must be in [1, 1e6] (got ", k, ")");
  for (double l : spec.lambdas) SIGHTLINE_CHECK(std::isfinite(l) && l > 0, "--lambda: must be positive and finite (got ", l, ")");
  for (double s : spec.sigmas) SIGHTLINE_CHECK(std::isfinite(s) && s > 0, "--sigma: must be positive and finite (got ", s, ")");

  nlohmann::json cells = nlohmann::json::array();
  const std::size_t total = spec.samples.size() * spec.lambdas.size() * spec.sigmas.size();
  std::size_t done = 0;
  for (double sigma : spec.sigmas)
    for (int k : spec.samples)
      for (double lambda : spec.lambdas) {
        const ControllerConfig config = tune_cell_config(spec.config, k, lambda, sigma);
        std::vector<double> path, occluded, ess, step_ms;
        for (int seed = 1; seed <= spec.seeds; ++seed) {
          const RunResult r = simulate(scenario, Variant::kFull, seed, spec.threads, config);
          double aux_path = 0;
          for (std::size_t i = 1; i < r.metrics.path_length_m.size(); ++i) aux_path += r.metrics.path_length_m[i];
          path.push_back(aux_path / (r.metrics.path_length_m.size() - 1));
          occluded.push_back(r.metrics.occluded_percent);
          ess.push_back(r.sampler.ess_mean);
          step_ms.push_back(r.timings.control_step_ms_mean);
        }
        cells.push_back({{"samples", k}, {"lambda", lambda}, {"sigma", sigma},
                         {"config_hash", config_hash(config)},
                         {"path_length_m", summary_json(path)},
                         {"occluded_percent", summary_json(occluded)},
                         {"mean_ess", summary_json(ess)},
                         {"control_step_ms", summary_json(step_ms)}});
        if (spec.progress)
          std::cerr << "tune: " << ++done << "/" << total << " cells (K " << k << ", lambda "
                    << lambda << ", sigma " << sigma << ")\n";
      }
  return {{"schema", "sightline.tune/1"}, {"scenario", scenario.name}, {"seeds", spec.seeds},
          {"horizon", spec.config.pic.horizon}, {"threads", spec.threads},
          {"base_config_hash", config_hash(spec.config)}, {"scenario_hash", scenario_hash(scenario)},
          {"cells", cells}};
}

}  // namespace sightline
