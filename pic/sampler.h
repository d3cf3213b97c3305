// The path integral sampler: the fast multi-core kernel and its scalar reference.
#pragma once

#include <memory>
#include <span>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "pic/config.h"

namespace sightline::pic {

/// Common interface so the closed loop, tests and benchmarks can use either implementation, for
/// any rollout model (pic/model.h) planning for a Problem with D controls per step.
template <class Problem, int D = 3>
class BasicSampler {
 public:
  static constexpr int kControlDim = D;
  using Control = Eigen::Matrix<double, D, 1>;  ///< one step's controls (Vec3 for the UAV)

  virtual ~BasicSampler() = default;
  /// One MPPI iteration: sample K noise sequences (Philox keyed by `key`), roll out, cost,
  /// weights, weighted update of the nominal sequence. Does not shift.
  virtual IterationStats iterate(const Problem& problem, const NoiseKey& key) = 0;
  /// The first control of the nominal sequence (what the UAV applies now).
  virtual Control first_control() const = 0;
  /// Warm start: drop the first control, repeat the last.
  virtual void shift() = 0;
  /// Nominal sequence, H controls.
  virtual const std::vector<Control>& nominal() const = 0;
  /// Sets the nominal sequence; with the smooth strategy the nominal rate restarts at zero.
  virtual void set_nominal(const std::vector<Control>& nominal) = 0;
  /// The smooth strategy's nominal rate (pic/sampling_strategy.h), H controls; empty otherwise
  /// (the default, so that a sampler of one's own without the strategies need not define it).
  virtual const std::vector<Control>& rate() const {
    static const std::vector<Control> kNone;
    return kNone;
  }
  virtual const PicConfig& config() const = 0;
  /// Softmax weights of the K samples in the last iterate() (sum 1), sample order; empty before.
  virtual std::span<const double> weights() const { return {}; }
  /// Total costs S_k of the K samples in the last iterate(), including the importance-sampling
  /// term at the temperature used.
  virtual std::span<const double> costs() const { return {}; }

  /// iterate() in passes, so that several samplers can share one parallel region
  /// (iterate_together, pic/sampler_group.h): begin_iteration returns the number of independent
  /// tasks of pass 0; run_task(pass, task) runs on a thread of a oneTBB arena of at most
  /// max_threads() threads (it may keep scratch per arena slot), in any order, concurrently with
  /// the pass's other tasks; end_pass(pass) (serial within the sampler) returns the next pass's
  /// task count, 0 when done; end_iteration returns what iterate() would have. end_pass and
  /// end_iteration may run on an arena thread while other samplers run theirs, so samplers must
  /// not share mutable state. `problem` must outlive the iteration. The results equal
  /// iterate()'s bitwise.
  virtual int max_threads() const = 0;
  virtual int begin_iteration(const Problem& problem, const NoiseKey& key) = 0;
  virtual void run_task(int pass, int task) = 0;
  virtual int end_pass(int pass) = 0;
  virtual IterationStats end_iteration() = 0;
};

/// The sampler of the UAV models (pic/double_integrator_model.h), the one the closed loop uses.
using Sampler = BasicSampler<PicProblem>;
static_assert(std::is_same_v<Sampler::Control, Vec3>);

/// The sampler interface of rollout model M.
template <class M>
using SamplerOf = BasicSampler<typename M::Problem, M::kControlDim>;

/// Fast kernel of the UAV model `params.model`: SIMD lanes over samples, oneTBB parallel_for over
/// fixed sample blocks inside a task_arena of `threads` threads. Bitwise identical results for
/// any thread count.
std::unique_ptr<Sampler> make_fast_sampler(const PicConfig& config, const UavModelParams& params, int threads);

/// Scalar reference: plain loops, one thread, the same arithmetic.
std::unique_ptr<Sampler> make_reference_sampler(const PicConfig& config, const UavModelParams& params);

/// The same with the UAV model's default parameters, the benchmark's (pic/benchmark_problem.h).
inline std::unique_ptr<Sampler> make_fast_sampler(const PicConfig& config, int threads) {
  return make_fast_sampler(config, UavModelParams{}, threads);
}
inline std::unique_ptr<Sampler> make_reference_sampler(const PicConfig& config) {
  return make_reference_sampler(config, UavModelParams{});
}

}  // namespace sightline::pic
