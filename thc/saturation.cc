#include "thc/saturation.h"

#include <algorithm>
#include <cmath>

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
  // |q + s e| <= R with q = v + p dt, e = d dt: the larger root of |e|^2 s^2 + 2 (q.e) s + |q|^2 - R^2.
  const Vec3 q = velocity + prefix * dt_s;
  const Vec3 e = direction * dt_s;
  const double ee = e.squaredNorm();
  if (ee > 0.0 && std::isfinite(bounds.max_speed)) {
    const double radius = std::max(bounds.max_speed, velocity.norm());
    const double qe = q.dot(e);
    const double c = std::min(0.0, q.squaredNorm() - radius * radius);
    s = std::min(s, (-qe + std::sqrt(qe * qe - ee * c)) / ee);
  }
  return std::clamp(s, 0.0, 1.0);
}

}  // namespace sightline::thc
