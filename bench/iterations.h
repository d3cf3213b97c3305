// The timed loop every sampler benchmark shares: one iteration and a shift per benchmark
// iteration on a fixed problem, counted in sample-steps.
#pragma once

#include <benchmark/benchmark.h>

#include <cstdint>

#include "pic/sampler.h"

namespace sightline::pic {

template <class Problem, int D>
void run_iterations(benchmark::State& state, BasicSampler<Problem, D>& sampler, const Problem& problem, int samples,
                    int horizon) {
  std::uint64_t control_step = 0;
  for (auto _ : state) {
    const IterationStats stats = sampler.iterate(problem, NoiseKey{1, 0, control_step++});
    benchmark::DoNotOptimize(stats);
    sampler.shift();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * samples * horizon);
}

}  // namespace sightline::pic
