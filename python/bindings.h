// Pieces of the Python module `sightline` shared between its files.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <mutex>
#include <string>

#include "core/scenario.h"
#include "experiments/loop/simulation.h"

namespace sightline::python {

namespace py = pybind11;

void bind_scenarios(py::module_& m);
void bind_simulation(py::module_& m);
void bind_sampler(py::module_& m);
void bind_rollout(py::module_& m);
void bind_analysis(py::module_& m);

/// A scenario argument: a sightline.Scenario, or a built-in name or path (str or os.PathLike)
/// read with load_scenario.
Scenario scenario_arg(const py::object& scenario);
/// A built-in variant's name, read by parse_builtin_variant.
const VariantSpec& variant_arg(const std::string& variant);
/// A seed: an int in [0, 2^64).
std::uint64_t seed_arg(const py::object& seed);
/// Sampler threads: 0 means every core, as in the CLI.
int threads_arg(int threads);

/// Obstacles as an (n, 4) array: centre at t = 0, radius (the layout Sampler.iterate takes).
py::array_t<double> obstacle_array(const std::vector<Obstacle>& obstacles);

/// Locks `mutex` with the GIL released while waiting, so that a thread inside a long call of the
/// same object (which runs without the GIL and may need it back to return) is never blocked.
std::unique_lock<std::mutex> lock_without_gil(std::mutex& mutex);

}  // namespace sightline::python
