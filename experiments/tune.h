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
/// mean aux path length, occluded percent, mean ESS and control-step ms, each with its 95% CI.
nlohmann::json run_tune(const TuneSpec& spec);

}  // namespace sightline
