// Controller settings from Python. Today these are the sampler settings of the CLI's `run` and
// `sweep` flags; controller_config is the one place that maps a Python value to the
// configuration.
#pragma once

#include <optional>
#include <string>

#include "bindings.h"
#include "pic/config.h"

namespace sightline::python {

/// The sampler settings the CLI's run flags set (--samples, --horizon, --lambda, --sigma,
/// --ess-target, --smoothing), by their Python names; unset ones keep their defaults.
struct SamplerSettings {
  std::optional<int> samples, horizon;
  std::optional<double> lambda, sigma, ess_target, smoothing;
};

/// Checks the settings as the CLI checks its flags, with the same messages naming
/// "<source>: <name>" instead of the flag, and applies them to `pic`. A lambda given switches the
/// adaptive temperature off unless ess_target is given too. Throws InputError.
void apply_sampler_settings(const SamplerSettings& settings, const std::string& source, pic::PicConfig& pic);

/// `config` of simulate and ClosedLoop: None (the defaults every table uses) or a dict with any
/// of samples, horizon, lambda, sigma, ess_target, smoothing. Unknown keys and bad values throw
/// InputError "config: <key>: ...".
ControllerConfig controller_config(const py::object& config);

}  // namespace sightline::python
