// Priority kept under saturation: what a higher task asks for survives when it alone is feasible,
// a level that alone is infeasible keeps its direction, and the speed bound always holds.
#include "thc/saturation.h"

#include <gtest/gtest.h>

#include <array>

#include "tests/uniform.h"
#include "thc/controller.h"

namespace sightline::thc {
namespace {

constexpr double kTol = 1e-9;
const MotionBounds kBounds{3.0, 3.0};
constexpr double kDt = 0.1;

// An aux UAV inside an obstacle's Task 1 zone (fully active row, x < 0), its target far away.
ThcInput input_near_obstacle(const Vec3& velocity) {
  ThcInput in;
  in.self.p = Vec3(0, 0, 0);
  in.self.v = velocity;
  in.has_target = true;
  in.target.p = Vec3(0, 5, 0);
  in.obstacles = {Obstacle{Vec3(1.2, 0, 0), 1.0, Vec3::Zero()}};  // 0.2 m from its surface
  in.safety_margin_m = 0.5;
  in.bounds = kBounds;
  in.dt_s = kDt;
  return in;
}

bool feasible(const Vec3& a, const Vec3& v) {
  const double along = v.norm() > 0.0 ? a.dot(v.normalized()) : 0.0;
  return a.cwiseAbs().maxCoeff() <= kBounds.max_accel + kTol &&
         along <= std::max(0.0, kBounds.max_speed - v.norm()) / kDt + kTol;
}

TEST(Saturation, Task4BeyondTheBoundLeavesTask1AsAsked) {
  const ThcInput in = input_near_obstacle(Vec3(-0.1, 0.2, 0.0));  // moving away: Task 1 asks 2.6 m/s^2
  const Vec3 task4(10.0, -8.0, 6.0);  // far beyond 3 m/s^2 per axis
  const TaskStack tasks = paper_task_order();
  const ThcOutput sat = compose(in, task4, tasks, ThcParams{});
  const ThcOutput alone = compose(in, Vec3::Zero(), {TaskId::kCollision, TaskId::kReach}, ThcParams{});
  ASSERT_EQ(sat.of(TaskId::kCollision).activation, 1.0);
  ASSERT_TRUE(feasible(alone.accel, in.self.v));  // what Task 1 asks for is feasible on its own
  ThcInput unsaturated = in;
  unsaturated.dt_s = 0.0;
  ASSERT_FALSE(feasible(compose(unsaturated, task4, tasks, ThcParams{}).accel, in.self.v));
  const Vec3 row = (in.self.p - in.obstacles[0].center).normalized();  // Task 1's Jacobian row
  EXPECT_NEAR(row.dot(sat.accel), row.dot(alone.accel), kTol);  // Task 1 gets what it asked for
  EXPECT_EQ(sat.of(TaskId::kCollision).scale, 1.0);
  EXPECT_LT(sat.of(TaskId::kReach).scale, 1.0);
  EXPECT_TRUE(feasible(sat.accel, in.self.v)) << sat.accel.transpose();
}

TEST(Saturation, InfeasibleHighestLevelIsScaledAsOneVector) {
  std::array<Vec3, 2> levels = {Vec3(6.0, -2.0, 1.0), Vec3(0.5, 0.5, 0.5)};
  const Vec3 asked = levels[0];
  const auto scale = saturate_levels(levels, Vec3::Zero(), kDt, kBounds);
  EXPECT_NEAR(scale[0], 0.5, 1e-12);  // the x axis binds: 6 -> 3
  EXPECT_EQ(scale[1], 0.0);
  EXPECT_NEAR(levels[0].normalized().dot(asked.normalized()), 1.0, 1e-12);  // direction kept
  EXPECT_EQ(levels[1], Vec3::Zero());
}

TEST(Saturation, SaturatedCommandsStayFeasibleAndThePlantNeverExceedsTheSpeedBound) {
  testing::Uniform rng(7, 11);
  for (int trial = 0; trial < 2000; ++trial) {
    Vec3 v(rng(-3, 3), rng(-3, 3), rng(-3, 3));
    if (v.norm() > kBounds.max_speed) v *= kBounds.max_speed / v.norm() * rng(0.5, 1.0);
    std::array<Vec3, 4> levels;
    for (Vec3& l : levels) l = Vec3(rng(-5, 5), rng(-5, 5), rng(-5, 5));
    const auto scale = saturate_levels(levels, v, kDt, kBounds);
    Vec3 a = Vec3::Zero();
    for (const Vec3& l : levels) a += l;
    EXPECT_TRUE(feasible(a, v)) << "trial " << trial << ": a " << a.transpose() << ", v " << v.transpose();
    const UavState next = step_double_integrator(UavState{Vec3::Zero(), v}, a, kDt, kBounds);
    EXPECT_LE(next.v.norm(), kBounds.max_speed * (1 + 1e-15)) << "trial " << trial;
    // Lowest first: once a level is cut, every lower level is dropped.
    for (int l = 1; l < 4; ++l) {
      if (scale[l - 1] < 1.0) {
        EXPECT_EQ(scale[l], 0.0) << "trial " << trial;
      }
    }
  }
}

TEST(Saturation, FeasibleCommandIsUnchanged) {
  std::array<Vec3, 3> levels = {Vec3(0.5, 0, 0), Vec3(0, -0.7, 0.2), Vec3(0.1, 0.1, 0.1)};
  const auto before = levels;
  const auto scale = saturate_levels(levels, Vec3(0.3, 0.2, 0.0), kDt, kBounds);
  for (int l = 0; l < 3; ++l) {
    EXPECT_EQ(scale[l], 1.0);
    EXPECT_EQ(levels[l], before[l]);
  }
}

}  // namespace
}  // namespace sightline::thc
