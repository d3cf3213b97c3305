// One model for plant and rollouts, and the importance-sampling scale gamma against its closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/error.h"
#include "core/types.h"
#include "pic/benchmark_problem.h"
#include "pic/sampler.h"

namespace sightline::pic {
namespace {

// A nominal plan inside the acceleration box that speeds the UAV up past its speed bound.
std::vector<Vec3> fast_plan(int horizon) {
  std::vector<Vec3> plan;
  for (int t = 0; t < horizon; ++t) plan.push_back(Vec3(2.5, t % 2 ? -2.75 : 1.25, 0.75 + 0.05 * t));
  return plan;
}

TEST(Model, RolloutOfTheNominalPlanIsThePlantsFlight) {
  PicConfig c = benchmark_config(16, 30);
  c.max_speed = 1.7;
  c.sigma = Vec3::Constant(1e-150);  // u = u_nom + sigma z rounds to u_nom: every sample is the plan
  c.weights = CostWeights{};
  c.weights[UavCostTerms::kGoal] = 1.0;
  c.weights[UavCostTerms::kVelocity] = 0.0;
  c.weights[UavCostTerms::kControl] = 0.0;
  c.weights[UavCostTerms::kObstacle] = 0.0;
  PicProblem problem = benchmark_problem();
  problem.obstacles.clear();
  problem.start.v = Vec3(0.3, -0.2, 0.1);
  const std::vector<Vec3> plan = fast_plan(c.horizon);

  // The plant: the closed loop's step_double_integrator, the cost summed as the samplers do.
  UavState s = problem.start;
  const MotionBounds bounds{c.max_accel, c.max_speed};
  double cost = 0.0;
  bool clamped = false;
  for (int t = 0; t < c.horizon; ++t) {
    const UavState next = step_double_integrator(s, plan[t], c.dt, bounds);
    clamped |= (s.v + clamp_accel(plan[t], bounds) * c.dt).norm() > c.max_speed;
    s = next;
    const Vec3 e = s.p - problem.goal;
    cost = cost + c.weights[UavCostTerms::kGoal] * (e.x() * e.x() + e.y() * e.y() + e.z() * e.z());
  }
  ASSERT_TRUE(clamped);  // the speed clamp is exercised
  for (const bool fast : {false, true}) {
    auto sampler = fast ? make_fast_sampler(c, 2) : make_reference_sampler(c);
    sampler->set_nominal(plan);
    sampler->iterate(problem, NoiseKey{5, 0, 0});
    for (double sample_cost : sampler->costs()) ASSERT_EQ(sample_cost, cost) << (fast ? "fast" : "reference");
  }
}

TEST(Model, ImportanceSamplingScaleMatchesTheClosedForm) {
  // K = 1, H = 1, no state cost: S = gamma u_nom^T Sigma^-1 eps, and the update is eps itself.
  for (const double gamma : {0.0, 1.0, 2.5}) {
    PicConfig c = benchmark_config(1, 1);
    c.weights = CostWeights::zero();
    c.sigma = Vec3(0.5, 1.0, 2.0);
    c.importance_sampling_scale = gamma;
    auto sampler = make_reference_sampler(c);
    const Vec3 nominal(0.4, -0.3, 0.2);
    sampler->set_nominal({nominal});
    PicProblem problem = benchmark_problem();
    problem.obstacles.clear();
    sampler->iterate(problem, NoiseKey{9, 1, 3});
    const Vec3 eps = sampler->nominal()[0] - nominal;
    ASSERT_GT(eps.norm(), 1e-3);
    double expected = 0.0;
    for (int i = 0; i < 3; ++i) expected += nominal[i] / (c.sigma[i] * c.sigma[i]) * eps[i];
    expected *= gamma;
    EXPECT_NEAR(sampler->costs()[0], expected, 1e-12 * (1.0 + std::abs(expected))) << "gamma " << gamma;
    EXPECT_EQ(sampler->weights()[0], 1.0);
  }
}

TEST(Model, BadModelParametersAreRejected) {
  PicConfig c = benchmark_config(8, 4);
  c.max_speed = 0.0;
  EXPECT_THROW(c.validate(), InputError);
  c.max_speed = std::nan("");
  EXPECT_THROW(c.validate(), InputError);
  c.max_speed = 2.0;
  c.importance_sampling_scale = -1.0;
  EXPECT_THROW(c.validate(), InputError);
}

}  // namespace
}  // namespace sightline::pic
