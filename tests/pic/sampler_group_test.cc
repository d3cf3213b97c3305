// iterate_together (pic/sampler_group.h): several samplers in one parallel region give bitwise
// what each gives on its own, for any thread count and any mix of precisions, temperatures and
// implementations; a sampler made for fewer threads than the arena is refused before any work.
#include <gtest/gtest.h>

#include <tbb/task_arena.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "core/error.h"
#include "pic/benchmark_problem.h"
#include "pic/sampler.h"
#include "pic/sampler_group.h"

namespace sightline::pic {
namespace {

struct Member {
  PicConfig config;
  PicProblem problem;
  bool reference = false;
  UavModelParams model = {};
};

std::vector<Member> members() {
  PicConfig fixed_float = benchmark_config(1000, 20);
  fixed_float.precision = Precision::kFloat;
  PicConfig adaptive_double = benchmark_config(777, 13);
  adaptive_double.adaptive_ess_fraction = 0.2;
  PicConfig adaptive_float = adaptive_double;
  adaptive_float.precision = Precision::kFloat;
  PicProblem moving = benchmark_problem();
  moving.goal_velocity = Vec3(0.3, -0.1, 0.05);
  moving.has_view_target = true;
  moving.view_target.p = Vec3(9, 9, 7);
  UavModelParams occlusion;
  occlusion.weights[UavCostTerms::kOcclusion] = 50.0;
  UavModelParams drag;
  drag.model = UavModel::kDoubleIntegratorDrag;
  drag.drag_per_m = 0.2;
  return {{fixed_float, benchmark_problem(), false},
          {adaptive_double, moving, false, occlusion},
          {fixed_float, moving, false, drag},
          {adaptive_float, benchmark_problem(), false},
          {benchmark_config(64, 9), benchmark_problem(), true}};
}

std::unique_ptr<Sampler> make(const Member& m, int threads) {
  return m.reference ? make_reference_sampler(m.config, m.model) : make_fast_sampler(m.config, m.model, threads);
}

TEST(SamplerGroup, TogetherEqualsAloneBitwiseForOneTwoAndEightThreads) {
  const std::vector<Member> ms = members();
  for (const int threads : {1, 2, 8}) {
    tbb::task_arena arena(threads);
    std::vector<std::unique_ptr<Sampler>> together, alone;
    std::vector<Sampler*> group;
    std::vector<PicProblem> problems;
    for (const Member& m : ms) {
      together.push_back(make(m, threads));
      alone.push_back(make(m, threads));
      group.push_back(together.back().get());
      problems.push_back(m.problem);
    }
    for (int it = 0; it < 3; ++it) {
      std::vector<NoiseKey> keys;
      for (std::size_t i = 0; i < ms.size(); ++i) keys.push_back({11, static_cast<std::uint32_t>(i), std::uint64_t(it)});
      const std::vector<IterationStats> stats = iterate_together<PicProblem>(group, problems, keys, arena);
      for (std::size_t i = 0; i < ms.size(); ++i) {
        const IterationStats s = alone[i]->iterate(problems[i], keys[i]);
        EXPECT_EQ(stats[i].min_cost, s.min_cost) << "member " << i << " threads " << threads;
        EXPECT_EQ(stats[i].effective_sample_size, s.effective_sample_size);
        EXPECT_EQ(stats[i].weight_entropy, s.weight_entropy);
        EXPECT_EQ(stats[i].lambda, s.lambda);
        const auto ct = together[i]->costs(), ca = alone[i]->costs();
        const auto wt = together[i]->weights(), wa = alone[i]->weights();
        ASSERT_EQ(ct.size(), ca.size());
        for (std::size_t k = 0; k < ca.size(); ++k) {
          ASSERT_EQ(ct[k], ca[k]) << "member " << i << " k " << k;
          ASSERT_EQ(wt[k], wa[k]) << "member " << i << " k " << k;
        }
        for (std::size_t t = 0; t < alone[i]->nominal().size(); ++t)
          for (int a = 0; a < 3; ++a) ASSERT_EQ(together[i]->nominal()[t][a], alone[i]->nominal()[t][a]);
        together[i]->shift();
        alone[i]->shift();
      }
    }
    EXPECT_GT(together[1]->nominal()[0].norm(), 0.0);  // the plans moved
  }
}

TEST(SamplerGroup, ASamplerForFewerThreadsThanTheArenaIsRefusedBeforeAnyWork) {
  tbb::task_arena arena(2);
  auto wide = make_fast_sampler(benchmark_config(256, 10), 2);
  auto narrow = make_fast_sampler(benchmark_config(256, 10), 1);
  std::vector<Sampler*> group = {wide.get(), narrow.get()};
  const std::vector<PicProblem> problems(2, benchmark_problem());
  const std::vector<NoiseKey> keys = {{1, 0, 0}, {1, 1, 0}};
  EXPECT_THROW(iterate_together<PicProblem>(group, problems, keys, arena), InvariantError);
  EXPECT_EQ(wide->nominal()[0], Vec3::Zero());  // nothing ran
  EXPECT_EQ(wide->costs()[0], 0.0);
}

}  // namespace
}  // namespace sightline::pic
