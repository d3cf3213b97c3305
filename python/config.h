// Controller settings from Python: simulate's `config`, a dict in the `sightline.controller/1`
// schema read by the same reader as a file; controller_config is the one place that maps a
// Python value to the configuration. (The Sampler's keywords go through
// apply_sampler_overrides, as the CLI's sampler flags do.)
#pragma once

#include "bindings.h"
#include "experiments/loop/simulation.h"

namespace sightline::python {

/// `config` of simulate and ClosedLoop: None (the defaults every table uses) or a dict in the
/// `sightline.controller/1` schema ("schema" optional); a partial dict changes only what it
/// names. Unknown keys and bad values throw InputError "config: <JSON path>: ...".
RunConfig controller_config(const py::object& config);
/// `base` with the keys of the dict `keys` (None: none) read as a `sightline.controller/1` file's
/// `sampler` section; errors name `source` and the JSON path.
pic::PicConfig with_sampler_keys(const py::object& keys, const pic::PicConfig& base, const std::string& source);

}  // namespace sightline::python
