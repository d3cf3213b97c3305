// Task hierarchical control of one UAV (paper Section IV-A). The tasks, their activations and
// laws, Task 3's two margin modes (LosMargin), the saturation rule and the known limits are
// stated once, in docs/model.md, "THC"; this header says where the code builds them.
//
// The tasks (thc/task_stack.h), each a priority level in the stack's order (the paper's by
// default, highest first): collision avoidance (rows per obstacle, other UAV and wall), distance
// keeping and LoS obstacle avoidance (aux UAVs only), reach (the given PIC or PID acceleration,
// J = I: the rest of the null space when it is last, a level of three rows above others). Rows come from thc/tasks.h; rows with activation 0 are
// not built, and the rows of one task are stacked at one priority, so the damped
// pseudo-inverse resolves them together (least squares when they conflict). solve_priority
// (thc/priority.h) composes the levels; thc/saturation.h keeps the priority order within one
// step's bounds. tests/thc/controller_test.cc (Theorem1) checks the LoS guarantee and its limit.
#pragma once

#include <array>
#include <limits>
#include <optional>
#include <vector>

#include "core/types.h"
#include "thc/priority.h"
#include "thc/task_stack.h"

namespace sightline::thc {


/// Where Task 3's zone lies (see the file comment).
enum class LosMargin { kConeSafe, kPaper };
const char* to_string(LosMargin margin);

/// The clearances (m) of a Task 3 zone: the row is fully active at or below `full_m`, absent at
/// or above `off_m`, and its PD drives the clearance toward `target_m`.
struct LosZone {
  double full_m = 0.0;
  double off_m = 0.0;
  double target_m = 0.0;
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
  double los_buffer_m = 1.5;         ///< kConeSafe: activation ramps from threshold+buffer down to threshold
  LosMargin los_margin = LosMargin::kConeSafe;
  /// Predictive Task 3 (the predictive_los variant, docs/model.md): each row is activated by,
  /// and its spring acts on, the lesser of the current clearance and the one predicted
  /// los_prediction_s ahead (thc/tasks.h predicted_los_clearance). Off: the current one alone.
  bool los_predictive = false;
  double los_prediction_s = 0.5;     ///< s, the prediction's horizon (0: the current clearance)

  DampingParams damping;             ///< damped pseudo-inverses (lambda^2 = 1e-6 floor, variable near singularities)
  /// The tasks' priority order, highest first; a variant drops some (every name once).
  TaskStack task_order = paper_task_order();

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
  /// Walls and floor (Task 1): the box the UAV's center must stay in is this one shrunk by
  /// uav_radius_m. Infinite by default (no walls).
  Vec3 world_min = Vec3::Constant(-std::numeric_limits<double>::infinity());
  Vec3 world_max = Vec3::Constant(std::numeric_limits<double>::infinity());
  double uav_radius_m = 0.0;
  /// What the UAV can do in one step of dt_s; dt_s = 0 leaves the command unsaturated.
  MotionBounds bounds;
  double dt_s = 0.0;
};

/// What one task did at one step (ThcOutput::task, indexed by TaskId).
struct TaskOutput {
  int rows = 0;               ///< rows built (those with activation > 0)
  double activation = 0.0;    ///< largest h of its rows (1 when Task 2 or Task 4 ran)
  Vec3 accel = Vec3::Zero();  ///< its contribution after saturation; the tasks' sum to accel
  double scale = 1.0;         ///< the factor saturation applied (1: as asked, 0: dropped)
  double residual = 0.0;      ///< |H (b - J a)| at the composed a (reach: |task4_accel - a|)
};

/// The composed acceleration and diagnostics. With ThcInput::dt_s > 0 the command is feasible for
/// one step (thc/saturation.h); the plant still clamps (a no-op then, up to rounding).
struct ThcOutput {
  Vec3 accel = Vec3::Zero();
  TaskStack stack;  ///< the order the tasks ran in, highest first
  /// Every task of the table; a task not run has no rows and no contribution.
  std::array<TaskOutput, kTaskCount> task{};
  const TaskOutput& of(TaskId t) const { return task[index(t)]; }
  /// Per obstacle (same order as ThcInput::obstacles; empty without a target or with Task 3 off):
  std::vector<double> los_clearance_m;   ///< the paper's signed ||p3 - p2||
  std::vector<double> los_row_activation;
  double min_collision_clearance_m = 0.0;  ///< smallest x of Task 1 (before the buffer), +inf if none
  /// h of every Task 1 row: listed spheres, one per shape (its nearest covering sphere), then
  /// other UAVs, then the walls (x min, x max, y min, ...).
  std::vector<double> collision_row_activation;
};

/// One stateless composition of the tasks of `stack` in its order (no integral terms: los_ki is
/// ignored). Tasks 2 and 3 run only with a target.
ThcOutput compose(const ThcInput& in, const Vec3& task4_accel, const TaskStack& stack, const ThcParams& params);

/// THC of one UAV across steps: holds the Task 3 integral per obstacle (los_ki). One per UAV.
class ThcController {
 public:
  /// Runs `stack`, by default params.task_order; throws InputError on invalid params or a task
  /// given twice.
  explicit ThcController(ThcParams params = {}, std::optional<TaskStack> stack = std::nullopt);

  ThcOutput step(const ThcInput& in, const Vec3& task4_accel, double dt);
  void reset();

  const ThcParams& params() const { return params_; }
  const TaskStack& stack() const { return stack_; }

 private:
  ThcParams params_;
  TaskStack stack_;
  std::vector<double> los_integral_;  ///< m s per obstacle; reset when the row deactivates
};

/// The C^1 activation: 1 at x <= 0, 0 at x >= buffer, smoothstep between. buffer > 0.
double activation_weight(double x, double buffer_m);

/// Task 3's zone for an obstacle of radius r under the given margin mode; gamma = los_margin_m.
LosZone los_zone(const ThcParams& params, double los_margin_m, double radius_m, double half_angle_rad);

/// The activation of a clearance c in a zone: 1 at c <= full_m, 0 at c >= off_m.
double zone_activation(const LosZone& zone, double clearance_m);

}  // namespace sightline::thc
