// Scenarios and variants from Python: load, parse, list; the argument readers every call shares.
#include <pybind11/stl.h>

#include <climits>
#include <thread>

#include "bindings.h"
#include "core/error.h"
#include "core/randomize.h"

namespace sightline::python {
namespace {

// (n, 3) array of points.
py::array_t<double> points(const std::vector<Vec3>& xs) {
  py::array_t<double> out({static_cast<py::ssize_t>(xs.size()), py::ssize_t{3}});
  auto a = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < xs.size(); ++i)
    for (int d = 0; d < 3; ++d) a(i, d) = xs[i][d];
  return out;
}

std::string repr(const Scenario& s) {
  return concat("<sightline.Scenario '", s.name, "': ", s.steps, " steps of ",
                py::repr(py::float_(s.dt)).cast<std::string>(), " s, ", s.aux.size(), " aux UAVs, ",
                s.obstacles.size(), " obstacles>");
}

}  // namespace

Scenario scenario_arg(const py::object& scenario) {
  if (py::isinstance<Scenario>(scenario)) return scenario.cast<Scenario>();
  const py::module_ os = py::module_::import("os");
  if (py::isinstance<py::str>(scenario) || py::isinstance(scenario, os.attr("PathLike")))
    return load_scenario(py::str(os.attr("fspath")(scenario)).cast<std::string>());
  throw InputError(concat("scenario: expected a built-in name, a path or a sightline.Scenario (got ",
                          py::str(py::type::of(scenario).attr("__name__")).cast<std::string>(), ")"));
}

const VariantSpec& variant_arg(const std::string& variant) { return parse_builtin_variant(variant, "variant"); }

std::uint64_t seed_arg(const py::object& seed) {
  if (py::isinstance<py::int_>(seed) && !py::isinstance<py::bool_>(seed)) {
    const unsigned long long value = PyLong_AsUnsignedLongLong(seed.ptr());
    if (!PyErr_Occurred()) return value;
    PyErr_Clear();
  }
  throw InputError(concat("seed: must be an integer in [0, 2^64) (got ", py::repr(seed).cast<std::string>(), ")"));
}

int threads_arg(int threads) {
  SIGHTLINE_CHECK(threads >= 0, "threads: must be non-negative (got ", threads, ")");
  if (threads > 0) return threads;
  const unsigned cores = std::thread::hardware_concurrency();
  return cores == 0 ? 1 : static_cast<int>(cores);
}

py::array_t<double> obstacle_array(const std::vector<Obstacle>& obstacles) {
  py::array_t<double> out({static_cast<py::ssize_t>(obstacles.size()), py::ssize_t{4}});
  auto a = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    for (int d = 0; d < 3; ++d) a(i, d) = obstacles[i].center[d];
    a(i, 3) = obstacles[i].radius;
  }
  return out;
}

std::unique_lock<std::mutex> lock_without_gil(std::mutex& mutex) {
  py::gil_scoped_release released;
  return std::unique_lock<std::mutex>(mutex);
}

void bind_scenarios(py::module_& m) {
  py::class_<Scenario>(m, "Scenario", "A validated scenario (sightline.scenario/1); read-only.")
      .def_readonly("name", &Scenario::name)
      .def_readonly("description", &Scenario::description)
      .def_readonly("source", &Scenario::source, "The file it was read from")
      .def_readonly("dt", &Scenario::dt, "Control step, s")
      .def_readonly("steps", &Scenario::steps, "Control steps; a run records steps + 1 states")
      .def_readonly("fov_deg", &Scenario::fov_deg, "Full camera aperture, degrees")
      .def_readonly("viewpoint_distance_m", &Scenario::viewpoint_distance_m)
      .def_property_readonly("num_aux", [](const Scenario& s) { return s.aux.size(); })
      .def_property_readonly("main_start", [](const Scenario& s) { return points({s.main.start}).attr("reshape")(3); })
      .def_property_readonly("waypoints", [](const Scenario& s) { return points(s.main.waypoints); },
                             "The main UAV's waypoints, (n, 3)")
      .def_property_readonly("aux_starts", [](const Scenario& s) {
        std::vector<Vec3> starts;
        for (const auto& a : s.aux) starts.push_back(a.start);
        return points(starts);
      }, "(n_aux, 3)")
      .def_property_readonly("obstacles", [](const Scenario& s) { return obstacle_array(s.obstacles); },
                             "Centres at t = 0 and radii, (n, 4)")
      .def_property_readonly("obstacle_velocities", [](const Scenario& s) {
        std::vector<Vec3> v;
        for (const auto& o : s.obstacles) v.push_back(o.velocity);
        return points(v);
      }, "(n, 3), m/s")
      .def_property_readonly("is_family", [](const Scenario& s) { return s.family != nullptr; },
                             "True for a random family: each seed flies its own instance")
      .def("__repr__", &repr);

  m.def("load_scenario", [](const py::object& name_or_path) { return scenario_arg(name_or_path); },
        py::arg("name_or_path"), "A built-in scenario by name, or a scenario file by path.");
  m.def("parse_scenario", [](const std::string& text, const std::string& source) { return parse_scenario(text, source); },
        py::arg("text"), py::arg("source") = "<string>",
        "A scenario from JSON text; `source` names it in error messages.");
  m.def("draw_instance", [](const Scenario& s, std::uint64_t seed) {
    int redraws = 0;
    Scenario instance = draw_instance(s, seed, &redraws);
    return py::make_tuple(std::move(instance), redraws);
  }, py::arg("scenario"), py::arg("seed"),
        "(instance, redraws): the scenario a run of a random family flies for `seed` (a fixed scenario: itself, 0).");
  m.def("builtin_scenarios", &builtin_scenario_names,
        "Names of the built-in scenarios: the paper's five, then the random families.");
  m.def("paper_scenarios", &paper_scenario_names, "The paper's five fixed scenarios, in its order.");
  m.def("builtin_scenario_dir", &builtin_scenario_dir, "The folder the built-in scenarios are read from.");
  m.def("variants", [] {
    std::vector<std::string> names;
    for (const VariantSpec& v : builtin_variants()) names.push_back(v.name);
    return names;
  }, "Names of the controller variants (the paper's ablation study).");
}

}  // namespace sightline::python
