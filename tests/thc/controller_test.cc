#include "thc/controller.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/geometry.h"
#include "thc/pid.h"
#include "thc/tasks.h"
#include "thc/viewpoints.h"

namespace sightline::thc {
namespace {

constexpr double kHalfAngle = 15.0 * M_PI / 180.0;

// An aux UAV near a tree that also sits close to the LoS: Tasks 1, 2 and 3 all active.
ThcInput crowded_input() {
  ThcInput in;
  in.self.p = Vec3(0, 0, 0);
  in.self.v = Vec3(0.3, -0.2, 0.1);
  in.has_target = true;
  in.target.p = Vec3(5, 0.5, 1);
  in.target.v = Vec3(0.1, 0.2, 0);
  Obstacle tree;  // 1.38 m from the aux: inside radius + margin, Task 1 fully active
  tree.center = Vec3(0.2, 1.3, -0.4);
  tree.radius = 1.0;
  Obstacle crossing;  // near the middle of the LoS, moving across it
  crossing.center = Vec3(2.5, -1.2, 0.5);
  crossing.radius = 0.8;
  crossing.velocity = Vec3(0, 0.5, 0);
  in.obstacles = {tree, crossing};
  in.alpha_m = 5.0;
  in.fov_half_angle_rad = kHalfAngle;
  return in;
}

TEST(ThcCompose, HigherTasksUnchangedByLowerOnes) {
  const ThcInput in = crowded_input();
  const ThcParams params;
  const TaskStack all = paper_task_order();
  const ThcOutput base = compose(in, Vec3(1, -2, 0.5), all, params);
  ASSERT_EQ(base.of(TaskId::kCollision).rows, 1);
  ASSERT_DOUBLE_EQ(base.of(TaskId::kCollision).activation, 1.0);
  ASSERT_EQ(base.of(TaskId::kDistance).activation, 1.0);
  ASSERT_GE(base.of(TaskId::kLos).rows, 1);
  ASSERT_GT(base.of(TaskId::kLos).activation, 0.0);
  const Vec3 j1 = radial_distance_task(in.self, in.obstacles[0].center, Vec3::Zero(), Vec3::Zero(), 1.5).jacobian;
  const Vec3 j2 = radial_distance_task(in.self, in.target.p, in.target.v, Vec3::Zero(), 5.0).jacobian;
  // Another Task 4 request: Tasks 1 and 2 keep their row values (3 has activation < 1 here).
  const ThcOutput other = compose(in, Vec3(-3, 0.4, 2), all, params);
  EXPECT_NEAR(j1.dot(other.accel), j1.dot(base.accel), 1e-9);
  EXPECT_NEAR(j2.dot(other.accel), j2.dot(base.accel), 1e-9);
  // Task 3 switched off (a lower task removed): Tasks 1 and 2 unchanged.
  const TaskStack no_los = without(all, {TaskId::kLos});
  const ThcOutput without = compose(in, Vec3(1, -2, 0.5), no_los, params);
  EXPECT_EQ(without.of(TaskId::kLos).rows, 0);
  EXPECT_NEAR(j1.dot(without.accel), j1.dot(base.accel), 1e-9);
  EXPECT_NEAR(j2.dot(without.accel), j2.dot(base.accel), 1e-9);
  // Contributions add up.
  Vec3 sum = Vec3::Zero();
  for (const TaskOutput& c : base.task) sum += c.accel;
  EXPECT_LT((sum - base.accel).norm(), 1e-12);
}

TEST(ThcCompose, FullyActiveLosRowIsStrictAboveTask4) {
  ThcInput in = crowded_input();
  in.obstacles.erase(in.obstacles.begin());           // no Task 1
  in.obstacles[0].center = Vec3(2.5, -0.9, 0.5);      // los_clearance below the threshold: h = 1
  const ThcParams params;
  const ThcOutput a = compose(in, Vec3(1, -2, 0.5), paper_task_order(), params);
  ASSERT_DOUBLE_EQ(a.of(TaskId::kLos).activation, 1.0);
  const ThcOutput b = compose(in, Vec3(-2, 3, -1), paper_task_order(), params);
  const Vec3 j3 = los_clearance_task(in.self, in.target, Vec3::Zero(), in.obstacles[0], kHalfAngle).jacobian;
  EXPECT_NEAR(j3.dot(a.accel), j3.dot(b.accel), 1e-9);
  EXPECT_GT((a.accel - b.accel).norm(), 0.1);  // Task 4 still acts in the remaining direction
}

// Moving the UAV by 1e-7 m across a threshold changes the acceleration by O(1e-7), not a jump.
TEST(ThcCompose, ActivationIsContinuousAcrossThresholds) {
  const ThcParams params;
  ThcInput in;
  in.self.p = Vec3(0, 0, 0);
  in.self.v = Vec3(0.4, 0, 0);
  in.fov_half_angle_rad = kHalfAngle;
  Obstacle obs;
  obs.radius = 1.0;
  const Vec3 task4(2, 1, 0);
  // Task 1 thresholds: edge of the buffer (x = buffer) and full activation (x = 0).
  for (const double x : {params.collision_buffer_m, 0.0}) {
    obs.center = Vec3(1.0 + in.safety_margin_m + x, 0.3, 0);  // distance along the radial direction
    const double d = (obs.center - in.self.p).norm();
    obs.center = in.self.p + (obs.center - in.self.p) * ((obs.radius + in.safety_margin_m + x) / d);
    in.obstacles = {obs};
    const Vec3 radial = (in.self.p - obs.center).normalized();
    ThcInput near = in, far = in;
    near.self.p -= 1e-7 * radial;
    far.self.p += 1e-7 * radial;
    const Vec3 a_near = compose(near, task4, paper_task_order(), params).accel;
    const Vec3 a_far = compose(far, task4, paper_task_order(), params).accel;
    EXPECT_LT((a_near - a_far).norm(), 1e-5) << "collision x = " << x;
  }
  // Task 3 threshold: the edge of the LoS buffer, found by bisection along a line.
  ThcInput los_in;
  los_in.self.p = Vec3(0, 0, 0);
  los_in.has_target = true;
  los_in.target.p = Vec3(5, 0, 0);
  los_in.fov_half_angle_rad = kHalfAngle;
  Obstacle o;
  o.radius = 0.8;
  const auto x_of = [&](double y) {
    o.center = Vec3(2.5, y, 0);
    const double threshold = los_in.los_margin_m + los_cone_correction_m(o.radius, kHalfAngle);
    return los_points(make_fov_cone(los_in.self.p, los_in.target.p, kHalfAngle), o.center, o.radius).los_clearance_m -
           threshold - params.los_buffer_m;
  };
  double lo = 0.0, hi = 10.0;
  for (int i = 0; i < 200; ++i) ((x_of(0.5 * (lo + hi)) < 0) ? lo : hi) = 0.5 * (lo + hi);
  Vec3 a_side[2];
  for (int side = 0; side < 2; ++side) {
    o.center = Vec3(2.5, (side == 0 ? lo : hi) + (side == 0 ? -1e-7 : 1e-7), 0);
    los_in.obstacles = {o};
    const ThcOutput out = compose(los_in, task4, paper_task_order(), params);
    EXPECT_LT(out.of(TaskId::kLos).activation, 1e-12);
    a_side[side] = out.accel;
  }
  EXPECT_LT((a_side[0] - a_side[1]).norm(), 1e-5);
}

TEST(ThcController, DistanceKeepingConvergesToAlpha) {
  ThcController controller;
  ThcInput in;
  in.self.p = Vec3(1, 2, 3);
  in.has_target = true;
  in.target.p = Vec3(4, 3, 4);
  in.target.v = Vec3(0.2, 0, 0);
  in.alpha_m = 5.0;
  const MotionBounds bounds{3.0, 3.0};
  for (int k = 0; k < 300; ++k) {
    const ThcOutput out = controller.step(in, Vec3::Zero(), 0.1);
    in.self = step_double_integrator(in.self, out.accel, 0.1, bounds);
    in.target.p += in.target.v * 0.1;
  }
  EXPECT_NEAR((in.self.p - in.target.p).norm(), 5.0, 1e-3);
}

TEST(ThcController, MainUavHasOnlyCollisionAndReach) {
  ThcInput in = crowded_input();
  in.has_target = false;
  const ThcOutput out = compose(in, Vec3(0.5, 0.5, 0), paper_task_order(), ThcParams{});
  EXPECT_EQ(out.of(TaskId::kDistance).activation, 0.0);
  EXPECT_EQ(out.of(TaskId::kLos).rows, 0);
  EXPECT_EQ(out.of(TaskId::kCollision).rows, 1);
  EXPECT_EQ(out.of(TaskId::kDistance).accel, Vec3::Zero());
  EXPECT_EQ(out.of(TaskId::kLos).accel, Vec3::Zero());
}

TEST(ThcController, RejectsBadParams) {
  ThcParams params;
  params.los_buffer_m = 0.0;
  EXPECT_THROW(ThcController{params}, InputError);
  params = ThcParams{};
  params.collision_kp = std::nan("");
  EXPECT_THROW(ThcController{params}, InputError);
}

// Theorem 1 in simulation: one aux UAV (double integrator, 3 m/s^2 per axis, 3 m/s) holds the
// front viewpoint of a static or slowly moving main UAV by Tasks 1, 2 and 4 (PID), while an
// obstacle of radius 1 m sweeps across the LoS at a fraction f of its length, a vertical offset
// dz and a speed v. With Task 3 on, the FoV cone never meets the obstacle
// (cone_sphere_clearance > 0 at every step); with Task 3 off, every one of these cases is
// occluded at some step, so the assertion has teeth.
struct SweepResult {
  double min_cone_clearance_m;
  int occluded_steps;
};

SweepResult sweep_obstacle(double fraction, double speed_mps, double dz_m, double main_speed_mps, bool los_on) {
  const double alpha = 5.0, dt = 0.1;
  const ViewpointParams view_params;
  UavState main;
  main.p = Vec3(11, 11, 8);
  main.v = Vec3(0, main_speed_mps, 0);
  const Vec3 heading = Vec3::UnitX();
  UavState aux;
  aux.p = viewpoint(View::kFront, main.p, heading, alpha, view_params);
  Obstacle obstacle;
  obstacle.radius = 1.0;
  obstacle.velocity = Vec3(0, speed_mps, 0);
  const double lead_m = 6.0;
  obstacle.center = aux.p + fraction * (main.p - aux.p) + Vec3(0, -lead_m, dz_m);
  const int steps = static_cast<int>(2.0 * lead_m / speed_mps / dt) + 50;
  ThcController controller(ThcParams{}, los_on ? paper_task_order() : without(paper_task_order(), {TaskId::kLos}));
  PidReach pid;
  const MotionBounds bounds{3.0, 3.0};
  SweepResult result{std::numeric_limits<double>::infinity(), 0};
  for (int k = 0; k <= steps; ++k) {
    Obstacle now = obstacle;
    now.center = obstacle.center_at(k * dt);
    const double clearance = cone_sphere_clearance(make_fov_cone(aux.p, main.p, kHalfAngle), now.center, now.radius);
    result.min_cone_clearance_m = std::min(result.min_cone_clearance_m, clearance);
    if (clearance <= 0.0) ++result.occluded_steps;
    ThcInput in;
    in.self = aux;
    in.has_target = true;
    in.target = main;
    in.other_uavs = {main};
    in.obstacles = {now};
    in.alpha_m = alpha;
    in.fov_half_angle_rad = kHalfAngle;
    const Vec3 goal = viewpoint(View::kFront, main.p, heading, alpha, view_params);
    const ThcOutput out = controller.step(in, pid.accel(aux, goal, dt, main.v), dt);
    aux = step_double_integrator(aux, out.accel, dt, bounds);
    main.p += main.v * dt;
  }
  return result;
}

TEST(Theorem1, ObstacleCrossingTheLosNeverEntersTheFov) {
  struct Case { double fraction, speed, dz, main_speed; };
  std::vector<Case> cases;
  for (const double f : {0.35, 0.45, 0.5}) {
    for (const double v : {0.3, 0.6, 1.0}) {
      for (const double dz : {-0.5, 0.0, 0.5}) cases.push_back({f, v, dz, 0.0});
    }
  }
  for (const double v : {0.6, 1.0}) {
    for (const double dz : {-0.5, 0.0, 0.5}) cases.push_back({0.5, v, dz, 0.2});  // main drifting at 0.2 m/s
  }
  double worst = std::numeric_limits<double>::infinity();
  for (const Case& c : cases) {
    const SweepResult on = sweep_obstacle(c.fraction, c.speed, c.dz, c.main_speed, true);
    const SweepResult off = sweep_obstacle(c.fraction, c.speed, c.dz, c.main_speed, false);
    const std::string label = "f=" + std::to_string(c.fraction) + " v=" + std::to_string(c.speed) +
                              " dz=" + std::to_string(c.dz) + " main=" + std::to_string(c.main_speed);
    EXPECT_EQ(on.occluded_steps, 0) << label << " min clearance " << on.min_cone_clearance_m;
    EXPECT_GT(on.min_cone_clearance_m, 0.0) << label;
    EXPECT_GT(off.occluded_steps, 0) << label;
    worst = std::min(worst, on.min_cone_clearance_m);
  }
  RecordProperty("worst_cone_clearance_m", std::to_string(worst));
}

}  // namespace
}  // namespace sightline::thc

