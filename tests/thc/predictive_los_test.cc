// The predictive Task 3 (ThcParams::los_predictive, the predictive_los variant): with a zero
// horizon it is full's Task 3 bit for bit; with a horizon it switches a row on for an obstacle
// that is clear now but predicted to reach the zone, whether the obstacle moves or the cone does.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "core/geometry.h"
#include "tests/uniform.h"
#include "thc/controller.h"
#include "thc/tasks.h"

namespace sightline::thc {
namespace {

constexpr double kHalfAngle = 15.0 * M_PI / 180.0;

ThcParams predictive(double horizon_s) {
  ThcParams p;
  p.los_predictive = true;
  p.los_prediction_s = horizon_s;
  return p;
}

// A random scene: the aux UAV, a moving main UAV and three moving obstacles near the LoS.
ThcInput random_scene(testing::Uniform& rng) {
  ThcInput in;
  in.self.p = Vec3(rng(-1, 1), rng(-1, 1), rng(-1, 1));
  in.self.v = Vec3(rng(-2, 2), rng(-2, 2), rng(-2, 2));
  in.has_target = true;
  in.target.p = Vec3(rng(4, 6), rng(-1, 1), rng(-1, 1));
  in.target.v = Vec3(rng(-2, 2), rng(-2, 2), rng(-1, 1));
  in.target_accel = Vec3(rng(-1, 1), rng(-1, 1), rng(-1, 1));
  for (int o = 0; o < 3; ++o)
    in.obstacles.push_back(
        Obstacle{Vec3(rng(0.5, 5), rng(-3, 3), rng(-3, 3)), rng(0.3, 1.2), Vec3(rng(-2, 2), rng(-2, 2), rng(-2, 2))});
  in.fov_half_angle_rad = kHalfAngle;
  in.bounds.max_accel = 3.0;
  in.bounds.max_speed = 3.0;
  in.dt_s = 0.05;
  return in;
}

void expect_same(const ThcOutput& a, const ThcOutput& b, int trial) {
  ASSERT_EQ(a.accel, b.accel) << "trial " << trial;
  for (int t = 0; t < kTaskCount; ++t) {
    EXPECT_EQ(a.task[t].rows, b.task[t].rows) << "trial " << trial << " task " << t;
    EXPECT_EQ(a.task[t].activation, b.task[t].activation) << "trial " << trial << " task " << t;
    EXPECT_EQ(a.task[t].accel, b.task[t].accel) << "trial " << trial << " task " << t;
    EXPECT_EQ(a.task[t].scale, b.task[t].scale) << "trial " << trial << " task " << t;
  }
  EXPECT_EQ(a.los_clearance_m, b.los_clearance_m) << "trial " << trial;
  EXPECT_EQ(a.los_row_activation, b.los_row_activation) << "trial " << trial;
}

TEST(PredictiveLos, ZeroHorizonIsFullsTaskThreeBitForBit) {
  testing::Uniform rng(11, 3);
  int active = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const ThcInput in = random_scene(rng);
    const Vec3 reach(rng(-3, 3), rng(-3, 3), rng(-3, 3));
    const ThcOutput full = compose(in, reach, paper_task_order(), ThcParams{});
    const ThcOutput ahead = compose(in, reach, paper_task_order(), predictive(0.0));
    expect_same(full, ahead, trial);
    active += full.of(TaskId::kLos).rows > 0;
  }
  EXPECT_GT(active, 300);  // the draw exercises Task 3, not only scenes without its rows
  // Across steps too, with the integral term on.
  ThcParams full_params, ahead_params = predictive(0.0);
  full_params.los_ki = ahead_params.los_ki = 0.5;
  ThcController full(full_params), ahead(ahead_params);
  for (int step = 0; step < 200; ++step) {
    const ThcInput in = random_scene(rng);
    expect_same(full.step(in, Vec3(1, 0, 0), 0.05), ahead.step(in, Vec3(1, 0, 0), 0.05), step);
  }
}

TEST(PredictiveLos, NothingMovingMeansNothingToPredict) {
  testing::Uniform rng(12, 3);
  for (int trial = 0; trial < 500; ++trial) {
    ThcInput in = random_scene(rng);
    in.self.v = in.target.v = Vec3::Zero();
    for (Obstacle& o : in.obstacles) o.velocity = Vec3::Zero();
    expect_same(compose(in, Vec3(0, 1, 0), paper_task_order(), ThcParams{}),
                compose(in, Vec3(0, 1, 0), paper_task_order(), predictive(0.5)), trial);
  }
}

// The aux UAV at the origin looking along +x at the main UAV 5 m away; one sphere of radius
// 0.5 above the middle of the LoS at height y. Its paper clearance is y - 0.5 - 2.5 tan(15 deg)
// = y - 1.17 m; the cone-safe zone switches off above 0.3 + 0.0176 + 1.5 = 1.82 m.
ThcInput crossing_scene(double y, const Vec3& obstacle_velocity) {
  ThcInput in;
  in.has_target = true;
  in.target.p = Vec3(5, 0, 0);
  in.obstacles = {Obstacle{Vec3(2.5, y, 0), 0.5, obstacle_velocity}};
  in.fov_half_angle_rad = kHalfAngle;
  in.los_margin_m = 0.3;
  return in;
}

const TaskStack kOnlyLos = {TaskId::kLos, TaskId::kReach};

TEST(PredictiveLos, ObstacleHeadingIntoTheConeActivatesThePredictiveTaskOnly) {
  // 3.5 m up, falling at 2 m/s: clearance 2.33 m now (outside the zone), 1.33 m in 0.5 s.
  const ThcInput in = crossing_scene(3.5, Vec3(0, -2, 0));
  const ThcParams params = predictive(0.5);
  const LosZone zone = los_zone(params, in.los_margin_m, 0.5, kHalfAngle);
  const TaskRow now = los_clearance_task(in.self, in.target, Vec3::Zero(), in.obstacles[0], kHalfAngle);
  ASSERT_GT(now.value, zone.off_m);
  const auto ahead = predicted_los_clearance(in.self, in.target, in.obstacles[0], kHalfAngle, 0.5);
  ASSERT_TRUE(ahead.has_value());
  EXPECT_NEAR(ahead->los_clearance_m, now.value - 1.0, 1e-12);  // the center 1 m lower, the cone still
  ASSERT_LT(ahead->los_clearance_m, zone.off_m);

  const ThcOutput plain = compose(in, Vec3::Zero(), kOnlyLos, ThcParams{});
  EXPECT_EQ(plain.of(TaskId::kLos).rows, 0);
  EXPECT_EQ(plain.los_row_activation[0], 0.0);
  EXPECT_EQ(plain.accel, Vec3::Zero());

  const ThcOutput out = compose(in, Vec3::Zero(), kOnlyLos, params);
  EXPECT_EQ(out.of(TaskId::kLos).rows, 1);
  const double h = std::min(zone_activation(zone, ahead->los_clearance_m), zone_activation(zone, ahead->cone_clearance_m));
  EXPECT_GT(h, 0.0);
  EXPECT_EQ(out.los_row_activation[0], h);
  EXPECT_EQ(out.los_clearance_m[0], now.value);  // the reported clearance is the current one
  // The row acts on the current geometry: the aux UAV accelerates away from the obstacle (down,
  // here), raising the current clearance.
  EXPECT_GT(now.jacobian.dot(out.accel), 0.1);
  EXPECT_LT(out.accel.y(), 0.0);

  // The same obstacle moving away: the current clearance is the lesser; no row either way.
  const ThcInput leaving = crossing_scene(3.5, Vec3(0, 2, 0));
  EXPECT_EQ(compose(leaving, Vec3::Zero(), kOnlyLos, params).of(TaskId::kLos).rows, 0);
  // A shorter horizon that does not reach the zone: no row.
  EXPECT_EQ(compose(in, Vec3::Zero(), kOnlyLos, predictive(0.2)).of(TaskId::kLos).rows, 0);
}

// Inside the zone now and falling further: both controllers have the row, and the predictive
// one's spring acts on the lesser, predicted clearance, so it pushes away harder; an obstacle
// rising out of the zone leaves the predictive row as the plain one (the current clearance is
// the lesser).
TEST(PredictiveLos, SpringActsOnTheLesserClearance) {
  const ThcInput falling = crossing_scene(2.5, Vec3(0, -1, 0));  // clearance 1.33 m now, 0.83 m in 0.5 s
  const ThcOutput plain = compose(falling, Vec3::Zero(), kOnlyLos, ThcParams{});
  const ThcOutput ahead = compose(falling, Vec3::Zero(), kOnlyLos, predictive(0.5));
  ASSERT_EQ(plain.of(TaskId::kLos).rows, 1);
  ASSERT_EQ(ahead.of(TaskId::kLos).rows, 1);
  EXPECT_GE(ahead.los_row_activation[0], plain.los_row_activation[0]);
  EXPECT_LT(plain.accel.y(), 0.0);
  EXPECT_LT(ahead.accel.y(), plain.accel.y() - 0.1) << plain.accel.transpose() << " / " << ahead.accel.transpose();

  const ThcInput rising = crossing_scene(2.5, Vec3(0, 1, 0));
  const ThcOutput plain_rising = compose(rising, Vec3::Zero(), kOnlyLos, ThcParams{});
  const ThcOutput ahead_rising = compose(rising, Vec3::Zero(), kOnlyLos, predictive(0.5));
  EXPECT_EQ(ahead_rising.accel, plain_rising.accel);
  EXPECT_EQ(ahead_rising.los_row_activation[0], plain_rising.los_row_activation[0]);
}

TEST(PredictiveLos, TheConeMovesWithBothUavs) {
  // A still obstacle, and the two UAVs climbing together at 2 m/s: the cone rises into it.
  ThcInput in = crossing_scene(3.5, Vec3::Zero());
  in.self.v = in.target.v = Vec3(0, 2, 0);
  const auto ahead = predicted_los_clearance(in.self, in.target, in.obstacles[0], kHalfAngle, 0.5);
  ASSERT_TRUE(ahead.has_value());
  const TaskRow now = los_clearance_task(in.self, in.target, Vec3::Zero(), in.obstacles[0], kHalfAngle);
  EXPECT_NEAR(ahead->los_clearance_m, now.value - 1.0, 1e-12);
  EXPECT_EQ(compose(in, Vec3::Zero(), kOnlyLos, ThcParams{}).of(TaskId::kLos).rows, 0);
  EXPECT_EQ(compose(in, Vec3::Zero(), kOnlyLos, predictive(0.5)).of(TaskId::kLos).rows, 1);
  // Only the main UAV climbing: the cone tilts up about its apex, 0.5 m at the sphere's middle,
  // and the part nearest the sphere moves toward the wider base: less than the 1 m of the
  // translation, more than the middle's 0.5 m.
  in.self.v = Vec3::Zero();
  const auto tilted = predicted_los_clearance(in.self, in.target, in.obstacles[0], kHalfAngle, 0.5);
  ASSERT_TRUE(tilted.has_value());
  EXPECT_LT(tilted->los_clearance_m, now.value - 0.5);
  EXPECT_GT(tilted->los_clearance_m, now.value - 1.0);
}

TEST(PredictiveLos, UavsPredictedToMeetGiveNoPrediction) {
  ThcInput in = crossing_scene(3.5, Vec3::Zero());
  in.self.v = Vec3(10, 0, 0);  // at the main UAV in 0.5 s
  EXPECT_FALSE(predicted_los_clearance(in.self, in.target, in.obstacles[0], kHalfAngle, 0.5).has_value());
  const ThcOutput out = compose(in, Vec3::Zero(), kOnlyLos, predictive(0.5));  // the current clearance alone
  EXPECT_EQ(out.los_row_activation, compose(in, Vec3::Zero(), kOnlyLos, ThcParams{}).los_row_activation);
}

TEST(PredictiveLos, NegativeOrNonFiniteHorizonIsRejected) {
  for (double bad : {-0.1, std::nan(""), static_cast<double>(INFINITY)}) {
    ThcParams p;
    p.los_prediction_s = bad;
    EXPECT_THROW(p.validate(), InputError) << bad;
  }
}

}  // namespace
}  // namespace sightline::thc
