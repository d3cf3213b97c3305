// The controller configuration as a file (`sightline.controller/1`, docs/configuration.md):
// every parameter of the samplers, THC, PID and viewpoints that is not part of the scenario,
// with its unit in the key. A partial document sets only what it names.
#pragma once

#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiments/loop/simulation.h"
#include "experiments/loop/variant.h"

namespace sightline {

inline constexpr const char* kControllerSchema = "sightline.controller/1";

/// One key of the file: where it lives, its kind, its range and what it does. The reader's
/// checks, its known-key lists and docs/configuration.md's table (`sightline config --keys`)
/// come from this one list.
struct ConfigKey {
  enum class Kind {
    kNumber,   ///< a finite number in the range
    kInteger,  ///< an integer in the range
    kVector3,  ///< three numbers, each in the range, or one number for all three
    kChoice,   ///< one of `choices`
    kChoiceList,  ///< a list of distinct `choices`
    kNumberOrNull,  ///< a number in the range, or null for none (stored as +infinity)
    kBoolean,       ///< true or false
  };
  std::string section;   ///< "sampler", "thc", ... ("" for the top level)
  std::string key;       ///< with its unit: "collision_buffer_m"
  Kind kind = Kind::kNumber;
  double lo = 0, hi = 0; ///< the range of a number; open ends where lo_open / hi_open
  bool lo_open = false, hi_open = false;
  std::vector<std::string> choices;  ///< kChoice's names
  std::string unit_text;             ///< the unit when the key's suffix does not say it
  const char* what = "";

  std::string path() const;   ///< "/sampler/samples"
  std::string range() const;  ///< "[1, 16777216] integer", "> 0", "double, float", ...
  std::string unit() const;   ///< from the key's suffix: "m", "m/s^2", "1/s", "rad", "" if none
};

/// The weight keys of a model's cost terms in `section` ("aux_weights"): one per row of its
/// term table (pic/cost_terms.h), named and described by it, each >= 0.
std::vector<ConfigKey> cost_weight_keys(const std::string& section, std::span<const pic::CostTermInfo> table);

/// Every key, section by section in file order.
std::vector<ConfigKey> controller_config_keys();

/// The Markdown table of every key (key, unit, default, range, meaning) that
/// docs/configuration.md holds: `sightline config --keys`.
std::string controller_config_keys_markdown();

/// The complete configuration as a `sightline.controller/1` document.
nlohmann::json controller_config_json(const RunConfig& config);

/// Applies the keys `doc` names on top of `base`; `source` names the file (or "config") in
/// errors. Unknown keys (with a did-you-mean), wrong types, NaN, infinity, values out of range
/// and a wrong schema string throw one-line InputErrors naming the JSON path and the value.
/// The schema is required when `require_schema` (files), optional otherwise (Python dicts).
/// Naming `lambda` without `ess_target` fixes the temperature, as `--lambda` does. `path_prefix`
/// is where `doc` sits in a larger file (a study's "/variants/5/config"): errors name the full path.
RunConfig apply_controller_config(const nlohmann::json& doc, const std::string& source,
                                         RunConfig base, bool require_schema,
                                         const std::string& path_prefix = "");

/// Sampler settings given one by one (the CLI's sampler flags, the Python Sampler's keywords);
/// unset ones keep the configuration's values.
struct SamplerOverrides {
  std::optional<int> samples = {}, horizon = {};
  std::optional<double> lambda = {}, sigma = {}, ess_target = {}, smoothing = {};  ///< sigma: every axis
  std::optional<std::string> precision = {};
};

/// Applies the overrides to `pic` through the configuration reader, as a file's sampler section
/// would be: each is checked as the file's key is, K * H on the final pair, and a lambda given
/// without ess_target fixes the temperature. A bad value throws InputError
/// "<source(key)>: /sampler/<key>: ..." where `key` is the configuration key ("samples",
/// "sigma_mps2", "ess_target", ...); K * H names samples when given, else horizon. The CLI names
/// its flag, Python its caller.
void apply_sampler_overrides(const SamplerOverrides& overrides, pic::PicConfig& pic,
                             const std::function<std::string(const std::string& key)>& source);

/// Reads a `sightline.controller/1` file on top of the defaults.
RunConfig load_controller_config(const std::string& path);

/// The configuration a run of `variant` actually uses: its `config` keys, then its own factors
/// (e.g. `paper_los` sets the Task 3 margin mode to the paper's), on top of `config`.
RunConfig effective_config(const RunConfig& config, const VariantSpec& variant);

}  // namespace sightline
