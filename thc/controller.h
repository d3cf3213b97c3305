// Task hierarchical control of one UAV (paper Section IV-A, DESIGN.md section 1).
//
// Acceleration-level tasks on the double integrator, in strict priority (thc/priority.h):
//   1. collision avoidance: one row per obstacle / other UAV inside its activation zone;
//   2. distance keeping: ||p - p_main|| = alpha (aux UAVs only);
//   3. LoS obstacle avoidance: one row per obstacle near the FoV cone (aux UAVs only);
//   4. reach: the given Task 4 acceleration (PIC or PID), J = I.
//
// Inequality rows (Tasks 1 and 3) carry x = clearance - threshold >= 0 and an activation
// h = smoothstep over the buffer zone x in [0, buffer]: h = 1 at x <= 0, h = 0 at x >= buffer,
// C^1 in between. Their law is the PD  xdd* = kp (buffer - x) - kd xdot  (pushing x out toward
// the edge of the zone), entered as the "intermediate desired value" h xdd* + (1 - h) (what
// the row would do without it) by solve_priority. Because the row fades in continuously, with
// both its effect and its null-space claim scaled by h, nothing jumps when a row appears and no
// hysteresis is needed. Rows with h = 0 are not built.
//
// Several obstacles: the rows of one task are stacked at the same priority, each with its own
// activation; the damped pseudo-inverse resolves them together (least squares when they
// conflict, e.g. two obstacles on opposite sides of the LoS).
//
// Task 3 and the whole cone: the row's variable is the paper's los_clearance (Theorem 1: p2 on
// the cone, p3 on the sphere, on the perpendicular from p1), with its analytic Jacobian. The
// threshold is gamma + r (1/cos b - 1) instead of gamma (los_cone_correction): by
// cone_clearance_lower_bound (thc/tasks.h) los_clearance >= that threshold implies
// cone_sphere_clearance >= gamma cos b > 0, so keeping x >= 0 keeps the whole solid cone clear,
// not only p2. Without the shift, los_clearance in [0, r (1/cos b - 1)) can still overlap the
// slant surface.
//
// Limits (tests/thc/controller_test.cc, Theorem1): with 3 m/s^2 and 3 m/s bounds an obstacle of
// radius 1 m crossing a 5 m LoS at 0.3-1 m/s at 35-50 % of its length never enters the cone.
// Closer to the main UAV (>= 60 %) Task 3 loses: rotating about the main UAV barely moves the
// cone there, and the one helpful direction (shortening the cone) belongs to Task 2. The row
// then becomes nearly singular and the variable damping fades it instead of demanding huge
// accelerations. Beyond the main UAV (p1 clamped at it) the paper's clearance counts the base
// rim in every direction, so an obstacle within r + L tan b + gamma of the main UAV keeps the
// row active even when it is behind the main UAV.
#pragma once

#include <array>
#include <vector>

#include "core/types.h"
#include "thc/priority.h"

namespace sightline::thc {

/// Which tasks are on (the ablation variants switch Tasks 2 and 3 off).
struct ThcTasks {
  bool collision = true;
  bool distance = true;
  bool los = true;
};

/// Gains (s^-2 for kp, s^-1 for kd) and thresholds. The PD pairs are near critical damping
/// (kd ~ 2 sqrt(kp)); kp * buffer exceeds the aux UAVs' default 3 m/s^2 so that a fully active
/// row can outweigh any Task 4 request.
struct ThcParams {
  double collision_kp = 4.0;
  double collision_kd = 4.0;
  double collision_buffer_m = 1.5;   ///< activation ramps from radius+margin+buffer down to radius+margin
  double uav_separation_m = 1.0;     ///< Task 1 between UAVs: keep centers this far apart (plus the buffer zone)

  double distance_kp = 2.0;
  double distance_kd = 3.0;

  double los_kp = 4.0;
  double los_kd = 4.0;
  double los_ki = 0.0;               ///< the paper's integral term of u_3; off by default
  double los_integral_limit = 1.0;   ///< m s, clamp of each row's integral (anti-windup)
  double los_buffer_m = 1.5;         ///< activation ramps from threshold+buffer down to threshold
  bool los_cone_correction = true;   ///< threshold gamma + r (1/cos b - 1), see the file comment

  DampingParams damping;             ///< damped pseudo-inverses (lambda^2 = 1e-6 floor, variable near singularities)

  /// Throws InputError naming the field when a value is negative, zero where it must not be, or not finite.
  void validate() const;
};

/// What one UAV knows at one control step.
struct ThcInput {
  UavState self;
  bool has_target = false;           ///< the main UAV, for aux UAVs; false for the main UAV itself
  UavState target;
  Vec3 target_accel = Vec3::Zero();  ///< feed-forward of the main UAV's acceleration, if known
  std::vector<UavState> other_uavs;  ///< every other UAV (collision avoidance)
  std::vector<Obstacle> obstacles;   ///< centers at the current time, with velocity
  double alpha_m = 5.0;              ///< distance to keep from the target
  double safety_margin_m = 0.5;      ///< Task 1: obstacle radius + margin
  double los_margin_m = 0.3;         ///< gamma
  double fov_half_angle_rad = 0.2617993877991494;  ///< theta / 2 (15 deg)
};

/// The composed acceleration and diagnostics. Nothing is clamped here (the closed loop clamps).
struct ThcOutput {
  Vec3 accel = Vec3::Zero();
  double collision_activation = 0.0;  ///< largest h of the Task 1 rows
  double distance_activation = 0.0;   ///< 1 when Task 2 ran
  double los_activation = 0.0;        ///< largest h of the Task 3 rows
  int collision_rows = 0;
  int los_rows = 0;
  /// Contribution of each level (collision, distance, LoS, reach); they sum to accel.
  std::array<Vec3, 4> task_accel{Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  /// Per obstacle (same order as ThcInput::obstacles; empty without a target or with Task 3 off):
  std::vector<double> los_clearance_m;   ///< the paper's signed ||p3 - p2||
  std::vector<double> los_row_activation;
  double min_collision_clearance_m = 0.0;  ///< smallest x of Task 1 (before the buffer), +inf if none
  std::vector<double> collision_row_activation;  ///< h of every Task 1 row: obstacles, then other UAVs
  /// |H (b - J a)| of each level at the composed a (Task 4: |task4_accel - a|).
  std::array<double, 4> level_residual{0.0, 0.0, 0.0, 0.0};
};

/// One stateless composition (no integral terms: los_ki is ignored).
ThcOutput compose(const ThcInput& in, const Vec3& task4_accel, const ThcTasks& tasks, const ThcParams& params);

/// THC of one UAV across steps: holds the Task 3 integral per obstacle (los_ki). One per UAV.
class ThcController {
 public:
  /// Throws InputError on invalid params.
  ThcController(ThcParams params = {}, ThcTasks tasks = {});

  ThcOutput step(const ThcInput& in, const Vec3& task4_accel, double dt);
  void reset();

  const ThcParams& params() const { return params_; }
  const ThcTasks& tasks() const { return tasks_; }

 private:
  ThcParams params_;
  ThcTasks tasks_;
  std::vector<double> los_integral_;  ///< m s per obstacle; reset when the row deactivates
};

/// The C^1 activation: 1 at x <= 0, 0 at x >= buffer, smoothstep between. buffer > 0.
double activation_weight(double x, double buffer_m);

}  // namespace sightline::thc
