#include "thc/tasks.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sightline::thc {

TaskRow radial_distance_task(const UavState& self, const Vec3& c, const Vec3& c_velocity, const Vec3& c_accel,
                             double offset_m) {
  TaskRow row;
  const Vec3 rel = self.p - c;
  const double dist = rel.norm();
  row.value = dist - offset_m;
  row.jacobian = dist > 1e-12 ? Vec3(rel / dist) : Vec3::UnitZ();
  const Vec3 v_rel = self.v - c_velocity;
  row.rate = row.jacobian.dot(v_rel);
  const double tangential_sq = std::max(0.0, v_rel.squaredNorm() - row.rate * row.rate);
  row.drift = (dist > 1e-12 ? tangential_sq / dist : 0.0) - row.jacobian.dot(c_accel);
  return row;
}

TaskRow wall_task(const UavState& self, int axis, double plane_m, double side) {
  TaskRow row;
  row.value = std::isfinite(plane_m) ? side * (self.p[axis] - plane_m) : std::numeric_limits<double>::infinity();
  row.jacobian[axis] = side;
  row.rate = side * self.v[axis];
  return row;
}

LosClearanceGradient los_clearance_gradient(const Vec3& self, const Vec3& target, const Vec3& center,
                                            double radius_m, double half_angle_rad) {
  LosClearanceGradient g;
  const FovCone cone = make_fov_cone(self, target, half_angle_rad);
  g.points = los_points(cone, center, radius_m);
  const Vec3& u = cone.axis;
  const Vec3& n = g.points.direction;
  const double length = cone.length_m;
  const double k = std::tan(half_angle_rad);
  const double s = (center - self).dot(u);
  g.d_center = n;
  if (s <= 0.0) {
    g.d_self = -n;
  } else if (s >= length) {
    g.d_self = k * u;
  } else {
    const double rho = (center - g.points.p1).norm();
    g.d_self = -(1.0 - s / length) * n + k * (u + (rho / length) * n);
    g.d_center -= k * u;
  }
  g.d_target = -(g.d_self + g.d_center);
  return g;
}

TaskRow los_clearance_task(const UavState& self, const UavState& target, const Vec3& target_accel,
                           const Obstacle& obstacle, double half_angle_rad) {
  const LosClearanceGradient g =
      los_clearance_gradient(self.p, target.p, obstacle.center, obstacle.radius, half_angle_rad);
  TaskRow row;
  row.value = g.points.los_clearance_m;
  row.jacobian = g.d_self;
  row.rate = g.d_self.dot(self.v) + g.d_target.dot(target.v) + g.d_center.dot(obstacle.velocity);
  row.drift = g.d_target.dot(target_accel);
  return row;
}

std::optional<LosPrediction> predicted_los_clearance(const UavState& self, const UavState& target,
                                                     const Obstacle& obstacle, double half_angle_rad,
                                                     double horizon_s) {
  const Vec3 self_p = self.p + horizon_s * self.v;
  const Vec3 target_p = target.p + horizon_s * target.v;
  if (!((target_p - self_p).norm() > 1e-9)) return std::nullopt;
  const Vec3 center = obstacle.center + horizon_s * obstacle.velocity;
  const FovCone cone = make_fov_cone(self_p, target_p, half_angle_rad);
  LosPrediction out;
  out.los_clearance_m = los_points(cone, center, obstacle.radius).los_clearance_m;
  out.cone_clearance_m = cone_sphere_clearance(cone, center, obstacle.radius);
  return out;
}

double cone_clearance_lower_bound(double los_clearance_m, double radius_m, double half_angle_rad) {
  return std::cos(half_angle_rad) * (los_clearance_m + radius_m) - radius_m;
}

double los_cone_correction_m(double radius_m, double half_angle_rad) {
  return radius_m * (1.0 / std::cos(half_angle_rad) - 1.0);
}

}  // namespace sightline::thc
