#include "core/types.h"

#include <algorithm>

#include "core/dynamics.h"

namespace sightline {

Vec3 clamp_accel(const Vec3& u, const MotionBounds& bounds) {
  return Vec3(clamp_axis(u.x(), bounds.max_accel), clamp_axis(u.y(), bounds.max_accel),
              clamp_axis(u.z(), bounds.max_accel));
}

UavState step_double_integrator(const UavState& s, const Vec3& u, double dt, const MotionBounds& bounds,
                                double drag_per_m) {
  double p[3], v[3], a[3];
  for (int i = 0; i < 3; ++i) {
    p[i] = s.p[i];
    v[i] = s.v[i];
    a[i] = clamp_axis(u[i], bounds.max_accel);
  }
  if (drag_per_m == 0.0) {
    step_model(p, v, a, dt, bounds.max_speed);
  } else {
    step_model_drag(p, v, a, dt, bounds.max_speed, drag_per_m);
  }
  UavState next;
  next.p = Vec3(p[0], p[1], p[2]);
  next.v = Vec3(v[0], v[1], v[2]);
  return next;
}

}  // namespace sightline
