// Basic 3-D types and the UAV double-integrator model (docs/model.md, "UAV model").
#pragma once

#include <Eigen/Core>

namespace sightline {

using Vec3 = Eigen::Vector3d;

/// Position and velocity of one UAV (the paper's configuration q plus its rate).
struct UavState {
  Vec3 p = Vec3::Zero();
  Vec3 v = Vec3::Zero();
};

/// Actuation limits. Acceleration is bounded per axis (a box, as the sampler's noise is per axis);
/// speed is bounded in norm.
struct MotionBounds {
  double max_accel = 3.0;  ///< m/s^2, per axis
  double max_speed = 3.0;  ///< m/s, norm
};

/// Clamps u to the acceleration box.
Vec3 clamp_accel(const Vec3& u, const MotionBounds& bounds);

/// One step of the paper's eq. (1): v <- v + u*dt (then the speed bound), then p <- p + v*dt.
/// u is clamped to the bounds first. With drag_per_m = c > 0, the airframe's quadratic drag
/// -c |v| v joins u (core/dynamics.h); c = 0 is the paper's model, operation for operation.
UavState step_double_integrator(const UavState& s, const Vec3& u, double dt, const MotionBounds& bounds,
                                double drag_per_m = 0.0);

/// Spherical obstacle, static or moving at constant velocity.
struct Obstacle {
  Vec3 center = Vec3::Zero();    ///< at t = 0
  double radius = 1.0;           ///< m
  Vec3 velocity = Vec3::Zero();  ///< m/s
  /// The scene's shape this sphere is part of the covering set of (core/shapes.h); -1 for a
  /// sphere listed as one.
  int shape = -1;

  Vec3 center_at(double t_s) const { return center + velocity * t_s; }
};

}  // namespace sightline
