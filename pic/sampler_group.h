// Several samplers' iterations in one parallel region: every pass's tasks of all samplers form
// one parallel loop, and the serial work between passes (the adaptive temperature) and after the
// last one (the update) runs for the samplers side by side. A closed-loop step plans all its UAVs
// this way, so no core waits for one UAV's sampler while another's blocks are left. Each
// sampler's results equal its own iterate() bitwise, for any thread count (its tasks are
// independent and its sums run in a fixed order).
#pragma once

#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <cstddef>
#include <span>
#include <type_traits>
#include <vector>

#include "core/error.h"
#include "pic/sampler.h"

namespace sightline::pic {

/// One iteration of samplers[i] on problems[i] with keys[i], in `arena`. Every sampler must allow
/// the arena's threads (max_threads(): a fast sampler keeps scratch per thread of the count it
/// was made for); otherwise InvariantError before any work.
template <class Problem, int D = 3>  // named, not deduced: a vector of samplers converts to the span
std::vector<IterationStats> iterate_together(std::span<std::type_identity_t<BasicSampler<Problem, D>>* const> samplers,
                                             std::span<const Problem> problems, std::span<const NoiseKey> keys,
                                             tbb::task_arena& arena) {
  const std::size_t n = samplers.size();
  SIGHTLINE_CHECK(problems.size() == n && keys.size() == n, "iterate_together: ", n, " samplers but ",
                  problems.size(), " problems and ", keys.size(), " keys");
  for (std::size_t i = 0; i < n; ++i) {
    SIGHTLINE_ASSERT(arena.max_concurrency() <= samplers[i]->max_threads(), "sampler ", i, " allows ",
                     samplers[i]->max_threads(), " threads, the arena has ", arena.max_concurrency());
  }
  std::vector<int> tasks(n);
  for (std::size_t i = 0; i < n; ++i) tasks[i] = samplers[i]->begin_iteration(problems[i], keys[i]);
  std::vector<int> first(n + 1);  // the pass's flat task range of sampler i: [first[i], first[i + 1])
  std::vector<IterationStats> stats(n);
  arena.execute([&] {
    for (int pass = 0;; ++pass) {
      first[0] = 0;
      for (std::size_t i = 0; i < n; ++i) first[i + 1] = first[i] + tasks[i];
      if (first[n] == 0) break;
      tbb::parallel_for(
          tbb::blocked_range<int>(0, first[n], 1),
          [&](const tbb::blocked_range<int>& r) {
            std::size_t i = 0;
            for (int t = r.begin(); t != r.end(); ++t) {
              while (t >= first[i + 1]) ++i;
              samplers[i]->run_task(pass, t - first[i]);
            }
          },
          tbb::simple_partitioner());
      tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
        tasks[i] = tasks[i] > 0 ? samplers[i]->end_pass(pass) : 0;
      });
    }
    tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) { stats[i] = samplers[i]->end_iteration(); });
  });
  return stats;
}

}  // namespace sightline::pic
