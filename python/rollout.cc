// sightline.benchmark_config and sightline.benchmark_rollout_costs: the benchmark problem's
// settings and the state cost of given control sequences under sightline's own model, so that
// another implementation of the same problem (scripts/torch_problem.py) can be checked against it.
#include <cmath>

#include "bindings.h"
#include "core/dynamics.h"
#include "core/error.h"
#include "pic/benchmark_problem.h"
#include "pic/double_integrator_model.h"
#include "pic/model_rollout.h"

namespace sightline::python {
namespace {

using Controls = py::array_t<double, py::array::c_style | py::array::forcecast>;

// The sampler's settings and the model's parameters, one dict.
py::dict config_dict(const pic::PicConfig& c, const pic::UavModelParams& m) {
  py::dict weights;  // by the UAV model's term names (pic/cost_terms.h)
  for (int t = 0; t < pic::UavCostTerms::kCount; ++t) weights[pic::UavCostTerms::kTable[t].name] = m.weights[t];
  py::dict d;
  d["dt"] = c.dt;
  d["lambda"] = c.lambda;
  d["sigma"] = py::make_tuple(c.sigma[0], c.sigma[1], c.sigma[2]);
  d["max_accel"] = c.max_accel;
  d["max_speed"] = m.max_speed;
  d["importance_sampling_scale"] = c.importance_sampling_scale;
  d["obstacle_margin_m"] = m.obstacle_margin_m;
  d["adaptive_ess_fraction"] = c.adaptive_ess_fraction;
  d["smoothing"] = c.smoothing;
  d["weights"] = weights;
  return d;
}

// C_k of every sample k: the samplers' own rollout (pic/model_rollout.h) of controls[k], clamped
// per axis to the box as the samplers clamp u_nom + eps.
py::array_t<double> rollout_costs(const py::object& value) {
  const Controls u = Controls::ensure(value);
  SIGHTLINE_CHECK(u && u.ndim() == 3 && u.shape(0) >= 1 && u.shape(1) >= 1 && u.shape(2) == 3,
                  "benchmark_rollout_costs: controls: expected shape (K, H, 3) with K, H >= 1 (got ",
                  py::repr(value).cast<std::string>(), ")");
  const auto samples = static_cast<int>(u.shape(0)), horizon = static_cast<int>(u.shape(1));
  const double* data = u.data();
  for (py::ssize_t i = 0; i < u.size(); ++i)
    SIGHTLINE_CHECK(std::isfinite(data[i]), "benchmark_rollout_costs: controls: entry ", i, " is not finite (got ",
                    data[i], ")");
  const pic::PicConfig config = pic::benchmark_config(samples, horizon);
  pic::DoubleIntegratorModel model{pic::UavModelParams{}};  // the benchmark's (pic/benchmark_problem.h)
  model.prepare(config, pic::benchmark_problem());
  py::array_t<double> out(samples);
  auto costs = out.mutable_unchecked<1>();
  py::gil_scoped_release released;
  for (int k = 0; k < samples; ++k) {
    const auto given = [&](int t, double u[3]) {
      const double* raw = data + (static_cast<std::size_t>(k) * horizon + t) * 3;
      for (int i = 0; i < 3; ++i) u[i] = clamp_axis(raw[i], config.max_accel);
    };
    costs(k) = pic::rollout_controls(model, horizon, given, [](int, double) {}, [](const auto&) {});
  }
  return out;
}

}  // namespace

void bind_rollout(py::module_& m) {
  m.def("benchmark_config", [](int samples, int horizon) {
          const pic::PicConfig config = pic::benchmark_config(samples, horizon);
          config.validate();
          return config_dict(config, pic::UavModelParams{});
        },
        py::kw_only(), py::arg("samples") = 1024, py::arg("horizon") = 50,
        "BM_PicIteration's settings (pic/benchmark_problem.h) as a dict: dt, lambda, sigma, max_accel,\n"
        "max_speed, obstacle_margin_m, weights (one per cost term of the UAV model, by its name), ...");
  m.def("benchmark_rollout_costs", &rollout_costs, py::arg("controls"),
        "State costs C_k (K,) of control sequences (K, H, 3) on BM_PicIteration's problem under sightline's\n"
        "model: each control clamped per axis to the box, then step and running cost, then the terminal cost.\n"
        "No importance-sampling term (it needs a nominal plan).");
}

}  // namespace sightline::python
