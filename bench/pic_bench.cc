// Microbenchmarks of one MPPI iteration (sample, roll out, cost, weights, update, shift) on the
// fixed benchmark problem of pic/benchmark_problem.h. items_per_second = sample-steps per second.
//
//   sightline_bench --benchmark_filter='BM_PicIteration(Scalar)?/K:4096/H:50'
//       --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "iterations.h"
#include "pic/benchmark_problem.h"
#include "pic/double_integrator_model.h"
#include "pic/model_fast_sampler.h"
#include "pic/normal.h"
#include "pic/sampler.h"

namespace sightline::pic {
namespace {

// The benchmark configuration with `strategy` at its defaults (kernel: 10 support points).
PicConfig config_in(Precision precision, int samples, int horizon,
                    SamplingStrategy strategy = SamplingStrategy::kWhite) {
  PicConfig c = benchmark_config(samples, horizon);
  c.precision = precision;
  c.strategy = strategy;
  return c;
}

template <Precision P, SamplingStrategy S = SamplingStrategy::kWhite>
void BM_PicIterationIn(benchmark::State& state) {
  const int samples = static_cast<int>(state.range(0));
  const int horizon = static_cast<int>(state.range(1));
  const int threads = static_cast<int>(state.range(2));
  auto sampler = make_fast_sampler(config_in(P, samples, horizon, S), threads);
  run_iterations(state, *sampler, benchmark_problem(), samples, horizon);
}

template <Precision P>
void BM_PicIterationScalarIn(benchmark::State& state) {
  const int samples = static_cast<int>(state.range(0));
  const int horizon = static_cast<int>(state.range(1));
  auto sampler = make_reference_sampler(config_in(P, samples, horizon));
  run_iterations(state, *sampler, benchmark_problem(), samples, horizon);
}

void BM_PicIteration(benchmark::State& state) { BM_PicIterationIn<Precision::kDouble>(state); }
void BM_PicIterationScalar(benchmark::State& state) { BM_PicIterationScalarIn<Precision::kDouble>(state); }
// The same iteration with float rollouts (16 lanes per AVX-512 register; weights in double).
void BM_PicIterationFloat(benchmark::State& state) { BM_PicIterationIn<Precision::kFloat>(state); }
void BM_PicIterationFloatScalar(benchmark::State& state) { BM_PicIterationScalarIn<Precision::kFloat>(state); }
// The sampling strategies (pic/sampling_strategy.h) at their defaults, against BM_PicIteration's
// white noise: the same problem, K, H and threads.
void BM_PicIterationSmooth(benchmark::State& state) {
  BM_PicIterationIn<Precision::kDouble, SamplingStrategy::kSmooth>(state);
}
void BM_PicIterationKernel(benchmark::State& state) {
  BM_PicIterationIn<Precision::kDouble, SamplingStrategy::kKernel>(state);
}
void BM_PicIterationColored(benchmark::State& state) {
  BM_PicIterationIn<Precision::kDouble, SamplingStrategy::kColored>(state);
}
void BM_PicIterationKernelFloat(benchmark::State& state) {
  BM_PicIterationIn<Precision::kFloat, SamplingStrategy::kKernel>(state);
}

// The machine's ceiling for BM_PicIteration/threads:2: one independent 1-thread sampler per
// benchmark thread, nothing shared, items summed over threads. The 2-thread sampler's
// items_per_second over this one is its parallel efficiency; this one over the 1-thread figure is
// the best 2-thread/1-thread ratio the cores allow (on a host whose vCPUs differ in speed it is
// below 2).
void BM_PicIterationIndependent(benchmark::State& state) {
  const int samples = static_cast<int>(state.range(0));
  const int horizon = static_cast<int>(state.range(1));
  auto sampler = make_fast_sampler(benchmark_config(samples, horizon), 1);
  run_iterations(state, *sampler, benchmark_problem(), samples, horizon);
}

// The kernel's noise alone: the three normals per sample-step of one iteration's K samples,
// drawn per group of simd::kFloatLanes samples by the fast kernel's own code
// (noise::normals_group_rows: Philox4x32-10 and Box-Muller) and stored as floats to one group's
// rows (L1-resident, as a group's are in the kernel; the double kernel also widens them). Both
// precisions draw these normals. items_per_second = sample-steps per second, so the noise's share of an iteration is
// BM_PicIteration's items_per_second over this one's (one thread each).
void BM_NoiseDraw(benchmark::State& state) {
  const int samples = static_cast<int>(state.range(0));
  const int horizon = static_cast<int>(state.range(1));
  constexpr int kGroup = simd::kFloatLanes;
  std::vector<float> rows(static_cast<std::size_t>(3) * horizon * kGroup);
  benchmark::DoNotOptimize(rows.data());  // the rows escape, so their stores cannot be dropped
  std::uint64_t control_step = 0;
  for (auto _ : state) {
    const noise::Stream stream = noise::make_stream(NoiseKey{1, 0, control_step++});
    for (int first = 0; first < samples; first += kGroup) {
      simd::PackU32 index;
      for (int l = 0; l < kGroup; ++l) index[l] = static_cast<std::uint32_t>(first + l);
      noise::normals_group_rows<float, 3>(stream, index, horizon, rows.data());
      benchmark::ClobberMemory();  // every group's stores happen, as the kernel's do
    }
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * samples * horizon);
}

// An urban street: N spheres (radius 0.8 to 1.2 m) on a 2 m lattice filling two rows of
// building blocks (10 m long, 6 m cross streets) at 6 <= |y| <= 10, 0 <= z <= 12, slice by slice
// along x from x = -10; the UAV in the street at (0, 0, 4) with the aux UAVs' limits (3 m/s^2 per
// axis, 3 m/s), the goal 30 m ahead and a view target 5 m ahead, the occlusion term on.
PicProblem street_problem(int spheres) {
  PicProblem p;
  p.start.p = Vec3(0, 0, 4);
  p.start.v = Vec3(1, 0, 0);
  p.goal = Vec3(30, 0, 4);
  p.has_view_target = true;
  p.view_target.p = Vec3(5, 0, 4);
  p.view_target.v = Vec3(1, 0, 0);
  for (int slice = 0; static_cast<int>(p.obstacles.size()) < spheres; ++slice) {
    const double x = -10.0 + 16.0 * (slice / 5) + 2.0 * (slice % 5);
    for (int k = 0; k < 42 && static_cast<int>(p.obstacles.size()) < spheres; ++k) {
      const double z = 2.0 * (k / 6), y = (6.0 + 2.0 * (k % 3)) * (k % 6 < 3 ? 1 : -1);
      const double radius = 0.8 + 0.1 * ((7 * static_cast<int>(p.obstacles.size())) % 5);
      p.obstacles.push_back(Obstacle{Vec3(x, y, z), radius, Vec3::Zero()});
    }
  }
  return p;
}

UavModelParams street_model() {
  UavModelParams m;
  m.max_speed = 3.0;
  m.weights[UavCostTerms::kOcclusion] = 50.0;
  return m;
}

// One iteration (K 4096, H 50) on the street of N spheres; `cull` false tests every sphere at
// every step, for the gain.
void BM_PicIterationSpheresIn(benchmark::State& state, bool cull) {
  const int spheres = static_cast<int>(state.range(0));
  constexpr int kSamples = 4096, kHorizon = 50;
  DoubleIntegratorModel<> model(street_model());
  model.set_obstacle_culling(cull);
  auto sampler = make_fast_sampler(benchmark_config(kSamples, kHorizon), model, static_cast<int>(state.range(1)));
  const PicProblem problem = street_problem(spheres);
  run_iterations(state, *sampler, problem, kSamples, kHorizon);
  model.prepare(benchmark_config(kSamples, kHorizon), problem);
  double kept = 0;
  for (int t = 0; t < kHorizon; ++t) kept += model.obstacle_spheres(t) + model.occlusion_spheres(t);
  state.counters["kept_per_step"] = kept / (2.0 * kHorizon);  // spheres per term and step, mean
}
void BM_PicIterationSpheres(benchmark::State& state) { BM_PicIterationSpheresIn(state, true); }
void BM_PicIterationSpheresUnculled(benchmark::State& state) { BM_PicIterationSpheresIn(state, false); }

BENCHMARK(BM_PicIterationSpheres)
    ->ArgNames({"N", "threads"})
    ->ArgsProduct({{3, 32, 128, 512}, {2}})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PicIterationSpheresUnculled)
    ->ArgNames({"N", "threads"})
    ->ArgsProduct({{3, 32, 128, 512}, {2}})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

BENCHMARK(BM_PicIteration)
    ->ArgNames({"K", "H", "threads"})
    ->ArgsProduct({{256, 1024, 4096, 16384}, {20, 50}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

BENCHMARK(BM_PicIterationIndependent)
    ->ArgNames({"K", "H"})
    ->ArgsProduct({{4096}, {50}})
    ->Threads(2)
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

BENCHMARK(BM_PicIterationScalar)
    ->ArgNames({"K", "H"})
    ->ArgsProduct({{256, 1024, 4096, 16384}, {20, 50}})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

BENCHMARK(BM_PicIterationFloat)
    ->ArgNames({"K", "H", "threads"})
    ->ArgsProduct({{1024, 4096, 16384}, {50}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

BENCHMARK(BM_PicIterationSmooth)
    ->ArgNames({"K", "H", "threads"})
    ->ArgsProduct({{4096}, {50}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PicIterationKernel)
    ->ArgNames({"K", "H", "threads"})
    ->ArgsProduct({{4096}, {50}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PicIterationColored)
    ->ArgNames({"K", "H", "threads"})
    ->ArgsProduct({{4096}, {50}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PicIterationKernelFloat)
    ->ArgNames({"K", "H", "threads"})
    ->ArgsProduct({{4096}, {50}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

BENCHMARK(BM_NoiseDraw)
    ->ArgNames({"K", "H"})
    ->ArgsProduct({{4096}, {50}})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

BENCHMARK(BM_PicIterationFloatScalar)
    ->ArgNames({"K", "H"})
    ->ArgsProduct({{4096}, {50}})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace sightline::pic
