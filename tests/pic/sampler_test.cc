// The MPPI samplers: fast kernel against the scalar reference, bitwise reproducibility across
// thread counts, weights and temperature, and closed-loop behaviour on the double integrator.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <vector>

#include "pic/benchmark_problem.h"
#include "pic/sampler.h"
#include "sampler_equality.h"

namespace sightline::pic {
namespace {

// |a - b| <= tol * max(|a|, |b|, 1): relative for quantities of size >= 1 (costs, ESS), and
// 1e-12 m/s^2 absolute for controls, whose scale is max_accel.
using testing::expect_close;

using testing::rich_config;
using testing::rich_model;
using testing::rich_problem;

// Iterates both samplers side by side (tests/pic/sampler_equality.h) and compares everything.
void compare_fast_to_reference(const PicConfig& config, const UavModelParams& model, const PicProblem& problem,
                               int threads) {
  auto fast = make_fast_sampler(config, model, threads);
  auto ref = make_reference_sampler(config, model);
  testing::expect_fast_equals_reference(*fast, *ref, problem, 6);
}

TEST(FastSampler, EqualsReferenceOnTheBenchmarkProblem) {
  compare_fast_to_reference(benchmark_config(1000, 20), UavModelParams{}, benchmark_problem(), 2);
}

TEST(FastSampler, EqualsReferenceWithEveryCostTerm) {
  compare_fast_to_reference(rich_config(203, 17), rich_model(), rich_problem(), 2);
}

TEST(FastSampler, EqualsReferenceWithTheDragModel) {
  compare_fast_to_reference(rich_config(203, 17), rich_model(true), rich_problem(), 2);
}

TEST(FastSampler, EqualsReferenceWithFewSamplesAndAdaptiveTemperature) {
  PicConfig c = rich_config(5, 9);
  compare_fast_to_reference(c, rich_model(), rich_problem(), 1);
  c = rich_config(700, 12);
  c.adaptive_ess_fraction = 0.1;
  compare_fast_to_reference(c, rich_model(), rich_problem(), 2);
}

TEST(FastSampler, BitwiseIdenticalForOneTwoAndEightThreads) {
  const struct {
    PicConfig config;
    UavModelParams model;
    PicProblem problem;
  } cases[] = {{benchmark_config(4096, 20), UavModelParams{}, benchmark_problem()},
               {rich_config(1111, 13), rich_model(), rich_problem()},
               {rich_config(1111, 13), rich_model(true), rich_problem()}};
  for (const auto& c : cases) {
    std::vector<std::unique_ptr<Sampler>> samplers;
    for (int threads : {1, 2, 8}) samplers.push_back(make_fast_sampler(c.config, c.model, threads));
    testing::expect_bitwise_identical(samplers, c.problem, 4);
  }
}

TEST(Sampler, SameKeySameResultOtherKeyOtherResult) {
  const PicConfig config = benchmark_config(256, 20);
  auto a = make_fast_sampler(config, 2);
  auto b = make_fast_sampler(config, 2);
  auto c = make_fast_sampler(config, 2);
  a->iterate(benchmark_problem(), NoiseKey{1, 0, 0});
  b->iterate(benchmark_problem(), NoiseKey{1, 0, 0});
  c->iterate(benchmark_problem(), NoiseKey{1, 1, 0});
  EXPECT_EQ(a->nominal()[3][0], b->nominal()[3][0]);
  EXPECT_NE(a->nominal()[3][0], c->nominal()[3][0]);
}

TEST(Sampler, WeightsAreTheSoftmaxOfTheCosts) {
  PicConfig config = rich_config(500, 15);
  for (int impl = 0; impl < 2; ++impl) {
    auto s = impl == 0 ? make_reference_sampler(config, rich_model()) : make_fast_sampler(config, rich_model(), 2);
    const IterationStats st = s->iterate(rich_problem(), NoiseKey{3, 0, 0});
    const auto costs = s->costs();
    const auto w = s->weights();
    ASSERT_EQ(w.size(), 500u);
    const double min_cost = *std::min_element(costs.begin(), costs.end());
    EXPECT_EQ(st.min_cost, min_cost);
    double z = 0, mean = 0;
    for (double c : costs) {
      z += std::exp(-(c - min_cost) / config.lambda);
      mean += c / 500.0;
    }
    double sum_w = 0, sum_w2 = 0, entropy = 0;
    for (std::size_t k = 0; k < w.size(); ++k) {
      const double expected = std::exp(-(costs[k] - min_cost) / config.lambda) / z;
      EXPECT_NEAR(w[k], expected, 1e-13 * std::max(expected, 1e-300) + 1e-300);
      sum_w += w[k];
      sum_w2 += w[k] * w[k];
      if (w[k] > 0) entropy -= w[k] * std::log(w[k]);
    }
    EXPECT_NEAR(sum_w, 1.0, 1e-13);
    expect_close(st.effective_sample_size, 1.0 / sum_w2, 1e-12, "ess");
    expect_close(st.weight_entropy, entropy, 1e-12, "entropy");
    expect_close(st.mean_cost, mean, 1e-12, "mean");
    EXPECT_GT(st.effective_sample_size, 1.0);
    EXPECT_LT(st.effective_sample_size, 500.0);
  }
}

TEST(Sampler, EqualCostsGiveUniformWeightsAndFullEss) {
  PicConfig config = benchmark_config(300, 10);
  UavModelParams model;
  model.weights = CostWeights::zero();  // every rollout costs 0 (zero nominal: no IS term)
  for (int impl = 0; impl < 2; ++impl) {
    auto s = impl == 0 ? make_reference_sampler(config, model) : make_fast_sampler(config, model, 2);
    const IterationStats st = s->iterate(benchmark_problem(), NoiseKey{});
    EXPECT_EQ(st.effective_sample_size, 300.0);
    EXPECT_NEAR(st.weight_entropy, std::log(300.0), 1e-13);
    EXPECT_EQ(st.min_cost, 0.0);
    for (double w : s->weights()) EXPECT_EQ(w, 1.0 / 300.0);
  }
}

TEST(Sampler, HugeCostsKeepWeightsFinite) {
  PicConfig config = benchmark_config(300, 10);
  UavModelParams model;
  model.weights[UavCostTerms::kGoal] = 1e290;
  model.weights[UavCostTerms::kObstacle] = 1e300;
  for (int impl = 0; impl < 2; ++impl) {
    auto s = impl == 0 ? make_reference_sampler(config, model) : make_fast_sampler(config, model, 2);
    const IterationStats st = s->iterate(benchmark_problem(), NoiseKey{5, 0, 0});
    EXPECT_TRUE(std::isfinite(st.min_cost));
    EXPECT_EQ(st.effective_sample_size, 1.0);  // the gaps are astronomically larger than lambda
    EXPECT_EQ(st.weight_entropy, 0.0);
    double sum = 0;
    for (double w : s->weights()) {
      EXPECT_TRUE(std::isfinite(w));
      sum += w;
    }
    EXPECT_EQ(sum, 1.0);
    for (const Vec3& u : s->nominal()) EXPECT_TRUE(u.allFinite());
  }
}

TEST(Sampler, AdaptiveTemperatureReachesTheEssTarget) {
  for (double fraction : {0.05, 0.2, 0.5}) {
    PicConfig config = benchmark_config(2000, 30);
    config.adaptive_ess_fraction = fraction;
    auto s = make_fast_sampler(config, 2);
    for (int it = 0; it < 3; ++it) {
      const IterationStats st = s->iterate(benchmark_problem(), NoiseKey{11, 0, static_cast<std::uint64_t>(it)});
      EXPECT_NEAR(st.effective_sample_size / (fraction * 2000), 1.0, 0.01) << "fraction " << fraction;
      EXPECT_NE(st.lambda, config.lambda);
    }
  }
}

// The double integrator the sampler plans for, stepped with the applied control.
UavState step(const UavState& s, const Vec3& u, double dt, double max_accel) {
  UavState n;
  const Vec3 uc = u.cwiseMax(-max_accel).cwiseMin(max_accel);
  n.v = s.v + uc * dt;
  n.p = s.p + n.v * dt;
  return n;
}

struct ClosedLoopResult {
  double final_distance_m = 0;
  double final_speed = 0;
  double min_clearance_m = 1e9;  // to the obstacle surfaces, not inflated
  double min_distance_to_probe_m = 1e9;
};

ClosedLoopResult closed_loop(PicProblem problem, const PicConfig& config, int steps,
                             const Vec3& probe = Vec3::Zero()) {
  auto sampler = make_fast_sampler(config, 2);
  ClosedLoopResult r;
  for (int k = 0; k < steps; ++k) {
    sampler->iterate(problem, NoiseKey{2024, 0, static_cast<std::uint64_t>(k)});
    problem.start = step(problem.start, sampler->first_control(), config.dt, config.max_accel);
    sampler->shift();
    for (const Obstacle& o : problem.obstacles) {
      r.min_clearance_m = std::min(r.min_clearance_m, (problem.start.p - o.center).norm() - o.radius);
    }
    r.min_distance_to_probe_m = std::min(r.min_distance_to_probe_m, (problem.start.p - probe).norm());
  }
  r.final_distance_m = (problem.start.p - problem.goal).norm();
  r.final_speed = problem.start.v.norm();
  return r;
}

// The benchmark's lambda = 1 leaves ESS ~ 1 (the best sample wins), which dithers ~0.3 m around
// the goal; the closed loop uses the adaptive temperature at 10% of K.
PicConfig closed_loop_config() {
  PicConfig config = benchmark_config(1024, 30);
  config.adaptive_ess_fraction = 0.1;
  return config;
}

TEST(ClosedLoop, ReachesTheGoalFromTheBenchmarkStart) {
  const PicConfig config = closed_loop_config();
  const ClosedLoopResult r = closed_loop(benchmark_problem(), config, 300);
  EXPECT_LT(r.final_distance_m, 0.15);
  EXPECT_LT(r.final_speed, 0.2);
  EXPECT_GT(r.min_clearance_m, UavModelParams{}.obstacle_margin_m);  // never inside an inflated obstacle
}

TEST(ClosedLoop, GoesAroundAnObstacleOnTheStraightLine) {
  PicProblem problem = benchmark_problem();
  const Vec3 middle = 0.5 * (problem.start.p + problem.goal);
  const double radius = 2.0;
  const PicConfig config = closed_loop_config();
  // Without obstacles the UAV flies (nearly) straight, right through where the obstacle will be.
  problem.obstacles.clear();
  const ClosedLoopResult free = closed_loop(problem, config, 300, middle);
  EXPECT_LT(free.min_distance_to_probe_m, 0.5 * radius);
  problem.obstacles = {Obstacle{middle, radius, Vec3::Zero()}};
  const ClosedLoopResult r = closed_loop(problem, config, 300, middle);
  EXPECT_GT(r.min_clearance_m, 0.0);  // never inside the obstacle
  EXPECT_GT(r.min_distance_to_probe_m, radius + 0.5 * UavModelParams{}.obstacle_margin_m);
  EXPECT_LT(r.final_distance_m, 0.15);
}

}  // namespace
}  // namespace sightline::pic

