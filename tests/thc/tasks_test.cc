#include "thc/tasks.h"

#include <cmath>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "tests/uniform.h"

#include "core/geometry.h"

namespace sightline::thc {
namespace {

using sightline::testing::Uniform;

constexpr double kHalfAngle = 15.0 * M_PI / 180.0;

double clearance(const Vec3& self, const Vec3& target, const Vec3& c, double r) {
  return los_points(make_fov_cone(self, target, kHalfAngle), c, r).los_clearance_m;
}

template <typename F>
Vec3 central_gradient(F f, const Vec3& x, double h = 1e-6) {
  Vec3 g;
  for (int i = 0; i < 3; ++i) {
    Vec3 e = Vec3::Zero();
    e[i] = h;
    g[i] = (f(x + e) - f(x - e)) / (2 * h);
  }
  return g;
}

TEST(RadialDistanceTask, JacobianRateAndDriftMatchFiniteDifferences) {
  Uniform u(1, 0x7443u);
  for (int trial = 0; trial < 50; ++trial) {
    UavState self{u.vec(-5, 5), u.vec(-2, 2)};
    const Vec3 c = u.vec(-5, 5), vc = u.vec(-1, 1), ac = u.vec(-1, 1), a = u.vec(-2, 2);
    const double offset = u(0.5, 2.0);
    if ((self.p - c).norm() < 0.5) continue;
    const TaskRow row = radial_distance_task(self, c, vc, ac, offset);
    const auto x_at = [&](double t) {
      return (self.p + self.v * t + 0.5 * a * t * t - (c + vc * t + 0.5 * ac * t * t)).norm() - offset;
    };
    EXPECT_NEAR(row.value, x_at(0), 1e-14);
    const Vec3 fd = central_gradient([&](const Vec3& p) { return (p - c).norm() - offset; }, self.p);
    EXPECT_NEAR((row.jacobian - fd).norm(), 0.0, 1e-8);
    const double h = 1e-4;
    EXPECT_NEAR(row.rate, (x_at(h) - x_at(-h)) / (2 * h), 1e-7);
    const double xdd = (x_at(h) - 2 * x_at(0) + x_at(-h)) / (h * h);
    EXPECT_NEAR(row.jacobian.dot(a) + row.drift, xdd, 1e-4);
  }
}

// The LoS clearance gradients against central differences, in the three regimes of p1:
// inside the segment, clamped at the aux UAV (obstacle behind the camera) and clamped at the
// main UAV (obstacle beyond it).
TEST(LosClearanceGradient, MatchesFiniteDifferencesInEveryRegime) {
  Uniform u(2, 0x7443u);
  int counted[3] = {0, 0, 0};
  for (int trial = 0; trial < 600; ++trial) {
    const Vec3 self = u.vec(-5, 5);
    const Vec3 target = self + u.vec(-5, 5);
    const double length = (target - self).norm();
    if (length < 1.0) continue;
    const Vec3 axis = (target - self) / length;
    const double s = u(-0.6, 1.6) * length;
    Vec3 perp = axis.cross(u.vec(-1, 1));
    if (perp.norm() < 0.1) continue;
    perp.normalize();
    const Vec3 c = self + s * axis + u(0.2, 3.0) * perp;
    const double r = u(0.3, 1.5);
    // Stay away from the kinks of the clamp (s = 0, s = L), where the derivative jumps.
    if (std::abs(s) < 0.05 * length || std::abs(s - length) < 0.05 * length) continue;
    const int regime = s < 0 ? 0 : (s > length ? 2 : 1);
    ++counted[regime];
    const LosClearanceGradient g = los_clearance_gradient(self, target, c, r, kHalfAngle);
    EXPECT_NEAR(g.points.los_clearance_m, clearance(self, target, c, r), 1e-14);
    const Vec3 fd_self = central_gradient([&](const Vec3& p) { return clearance(p, target, c, r); }, self);
    const Vec3 fd_target = central_gradient([&](const Vec3& p) { return clearance(self, p, c, r); }, target);
    const Vec3 fd_center = central_gradient([&](const Vec3& p) { return clearance(self, target, p, r); }, c);
    EXPECT_NEAR((g.d_self - fd_self).norm(), 0.0, 1e-7) << "regime " << regime;
    EXPECT_NEAR((g.d_target - fd_target).norm(), 0.0, 1e-7) << "regime " << regime;
    EXPECT_NEAR((g.d_center - fd_center).norm(), 0.0, 1e-7) << "regime " << regime;
  }
  for (const int n : counted) EXPECT_GT(n, 30);
}

TEST(LosClearanceTask, RateIncludesMovingTargetAndObstacle) {
  Uniform u(3, 0x7443u);
  for (int trial = 0; trial < 50; ++trial) {
    const UavState self{u.vec(-3, 3), u.vec(-1, 1)};
    const UavState target{self.p + Vec3(5, 0, 1) + u.vec(-1, 1), u.vec(-1, 1)};
    Obstacle obs;
    obs.center = 0.5 * (self.p + target.p) + u.vec(-2, 2);
    obs.radius = 0.8;
    obs.velocity = u.vec(-1, 1);
    const TaskRow row = los_clearance_task(self, target, Vec3::Zero(), obs, kHalfAngle);
    const auto x_at = [&](double t) {
      return clearance(self.p + self.v * t, target.p + target.v * t, obs.center + obs.velocity * t, obs.radius);
    };
    const double h = 1e-6;
    EXPECT_NEAR(row.rate, (x_at(h) - x_at(-h)) / (2 * h), 1e-6);
  }
}

// cone_sphere_clearance >= cos(b) (los_clearance + r) - r for every configuration, so the
// shifted threshold of Task 3 keeps the whole cone clear.
TEST(ConeClearanceLowerBound, HoldsForRandomConfigurations) {
  Uniform u(4, 0x7443u);
  int near_tight = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const Vec3 self = u.vec(-5, 5);
    const Vec3 target = self + u.vec(-6, 6);
    if ((target - self).norm() < 0.5) continue;
    const Vec3 c = self + u.vec(-8, 8);
    const double r = u(0.2, 2.0);
    const double half_angle = u(0.05, 0.7);
    const FovCone cone = make_fov_cone(self, target, half_angle);
    const double los = los_points(cone, c, r).los_clearance_m;
    const double exact = cone_sphere_clearance(cone, c, r);
    const double bound = cone_clearance_lower_bound(los, r, half_angle);
    EXPECT_GE(exact, bound - 1e-12) << trial;
    if (los >= 0.3 + los_cone_correction_m(r, half_angle)) {
      EXPECT_GE(exact, 0.3 * std::cos(half_angle) - 1e-12);
    }
    if (exact - bound < 1e-3) ++near_tight;
  }
  EXPECT_GT(near_tight, 100);  // the bound is attained (lateral region), not just loose
}

}  // namespace
}  // namespace sightline::thc
