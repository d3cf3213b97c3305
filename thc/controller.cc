#include "thc/controller.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "core/error.h"
#include "core/geometry.h"
#include "thc/saturation.h"
#include "thc/tasks.h"

namespace sightline::thc {
namespace {

// The inequality law: PD toward a target value of the row's variable, its spring term no larger
// than what the UAV can do in one axis (a saturated PD): a spring that asks for more only winds
// the level into saturation, where it starves every lower level (thc/saturation.h).
double inequality_desired(double x, double rate, double target, double kp, double kd, double spring_limit) {
  return std::min(kp * (target - x), spring_limit) - kd * rate;
}

// The spring limit of a UAV with bounds (none when the command is not saturated).
double spring_limit(const ThcInput& in) {
  return in.dt_s > 0.0 ? in.bounds.max_accel : std::numeric_limits<double>::infinity();
}

// Task 1: one row per obstacle sphere (per shape, for a shape's spheres), per other UAV and per wall within the activation zone. The
// centripetal part of xdd (always >= 0 for a distance) is left out: it can only help the
// inequality, and counting it would let the row pull toward an obstacle being passed.
void add_collision_rows(const ThcInput& in, const ThcParams& params, PriorityLevel& level, ThcOutput& out) {
  TaskOutput& task = out.task[index(TaskId::kCollision)];
  const auto add_row = [&](const TaskRow& row) {
    out.min_collision_clearance_m = std::min(out.min_collision_clearance_m, row.value);
    const double h = activation_weight(row.value, params.collision_buffer_m);
    out.collision_row_activation.push_back(h);
    if (!(h > 0.0)) return;
    level.add(row.jacobian,
              inequality_desired(row.value, row.rate, params.collision_buffer_m, params.collision_kp,
                                 params.collision_kd, spring_limit(in)),
              h);
    task.activation = std::max(task.activation, h);
  };
  // A shape's covering spheres stand for one body: its one row is its nearest sphere's (the
  // smallest x), after the listed spheres' rows, in the shapes' order.
  std::vector<std::optional<TaskRow>> nearest;
  for (const Obstacle& obstacle : in.obstacles) {
    const TaskRow row = radial_distance_task(in.self, obstacle.center, obstacle.velocity, Vec3::Zero(),
                                             obstacle.radius + in.safety_margin_m);
    if (obstacle.shape < 0) {
      add_row(row);
      continue;
    }
    if (nearest.size() <= static_cast<std::size_t>(obstacle.shape)) nearest.resize(obstacle.shape + 1);
    std::optional<TaskRow>& best = nearest[obstacle.shape];
    if (!best || row.value < best->value) best = row;
  }
  for (const auto& row : nearest)
    if (row) add_row(*row);
  for (const UavState& other : in.other_uavs) {
    add_row(radial_distance_task(in.self, other.p, other.v, Vec3::Zero(), params.uav_separation_m));
  }
  for (int axis = 0; axis < 3; ++axis) {
    add_row(wall_task(in.self, axis, in.world_min[axis] + in.uav_radius_m, +1.0));
    add_row(wall_task(in.self, axis, in.world_max[axis] - in.uav_radius_m, -1.0));
  }
  task.rows = level.rows();
}

// Task 2: equality, always fully active; the target's motion is feed-forward.
void add_distance_row(const ThcInput& in, const ThcParams& params, PriorityLevel& level, ThcOutput& out) {
  const TaskRow row = radial_distance_task(in.self, in.target.p, in.target.v, in.target_accel, in.alpha_m);
  level.add(row.jacobian, -params.distance_kp * row.value - params.distance_kd * row.rate - row.drift, 1.0);
  out.task[index(TaskId::kDistance)].activation = 1.0;
  out.task[index(TaskId::kDistance)].rows = 1;
}

// Task 3's rows kept for the Cartesian damping of the UAV's own velocity (see compose_impl).
struct LosRows {
  std::vector<Vec3> jacobian;
  std::vector<double> activation;
};

// Task 3: one row per obstacle that can reach the cone (the file comment says how that is judged).
// The damping of the UAV's own velocity is left out of the row's desired value: compose_impl
// applies it in Cartesian space.
LosRows add_los_rows(const ThcInput& in, const ThcParams& params, const std::vector<double>* los_integral,
                     PriorityLevel& level, ThcOutput& out) {
  LosRows rows;
  const FovCone cone = make_fov_cone(in.self.p, in.target.p, in.fov_half_angle_rad);
  out.los_clearance_m.resize(in.obstacles.size());
  out.los_row_activation.assign(in.obstacles.size(), 0.0);
  for (size_t j = 0; j < in.obstacles.size(); ++j) {
    const Obstacle& obstacle = in.obstacles[j];
    const TaskRow row = los_clearance_task(in.self, in.target, in.target_accel, obstacle, in.fov_half_angle_rad);
    out.los_clearance_m[j] = row.value;
    const LosZone zone = los_zone(params, in.los_margin_m, obstacle.radius, in.fov_half_angle_rad);
    const double exact = cone_sphere_clearance(cone, obstacle.center, obstacle.radius);
    double h = std::min(zone_activation(zone, row.value), zone_activation(zone, exact));
    // Predictive Task 3: the lesser (more dangerous) of the current and the predicted clearance.
    // The row stays the current one (J, rate, drift: how this step's acceleration moves the
    // clearance now); only its activation and its spring's value look ahead.
    double value = row.value;
    if (params.los_predictive) {
      if (const auto ahead =
              predicted_los_clearance(in.self, in.target, obstacle, in.fov_half_angle_rad, params.los_prediction_s)) {
        h = std::max(h, std::min(zone_activation(zone, ahead->los_clearance_m),
                                 zone_activation(zone, ahead->cone_clearance_m)));
        value = std::min(value, ahead->los_clearance_m);
      }
    }
    out.los_row_activation[j] = h;
    if (!(h > 0.0)) continue;
    const double other_bodies_rate = row.rate - row.jacobian.dot(in.self.v);
    double desired =
        inequality_desired(value, other_bodies_rate, zone.target_m, params.los_kp, params.los_kd, spring_limit(in)) -
        row.drift;
    if (los_integral != nullptr && j < los_integral->size()) desired += params.los_ki * (*los_integral)[j];
    level.add(row.jacobian, desired, h);
    rows.jacobian.push_back(row.jacobian);
    rows.activation.push_back(h);
    out.task[index(TaskId::kLos)].activation = std::max(out.task[index(TaskId::kLos)].activation, h);
  }
  out.task[index(TaskId::kLos)].rows = level.rows();
  return rows;
}

ThcOutput compose_impl(const ThcInput& in, const Vec3& task4_accel, const TaskStack& stack, const ThcParams& params,
                       const std::vector<double>* los_integral) {
  ThcOutput out;
  out.stack = stack;
  out.min_collision_clearance_m = std::numeric_limits<double>::infinity();
  const bool target_apart = in.has_target && (in.self.p - in.target.p).norm() > 1e-9;
  // One priority level per task in the stack's order. Reach is the rest of the null space when it
  // is last (solve_priority's lowest task); above other tasks it is a level of three rows.
  const bool reach_last = !stack.empty() && stack.back() == TaskId::kReach;
  std::vector<PriorityLevel> levels(stack.size() - (reach_last ? 1 : 0));
  std::array<int, kTaskCount> level_of;
  level_of.fill(-1);
  LosRows los;
  for (std::size_t l = 0; l < levels.size(); ++l) {
    level_of[index(stack[l])] = static_cast<int>(l);
    switch (stack[l]) {
      case TaskId::kCollision:
        add_collision_rows(in, params, levels[l], out);
        break;
      case TaskId::kDistance:
        if (in.has_target) add_distance_row(in, params, levels[l], out);
        break;
      case TaskId::kLos:
        if (target_apart) los = add_los_rows(in, params, los_integral, levels[l], out);
        break;
      case TaskId::kReach:
        for (int axis = 0; axis < 3; ++axis) levels[l].add(Vec3::Unit(axis), task4_accel[axis], 1.0);
        break;
    }
  }
  const Vec3 lowest = reach_last ? task4_accel : Vec3::Zero();
  if (contains(stack, TaskId::kReach)) {
    out.task[index(TaskId::kReach)].activation = 1.0;
    out.task[index(TaskId::kReach)].rows = 3;
  }

  const PriorityResult result = solve_priority(levels, lowest, params.damping);
  for (std::size_t l = 0; l < levels.size(); ++l) out.task[index(stack[l])].accel = result.level_accel[l];
  if (reach_last) out.task[index(TaskId::kReach)].accel = result.level_accel.back();
  // Task 3 damps the UAV's own velocity in Cartesian space along the rows' projected directions,
  // not through the damped pseudo-inverse: where a row is nearly dependent on Task 2 (the best it
  // can do on the distance sphere is a clearance maximum, still inside the zone), the
  // pseudo-inverse passes the spring term scaled by |J N| but the damping term by |J N|^2, and the
  // UAV swung undamped about that maximum. With a well-conditioned row the two forms are the same.
  if (!los.jacobian.empty()) {
    const Mat3 n = result.level_null_space[level_of[index(TaskId::kLos)]].transpose();
    for (Vec3& j : los.jacobian) j = n * j;  // as solve_priority projects the rows
    out.task[index(TaskId::kLos)].accel +=
        -params.los_kd * activation_projector(los.jacobian, los.activation, params.damping.projector_regularization) *
        in.self.v;
  }
  // Saturation keeps the stack's order: its tasks highest first, then the ones not run (zero).
  // The stack holds distinct tasks, so with the rest appended every task stands once: fixed-size
  // arrays, no allocation on the control step's path.
  if (in.dt_s > 0.0) {
    std::array<TaskId, kTaskCount> ids;
    std::size_t n = 0;
    for (TaskId t : stack) ids[n++] = t;
    for (const TaskInfo& t : kTaskTable)
      if (!contains(stack, t.id)) ids[n++] = t.id;
    std::array<Vec3*, kTaskCount> order;
    for (std::size_t i = 0; i < ids.size(); ++i) order[i] = &out.task[index(ids[i])].accel;
    std::array<double, kTaskCount> scale;
    saturate_levels(order, in.self.v, in.dt_s, in.bounds, scale);
    for (std::size_t i = 0; i < ids.size(); ++i) out.task[index(ids[i])].scale = scale[i];
  }
  out.accel = Vec3::Zero();
  for (const TaskOutput& t : out.task) out.accel += t.accel;  // in the table's order, for any stack
  for (std::size_t l = 0; l < levels.size(); ++l) {
    double& residual = out.task[index(stack[l])].residual;
    for (int j = 0; j < levels[l].rows(); ++j)
      residual = std::hypot(residual, levels[l].activation[j] * (levels[l].desired[j] -
                                                                 levels[l].jacobian[j].dot(out.accel)));
  }
  if (contains(stack, TaskId::kReach)) out.task[index(TaskId::kReach)].residual = (task4_accel - out.accel).norm();
  return out;
}

}  // namespace

double activation_weight(double x, double buffer_m) {
  if (!(x < buffer_m)) return 0.0;
  if (x <= 0.0) return 1.0;
  const double u = 1.0 - x / buffer_m;
  return u * u * (3.0 - 2.0 * u);
}

const char* to_string(LosMargin margin) { return margin == LosMargin::kPaper ? "paper" : "cone_safe"; }

LosZone los_zone(const ThcParams& params, double los_margin_m, double radius_m, double half_angle_rad) {
  LosZone zone;
  if (params.los_margin == LosMargin::kPaper) {
    zone.full_m = 0.0;
    zone.off_m = los_margin_m;
    zone.target_m = los_margin_m;
  } else {
    zone.full_m = los_margin_m + los_cone_correction_m(radius_m, half_angle_rad);
    zone.off_m = zone.full_m + params.los_buffer_m;
    zone.target_m = zone.off_m;
  }
  return zone;
}

double zone_activation(const LosZone& zone, double clearance_m) {
  return activation_weight(clearance_m - zone.full_m, zone.off_m - zone.full_m);
}

void ThcParams::validate() const {
  const auto nonneg = [](double v) { return std::isfinite(v) && v >= 0.0; };
  const auto pos = [](double v) { return std::isfinite(v) && v > 0.0; };
  SIGHTLINE_CHECK(nonneg(collision_kp), "ThcParams: collision_kp: must be finite and >= 0 (got ", collision_kp, ")");
  SIGHTLINE_CHECK(nonneg(collision_kd), "ThcParams: collision_kd: must be finite and >= 0 (got ", collision_kd, ")");
  SIGHTLINE_CHECK(pos(collision_buffer_m), "ThcParams: collision_buffer_m: must be finite and > 0 (got ",
                  collision_buffer_m, ")");
  SIGHTLINE_CHECK(nonneg(uav_separation_m), "ThcParams: uav_separation_m: must be finite and >= 0 (got ",
                  uav_separation_m, ")");
  SIGHTLINE_CHECK(nonneg(distance_kp), "ThcParams: distance_kp: must be finite and >= 0 (got ", distance_kp, ")");
  SIGHTLINE_CHECK(nonneg(distance_kd), "ThcParams: distance_kd: must be finite and >= 0 (got ", distance_kd, ")");
  SIGHTLINE_CHECK(nonneg(los_kp), "ThcParams: los_kp: must be finite and >= 0 (got ", los_kp, ")");
  SIGHTLINE_CHECK(nonneg(los_kd), "ThcParams: los_kd: must be finite and >= 0 (got ", los_kd, ")");
  SIGHTLINE_CHECK(nonneg(los_ki), "ThcParams: los_ki: must be finite and >= 0 (got ", los_ki, ")");
  SIGHTLINE_CHECK(nonneg(los_integral_limit), "ThcParams: los_integral_limit: must be finite and >= 0 (got ",
                  los_integral_limit, ")");
  SIGHTLINE_CHECK(nonneg(los_prediction_s), "ThcParams: los_prediction_s: must be finite and >= 0 (got ",
                  los_prediction_s, ")");
  SIGHTLINE_CHECK(pos(los_buffer_m), "ThcParams: los_buffer_m: must be finite and > 0 (got ", los_buffer_m, ")");
  SIGHTLINE_CHECK(pos(damping.damping), "ThcParams: damping.damping: must be finite and > 0 (got ", damping.damping,
                  ")");
  SIGHTLINE_CHECK(nonneg(damping.max_damping), "ThcParams: damping.max_damping: must be finite and >= 0 (got ",
                  damping.max_damping, ")");
  SIGHTLINE_CHECK(nonneg(damping.singular_threshold),
                  "ThcParams: damping.singular_threshold: must be finite and >= 0 (got ", damping.singular_threshold,
                  ")");
  SIGHTLINE_CHECK(nonneg(damping.projector_regularization),
                  "ThcParams: damping.projector_regularization: must be finite and >= 0 (got ",
                  damping.projector_regularization, ")");
  validate_stack(task_order, "ThcParams: task_order");
}

ThcOutput compose(const ThcInput& in, const Vec3& task4_accel, const TaskStack& stack, const ThcParams& params) {
  validate_stack(stack, "compose: stack");
  return compose_impl(in, task4_accel, stack, params, nullptr);
}

ThcController::ThcController(ThcParams params, std::optional<TaskStack> stack)
    : params_(params), stack_(stack ? std::move(*stack) : params_.task_order) {
  params_.validate();
  validate_stack(stack_, "ThcController: stack");
}

ThcOutput ThcController::step(const ThcInput& in, const Vec3& task4_accel, double dt) {
  if (los_integral_.size() != in.obstacles.size()) los_integral_.assign(in.obstacles.size(), 0.0);
  ThcOutput out = compose_impl(in, task4_accel, stack_, params_, &los_integral_);
  // Integral of the Task 3 error toward the zone's edge, only while the row is active.
  for (size_t j = 0; j < los_integral_.size(); ++j) {
    const double h = j < out.los_row_activation.size() ? out.los_row_activation[j] : 0.0;
    if (!(h > 0.0)) {
      los_integral_[j] = 0.0;
      continue;
    }
    const LosZone zone = los_zone(params_, in.los_margin_m, in.obstacles[j].radius, in.fov_half_angle_rad);
    los_integral_[j] = std::clamp(los_integral_[j] + h * (zone.target_m - out.los_clearance_m[j]) * dt,
                                  -params_.los_integral_limit, params_.los_integral_limit);
  }
  return out;
}

void ThcController::reset() { los_integral_.clear(); }

}  // namespace sightline::thc
