#include "core/types.h"

#include <algorithm>

namespace sightline {

Vec3 clamp_accel(const Vec3& u, const MotionBounds& bounds) {
  return u.cwiseMax(-bounds.max_accel).cwiseMin(bounds.max_accel);
}

UavState step_double_integrator(const UavState& s, const Vec3& u, double dt, const MotionBounds& bounds) {
  UavState next;
  next.v = s.v + clamp_accel(u, bounds) * dt;
  const double speed = next.v.norm();
  if (speed > bounds.max_speed) next.v *= bounds.max_speed / speed;
  next.p = s.p + next.v * dt;
  return next;
}

}  // namespace sightline
