// One model for plant and rollouts, and the importance-sampling scale gamma against its closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/error.h"
#include "core/types.h"
#include "pic/benchmark_problem.h"
#include "pic/double_integrator_model.h"
#include "pic/sampler.h"

namespace sightline::pic {
namespace {

// A nominal plan inside the acceleration box that speeds the UAV up past its speed bound.
std::vector<Vec3> fast_plan(int horizon) {
  std::vector<Vec3> plan;
  for (int t = 0; t < horizon; ++t) plan.push_back(Vec3(2.5, t % 2 ? -2.75 : 1.25, 0.75 + 0.05 * t));
  return plan;
}

// The drag model with the plant's drag is the plant, as the drag-free model is the paper's plant.
TEST(Model, RolloutOfTheNominalPlanIsThePlantsFlight) {
  for (const double drag : {0.0, 0.15}) {
  PicConfig c = benchmark_config(16, 30);
  UavModelParams m;
  m.max_speed = 1.7;
  if (drag > 0) {
    m.model = UavModel::kDoubleIntegratorDrag;
    m.drag_per_m = drag;
  }
  c.sigma = {1e-150, 1e-150, 1e-150};  // u = u_nom + sigma z rounds to u_nom: every sample is the plan
  m.weights = CostWeights{};
  m.weights[UavCostTerms::kGoal] = 1.0;
  m.weights[UavCostTerms::kVelocity] = 0.0;
  m.weights[UavCostTerms::kControl] = 0.0;
  m.weights[UavCostTerms::kObstacle] = 0.0;
  PicProblem problem = benchmark_problem();
  problem.obstacles.clear();
  problem.start.v = Vec3(0.3, -0.2, 0.1);
  const std::vector<Vec3> plan = fast_plan(c.horizon);

  // The plant: the closed loop's step_double_integrator, the cost summed as the samplers do.
  UavState s = problem.start;
  const MotionBounds bounds{c.max_accel, m.max_speed};
  double cost = 0.0;
  bool clamped = false;
  for (int t = 0; t < c.horizon; ++t) {
    const UavState next = step_double_integrator(s, plan[t], c.dt, bounds, drag);
    clamped |= (s.v + (clamp_accel(plan[t], bounds) - drag * s.v.norm() * s.v) * c.dt).norm() > m.max_speed;
    s = next;
    const Vec3 e = s.p - problem.goal;
    cost = cost + m.weights[UavCostTerms::kGoal] * (e.x() * e.x() + e.y() * e.y() + e.z() * e.z());
  }
  ASSERT_TRUE(clamped) << "drag " << drag;  // the speed clamp is exercised
  for (const bool fast : {false, true}) {
    auto sampler = fast ? make_fast_sampler(c, m, 2) : make_reference_sampler(c, m);
    sampler->set_nominal(plan);
    sampler->iterate(problem, NoiseKey{5, 0, 0});
    for (double sample_cost : sampler->costs())
      ASSERT_EQ(sample_cost, cost) << (fast ? "fast" : "reference") << ", drag " << drag;
  }
  }
}

// Drag slows a coasting UAV as c |v| v: from 2 m/s with u = 0, one step of 0.1 s at c = 0.25
// leaves 2 - 0.25 * 2 * 2 * 0.1 = 1.9 m/s; c = 0 keeps 2 m/s.
TEST(Model, PlantDragDeceleratesAsCSpeedSquared) {
  const UavState s{Vec3::Zero(), Vec3(2, 0, 0)};
  const MotionBounds bounds{3.0, 10.0};
  EXPECT_DOUBLE_EQ(step_double_integrator(s, Vec3::Zero(), 0.1, bounds, 0.25).v.x(), 1.9);
  EXPECT_EQ(step_double_integrator(s, Vec3::Zero(), 0.1, bounds, 0.0).v.x(), 2.0);
  EXPECT_EQ(step_double_integrator(s, Vec3::Zero(), 0.1, bounds).v.x(), 2.0);
}

TEST(Model, ImportanceSamplingScaleMatchesTheClosedForm) {
  // K = 1, H = 1, no state cost: S = gamma u_nom^T Sigma^-1 eps, and the update is eps itself.
  for (const double gamma : {0.0, 1.0, 2.5}) {
    PicConfig c = benchmark_config(1, 1);
    UavModelParams m;
    m.weights = CostWeights::zero();
    c.sigma = {0.5, 1.0, 2.0};
    c.importance_sampling_scale = gamma;
    auto sampler = make_reference_sampler(c, m);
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
  UavModelParams m;
  m.max_speed = 0.0;
  EXPECT_THROW(DoubleIntegratorModel<>{m}, InputError);
  m.max_speed = std::nan("");
  EXPECT_THROW(DoubleIntegratorModel<>{m}, InputError);
  m.max_speed = 2.0;
  EXPECT_NO_THROW(DoubleIntegratorModel<>{m});
  // Each instantiation takes only its own model's parameters.
  EXPECT_THROW((DoubleIntegratorModel<double, true>{m}), InputError);
  m.model = UavModel::kDoubleIntegratorDrag;
  EXPECT_THROW(DoubleIntegratorModel<>{m}, InputError);
  EXPECT_NO_THROW((DoubleIntegratorModel<double, true>{m}));
  PicConfig c = benchmark_config(8, 4);
  c.importance_sampling_scale = -1.0;
  EXPECT_THROW(c.validate(), InputError);
}

}  // namespace
}  // namespace sightline::pic
