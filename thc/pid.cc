#include "thc/pid.h"

#include <cmath>

#include "core/error.h"

namespace sightline::thc {

PidReach::PidReach(PidGains gains) : gains_(gains) {
  const auto ok = [](double g) { return std::isfinite(g) && g >= 0.0; };
  SIGHTLINE_CHECK(ok(gains.kp), "PidGains: kp: must be finite and >= 0 (got ", gains.kp, ")");
  SIGHTLINE_CHECK(ok(gains.ki), "PidGains: ki: must be finite and >= 0 (got ", gains.ki, ")");
  SIGHTLINE_CHECK(ok(gains.kd), "PidGains: kd: must be finite and >= 0 (got ", gains.kd, ")");
  SIGHTLINE_CHECK(ok(gains.integral_zone_m), "PidGains: integral_zone_m: must be finite and >= 0 (got ",
                  gains.integral_zone_m, ")");
  SIGHTLINE_CHECK(ok(gains.integral_limit), "PidGains: integral_limit: must be finite and >= 0 (got ",
                  gains.integral_limit, ")");
}

Vec3 PidReach::accel(const UavState& s, const Vec3& goal, double dt, const Vec3& goal_velocity) {
  const Vec3 error = goal - s.p;
  // Anti-windup: integrate only near the goal, and clamp so the integral can never ask for more
  // than ki * integral_limit.
  for (int i = 0; i < 3; ++i) {
    if (std::abs(error[i]) <= gains_.integral_zone_m) integral_[i] += error[i] * dt;
  }
  integral_ = integral_.cwiseMax(-gains_.integral_limit).cwiseMin(gains_.integral_limit);
  return gains_.kp * error + gains_.ki * integral_ - gains_.kd * (s.v - goal_velocity);
}

void PidReach::reset() { integral_.setZero(); }

}  // namespace sightline::thc
