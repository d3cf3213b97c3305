// Run metrics on a small hand-made trajectory whose answers are known (docs/model.md, "Metrics").
#include "core/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/geometry.h"

namespace sightline {
namespace {

constexpr double kHalfAngle = 20.0 * std::numbers::pi / 180.0;
constexpr double kAlpha = 4.0;
constexpr double kUavRadius = 0.2;

// Six states, 2 m apart along x:
// - main flies straight from (0, 0, 0) to (10, 0, 0);
// - aux 1 flies beside it at y = -(5 + 0.1 k); at k = 3 obstacle 0 (static, (6, -2.5, 0),
//   r = 0.5) sits on its line of sight, wholly inside its FoV cone;
// - aux 2 flies at y = 5; at k = 1 the moving obstacle 1 is at (2, 5.5, 0) with r = 1, so aux 2
//   is inside it (a collision, and its cone's apex is inside a sphere: occluded); at k = 4 aux 2
//   is 0.1 m from the main UAV (a UAV-UAV collision with 0.2 m radii).
Trajectory hand_made() {
  Trajectory traj;
  traj.dt = 0.1;
  traj.p.assign(3, {});
  traj.v.assign(3, {});
  traj.obstacle_centers.assign(2, {});
  traj.obstacle_radius = {0.5, 1.0};
  for (int k = 0; k <= 5; ++k) {
    const double x = 2.0 * k;
    traj.p[0].push_back(Vec3(x, 0, 0));
    traj.p[1].push_back(Vec3(x, -(5.0 + 0.1 * k), 0));
    traj.p[2].push_back(Vec3(x, k == 4 ? 0.1 : 5.0, 0));
    for (auto& v : traj.v) v.push_back(Vec3::Zero());
    traj.obstacle_centers[0].push_back(Vec3(6, -2.5, 0));
    traj.obstacle_centers[1].push_back(k == 1 ? Vec3(2, 5.5, 0) : Vec3(x, 7, 0));
  }
  return traj;
}

TEST(Metrics, HandMadeTrajectory) {
  const Trajectory traj = hand_made();
  const RunMetrics m = compute_metrics(traj, kHalfAngle, kAlpha, kUavRadius);

  // Path lengths: a straight 10 m line; aux 1 slanted; aux 2 with the excursion at k = 4.
  ASSERT_EQ(m.path_length_m.size(), 3u);
  EXPECT_NEAR(m.path_length_m[0], 10.0, 1e-12);
  EXPECT_NEAR(m.path_length_m[1], 5.0 * std::hypot(2.0, 0.1), 1e-12);
  EXPECT_NEAR(m.path_length_m[2], 6.0 + 2.0 * std::hypot(2.0, 4.9), 1e-12);

  // Distance errors against alpha = 4: aux 1 is 5 + 0.1 k away -> 1 + 0.1 k.
  ASSERT_EQ(m.aux.size(), 2u);
  EXPECT_NEAR(m.aux[0].distance_error_max_m, 1.5, 1e-12);
  EXPECT_NEAR(m.aux[0].distance_error_mean_m, 1.25, 1e-12);
  // Aux 2: 5 m (error 1) except 0.1 m at k = 4 (error 3.9).
  EXPECT_NEAR(m.aux[1].distance_error_max_m, 3.9, 1e-12);
  EXPECT_NEAR(m.aux[1].distance_error_mean_m, (5 * 1.0 + 3.9) / 6.0, 1e-12);

  // Occlusion: aux 1 only at k = 3, with the whole obstacle inside its cone; aux 2 only at k = 1.
  const std::vector<bool> aux1 = {false, false, false, true, false, false};
  const std::vector<bool> aux2 = {false, true, false, false, false, false};
  EXPECT_EQ(m.aux[0].occluded, aux1);
  EXPECT_EQ(m.aux[1].occluded, aux2);
  EXPECT_NEAR(m.aux[0].occluded_percent, 100.0 / 6.0, 1e-12);
  EXPECT_NEAR(m.aux[1].occluded_percent, 100.0 / 6.0, 1e-12);
  EXPECT_EQ(m.occluded, (std::vector<bool>{false, true, false, true, false, false}));
  EXPECT_NEAR(m.occluded_percent, 100.0 / 3.0, 1e-12);
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(m.aux[0].intersection_volume_m3[k] > 0.0, k == 3) << k;
    EXPECT_EQ(m.aux[1].intersection_volume_m3[k] > 0.0, k == 1) << k;
  }
  EXPECT_NEAR(m.aux[0].intersection_volume_m3[3], 4.0 / 3.0 * std::numbers::pi * 0.125, 1e-12);
  // Aux 2 at k = 1 looks along -y from inside obstacle 1 (center 0.5 m behind the apex).
  const FovCone cone = make_fov_cone(Vec3(2, 5, 0), Vec3(2, 0, 0), kHalfAngle);
  EXPECT_GT(m.aux[1].intersection_volume_m3[1], 0.0);
  EXPECT_DOUBLE_EQ(m.aux[1].intersection_volume_m3[1],
                   intersection_volume(cone, Vec3(2, 5.5, 0), 1.0));

