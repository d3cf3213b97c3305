// Task variables of the THC layer and their Jacobians (paper Section IV-A, Tasks 1-3).
//
// Every task here is a scalar x(p_self, other bodies). At acceleration level the UAV (a double
// integrator) sees  xdd = J a_self + drift,  where J = dx/dp_self and drift collects the motion of
// the other bodies and the curvature term Jdot v.
#pragma once

#include <optional>

#include "core/geometry.h"
#include "core/types.h"

namespace sightline::thc {

/// One scalar task at the current state.
struct TaskRow {
  double value = 0.0;            ///< x
  Vec3 jacobian = Vec3::Zero();  ///< dx / dp_self
  double rate = 0.0;             ///< dx/dt with every body moving at its current velocity
  double drift = 0.0;            ///< xdd - J a_self (0 where not modelled, see each function)
};

/// x = ||p_self - c|| - offset_m: the distance to a sphere's surface (Task 1, offset = radius +
/// margin) or to the main UAV minus alpha (Task 2). J is the unit vector from c to p_self.
/// drift = |v_rel,perp|^2 / ||p - c|| - J a_c exactly (a_c = c_accel). When p_self == c the
/// direction is undefined and +z is used.
TaskRow radial_distance_task(const UavState& self, const Vec3& c, const Vec3& c_velocity, const Vec3& c_accel,
                             double offset_m);

/// x = side (p_self[axis] - plane_m): the distance to a wall on one axis, side = +1 for a wall
/// below (the floor, the min faces) and -1 for one above. J = side e_axis, drift = 0. An infinite
/// plane gives x = +inf (no wall).
TaskRow wall_task(const UavState& self, int axis, double plane_m, double side);

/// The paper's LoS clearance (core/geometry.h los_points, the cone from self to target) and its
/// gradients with respect to the three points it depends on. With s the axial coordinate of the
/// obstacle center c, L = ||target - self||, u the unit axis, n the unit vector p1 -> c,
/// rho = ||c - p1|| and k = tan(half angle), clearance = rho - r - k clamp(s, 0, L) and
///   0 < s < L:  d_self = -(1 - s/L) n + k (u + rho/L n),  d_center = n - k u;
///   s <= 0:     d_self = -n,                             d_center = n;
///   s >= L:     d_self = k u,                            d_center = n;
/// d_target = -(d_self + d_center) (translating all three points changes nothing).
struct LosClearanceGradient {
  LosPoints points;
  Vec3 d_self = Vec3::Zero();
  Vec3 d_target = Vec3::Zero();
  Vec3 d_center = Vec3::Zero();
};
LosClearanceGradient los_clearance_gradient(const Vec3& self, const Vec3& target, const Vec3& center,
                                            double radius_m, double half_angle_rad);

/// Task 3 row for one obstacle: x = los_clearance_m, J = d_self, rate from the velocities of all
/// three bodies (moving obstacles and a moving main UAV included), drift = d_target . a_target
/// (the Jdot v curvature term is not modelled). Requires self != target.
TaskRow los_clearance_task(const UavState& self, const UavState& target, const Vec3& target_accel,
                           const Obstacle& obstacle, double half_angle_rad);

/// Task 3's two clearances with every body extrapolated `horizon_s` ahead at constant velocity:
/// self, target and the obstacle's center each at p + horizon_s v (the cone moves with the two
/// UAVs). `los_clearance_m` is the paper's (los_points), `cone_clearance_m` the exact
/// cone/sphere one (cone_sphere_clearance). horizon_s = 0 gives the current clearances exactly.
/// Empty when the predicted self and target are within 1e-9 m (no cone to predict).
struct LosPrediction {
  double los_clearance_m = 0.0;
  double cone_clearance_m = 0.0;
};
std::optional<LosPrediction> predicted_los_clearance(const UavState& self, const UavState& target,
                                                     const Obstacle& obstacle, double half_angle_rad,
                                                     double horizon_s);

/// Lower bound of the exact cone/sphere clearance by the paper's clearance:
///   cone_sphere_clearance >= cos(b) (los_clearance + r) - r,   b = half angle.
/// (Lateral part: the distance to the slant surface is (rho - k s) cos b; behind the apex the
/// distance to the cone is at least ||c - apex|| cos b; beyond the base it is at least
/// ||c - main|| - L k.) Hence los_clearance >= gamma + r (1/cos b - 1) implies a cone clearance of
/// at least gamma cos b > 0: this is the threshold shift Task 3 uses so that the whole cone, not
/// only p2, stays clear.
double cone_clearance_lower_bound(double los_clearance_m, double radius_m, double half_angle_rad);

/// The threshold shift r (1/cos b - 1) of cone_clearance_lower_bound.
double los_cone_correction_m(double radius_m, double half_angle_rad);

}  // namespace sightline::thc
