// PID reach law for Task 4, the ablation baseline of the paper's Table IV (PID vs PIC).
#pragma once

#include "core/types.h"

namespace sightline::thc {

/// Gains of the reach law a = kp e + ki int(e) - kd (v - v_goal), e = goal - p, per axis.
/// Defaults: kp = 1 s^-2 and kd = 2 s^-1 make the PD part critically damped on a double
/// integrator (poles at -1, -1); ki = 0.05 s^-3 removes a steady offset (e.g. from a constant
/// disturbance) slowly and keeps the closed loop stable (Routh: kd kp > ki). Anti-windup: an axis
/// integrates only while its error is within integral_zone_m (so a long approach does not wind
/// the integral up), and the state is clamped to +-integral_limit (m s), so ki * integral_limit
/// = 0.1 m/s^2 at most.
struct PidGains {
  double kp = 1.0;               ///< s^-2
  double ki = 0.05;              ///< s^-3
  double kd = 2.0;               ///< s^-1
  double integral_limit = 2.0;   ///< m s, per axis (anti-windup clamp)
  double integral_zone_m = 1.0;  ///< integrate an axis only while |error| <= this
};

/// Stateful PID toward a goal point. One instance per UAV.
class PidReach {
 public:
  /// Throws InputError for negative or non-finite gains.
  explicit PidReach(PidGains gains = {});

  /// Acceleration toward goal. The integral advances by e * dt on the axes inside the
  /// integration zone (then clamped), so it must be called once per control step. goal_velocity (the goal's own motion) enters the D term.
  Vec3 accel(const UavState& s, const Vec3& goal, double dt, const Vec3& goal_velocity = Vec3::Zero());

  /// Clears the integral (e.g. when the goal jumps to another viewpoint).
  void reset();

  const PidGains& gains() const { return gains_; }
  const Vec3& integral() const { return integral_; }

 private:
  PidGains gains_;
  Vec3 integral_ = Vec3::Zero();
};

}  // namespace sightline::thc
