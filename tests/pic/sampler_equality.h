// Checks shared by the sampler tests of any rollout model: the fast kernel against the scalar
// reference, and bitwise equality across thread counts; and the UAV model's problem and
// configuration that switch every cost term on.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "pic/benchmark_problem.h"
#include "pic/sampler.h"

namespace sightline::pic::testing {

// A problem that switches every cost term on: moving obstacles, an occlusion target, a
// moving goal.
inline PicProblem rich_problem() {
  PicProblem p = benchmark_problem();
  p.start.v = Vec3(0.5, -0.2, 0.1);
  p.goal_velocity = Vec3(0.3, -0.1, 0.05);
  p.obstacles.push_back(Obstacle{Vec3(5, 4, 4.5), 1.0, Vec3(-0.3, 0.2, 0.0)});
  p.has_view_target = true;
  p.view_target.p = Vec3(9, 9, 7);
  p.view_target.v = Vec3(0.4, 0.3, 0.0);
  return p;
}

inline PicConfig rich_config(int samples, int horizon) {
  PicConfig c = benchmark_config(samples, horizon);
  c.sigma = {1.0, 0.7, 0.4};
  c.lambda = 20.0;
  c.smoothing = 0.3;
  c.importance_sampling_scale = 0.7;
  return c;
}

// The UAV model with every term weighted (for rich_problem) and a speed clamp that bites in many
// rollouts; with `drag`, the drag model (its step replaces the plain one).
inline UavModelParams rich_model(bool drag = false) {
  UavModelParams m;
  m.weights[UavCostTerms::kTerminal] = 5.0;
  m.weights[UavCostTerms::kOcclusion] = 50.0;
  m.max_speed = 1.5;
  if (drag) {
    m.model = UavModel::kDoubleIntegratorDrag;
    m.drag_per_m = 0.3;
  }
  return m;
}

// |a - b| <= tol * max(|a|, |b|, 1).
inline void expect_close(double a, double b, double tol, const char* what) {
  const double scale = std::max({std::abs(a), std::abs(b), 1.0});
  EXPECT_LE(std::abs(a - b), tol * scale) << what << ": " << a << " vs " << b;
}

// Iterates both samplers side by side (with a shift in between): the first iteration's rollout
// costs are bitwise equal (same nominal, same per-sample arithmetic); weights, statistics and the
// nominal agree to rounding (the sums over samples run in different orders).
template <class Problem, int D>
void expect_fast_equals_reference(BasicSampler<Problem, D>& fast, BasicSampler<Problem, D>& ref, const Problem& problem,
                                  int iterations) {
  const int horizon = ref.config().horizon;
  for (int it = 0; it < iterations; ++it) {
    const NoiseKey key{321, 2, static_cast<std::uint64_t>(it)};
    const IterationStats fs = fast.iterate(problem, key);
    const IterationStats rs = ref.iterate(problem, key);
    expect_close(fs.min_cost, rs.min_cost, 1e-12, "min_cost");
    expect_close(fs.mean_cost, rs.mean_cost, 1e-12, "mean_cost");
    expect_close(fs.effective_sample_size, rs.effective_sample_size, 1e-12, "ess");
    expect_close(fs.weight_entropy, rs.weight_entropy, 1e-12, "entropy");
    expect_close(fs.lambda, rs.lambda, 1e-12, "lambda");
    ASSERT_EQ(fast.costs().size(), ref.costs().size());
    for (std::size_t k = 0; k < ref.costs().size(); ++k) {
      if (it == 0) {
        ASSERT_EQ(fast.costs()[k], ref.costs()[k]) << "k=" << k;
      }
      expect_close(fast.costs()[k], ref.costs()[k], 1e-12, "cost");
      expect_close(fast.weights()[k], ref.weights()[k], 1e-12, "weight");
    }
    for (int t = 0; t < horizon; ++t) {
      for (int i = 0; i < D; ++i) expect_close(fast.nominal()[t][i], ref.nominal()[t][i], 1e-12, "nominal");
    }
    fast.shift();
    ref.shift();
  }
  double moved = 0;  // the comparison is not between two zero sequences
  for (const auto& u : ref.nominal()) moved += u.norm();
  EXPECT_GT(moved, 0.1);
}

// Every sampler gives bitwise the same statistics, nominal and weights on every iteration.
template <class Problem, int D>
void expect_bitwise_identical(const std::vector<std::unique_ptr<BasicSampler<Problem, D>>>& samplers,
                              const Problem& problem, int iterations) {
  const int horizon = samplers[0]->config().horizon;
  for (int it = 0; it < iterations; ++it) {
    const NoiseKey key{77, 0, static_cast<std::uint64_t>(it)};
    const IterationStats s0 = samplers[0]->iterate(problem, key);
    for (std::size_t j = 1; j < samplers.size(); ++j) {
      const IterationStats sj = samplers[j]->iterate(problem, key);
      EXPECT_EQ(s0.min_cost, sj.min_cost);
      EXPECT_EQ(s0.mean_cost, sj.mean_cost);
      EXPECT_EQ(s0.effective_sample_size, sj.effective_sample_size);
      EXPECT_EQ(s0.weight_entropy, sj.weight_entropy);
      EXPECT_EQ(s0.lambda, sj.lambda);
      for (int t = 0; t < horizon; ++t) {
        for (int i = 0; i < D; ++i) ASSERT_EQ(samplers[0]->nominal()[t][i], samplers[j]->nominal()[t][i]);
      }
      const auto w0 = samplers[0]->weights(), wj = samplers[j]->weights();
      ASSERT_EQ(w0.size(), wj.size());
      for (std::size_t k = 0; k < w0.size(); ++k) ASSERT_EQ(w0[k], wj[k]) << "k=" << k;
    }
    for (auto& s : samplers) s->shift();
  }
}

}  // namespace sightline::pic::testing
