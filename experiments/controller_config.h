// The controller configuration as a file (`sightline.controller/1`, README "Controller
// configuration"): every parameter of the samplers, THC, PID and viewpoints that is not part of
// the scenario, with its unit in the key. A partial document sets only what it names.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiments/simulation.h"
#include "experiments/variant.h"

namespace sightline {

inline constexpr const char* kControllerSchema = "sightline.controller/1";

/// One numeric key of the file: where it lives, its range and what it does (the README table
/// and the reader's checks come from this one list).
struct ConfigKey {
  std::string section;   ///< "sampler", "thc", ... ("" for the top level)
  std::string key;       ///< with its unit: "collision_buffer_m"
  double lo, hi;         ///< the range; open ends where lo_open / hi_open
  bool lo_open, hi_open;
  bool integer;
  const char* what;
};

/// Every numeric key, in file order (the sigma vector and the Task 3 margin mode are not numeric
/// scalars and are listed by the README separately).
std::vector<ConfigKey> controller_config_keys();

/// The complete configuration as a `sightline.controller/1` document.
nlohmann::json controller_config_json(const ControllerConfig& config);

/// Applies the keys `doc` names on top of `base`; `source` names the file (or "config") in
/// errors. Unknown keys (with a did-you-mean), wrong types, NaN, infinity, values out of range
/// and a wrong schema string throw one-line InputErrors naming the JSON path and the value.
/// The schema is required when `require_schema` (files), optional otherwise (Python dicts).
/// Naming `lambda` without `ess_target` fixes the temperature, as `--lambda` does.
ControllerConfig apply_controller_config(const nlohmann::json& doc, const std::string& source,
                                         ControllerConfig base, bool require_schema);

/// Reads a `sightline.controller/1` file on top of the defaults.
ControllerConfig load_controller_config(const std::string& path);

/// The configuration a run of `variant` actually uses: the variant's override (e.g. `paper_los`
/// sets the Task 3 margin mode to the paper's) applied on top of `config`.
ControllerConfig effective_config(const ControllerConfig& config, Variant variant);

}  // namespace sightline
