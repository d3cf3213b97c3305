// Controller settings from Python: the Sampler's keyword arguments, checked as the CLI checks its
// sampler flags, and simulate's `config`, a dict in the `sightline.controller/1` schema read by
// the same reader as a file; controller_config is the one place that maps a Python value to the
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

/// `config` of simulate and ClosedLoop: None (the defaults every table uses) or a dict in the
/// `sightline.controller/1` schema ("schema" optional); a partial dict changes only what it
/// names. Unknown keys and bad values throw InputError "config: <JSON path>: ...".
ControllerConfig controller_config(const py::object& config);

}  // namespace sightline::python
