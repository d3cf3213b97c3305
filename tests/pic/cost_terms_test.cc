// The UAV model's cost terms against their closed forms, lane by lane in packs as in scalars,
// and the model's running and terminal costs as the sums of those terms.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "pic/benchmark_problem.h"
#include "pic/double_integrator_model.h"

#pragma GCC diagnostic ignored "-Wpsabi"

namespace sightline::pic {
namespace {

using simd::kLanes;
using simd::PackD;

TEST(CostTerms, QuadraticTermsMatchTheirClosedForms) {
  const double p[3] = {1, 2, 3}, goal[3] = {1, 0, -1};
  EXPECT_EQ(goal_cost(2.0, p, goal), 2.0 * (0 + 4 + 16));
  const double v[3] = {3, 0, 4}, rest[3] = {0, 0, 0};
  EXPECT_EQ(velocity_cost(0.5, v, rest), 0.5 * 25);
  const double gv[3] = {1, 0, 4};
  EXPECT_EQ(velocity_cost(0.5, v, gv), 0.5 * 4);
  const double u[3] = {1, 2, 2};
  EXPECT_EQ(control_cost(0.25, u), 0.25 * 9);
}

TEST(CostTerms, ObstacleTermCountsAStrictlyInsidePointOnce) {
  const double centers[6] = {0, 0, 0, 0.5, 0, 0};
  const double r2[2] = {4, 4};
  const double inside_both[3] = {1, 1, 1};  // |p|^2 = 3 < 4, and inside the second sphere too
  EXPECT_EQ(obstacle_cost(7.0, inside_both, centers, r2, 2), 7.0);
  const double on_surface[3] = {0, 2, 0};  // |p|^2 = 4: not strictly inside the first
  EXPECT_EQ(obstacle_cost(7.0, on_surface, centers, r2, 1), 0.0);
  const double outside[3] = {3, 0, 0};
  EXPECT_EQ(obstacle_cost(7.0, outside, centers, r2, 2), 0.0);
  EXPECT_EQ(obstacle_cost(7.0, inside_both, centers, r2, 0), 0.0);  // no obstacles
}

TEST(CostTerms, OcclusionTermTestsTheSegmentNotTheLine) {
  const double p[3] = {-5, 0, 0}, target[3] = {5, 0, 0};
  const double r2[1] = {1};
  const double between[3] = {0, 0.5, 0};  // 0.5 from the segment
  EXPECT_EQ(occlusion_cost(3.0, p, target, between, r2, 1), 3.0);
  const double aside[3] = {0, 2, 0};
  EXPECT_EQ(occlusion_cost(3.0, p, target, aside, r2, 1), 0.0);
  const double beyond_target[3] = {8, 0, 0};  // on the line, 3 past the target's end
  EXPECT_EQ(occlusion_cost(3.0, p, target, beyond_target, r2, 1), 0.0);
  const double behind_viewer[3] = {-8, 0, 0};
  EXPECT_EQ(occlusion_cost(3.0, p, target, behind_viewer, r2, 1), 0.0);
  const double near_target[3] = {5.5, 0.5, 0};  // 0.5^2 + 0.5^2 < 1 from the segment's end
  EXPECT_EQ(occlusion_cost(3.0, p, target, near_target, r2, 1), 3.0);
  // A zero-length segment is the point p itself.
  const double near_p[3] = {-5, 0.9, 0};
  EXPECT_EQ(occlusion_cost(3.0, p, p, near_p, r2, 1), 3.0);
  EXPECT_EQ(occlusion_cost(3.0, p, p, aside, r2, 1), 0.0);
}

// Every lane of a pack computes exactly what the scalar code computes for that lane's inputs.
TEST(CostTerms, PacksAgreeBitwiseWithScalarsLaneByLane) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> coord(-3.0, 3.0);
  const double centers[6] = {0.5, -0.5, 0.2, -1.0, 1.0, 0.0};
  const double r2[2] = {2.0, 1.5};
  const double target[3] = {2.5, 2.0, -1.0}, goal[3] = {1.0, -2.0, 0.5};
  for (int round = 0; round < 200; ++round) {
    double p[3][kLanes], u[3][kLanes];
    PackD pp[3], up[3];
    for (int i = 0; i < 3; ++i) {
      for (int l = 0; l < kLanes; ++l) {
        p[i][l] = coord(rng);
        u[i][l] = coord(rng);
      }
      pp[i] = simd::load(p[i]);
      up[i] = simd::load(u[i]);
    }
    const PackD goal_p = goal_cost(1.3, pp, goal), control_p = control_cost(0.7, up),
                obstacle_p = obstacle_cost(9.0, pp, centers, r2, 2),
                occlusion_p = occlusion_cost(5.0, pp, target, centers, r2, 2);
    for (int l = 0; l < kLanes; ++l) {
      const double ps[3] = {p[0][l], p[1][l], p[2][l]}, us[3] = {u[0][l], u[1][l], u[2][l]};
      ASSERT_EQ(goal_p[l], goal_cost(1.3, ps, goal));
      ASSERT_EQ(control_p[l], control_cost(0.7, us));
      ASSERT_EQ(obstacle_p[l], obstacle_cost(9.0, ps, centers, r2, 2));
      ASSERT_EQ(occlusion_p[l], occlusion_cost(5.0, ps, target, centers, r2, 2));
    }
  }
}

TEST(DoubleIntegratorModel, CostsAreTheTermsAtTheStepsPredictedGoalAndObstacles) {
  PicConfig config = benchmark_config(8, 4);
  using T = UavCostTerms;
  UavModelParams params;
  params.weights[T::kGoal] = 2.0;
  params.weights[T::kVelocity] = 0.5;
  params.weights[T::kControl] = 0.25;
  params.weights[T::kTerminal] = 3.0;
  params.weights[T::kObstacle] = 1000.0;
  params.weights[T::kOcclusion] = 40.0;
  params.obstacle_margin_m = 0.5;
  PicProblem problem = benchmark_problem();
  problem.goal = Vec3(1, 2, 3);
  problem.goal_velocity = Vec3(1, 0, 0);
  problem.obstacles = {Obstacle{Vec3(0, 0, 0), 0.5, Vec3(0, 1, 0)}};  // inflated radius 1
  problem.has_view_target = true;
  problem.view_target.p = Vec3(10, 0.3, 0);
  problem.view_target.v = Vec3::Zero();
  DoubleIntegratorModel<> model(params);
  model.set_obstacle_culling(false);  // the hand-made state is not one a sample can reach from the start
  model.prepare(config, problem);
  // Step t = 1 is at time 0.2 s: goal (1.2, 2, 3), obstacle center (0, 0.2, 0).
  DoubleIntegratorModel<>::State<double> s{{0.2, 0.4, 0.0}, {2.0, 0.0, 1.0}};
  const double u[3] = {1.0, -1.0, 2.0};
  std::vector<std::pair<int, double>> terms;
  model.running_cost(s, u, 1, [&](int term, double value) { terms.emplace_back(term, value); });
  using M = DoubleIntegratorModel<>;
  const std::vector<std::pair<int, double>> expected = {
      {M::kGoal, 2.0 * (1.0 * 1.0 + 1.6 * 1.6 + 3.0 * 3.0)},
      {M::kVelocity, 0.5 * (1.0 + 0.0 + 1.0)},
      {M::kControl, 0.25 * 6.0},
      {M::kObstacle, 1000.0},  // |p - c|^2 = 0.04 + 0.04 < 1
      {M::kOcclusion, 40.0},   // the view towards (10, 0.3, 0) starts inside the sphere
  };
  ASSERT_EQ(terms.size(), expected.size());
  for (std::size_t j = 0; j < terms.size(); ++j) {
    EXPECT_EQ(terms[j].first, expected[j].first);
    EXPECT_NEAR(terms[j].second, expected[j].second, 1e-12) << "term " << terms[j].first;
  }
  // Terminal: |p_H - goal(H dt)|^2 with the goal at (1.4, 2, 3).
  terms.clear();
  model.terminal_cost(s, [&](int term, double value) { terms.emplace_back(term, value); });
  ASSERT_EQ(terms.size(), 1u);
  EXPECT_EQ(terms[0].first, M::kTerminal);
  EXPECT_NEAR(terms[0].second, 3.0 * (1.2 * 1.2 + 1.6 * 1.6 + 3.0 * 3.0), 1e-12);
  // Without a view target the occlusion term is not evaluated at all.
  problem.has_view_target = false;
  model.prepare(config, problem);
  terms.clear();
  model.running_cost(s, u, 1, [&](int term, double value) { terms.emplace_back(term, value); });
  EXPECT_EQ(terms.size(), expected.size() - 1);
}

}  // namespace
}  // namespace sightline::pic