  // Clearances, each body's surface against the 0.2 m UAV radius: aux 2's center is 0.5 m inside
  // obstacle 1 at k = 1 (-0.5 - 0.2); main and aux 2 are 0.1 m apart at k = 4 (0.1 - 2 * 0.2).
  // Aux 1 is nearest to obstacle 0 at k = 3 (2.8 - 0.5 - 0.2).
  ASSERT_EQ(m.min_clearance_m.size(), 3u);
  EXPECT_NEAR(m.min_clearance_m[0], -0.3, 1e-12);
  EXPECT_NEAR(m.min_clearance_m[1], 2.1, 1e-12);
  EXPECT_NEAR(m.min_clearance_m[2], -0.7, 1e-12);
  EXPECT_EQ(m.collisions, 2);
}

TEST(Metrics, PointUavsClearBodiesByTheirSurfaces) {
  const Trajectory traj = hand_made();
  const RunMetrics points = compute_metrics(traj, kHalfAngle, kAlpha, 0.0);
  EXPECT_NEAR(points.min_clearance_m[0], 0.1, 1e-12);   // main: only aux 2 at k = 4
  EXPECT_NEAR(points.min_clearance_m[1], 2.3, 1e-12);   // aux 1: obstacle 0 at k = 3
  EXPECT_NEAR(points.min_clearance_m[2], -0.5, 1e-12);  // aux 2: obstacle 1 at k = 1
  EXPECT_EQ(points.collisions, 1);
}

// One rule for every body: a UAV 0.1 m from a sphere's surface and 0.1 m from a box's face has the
// same clearance to each, 0.1 m minus its radius, and collides with either once its radius
// passes 0.1 m.
TEST(Metrics, SpheresAndShapesCollideByOneRule) {
  const auto flown_past = [](bool as_box) {
    Trajectory traj;
    traj.p = {{Vec3(0, 0, 0), Vec3(0.05, 0, 0)}, {Vec3(10, 10, 0), Vec3(10, 10, 0)}};
    if (as_box) {
      Shape box;
      box.type = ShapeType::kBox;
      box.box.center = Vec3(0.6, 0, 0);  // its -x face at x = 0.1
      box.box.half_extents_m = Vec3(0.5, 0.5, 0.5);
      traj.shapes = {box};
    } else {
      traj.obstacle_centers = {{Vec3(0.6, 0, 0), Vec3(0.6, 0, 0)}};  // its surface at x = 0.1
      traj.obstacle_radius = {0.5};
    }
    return traj;
  };
  for (const double radius : {0.0, 0.03, 0.07, 0.25, 0.5}) {
    const RunMetrics sphere = compute_metrics(flown_past(false), kHalfAngle, kAlpha, radius);
    const RunMetrics box = compute_metrics(flown_past(true), kHalfAngle, kAlpha, radius);
    EXPECT_NEAR(sphere.min_clearance_m[0], 0.05 - radius, 1e-12) << radius;
    EXPECT_NEAR(box.min_clearance_m[0], 0.05 - radius, 1e-12) << radius;
    EXPECT_EQ(sphere.collisions, box.collisions) << radius;
    EXPECT_EQ(sphere.collisions, radius > 0.1 ? 2 : radius > 0.05 ? 1 : 0) << radius;
  }
}

TEST(Metrics, AuxOnTheMainUavDoesNotThrow) {
  Trajectory traj;
  traj.p = {{Vec3(1, 1, 1), Vec3(3, 3, 3)}, {Vec3(1, 1, 1), Vec3(0, 0, 0)}};
  traj.obstacle_centers = {{Vec3(3, 3, 3.5), Vec3(9, 9, 9)}};
  traj.obstacle_radius = {1.0};
  const RunMetrics m = compute_metrics(traj, kHalfAngle, 0.0);
  EXPECT_FALSE(m.aux[0].occluded[0]);  // a point outside every obstacle
  EXPECT_EQ(m.aux[0].intersection_volume_m3[0], 0.0);
  EXPECT_NEAR(m.aux[0].distance_error_max_m, std::sqrt(27.0), 1e-12);
  EXPECT_NEAR(m.path_length_m[0], std::sqrt(12.0), 1e-12);
}

TEST(Metrics, NothingToClearIsInfinite) {
  Trajectory traj;
  traj.p = {{Vec3(0, 0, 0), Vec3(1, 0, 0)}};
  const RunMetrics m = compute_metrics(traj, kHalfAngle, kAlpha);
  EXPECT_TRUE(std::isinf(m.min_clearance_m[0]));
  EXPECT_EQ(m.collisions, 0);
  EXPECT_EQ(m.occluded_percent, 0.0);
}

// The commands' smoothness by hand: aux 1 holds (1, 0, 0) then steps to (1, 2, 0) once; the
// main UAV ramps x by 0.5 per step; aux 2 has no commands' change.
TEST(Metrics, SmoothnessOfTheCommands) {
  Trajectory t = hand_made();
  t.u.assign(3, {});
  for (int k = 0; k < 5; ++k) {
    t.u[0].push_back(Vec3(0.5 * k, 0, 0));
    t.u[1].push_back(k < 3 ? Vec3(1, 0, 0) : Vec3(1, 2, 0));
    t.u[2].push_back(Vec3(0, 0, -1));
  }
  const RunMetrics m = compute_metrics(t, kHalfAngle, kAlpha, kUavRadius);
  // Four changes each: main 0.5 every step; aux 1 one change of 2.
  EXPECT_DOUBLE_EQ(m.control_change_mean_mps2[0], 0.5);
  EXPECT_DOUBLE_EQ(m.jerk_squared_mean_m2_per_s6[0], 25.0);  // (0.5 / 0.1)^2
  EXPECT_DOUBLE_EQ(m.control_change_mean_mps2[1], 0.5);
  EXPECT_NEAR(m.jerk_squared_mean_m2_per_s6[1], 400.0 / 4, 1e-9);  // (2 / 0.1)^2 once in four
  EXPECT_EQ(m.control_change_mean_mps2[2], 0.0);
  EXPECT_EQ(m.jerk_squared_mean_m2_per_s6[2], 0.0);
  // Without commands both are 0.
  const RunMetrics none = compute_metrics(hand_made(), kHalfAngle, kAlpha, kUavRadius);
  EXPECT_EQ(none.control_change_mean_mps2, std::vector<double>(3, 0.0));
}

TEST(Metrics, RejectsInconsistentInput) {
  const auto expect_rejected = [](const Trajectory& traj, const char* what) {
    try {
      compute_metrics(traj, kHalfAngle, kAlpha);
      ADD_FAILURE() << "accepted: " << what;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  Trajectory t = hand_made();
  t.p[2].pop_back();
  expect_rejected(t, "p[2]");
  t = hand_made();
  t.v[1].pop_back();
  expect_rejected(t, "v[1]");
  t = hand_made();
  t.obstacle_centers[1].push_back(Vec3::Zero());
  expect_rejected(t, "obstacle_centers[1]");
  t = hand_made();
  t.u.assign(3, std::vector<Vec3>(5, Vec3::Zero()));
  t.u[1].pop_back();
  expect_rejected(t, "u[1]: needs one command per step (5) (got 4)");
  t = hand_made();
  t.obstacle_radius.pop_back();
  expect_rejected(t, "obstacle_centers");
  t = hand_made();
  t.obstacle_radius[0] = -1.0;
  expect_rejected(t, "obstacle_radius[0]");
  t = hand_made();
  t.p[1][2].x() = std::nan("");
  expect_rejected(t, "p[1]");
  expect_rejected(Trajectory{}, "p:");
  EXPECT_THROW(compute_metrics(hand_made(), 0.0, kAlpha), InputError);
  EXPECT_THROW(compute_metrics(hand_made(), kHalfAngle, -1.0), InputError);
  EXPECT_THROW(compute_metrics(hand_made(), kHalfAngle, kAlpha, -0.1), InputError);
}

}  // namespace
}  // namespace sightline
