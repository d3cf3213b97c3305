// Single-precision rollouts: the float kernel against the float reference (bitwise costs),
// bitwise determinism across thread counts, and how far the float plan is from the double plan on
// the benchmark problem (both precisions draw the same normals).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <vector>

#include "core/error.h"
#include "pic/benchmark_problem.h"
#include "pic/drag_box_model.h"
#include "pic/model_fast_sampler.h"
#include "pic/model_reference_sampler.h"
#include "pic/normal.h"
#include "pic/sampler.h"
#include "sampler_equality.h"

namespace sightline::pic {
namespace {

PicConfig float_config(PicConfig c) {
  c.precision = Precision::kFloat;
  return c;
}

// Both samplers iterate from the same nominal every time (the reference's, handed to the fast
// one), so every iteration's costs must be bitwise equal; the weights, statistics and update are
// double sums in different orders and agree to rounding.
template <class Problem, int D>
void expect_float_fast_equals_reference(BasicSampler<Problem, D>& fast, BasicSampler<Problem, D>& ref,
                                        const Problem& problem, int iterations) {
  for (int it = 0; it < iterations; ++it) {
    const NoiseKey key{321, 2, static_cast<std::uint64_t>(it)};
    fast.set_nominal(ref.nominal());
    const IterationStats fs = fast.iterate(problem, key);
    const IterationStats rs = ref.iterate(problem, key);
    testing::expect_close(fs.min_cost, rs.min_cost, 1e-12, "min_cost");
    testing::expect_close(fs.effective_sample_size, rs.effective_sample_size, 1e-12, "ess");
    testing::expect_close(fs.lambda, rs.lambda, 1e-12, "lambda");
    ASSERT_EQ(fast.costs().size(), ref.costs().size());
    for (std::size_t k = 0; k < ref.costs().size(); ++k) {
      ASSERT_EQ(fast.costs()[k], ref.costs()[k]) << "iteration " << it << " k=" << k;
      testing::expect_close(fast.weights()[k], ref.weights()[k], 1e-12, "weight");
    }
    for (std::size_t t = 0; t < ref.nominal().size(); ++t) {
      for (int i = 0; i < D; ++i) testing::expect_close(fast.nominal()[t][i], ref.nominal()[t][i], 1e-12, "nominal");
    }
    fast.shift();
    ref.shift();
  }
  double moved = 0;
  for (const auto& u : ref.nominal()) moved += u.norm();
  EXPECT_GT(moved, 0.1);
}

PicConfig every_term_config(int samples, int horizon) { return float_config(testing::rich_config(samples, horizon)); }
using testing::rich_model;

TEST(FloatSampler, EqualsFloatReferenceOnTheBenchmarkProblem) {
  const PicConfig c = float_config(benchmark_config(1000, 20));
  auto fast = make_fast_sampler(c, 2);
  auto ref = make_reference_sampler(c);
  expect_float_fast_equals_reference(*fast, *ref, benchmark_problem(), 5);
}

TEST(FloatSampler, EqualsFloatReferenceWithEveryCostTermFewSamplesAndAdaptiveTemperature) {
  for (const int samples : {203, 5}) {
    const PicConfig c = every_term_config(samples, 17);
    for (const bool drag : {false, true}) {
      auto fast = make_fast_sampler(c, rich_model(drag), 2);
      auto ref = make_reference_sampler(c, rich_model(drag));
      expect_float_fast_equals_reference(*fast, *ref, testing::rich_problem(), 5);
    }
  }
  PicConfig adaptive = every_term_config(700, 12);
  adaptive.adaptive_ess_fraction = 0.1;
  auto fast = make_fast_sampler(adaptive, rich_model(), 2);
  auto ref = make_reference_sampler(adaptive, rich_model());
  expect_float_fast_equals_reference(*fast, *ref, testing::rich_problem(), 5);
}

TEST(FloatSampler, BitwiseIdenticalForOneTwoAndEightThreads) {
  const struct {
    PicConfig config;
    UavModelParams model;
    PicProblem problem;
  } cases[] = {{float_config(benchmark_config(4096, 20)), UavModelParams{}, benchmark_problem()},
               {every_term_config(1111, 13), rich_model(), testing::rich_problem()},
               {every_term_config(1111, 13), rich_model(true), testing::rich_problem()}};
  for (const auto& c : cases) {
    std::vector<std::unique_ptr<Sampler>> samplers;
    for (int threads : {1, 2, 8}) samplers.push_back(make_fast_sampler(c.config, c.model, threads));
    testing::expect_bitwise_identical(samplers, c.problem, 4);
  }
}

TEST(FloatSampler, DragBoxModelInFloatEqualsItsReference) {
  PicConfig c = float_config(benchmark_config(515, 16));
  c.dt = 0.05;
  BoxWorldProblem problem;
  problem.start.p = Vec3(0.5, 0.5, 0.5);
  problem.goal = Vec3(4, 3, 1.5);
  problem.room = AxisBox{Vec3(0, 0, 0), Vec3(5, 4, 2)};
  problem.obstacles = {AxisBox{Vec3(1.5, 1, 0), Vec3(2.5, 2, 2)}};
  auto fast = make_fast_sampler(c, DragBoxModel<float>(), 2);
  auto ref = make_reference_sampler(c, DragBoxModel<float>());
  expect_float_fast_equals_reference(*fast, *ref, problem, 4);
}

TEST(FloatSampler, AModelOfOnePrecisionRefusesAConfigurationOfTheOther) {
  const PicConfig c = float_config(benchmark_config(64, 8));
  try {
    make_fast_sampler(c, DragBoxModel<double>(), 1);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "pic sampler: precision: the model rolls out in double but the configuration asks for float");
  }
}

// The float and double plans of the benchmark problem (K 4096, H 50) over 30 iterations with the
// same keys: the largest and RMS difference of the nominal controls, m/s^2. With `synced` the
// float sampler starts every iteration from the double's nominal (one iteration's difference);
// otherwise both run on their own (iterate, shift).
struct PlanGap {
  double max = 0, rms = 0;
};
PlanGap float_double_gap(const PicConfig& d, bool synced) {
  auto fd = make_fast_sampler(d, 2);
  auto ff = make_fast_sampler(float_config(d), 2);
  double sum_sq = 0;
  int n = 0;
  PlanGap gap;
  for (int it = 0; it < 30; ++it) {
    const NoiseKey key{5, 0, static_cast<std::uint64_t>(it)};
    if (synced) ff->set_nominal(fd->nominal());
    fd->iterate(benchmark_problem(), key);
    ff->iterate(benchmark_problem(), key);
    for (int t = 0; t < d.horizon; ++t) {
      for (int i = 0; i < 3; ++i) {
        const double diff = std::abs(fd->nominal()[t][i] - ff->nominal()[t][i]);
        gap.max = std::max(gap.max, diff);
        sum_sq += diff * diff;
        ++n;
      }
    }
    fd->shift();
    ff->shift();
  }
  gap.rms = std::sqrt(sum_sq / n);
  return gap;
}

// One float iteration from the double's nominal, at the benchmark's fixed temperature. The bounds
// are about five times what this test measured: largest control difference 0.0028 m/s^2 (of the
// 3 m/s^2 box), RMS 1.9e-4. At this temperature a few samples carry the weight, so rounding that
// reorders two of them moves the update most.
TEST(FloatSampler, OneIterationStaysCloseToTheDoubleOne) {
  const PlanGap gap = float_double_gap(benchmark_config(4096, 50), true);
  std::printf("float vs double, one iteration from the same nominal: max %.4g, rms %.4g m/s^2\n", gap.max, gap.rms);
  // Both draw the same normals, so only the rollouts' rounding differs (measured 2.5e-7, 4.6e-8).
  EXPECT_LT(gap.max, 2.5e-6);
  EXPECT_LT(gap.rms, 5e-7);
  EXPECT_GT(gap.max, 0.0);  // the two precisions are really different computations
}

// Left to run on their own with the closed loop's adaptive temperature, the float and double
// plans stay together: measured largest difference 1.5e-6 m/s^2 after 30 iterations, RMS 3.7e-7;
// the bounds are about seven times that.
TEST(FloatSampler, PlanStaysCloseToTheDoublePlan) {
  PicConfig d = benchmark_config(4096, 50);
  d.adaptive_ess_fraction = 0.3;
  const PlanGap gap = float_double_gap(d, false);
  std::printf("float vs double, 30 iterations apart: max %.4g, rms %.4g m/s^2\n", gap.max, gap.rms);
  EXPECT_LT(gap.max, 1e-5);
  EXPECT_LT(gap.rms, 3e-6);
  EXPECT_GT(gap.max, 0.0);
}

}  // namespace
}  // namespace sightline::pic
