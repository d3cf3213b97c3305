// One closed-loop control step for all UAVs (main + two aux): PIC for every UAV, THC, dynamics.
// items_per_second counts sample-steps of all UAVs; realtime_factor is simulated s per wall s.
#include <benchmark/benchmark.h>

#include "core/scenario.h"
#include "experiments/loop/simulation.h"

namespace {

void control_steps(benchmark::State& state, sightline::pic::Precision precision) {
  const sightline::Scenario scenario = sightline::load_scenario("s1_trees");
  sightline::RunConfig config;
  config.pic.precision = precision;
  config.pic.samples = static_cast<int>(state.range(0));
  config.pic.horizon = static_cast<int>(state.range(1));
  const int threads = static_cast<int>(state.range(2));
  auto loop = std::make_unique<sightline::ClosedLoop>(scenario, sightline::parse_builtin_variant("full"), 1, threads, config);
  for (auto _ : state) {
    if (loop->current_step() >= scenario.steps) {  // restart outside the timed region
      state.PauseTiming();
      loop = std::make_unique<sightline::ClosedLoop>(scenario, sightline::parse_builtin_variant("full"), 1, threads, config);
      state.ResumeTiming();
    }
    loop->step();
  }
  const double uavs = static_cast<double>(scenario.aux.size() + 1);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * uavs * config.pic.samples * config.pic.horizon));
  state.counters["realtime_factor"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * scenario.dt, benchmark::Counter::kIsRate);
}
void BM_ControlStep(benchmark::State& state) { control_steps(state, sightline::pic::Precision::kDouble); }
// The same step with float32 rollouts (docs/performance.md, "Float32 rollouts").
void BM_ControlStepFloat(benchmark::State& state) { control_steps(state, sightline::pic::Precision::kFloat); }

BENCHMARK(BM_ControlStep)
    ->ArgNames({"K", "H", "threads"})
    ->Args({2048, 40, 1})
    ->Args({2048, 40, 2})
    ->Args({1024, 30, 1})
    ->Args({1024, 30, 2})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ControlStepFloat)
    ->ArgNames({"K", "H", "threads"})
    ->Args({2048, 40, 1})
    ->Args({2048, 40, 2})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
