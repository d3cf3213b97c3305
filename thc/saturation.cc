#include "thc/saturation.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace sightline::thc {

double feasible_scale(const Vec3& prefix, const Vec3& direction, const Vec3& velocity, double dt_s,
                      const MotionBounds& bounds) {
  double s = 1.0;
  const double a = bounds.max_accel;
  for (int i = 0; i < 3; ++i) {
    const double d = direction[i];
    if (d > 0.0) s = std::min(s, (a - prefix[i]) / d);
    if (d < 0.0) s = std::min(s, (-a - prefix[i]) / d);
  }
  // The speed bound as a bound on this step's acceleration along the velocity: a.v^ <= (v_max - |v|) / dt
  // (turning stays free: the plant's speed clamp takes the second-order rest).
  const double speed = velocity.norm();
  if (speed > 0.0 && std::isfinite(bounds.max_speed)) {
    const Vec3 along = velocity / speed;
    const double room = std::max(0.0, bounds.max_speed - speed) / dt_s - prefix.dot(along);
    const double rate = direction.dot(along);
    if (rate > 0.0) s = std::min(s, room / rate);
  }
  return std::clamp(s, 0.0, 1.0);
}

void saturate_levels(std::span<Vec3* const> levels, const Vec3& velocity, double dt_s, const MotionBounds& bounds,
                     std::span<double> scale) {
  SIGHTLINE_ASSERT(scale.size() >= levels.size(), "a scale per level");
  Vec3 prefix = Vec3::Zero();
  bool full = false;
  for (std::size_t l = 0; l < levels.size(); ++l) {
    Vec3& level = *levels[l];
    scale[l] = full ? 0.0 : feasible_scale(prefix, level, velocity, dt_s, bounds);
    if (scale[l] < 1.0) {
      level *= scale[l];
      full = true;
    }
    prefix += level;
  }
}

}  // namespace sightline::thc