namespace sightline::thc {
namespace {

// A shape's covering spheres give Task 1 one row, its nearest sphere's: the same command as that
// sphere alone, and one activation entry per shape, not per sphere.
TEST(ThcCompose, OneCollisionRowPerShapeItsNearestSphere) {
  ThcInput in;
  in.self.p = Vec3(0, 0, 0);
  in.self.v = Vec3(0.4, 0, 0);
  std::vector<Obstacle> wall;
  for (int i = 0; i < 5; ++i) wall.push_back({Vec3(0.9 + 0.2 * i, 0.3 * (i - 2), 0), 0.4, Vec3::Zero(), 0});
  in.obstacles = wall;
  const TaskStack stack{TaskId::kCollision, TaskId::kReach};
  const ThcOutput grouped = compose(in, Vec3(1, 0, 0), stack, ThcParams{});
  ASSERT_EQ(grouped.collision_row_activation.size(), 1u + 6u);  // the wall, then the six walls of the world
  // The nearest sphere alone, as a listed sphere.
  int nearest = 0;
  for (int i = 1; i < 5; ++i)
    if (wall[i].center.norm() - wall[i].radius < wall[nearest].center.norm() - wall[nearest].radius) nearest = i;
  in.obstacles = {wall[nearest]};
  in.obstacles[0].shape = -1;
  const ThcOutput alone = compose(in, Vec3(1, 0, 0), stack, ThcParams{});
  EXPECT_EQ(grouped.accel, alone.accel);
  EXPECT_EQ(grouped.collision_row_activation, alone.collision_row_activation);
  // Listed spheres keep a row each.
  for (Obstacle& o : wall) o.shape = -1;
  in.obstacles = wall;
  EXPECT_EQ(compose(in, Vec3(1, 0, 0), stack, ThcParams{}).collision_row_activation.size(), 5u + 6u);
}

}  // namespace
}  // namespace sightline::thc