namespace sightline::pic {
namespace {

// Galilean invariance: the double integrator looks the same from a frame moving with the goal,
// so a goal moving at gv with the UAV starting at v0 costs exactly what a still goal costs with
// the UAV starting at v0 - gv (the velocity term is |v - gv|^2, the goal term follows g + gv t).
TEST(Samplers, MovingGoalEqualsStillGoalInTheGoalFrame) {
  PicConfig config = benchmark_config(40, 12);
  UavModelParams model;
  model.weights[UavCostTerms::kTerminal] = 3.0;
  PicProblem moving = benchmark_problem();
  moving.obstacles.clear();  // obstacles would move relative to the goal frame
  moving.start.v = Vec3(0.2, -0.4, 0.1);
  moving.goal_velocity = Vec3(0.7, 0.3, -0.2);
  PicProblem still = moving;
  still.goal_velocity = Vec3::Zero();
  still.start.v = moving.start.v - moving.goal_velocity;
  for (int threads : {0, 2}) {  // 0: the reference
    auto a = threads ? make_fast_sampler(config, model, threads) : make_reference_sampler(config, model);
    auto b = threads ? make_fast_sampler(config, model, threads) : make_reference_sampler(config, model);
    a->iterate(moving, NoiseKey{5, 1, 9});
    b->iterate(still, NoiseKey{5, 1, 9});
    ASSERT_EQ(a->costs().size(), 40u);
    for (std::size_t k = 0; k < 40; ++k)
      EXPECT_NEAR(a->costs()[k], b->costs()[k], 1e-9 * std::abs(b->costs()[k])) << "sample " << k;
    // And the moving goal matters: without the shift of frame the costs differ.
    auto c = threads ? make_fast_sampler(config, model, threads) : make_reference_sampler(config, model);
    PicProblem ignored = moving;
    ignored.goal_velocity = Vec3::Zero();
    c->iterate(ignored, NoiseKey{5, 1, 9});
    EXPECT_GT(std::abs(c->costs()[0] - a->costs()[0]), 1.0);
  }
}

}  // namespace
}  // namespace sightline::pic
