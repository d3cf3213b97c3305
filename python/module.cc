// The Python module `sightline`: scenarios, closed-loop simulation and the PIC sampler on numpy.
// Bad input raises sightline.InputError, a ValueError carrying the CLI's one-line message.
#include "core/error.h"
#include "bindings.h"

PYBIND11_MODULE(sightline, m) {
  namespace py = pybind11;
  m.doc() = "Multi-UAV best-viewpoint coordination: scenarios, closed-loop simulation, PIC sampler";
  py::register_exception<sightline::InputError>(m, "InputError", PyExc_ValueError);
  sightline::python::bind_scenarios(m);
  sightline::python::bind_simulation(m);
  sightline::python::bind_sampler(m);
  sightline::python::bind_rollout(m);
  sightline::python::bind_analysis(m);
}
