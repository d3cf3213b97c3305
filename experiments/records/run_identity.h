// What identifies the inputs of a run beyond its key: hashes of the effective controller
// configuration and of the scenario's content, and the build's revision. A sweep or merge
// never mixes records that differ in any of them (docs/reproducibility.md, "Never mixed").
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "core/scenario.h"
#include "experiments/loop/simulation.h"
#include "experiments/records/content_hash.h"

namespace sightline {

/// The hash of the configuration's `sightline.controller/1` document.
std::string config_hash(const RunConfig& config);

/// Everything of the scenario a run depends on, in canonical JSON: not its name, description or
/// file, so a renamed copy matches and an edited one does not.
nlohmann::json scenario_content_json(const Scenario& scenario);
std::string scenario_hash(const Scenario& scenario);

}  // namespace sightline
