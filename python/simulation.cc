// Closed-loop runs from Python: simulate() and a steppable ClosedLoop, both giving their
// trajectory and exact metrics as numpy arrays.
#include <chrono>
#include <memory>

#include "bindings.h"
#include "config.h"
#include "core/error.h"
#include "experiments/records/run_output.h"

namespace sightline::python {
namespace {

using Clock = std::chrono::steady_clock;

// rows[i][k] (state k of UAV or obstacle i) as a (states, rows, 3) array.
py::array_t<double> per_state(const std::vector<std::vector<Vec3>>& rows, int states) {
  py::array_t<double> out({static_cast<py::ssize_t>(states), static_cast<py::ssize_t>(rows.size()), py::ssize_t{3}});
  auto a = out.mutable_unchecked<3>();
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (int k = 0; k < states; ++k)
      for (int d = 0; d < 3; ++d) a(k, i, d) = rows[i][k][d];
  return out;
}

// One per-aux series of the metrics (occluded, intersection volume) as a (states, n_aux) array.
template <class T, class Series>
py::array_t<T> per_aux(const std::vector<AuxMetrics>& aux, Series AuxMetrics::*series, int states) {
  py::array_t<T> out({static_cast<py::ssize_t>(states), static_cast<py::ssize_t>(aux.size())});
  auto a = out.template mutable_unchecked<2>();
  for (std::size_t j = 0; j < aux.size(); ++j)
    for (int k = 0; k < states; ++k) a(k, j) = static_cast<T>((aux[j].*series)[k]);
  return out;
}

// A finished run (or a closed loop's steps so far) as Python sees it: arrays built once.
struct Run {
  std::string scenario;
  std::string variant;
  std::uint64_t seed = 0;
  py::array_t<double> t, positions, velocities, intersection_volume, obstacle_centers;
  py::array_t<bool> occluded;
  py::dict metrics;
};

Run make_run(const Scenario& scenario, const VariantSpec& variant, std::uint64_t seed, const RunResult& result) {
  const Trajectory& tr = result.trajectory;
  const int states = tr.num_states();
  Run run;
  run.scenario = scenario.name;
  run.variant = variant.name;
  run.seed = seed;
  run.t = py::array_t<double>(states);
  auto t = run.t.mutable_unchecked<1>();
  for (int k = 0; k < states; ++k) t(k) = k * tr.dt;  // as trajectory.json's "t"
  run.positions = per_state(tr.p, states);
  run.velocities = per_state(tr.v, states);
  run.obstacle_centers = per_state(tr.obstacle_centers, states);
  run.occluded = per_aux<bool>(result.metrics.aux, &AuxMetrics::occluded, states);
  run.intersection_volume = per_aux<double>(result.metrics.aux, &AuxMetrics::intersection_volume_m3, states);
  // metrics.json, exactly: nlohmann-json prints doubles so that they read back bit for bit.
  run.metrics = py::module_::import("json").attr("loads")(metrics_json(scenario, variant, seed, result).dump());
  return run;
}

// sightline.ClosedLoop: the library's ClosedLoop, stepped without the GIL, one caller at a time.
class PyClosedLoop {
 public:
  PyClosedLoop(const py::object& scenario, const std::string& variant, const py::object& seed,
               int threads, const py::object& config)
      : scenario_(scenario_arg(scenario)), variant_(variant_arg(variant)), seed_(seed_arg(seed)),
        config_(controller_config(config)) {
    const int n = threads_arg(threads);
    py::gil_scoped_release released;
    loop_ = std::make_unique<ClosedLoop>(scenario_, variant_, seed_, n, config_);
  }

  // Advances `n` steps (never past the scenario's steps); returns the step reached.
  int step(int n) {
    SIGHTLINE_CHECK(n >= 1, "ClosedLoop.step: n: must be at least 1 (got ", n, ")");
    for (int i = 0; i < n; ++i) {
      {
        auto lock = lock_without_gil(mutex_);
        SIGHTLINE_CHECK(loop_->current_step() < scenario_.steps, "ClosedLoop.step: the scenario has ",
                        scenario_.steps, " steps, all taken");
        {
          py::gil_scoped_release released;
          const auto t0 = Clock::now();
          loop_->step();
          const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
          step_ms_sum_ += ms;
          step_ms_max_ = std::max(step_ms_max_, ms);
        }
        snapshot_.reset();  // holds Python objects: dropped with the GIL
      }
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();  // Ctrl-C between steps
    }
    return current_step();
  }

  int current_step() {
    auto lock = lock_without_gil(mutex_);
    return loop_->current_step();
  }

