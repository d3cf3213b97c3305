// Task 3 acts only on what can occlude (the exact cone/sphere clearance gates the paper's row),
// leaves Theorem 1's row unchanged where the centre projects inside the LoS, switches rows on and
// off continuously, and places its zone by the margin mode.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>

#include "core/geometry.h"
#include "tests/uniform.h"
#include "thc/controller.h"
#include "thc/tasks.h"

namespace sightline::thc {
namespace {

constexpr double kHalfAngle = 15.0 * M_PI / 180.0;

// The aux UAV at the origin looking along +x at the main UAV 5 m away; one obstacle.
ThcInput los_input(const Vec3& center, double radius) {
  ThcInput in;
  in.has_target = true;
  in.target.p = Vec3(5, 0, 0);
  in.obstacles = {Obstacle{center, radius, Vec3::Zero()}};
  in.fov_half_angle_rad = kHalfAngle;
  in.los_margin_m = 0.3;
  return in;
}

TaskStack only_los() { return {TaskId::kLos, TaskId::kReach}; }

double paper_activation(const ThcInput& in, const ThcParams& params) {
  const Obstacle& o = in.obstacles[0];
  const TaskRow row = los_clearance_task(in.self, in.target, Vec3::Zero(), o, in.fov_half_angle_rad);
  return zone_activation(los_zone(params, in.los_margin_m, o.radius, in.fov_half_angle_rad), row.value);
}

TEST(LosGating, SphereWellBeyondTheMainUavGivesNoRow) {
  // 3.5 m behind the main UAV on the axis: the paper's clearance (p1 clamped to the main UAV)
  // counts the base rim in every direction and would activate the row; the sphere cannot reach
  // the finite cone within the zone.
  const ThcInput in = los_input(Vec3(8.5, 0, 0), 1.0);
  const ThcParams params;
  ASSERT_GT(paper_activation(in, params), 0.0);
  const ThcOutput out = compose(in, Vec3::Zero(), only_los(), params);
  EXPECT_EQ(out.of(TaskId::kLos).rows, 0);
  EXPECT_EQ(out.los_row_activation[0], 0.0);
  EXPECT_EQ(out.accel, Vec3::Zero());
}

TEST(LosGating, SphereAcrossTheMiddleOfTheLosGivesARow) {
  const ThcInput in = los_input(Vec3(2.5, 0.9, 0), 0.8);
  const ThcOutput out = compose(in, Vec3::Zero(), only_los(), ThcParams{});
  EXPECT_EQ(out.of(TaskId::kLos).rows, 1);
  EXPECT_EQ(out.los_row_activation[0], 1.0);
  EXPECT_GT(out.accel.norm(), 0.1);
}

TEST(LosGating, RowUnchangedWhereTheCentreProjectsInsideTheSegment) {
  testing::Uniform rng(3, 5);
  const ThcParams params;
  int active = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const Vec3 c(rng(0.05, 4.95), rng(-3, 3), rng(-3, 3));
    const ThcInput in = los_input(c, rng(0.2, 1.5));
    const ThcOutput out = compose(in, Vec3::Zero(), only_los(), params);
    const double h = paper_activation(in, params);
    EXPECT_EQ(out.los_row_activation[0], h) << "trial " << trial << " c " << c.transpose();
    active += h > 0.0;
  }
  EXPECT_GT(active, 500);  // the draw exercises active rows, not only absent ones
}

// Largest change of Task 3's command while the obstacle slides from `from` to `to`.
double largest_change(const Vec3& from, const Vec3& to, double radius, int steps) {
  const ThcParams params;
  double worst = 0.0;
  Vec3 previous = compose(los_input(from, radius), Vec3::Zero(), only_los(), params).accel;
  for (int i = 1; i <= steps; ++i) {
    const Vec3 c = from + (to - from) * (static_cast<double>(i) / steps);
    const Vec3 a = compose(los_input(c, radius), Vec3::Zero(), only_los(), params).accel;
    worst = std::max(worst, (a - previous).norm());
    previous = a;
  }
  return worst;
}

TEST(LosGating, CommandIsContinuousAcrossTheGate) {
  // Behind the main UAV, from inside the zone (the sphere overlapping the cone's base) out past
  // the point where the exact clearance takes over from the paper's and then past the zone's
  // edge, along the axis and obliquely. Ten times finer steps must give about ten times smaller
  // changes: nothing jumps.
  for (const auto& [from, to] : {std::pair{Vec3(5.6, 0.3, 0), Vec3(9.5, 0.3, 0)},
                                 std::pair{Vec3(5.4, 0.2, 0.1), Vec3(8.0, 3.0, 1.5)}}) {
    const double coarse = largest_change(from, to, 0.8, 2000), fine = largest_change(from, to, 0.8, 20000);
    EXPECT_GT(coarse, 0.0);  // the command does change along the way
    EXPECT_LT(fine, 0.2 * coarse) << "coarse " << coarse << ", fine " << fine;
    EXPECT_LT(coarse, 0.1) << from.transpose();
  }
}

TEST(LosZones, ConeSafeAndPaperMargins) {
  ThcParams params;
  const double gamma = 0.3, r = 1.0;
  const LosZone ours = los_zone(params, gamma, r, kHalfAngle);
  EXPECT_NEAR(ours.full_m, gamma + r * (1.0 / std::cos(kHalfAngle) - 1.0), 1e-15);
  EXPECT_EQ(ours.off_m, ours.full_m + params.los_buffer_m);
  EXPECT_EQ(ours.target_m, ours.off_m);
  params.los_margin = LosMargin::kPaper;
  const LosZone paper = los_zone(params, gamma, r, kHalfAngle);
  EXPECT_EQ(paper.full_m, 0.0);
  EXPECT_EQ(paper.off_m, gamma);
  EXPECT_EQ(paper.target_m, gamma);
  EXPECT_EQ(zone_activation(paper, gamma), 0.0);
  EXPECT_EQ(zone_activation(paper, 0.0), 1.0);
  EXPECT_GT(zone_activation(paper, 0.5 * gamma), 0.0);
}

}  // namespace
}  // namespace sightline::thc
