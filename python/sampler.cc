// sightline.Sampler: the fast PIC (MPPI) sampler on the benchmark's double-integrator problem
// with sphere obstacles, one iteration per call, without the GIL.
#include <memory>

#include "bindings.h"
#include "config.h"
#include "core/error.h"
#include "experiments/config/controller_config.h"
#include "pic/benchmark_problem.h"
#include "pic/sampler.h"

namespace sightline::python {
namespace {

using Input = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::string shape_of(const Input& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += concat(i ? ", " : "", a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// `value` as a float64 array of `ndim` dimensions whose last one has `width` entries.
Input float_array(const py::object& value, const char* name, int ndim, py::ssize_t width, const char* expected) {
  const Input a = Input::ensure(value);  // null when it is not convertible
  SIGHTLINE_CHECK(a && a.ndim() == ndim && a.shape(ndim - 1) == width, "Sampler.iterate: ", name,
                  ": expected shape ", expected, " (got ", a ? shape_of(a) : py::repr(value).cast<std::string>(), ")");
  return a;
}

// Read-only (n,) float64 view of `data`, kept alive (with its sampler) by `owner`.
py::array_t<double> view(std::span<const double> data, const py::object& owner) {
  py::array_t<double> out({static_cast<py::ssize_t>(data.size())}, {py::ssize_t{sizeof(double)}}, data.data(), owner);
  out.attr("flags").attr("writeable") = false;
  return out;
}

class PySampler {
 public:
  PySampler(int samples, int horizon, double sigma, double lambda, double ess_target, double smoothing,
            double dt, double max_accel, double obstacle_margin_m, const py::object& seed, int threads,
            const std::string& precision, const py::object& sampler_keys)
      : seed_(seed_arg(seed)) {
    config_ = pic::benchmark_config(1, 1);
    config_.dt = dt;
    config_.max_accel = max_accel;
    model_.obstacle_margin_m = obstacle_margin_m;
    config_.validate();  // the model's keywords, named as PicConfig and UavModelParams name them
    model_.validate();
    // Checked and applied as the CLI's sampler flags are: "Sampler: /sampler/samples: ...".
    apply_sampler_overrides({.samples = samples,
                             .horizon = horizon,
                             .lambda = lambda,
                             .sigma = sigma,
                             .ess_target = ess_target,
                             .smoothing = smoothing,
                             .precision = precision},
                            config_,
                            [](const std::string&) { return std::string("Sampler"); });
    config_ = with_sampler_keys(sampler_keys, config_, "Sampler: sampler");
    config_.validate();
    const int n = threads_arg(threads);
    py::gil_scoped_release released;
    sampler_ = pic::make_fast_sampler(config_, model_, n);
  }

  // One MPPI iteration from `state` (p, v) toward `goal` around `obstacles` (centre, radius);
  // returns the updated nominal plan, (H, 3). Noise key: (seed, 0, number of earlier iterations).
  py::array_t<double> iterate(const py::object& state, const py::object& goal, const py::object& obstacles) {
    const Input s = float_array(state, "state", 1, 6, "(6,)");
    const Input g = float_array(goal, "goal", 1, 3, "(3,)");
    pic::PicProblem problem;
    problem.start.p = Vec3(s.at(0), s.at(1), s.at(2));
    problem.start.v = Vec3(s.at(3), s.at(4), s.at(5));
    problem.goal = Vec3(g.at(0), g.at(1), g.at(2));
    if (!obstacles.is_none()) {
      const Input o = float_array(obstacles, "obstacles", 2, 4, "(n, 4)");
      for (py::ssize_t i = 0; i < o.shape(0); ++i)
        problem.obstacles.push_back(Obstacle{Vec3(o.at(i, 0), o.at(i, 1), o.at(i, 2)), o.at(i, 3), Vec3::Zero()});
    }
    std::vector<Vec3> plan;
    {
      auto lock = lock_without_gil(mutex_);
      py::gil_scoped_release released;
      last_ = sampler_->iterate(problem, pic::NoiseKey{seed_, 0, iterations_});
      ++iterations_;
      plan = sampler_->nominal();
    }
    py::array_t<double> out({static_cast<py::ssize_t>(plan.size()), py::ssize_t{3}});
    auto a = out.mutable_unchecked<2>();
    for (std::size_t k = 0; k < plan.size(); ++k)
      for (int d = 0; d < 3; ++d) a(k, d) = plan[k][d];
    return out;
  }

  void shift() {
    auto lock = lock_without_gil(mutex_);
    sampler_->shift();
  }

  py::array_t<double> first_control() {
    auto lock = lock_without_gil(mutex_);
    const Vec3 u = sampler_->first_control();
    py::array_t<double> out(3);
    for (int d = 0; d < 3; ++d) out.mutable_at(d) = u[d];
    return out;
  }

  // The sampler forms its weights on demand, so each access forms them and returns a view.
  static py::array_t<double> weights(const py::object& self) {
    PySampler& s = self.cast<PySampler&>();
    auto lock = lock_without_gil(s.mutex_);
    return view(s.sampler_->weights(), self);
  }
  static py::array_t<double> costs(const py::object& self) {
    PySampler& s = self.cast<PySampler&>();
    auto lock = lock_without_gil(s.mutex_);
    return view(s.sampler_->costs(), self);
  }

  py::dict stats() {
    auto lock = lock_without_gil(mutex_);
    py::dict d;
    d["min_cost"] = last_.min_cost;
    d["mean_cost"] = last_.mean_cost;
    d["effective_sample_size"] = last_.effective_sample_size;
    d["weight_entropy"] = last_.weight_entropy;
    d["lambda"] = last_.lambda;
    return d;
  }

  const pic::PicConfig& config() const { return config_; }
  std::uint64_t iterations() {
    auto lock = lock_without_gil(mutex_);
    return iterations_;
  }

 private:
  pic::PicConfig config_;
  pic::UavModelParams model_;  // the benchmark's, with the given margin
  const std::uint64_t seed_;
  std::unique_ptr<pic::Sampler> sampler_;
  std::mutex mutex_;
  std::uint64_t iterations_ = 0;
  pic::IterationStats last_;
};

}  // namespace

void bind_sampler(py::module_& m) {
  m.def("benchmark_problem", [] {
    const pic::PicProblem p = pic::benchmark_problem();
    py::array_t<double> state(6), goal(3);
    for (int d = 0; d < 3; ++d) {
      state.mutable_at(d) = p.start.p[d];
      state.mutable_at(3 + d) = p.start.v[d];
      goal.mutable_at(d) = p.goal[d];
    }
    return py::make_tuple(state, goal, obstacle_array(p.obstacles));
  }, "BM_PicIteration's problem as Sampler.iterate's arguments: (state (6,), goal (3,), obstacles (n, 4)).");

  // The benchmark problem at the library's default K and H.
  const pic::PicConfig d = pic::benchmark_config(pic::PicConfig{}.samples, pic::PicConfig{}.horizon);
  py::class_<PySampler>(m, "Sampler", R"(The fast PIC (MPPI) sampler on a double integrator among sphere obstacles.
Costs and defaults are the benchmark's (BM_PicIteration): |p-goal|^2 + 0.1|v|^2 + 0.01|u|^2 per step,
1000 per step inside an obstacle inflated by obstacle_margin_m. ess_target > 0 adapts the
temperature so that ESS is about ess_target*K instead of using lambda.
threads: 0 = every core; results are the same for any thread count. precision: "double" or
"float" (float32 rollouts, twice the lanes; weights and the plan stay float64). sampler: a dict of
further keys of the controller configuration's sampler section, as a file gives them, e.g.
{"strategy": "kernel", "support_points": 10}.)")
      .def(py::init<int, int, double, double, double, double, double, double, double, const py::object&, int,
                    const std::string&, const py::object&>(),
           py::kw_only(), py::arg("samples") = d.samples, py::arg("horizon") = d.horizon,
           py::arg("sigma") = d.sigma[0], py::arg("lambda_") = d.lambda, py::arg("ess_target") = d.adaptive_ess_fraction,
           py::arg("smoothing") = d.smoothing, py::arg("dt") = d.dt, py::arg("max_accel") = d.max_accel,
           py::arg("obstacle_margin_m") = pic::UavModelParams{}.obstacle_margin_m, py::arg("seed") = 1, py::arg("threads") = 0,
           py::arg("precision") = pic::to_string(d.precision), py::arg("sampler") = py::none())
      .def("iterate", &PySampler::iterate, py::arg("state"), py::arg("goal"), py::arg("obstacles") = py::none(),
           "One iteration: state (6,) = position, velocity; goal (3,); obstacles (n, 4) = centre, radius.\n"
           "Returns the updated nominal plan (H, 3). Does not shift (see shift).")
      .def("shift", &PySampler::shift, "Warm start for the next step: drop the first control, repeat the last.")
      .def_property_readonly("first_control", &PySampler::first_control, "The control to apply now, (3,)")
      .def_property_readonly("weights", &PySampler::weights,
                             "Softmax weights (K,) of the last iteration (sum 1): a read-only view of the sampler's\n"
                             "buffer, valid until the next iterate (zeros before the first).")
      .def_property_readonly("costs", &PySampler::costs,
                             "Total costs S_k (K,) of the last iteration: a read-only view, valid until the next iterate.")
      .def_property_readonly("stats", &PySampler::stats, "Diagnostics of the last iteration")
      .def_property_readonly("iterations", &PySampler::iterations, "Iterations so far (the noise key's step)")
      .def_property_readonly("samples", [](const PySampler& s) { return s.config().samples; })
      .def_property_readonly("horizon", [](const PySampler& s) { return s.config().horizon; });
}

}  // namespace sightline::python
