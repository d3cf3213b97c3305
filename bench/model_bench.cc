// One MPPI iteration of the second rollout model (pic/drag_box_model.h: quadratic drag in a box
// world), fast kernel and scalar reference, on a fixed problem. Beside BM_PicIteration it shows
// what the kernel costs for a model with a square root per step and box tests instead of
// spheres. items_per_second = sample-steps per second.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <memory>

#include "iterations.h"
#include "pic/benchmark_problem.h"
#include "pic/drag_box_model.h"
#include "pic/model_fast_sampler.h"
#include "pic/model_reference_sampler.h"

namespace sightline::pic {
namespace {

// A room 20 x 20 x 10 m with two box obstacles between the start at rest and the goal.
BoxWorldProblem drag_box_benchmark_problem() {
  BoxWorldProblem p;
  p.start.p = Vec3(2, 2, 4);
  p.start.v = Vec3::Zero();
  p.goal = Vec3(18, 18, 8);
  p.room = AxisBox{Vec3(0, 0, 0), Vec3(20, 20, 10)};
  p.obstacles = {AxisBox{Vec3(7, 6, 0), Vec3(9, 11, 8)}, AxisBox{Vec3(12, 12, 4), Vec3(15, 16, 9)}};
  return p;
}

void BM_DragBoxIteration(benchmark::State& state) {
  const int samples = static_cast<int>(state.range(0));
  const int horizon = static_cast<int>(state.range(1));
  auto sampler = make_fast_sampler(benchmark_config(samples, horizon), DragBoxModel(), static_cast<int>(state.range(2)));
  run_iterations(state, *sampler, drag_box_benchmark_problem(), samples, horizon);
}

void BM_DragBoxIterationScalar(benchmark::State& state) {
  const int samples = static_cast<int>(state.range(0));
  const int horizon = static_cast<int>(state.range(1));
  auto sampler = make_reference_sampler(benchmark_config(samples, horizon), DragBoxModel());
  run_iterations(state, *sampler, drag_box_benchmark_problem(), samples, horizon);
}

BENCHMARK(BM_DragBoxIteration)
    ->ArgNames({"K", "H", "threads"})
    ->ArgsProduct({{4096}, {50}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

BENCHMARK(BM_DragBoxIterationScalar)
    ->ArgNames({"K", "H"})
    ->Args({4096, 50})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace sightline::pic