  // The steps so far as a Run, with the same metrics simulate computes; rebuilt after a step.
  Run snapshot() {
    auto lock = lock_without_gil(mutex_);
    if (snapshot_) return *snapshot_;
    RunResult result;
    {
      py::gil_scoped_release released;
      result = run_so_far(*loop_, scenario_);
      const int steps = loop_->current_step();
      result.timings.control_step_ms_mean = steps > 0 ? step_ms_sum_ / steps : 0.0;
      result.timings.control_step_ms_max = step_ms_max_;
      result.timings.wall_s = step_ms_sum_ / 1000.0;
    }
    snapshot_ = std::make_unique<Run>(make_run(scenario_, variant_, seed_, result));
    return *snapshot_;
  }

  const Scenario& scenario() const { return scenario_; }

 private:
  const Scenario scenario_;
  const VariantSpec variant_;
  const std::uint64_t seed_;
  const RunConfig config_;
  std::unique_ptr<ClosedLoop> loop_;
  std::mutex mutex_;
  double step_ms_sum_ = 0, step_ms_max_ = 0;
  std::unique_ptr<Run> snapshot_;
};

constexpr const char* kArrays = R"(
t: (steps+1,) seconds; positions, velocities: (steps+1, n_uavs, 3), the main UAV first, then the
aux UAVs in file order; occluded (bool) and intersection_volume (m^3): (steps+1, n_aux);
obstacle_centers: (steps+1, n_obstacles, 3); metrics: metrics.json as a dict.)";

}  // namespace

void bind_simulation(py::module_& m) {
  py::class_<Run>(m, "Run", (std::string("A closed-loop run.") + kArrays).c_str())
      .def_readonly("scenario", &Run::scenario)
      .def_readonly("variant", &Run::variant)
      .def_readonly("seed", &Run::seed)
      .def_readonly("t", &Run::t)
      .def_readonly("positions", &Run::positions)
      .def_readonly("velocities", &Run::velocities)
      .def_readonly("occluded", &Run::occluded)
      .def_readonly("intersection_volume", &Run::intersection_volume)
      .def_readonly("obstacle_centers", &Run::obstacle_centers)
      .def_readonly("metrics", &Run::metrics)
      .def("__repr__", [](const Run& r) {
        return concat("<sightline.Run ", r.scenario, " ", r.variant, " seed ", r.seed, ": ",
                      r.positions.shape(0), " states>");
      });

  m.def(
      "simulate",
      [](const py::object& scenario, const std::string& variant, const py::object& seed, int threads,
         const py::object& config) {
        const Scenario s = scenario_arg(scenario);
        const VariantSpec& v = variant_arg(variant);
        const std::uint64_t sd = seed_arg(seed);
        const int n = threads_arg(threads);
        const RunConfig c = controller_config(config);
        RunResult result;
        {
          py::gil_scoped_release released;
          result = simulate(s, v, sd, n, c);
        }
        return make_run(s, v, sd, result);
      },
      py::arg("scenario"), py::arg("variant") = "full", py::arg("seed") = 1, py::arg("threads") = 0,
      py::arg("config") = py::none(),
      (std::string("Runs one closed-loop simulation; the same as `sightline run` (bit for bit).\n"
                   "scenario: a built-in name, a path or a Scenario; threads: 0 = every core (changes\n"
                   "only the speed); config: None or a dict of sampler settings (samples, horizon,\n"
                   "lambda, sigma, ess_target, smoothing, as the CLI's flags). Returns a Run:") + kArrays)
          .c_str());

  auto run_property = [](auto member) {
    return [member](PyClosedLoop& loop) -> py::object { return loop.snapshot().*member; };
  };
  py::class_<PyClosedLoop>(m, "ClosedLoop",
                           "A closed loop stepped by hand; the arrays hold the steps so far (see Run).")
      .def(py::init<const py::object&, const std::string&, const py::object&, int, const py::object&>(),
           py::arg("scenario"), py::arg("variant") = "full", py::arg("seed") = 1, py::arg("threads") = 0,
           py::arg("config") = py::none())
      .def("step", &PyClosedLoop::step, py::arg("n") = 1,
           "Advances n control steps (at most to the scenario's steps); returns the step reached.")
      .def_property_readonly("current_step", &PyClosedLoop::current_step)
      .def_property_readonly("scenario", &PyClosedLoop::scenario)
      .def("result", [](PyClosedLoop& loop) { return loop.snapshot(); }, "The steps so far as a Run.")
      .def_property_readonly("t", run_property(&Run::t))
      .def_property_readonly("positions", run_property(&Run::positions))
      .def_property_readonly("velocities", run_property(&Run::velocities))
      .def_property_readonly("occluded", run_property(&Run::occluded))
      .def_property_readonly("intersection_volume", run_property(&Run::intersection_volume))
      .def_property_readonly("obstacle_centers", run_property(&Run::obstacle_centers))
      .def_property_readonly("metrics", run_property(&Run::metrics));
}

}  // namespace sightline::python
