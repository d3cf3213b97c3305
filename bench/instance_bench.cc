// Drawing one random family's instance (jitter, generated trees, redraws until valid): what a
// run of a family pays before its first control step.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <string>
#include <vector>

#include "core/randomize.h"
#include "core/scenario.h"

namespace {

const std::vector<std::string>& families() {
  static const std::vector<std::string> names = {"s1_trees_random", "s5_figure_eight_random", "forest",
                                                 "forest[density=0.008]"};
  return names;
}

void BM_DrawInstance(benchmark::State& state) {
  const std::string& name = families()[static_cast<std::size_t>(state.range(0))];
  const sightline::Scenario family = sightline::load_scenario(name);
  std::uint64_t seed = 0;
  long long redraws = 0;
  for (auto _ : state) {
    int r = 0;
    benchmark::DoNotOptimize(sightline::draw_instance(family, ++seed, &r));
    redraws += r;
  }
  state.SetLabel(name);
  state.counters["redraws_per_instance"] = static_cast<double>(redraws) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_DrawInstance)->DenseRange(0, 3)->Unit(benchmark::kMicrosecond);

}  // namespace
