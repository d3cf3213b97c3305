// The sampling strategies (pic/sampling_strategy.h): each one's fast kernel against its scalar
// reference and across thread counts, in double and float32; what each one's noise is; and the
// configuration's checks of their keys.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "pic/benchmark_problem.h"
#include "pic/normal.h"
#include "pic/sampler.h"
#include "pic/sampling_strategy.h"
#include "sampler_equality.h"

namespace sightline::pic {
namespace {

using testing::rich_config;
using testing::rich_model;
using testing::rich_problem;

// The rich configuration with `strategy` and keys that make each strategy's part matter: a
// smoothness weight that is a visible share of the cost, a rate step that is not 1, few
// support points, a cutoff well below the step rate.
PicConfig strategy_config(SamplingStrategy strategy, int samples, int horizon, Precision precision) {
  PicConfig c = rich_config(samples, horizon);
  c.strategy = strategy;
  c.precision = precision;
  c.rate_dt_s = 0.5;
  c.smoothness_weight = 3.0;
  c.support_points = 4;
  c.kernel_width_steps = 3.0;
  c.cutoff_hz = 0.8;
  return c;
}

std::string name(SamplingStrategy s, Precision p) { return std::string(to_string(s)) + " " + to_string(p); }

TEST(Strategies, FastEqualsReferenceForEverySampleCountAndPrecision) {
  for (const SamplingStrategy s : kSamplingStrategies) {
    for (const Precision p : {Precision::kDouble, Precision::kFloat}) {
      for (const int k : {5, 203, 1000}) {
        SCOPED_TRACE(name(s, p) + " K " + std::to_string(k));
        const PicConfig c = strategy_config(s, k, 17, p);
        for (const int threads : {1, 2, 8}) {
          auto fast = make_fast_sampler(c, rich_model(), threads);
          auto ref = make_reference_sampler(c, rich_model());
          testing::expect_fast_equals_reference(*fast, *ref, rich_problem(), 4);
        }
      }
    }
  }
}

TEST(Strategies, FastEqualsReferenceWithTheAdaptiveTemperatureAndDrag) {
  for (const SamplingStrategy s : kSamplingStrategies) {
    for (const Precision p : {Precision::kDouble, Precision::kFloat}) {
      SCOPED_TRACE(name(s, p));
      PicConfig c = strategy_config(s, 700, 12, p);
      c.adaptive_ess_fraction = 0.1;
      auto fast = make_fast_sampler(c, rich_model(true), 2);
      auto ref = make_reference_sampler(c, rich_model(true));
      testing::expect_fast_equals_reference(*fast, *ref, rich_problem(), 4);
    }
  }
}

TEST(Strategies, BitwiseIdenticalForOneTwoAndEightThreads) {
  for (const SamplingStrategy s : kSamplingStrategies) {
    for (const Precision p : {Precision::kDouble, Precision::kFloat}) {
      SCOPED_TRACE(name(s, p));
      const PicConfig c = strategy_config(s, 1111, 13, p);
      std::vector<std::unique_ptr<Sampler>> samplers;
      for (const int threads : {1, 2, 8}) samplers.push_back(make_fast_sampler(c, rich_model(), threads));
      testing::expect_bitwise_identical(samplers, rich_problem(), 4);
    }
  }
}

// Each strategy samples differently: no two give the same costs.
TEST(Strategies, EachStrategyDrawsItsOwnSamples) {
  std::vector<std::vector<double>> costs;
  for (const SamplingStrategy s : kSamplingStrategies) {
    auto sampler = make_fast_sampler(strategy_config(s, 64, 17, Precision::kDouble), rich_model(), 1);
    sampler->iterate(rich_problem(), NoiseKey{1, 0, 0});
    costs.emplace_back(sampler->costs().begin(), sampler->costs().end());
  }
  for (std::size_t a = 0; a < costs.size(); ++a)
    for (std::size_t b = a + 1; b < costs.size(); ++b) EXPECT_NE(costs[a], costs[b]) << a << " vs " << b;
}

// Smooth with dt_r = 1 and no smoothness weight samples white's actions around a zero plan: the
// first iteration is white's bitwise (rate and plan both start at zero). The second differs: the
// rate carries the first update on.
TEST(Strategies, SmoothWithoutWeightStartsAsWhite) {
  PicConfig white = benchmark_config(203, 17);
  PicConfig smooth = white;
  smooth.strategy = SamplingStrategy::kSmooth;
  smooth.smoothness_weight = 0.0;
  smooth.rate_dt_s = 1.0;
  auto w = make_fast_sampler(white, 2);
  auto s = make_fast_sampler(smooth, 2);
  const PicProblem problem = benchmark_problem();
  w->iterate(problem, NoiseKey{3, 0, 0});
  s->iterate(problem, NoiseKey{3, 0, 0});
  for (std::size_t k = 0; k < w->costs().size(); ++k) ASSERT_EQ(w->costs()[k], s->costs()[k]) << k;
  for (int t = 0; t < white.horizon; ++t) ASSERT_EQ(w->nominal()[t], s->nominal()[t]) << t;
  ASSERT_EQ(s->rate().size(), static_cast<std::size_t>(white.horizon));
  EXPECT_EQ(s->rate()[0], s->nominal()[0]) << "the first rate update is the first plan update at dt_r = 1";
  EXPECT_TRUE(w->rate().empty());
  w->iterate(problem, NoiseKey{3, 0, 1});
  s->iterate(problem, NoiseKey{3, 0, 1});
  EXPECT_NE(w->nominal()[0], s->nominal()[0]);
}

// The smooth strategy's rate shifts as pytorch_mppi's SMPPI shifts it (its last step becomes 0),
// and setting the plan restarts it.
TEST(Strategies, SmoothRateShiftsAndRestarts) {
  PicConfig c = benchmark_config(64, 6);
  c.strategy = SamplingStrategy::kSmooth;
  auto s = make_reference_sampler(c);
  s->iterate(benchmark_problem(), NoiseKey{3, 0, 0});
  const std::vector<Vec3> rate = s->rate();
  s->shift();
  for (int t = 0; t + 1 < c.horizon; ++t) EXPECT_EQ(s->rate()[t], rate[t + 1]);
  EXPECT_EQ(s->rate().back(), Vec3::Zero());
  s->set_nominal(std::vector<Vec3>(6, Vec3::Ones()));
  for (const Vec3& r : s->rate()) EXPECT_EQ(r, Vec3::Zero());
}

// Kernel noise with a support point at every step interpolates nothing: W is the identity to
// rounding, so its costs are white's to float rounding of the normals.
TEST(Strategies, KernelWithASupportPointPerStepIsWhite) {
  PicConfig white = benchmark_config(203, 12);
  PicConfig kernel = white;
  kernel.strategy = SamplingStrategy::kKernel;
  kernel.support_points = 12;
  kernel.kernel_width_steps = 0.6;
  const StrategyTables tables = make_strategy_tables(kernel);
  for (int t = 0; t < 12; ++t)
    for (int j = 0; j < 12; ++j) EXPECT_NEAR(tables.interpolation[t * 12 + j], t == j ? 1.0 : 0.0, 1e-6);
  auto w = make_reference_sampler(white);
  auto k = make_reference_sampler(kernel);
  w->iterate(benchmark_problem(), NoiseKey{5, 0, 0});
  k->iterate(benchmark_problem(), NoiseKey{5, 0, 0});
  for (std::size_t i = 0; i < w->costs().size(); ++i) EXPECT_NEAR(w->costs()[i], k->costs()[i], 1e-5 * w->costs()[i]);
}

// The interpolation passes through the support points and its rows are pytorch_mppi's
// K(t, T) K(T, T)^-1, checked here at a point between two supports against the formula solved
// by hand for M = 2.
TEST(Strategies, KernelInterpolatesThroughItsSupportPoints) {
  PicConfig c = benchmark_config(8, 31);
  c.strategy = SamplingStrategy::kKernel;
  c.support_points = 4;  // at steps 0, 10, 20, 30
  c.kernel_width_steps = 6.0;
  const StrategyTables s = make_strategy_tables(c);
  ASSERT_EQ(s.draws, 4);
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(s.interpolation[(10 * j) * 4 + i], i == j ? 1.0 : 0.0, 1e-6);
  c.support_points = 2;  // at 0 and 30: W(t) = [k0 k1] [[1 g] [g 1]]^-1
  const StrategyTables two = make_strategy_tables(c);
  const auto k = [](double d) { return std::exp(-d * d / 72.0); };
  const double g = k(30), k0 = k(12), k1 = k(18);
  EXPECT_NEAR(two.interpolation[12 * 2 + 0], (k0 - g * k1) / (1 - g * g), 1e-6);
  EXPECT_NEAR(two.interpolation[12 * 2 + 1], (k1 - g * k0) / (1 - g * g), 1e-6);
}

// The kernel shapes by the mirrored tables (half the multiply-adds): the same z = W z as the
// plain interpolation to float rounding, for odd and even M and H.
TEST(Strategies, MirroredInterpolationIsWTimesZ) {
  for (const auto [m, h] : {std::pair{2, 3}, {5, 17}, {10, 50}, {7, 7}, {4, 30}}) {
    PicConfig c = benchmark_config(8, h);
    c.strategy = SamplingStrategy::kKernel;
    c.support_points = m;
    c.kernel_width_steps = 0.6 * (h - 1) / (m - 1) + 0.5;
    const StrategyTables s = make_strategy_tables(c);
    constexpr int D = 3;
    std::vector<float> z(static_cast<std::size_t>(D) * m), shaped(static_cast<std::size_t>(D) * h, NAN);
    for (std::size_t r = 0; r < z.size(); ++r) z[r] = std::sin(1.7f * static_cast<float>(r) + 0.3f) * 2.0f;
    shape_normals<float, D>(s, h, z.data(), [&](int r, float v) { shaped[r] = v; });
    for (int t = 0; t < h; ++t) {
      for (int i = 0; i < D; ++i) {
        double expected = 0;
        for (int j = 0; j < m; ++j) expected += double(s.interpolation[t * m + j]) * z[D * j + i];
        EXPECT_NEAR(shaped[D * t + i], expected, 2e-6) << "M " << m << " H " << h << " t " << t << " axis " << i;
      }
    }
  }
}

// Colored noise keeps unit variance at every step and has the AR(1) correlation alpha^lag.
TEST(Strategies, ColoredNoiseHasUnitVarianceAndTheFiltersCorrelation) {
  PicConfig c = benchmark_config(8, 24);
  c.strategy = SamplingStrategy::kColored;
  c.cutoff_hz = 0.5;
  const StrategyTables s = make_strategy_tables(c);
  const double alpha = std::exp(-2.0 * std::numbers::pi * 0.5 * c.dt);
  EXPECT_NEAR(s.alpha, alpha, 1e-7);
  const noise::Stream stream = noise::make_stream(NoiseKey{9, 0, 0});
  constexpr int kSamples = 20000, D = 3, H = 24;
  double sq[H] = {}, lag1 = 0, lag4 = 0;
  for (int k = 0; k < kSamples; ++k) {
    float drawn[D * H], shaped[D * H];
    for (int q = 0; q < H / 4; ++q) {
      float z[noise::kNormalsPerDrawOf<D>];
      noise::normals_step_quad<float, D>(stream, static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(q), z);
      std::copy(z, z + noise::kNormalsPerDrawOf<D>, drawn + noise::kNormalsPerDrawOf<D> * q);
    }
    shape_normals<float, D>(s, H, drawn, [&](int r, float v) { shaped[r] = v; });
    for (int t = 0; t < H; ++t) sq[t] += shaped[D * t] * shaped[D * t];
    lag1 += shaped[D * 10] * shaped[D * 11];
    lag4 += shaped[D * 10] * shaped[D * 14];
  }
  for (int t = 0; t < H; ++t) EXPECT_NEAR(sq[t] / kSamples, 1.0, 0.04) << "t " << t;
  EXPECT_NEAR(lag1 / kSamples, alpha, 0.03);
  EXPECT_NEAR(lag4 / kSamples, std::pow(alpha, 4), 0.03);
}

// A strategy's keys are checked when it is chosen, and only then.
TEST(Strategies, ConfigurationRefusesBadKeysOfTheChosenStrategy) {
  const auto error = [](auto change) {
    PicConfig c = benchmark_config(16, 20);
    change(c);
    try {
      c.validate();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  using S = SamplingStrategy;
  EXPECT_EQ(error([](PicConfig& c) { c.strategy = S::kKernel; c.support_points = 1; }),
            "pic config: support_points: must be in [2, 20] (the horizon 20, at most 256) (got 1)");
  EXPECT_EQ(error([](PicConfig& c) { c.strategy = S::kKernel; c.support_points = 21; }),
            "pic config: support_points: must be in [2, 20] (the horizon 20, at most 256) (got 21)");
  EXPECT_EQ(error([](PicConfig& c) { c.strategy = S::kKernel; c.kernel_width_steps = 0; }),
            "pic config: kernel_width_steps: must be in [0.01, 1000] (got 0)");
  // Beyond the range a width is refused as out of range, never as singular with the wrong remedy:
  // 2 w^2 overflows at 1e300 (an all-ones kernel) and underflows at 1e-300 (NaN on the diagonal).
  EXPECT_EQ(error([](PicConfig& c) { c.strategy = S::kKernel; c.kernel_width_steps = 1e300; }),
            "pic config: kernel_width_steps: must be in [0.01, 1000] (got 1e+300)");
  EXPECT_EQ(error([](PicConfig& c) { c.strategy = S::kKernel; c.kernel_width_steps = 1e-300; }),
            "pic config: kernel_width_steps: must be in [0.01, 1000] (got 1e-300)");
  // The narrowest width is well conditioned (the kernel is the identity); the widest is singular,
  // and said so with the remedy that applies.
  EXPECT_EQ(error([](PicConfig& c) { c.strategy = S::kKernel; c.kernel_width_steps = 0.01; }), "");
  const std::string widest = error([](PicConfig& c) { c.strategy = S::kKernel; c.kernel_width_steps = 1000; });
  EXPECT_NE(widest.find("is singular at width 1000 (reciprocal condition "), std::string::npos) << widest;
  EXPECT_NE(widest.find("); use a narrower width"), std::string::npos) << widest;
  EXPECT_NE(error([](PicConfig& c) { c.strategy = S::kKernel; c.kernel_width_steps = 200; }).find(
                "pic config: kernel_width_steps: the kernel matrix of 10 support points over 20 steps is singular at width 200"),
            std::string::npos);
  EXPECT_EQ(error([](PicConfig& c) { c.strategy = S::kColored; c.cutoff_hz = -1; }),
            "pic config: cutoff_hz: must be > 0 (got -1)");
  EXPECT_EQ(error([](PicConfig& c) { c.strategy = S::kSmooth; c.rate_dt_s = 0; }),
            "pic config: rate_dt_s: must be > 0 (got 0)");
  EXPECT_EQ(error([](PicConfig& c) { c.strategy = S::kSmooth; c.smoothness_weight = NAN; }),
            "pic config: smoothness_weight: must be finite (got nan)");
  // The default support points (10) exceed a horizon of 5, which white does not read.
  EXPECT_EQ(error([](PicConfig& c) { c.horizon = 5; c.cutoff_hz = -1; c.kernel_width_steps = -1; }), "");
}

}  // namespace
}  // namespace sightline::pic
