// Controller settings from Python: simulate's `config`, a dict in the `sightline.controller/1`
// schema read by the same reader as a file; controller_config is the one place that maps a
// Python value to the configuration. (The Sampler's keywords go through
// apply_sampler_overrides, as the CLI's sampler flags do.)
#pragma once

#include "bindings.h"
#include "experiments/simulation.h"

namespace sightline::python {

/// `config` of simulate and ClosedLoop: None (the defaults every table uses) or a dict in the
/// `sightline.controller/1` schema ("schema" optional); a partial dict changes only what it
/// names. Unknown keys and bad values throw InputError "config: <JSON path>: ...".
ControllerConfig controller_config(const py::object& config);

}  // namespace sightline::python
