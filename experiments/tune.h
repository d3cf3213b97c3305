// `sightline tune`: the full variant over a grid of sample counts, temperatures and noise
// levels, to choose K and lambda (README, "Tuning").
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiments/simulation.h"

namespace sightline {

struct TuneSpec {
  std::string scenario;
  std::vector<int> samples;
  std::vector<double> lambdas;
  std::vector<double> sigmas{1.0};
  int seeds = 5;
  int threads = 1;  ///< sampler threads; cells run one at a time so step times are comparable
  std::filesystem::path out;
  ControllerConfig config;
  bool progress = true;
};

/// Runs every grid cell over seeds 1..seeds; returns the tune.json document: per cell the
/// mean aux path length, occluded percent, mean ESS and control-step ms, each with its 95% CI,
/// and the cell's configuration hash; the base configuration's and the scenario's hashes.
nlohmann::json run_tune(const TuneSpec& spec);

/// The configuration of one grid cell: `base` with K, a fixed temperature lambda and sigma.
ControllerConfig tune_cell_config(const ControllerConfig& base, int samples, double lambda, double sigma);

/// The best cell of a tune.json document (lowest mean % occluded, then shortest mean aux path;
/// the first in grid order on a tie) as a configuration on top of `base`.
ControllerConfig best_tune_config(const nlohmann::json& tune, const ControllerConfig& base);

}  // namespace sightline
