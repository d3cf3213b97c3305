// `sightline tune`: the full variant over a grid of controller settings (K, H, sigma, one
// temperature axis, any configuration key), every cell on the same seeds and compared pairwise
// with the base configuration (docs/experiments.md, "Tuning the sampler").
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiments/loop/simulation.h"

namespace sightline {

/// One grid axis: a configuration key (its JSON path, "sampler/samples") and its values.
/// `flag` names the axis in errors ("--samples", "--set sampler/smoothing").
struct TuneAxis {
  std::string flag;
  std::string key;
  std::vector<double> values;
};

/// Parses one axis given on the command line: `text` is "v1,v2,..." for a flag bound to `key`.
/// An empty list, an empty item or a non-numeric or non-finite value is an InputError naming
/// the flag and the value.
TuneAxis parse_tune_axis(const std::string& flag, const std::string& key, const std::string& text);

/// Parses `--set key=v1,v2`: the key must be a numeric key of sightline.controller/1.
TuneAxis parse_set_axis(const std::string& text);

struct TuneSpec {
  std::string scenario;
  std::vector<TuneAxis> axes;  ///< at most one of sampler/lambda and sampler/ess_target
  int seeds = 5;
  int threads = 1;  ///< sampler threads; cells run one at a time so step times are comparable
  RunConfig config;     ///< the base configuration: the reference cell and every axis' default
  bool progress = true;
};

/// The configuration of one cell: `base` with the keys of `values` (JSON paths to numbers)
/// applied through the configuration reader, so an out-of-range value fails as it would in a
/// file, under `source`.
RunConfig tune_cell_config(const RunConfig& base, const nlohmann::json& values,
                                  const std::string& source);

/// Checks the spec as check_tune_spec does, then runs every cell over seeds 1..seeds and
/// returns the tune.json document: per cell its axis values, lambda or ess_target, config hash, each
/// metric's mean with its 95% CI and its paired difference to the reference cell.
nlohmann::json run_tune(const TuneSpec& spec);

/// Builds every cell's configuration without running any: throws the InputError run_tune
/// would, so the CLI can refuse bad axes before it creates the output directory.
void check_tune_spec(const TuneSpec& spec);

/// The best cell of a tune.json document (lowest mean % occluded, then shortest mean aux path;
/// the first in grid order on a tie) as a configuration on top of `base`.
RunConfig best_tune_config(const nlohmann::json& tune, const RunConfig& base);

}  // namespace sightline
