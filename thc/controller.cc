#include "thc/controller.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "thc/tasks.h"

namespace sightline::thc {
namespace {

double los_threshold_m(const ThcInput& in, const ThcParams& params, double radius_m) {
  return in.los_margin_m + (params.los_cone_correction ? los_cone_correction_m(radius_m, in.fov_half_angle_rad) : 0.0);
}

// The inequality law: PD toward the edge of the buffer zone.
double inequality_desired(double x, double rate, double buffer_m, double kp, double kd) {
  return kp * (buffer_m - x) - kd * rate;
}

ThcOutput compose_impl(const ThcInput& in, const Vec3& task4_accel, const ThcTasks& tasks, const ThcParams& params,
                       const std::vector<double>* los_integral) {
  ThcOutput out;
  out.min_collision_clearance_m = std::numeric_limits<double>::infinity();
  std::vector<PriorityLevel> levels(3);

  // Task 1. The centripetal part of xdd (always >= 0 for a distance) is left out: it can only
  // help the inequality, and counting it would let the row pull toward an obstacle being passed.
  if (tasks.collision) {
    PriorityLevel& level = levels[0];
    const auto add_row = [&](const TaskRow& row) {
      out.min_collision_clearance_m = std::min(out.min_collision_clearance_m, row.value);
      const double h = activation_weight(row.value, params.collision_buffer_m);
      out.collision_row_activation.push_back(h);
      if (!(h > 0.0)) return;
      level.add(row.jacobian,
                inequality_desired(row.value, row.rate, params.collision_buffer_m, params.collision_kp,
                                   params.collision_kd),
                h);
      out.collision_activation = std::max(out.collision_activation, h);
    };
    for (const Obstacle& obstacle : in.obstacles) {
      add_row(radial_distance_task(in.self, obstacle.center, obstacle.velocity, Vec3::Zero(),
                                   obstacle.radius + in.safety_margin_m));
    }
    for (const UavState& other : in.other_uavs) {
      add_row(radial_distance_task(in.self, other.p, other.v, Vec3::Zero(), params.uav_separation_m));
    }
    out.collision_rows = level.rows();
  }

  const bool target_apart = in.has_target && (in.self.p - in.target.p).norm() > 1e-9;

  // Task 2: equality, always fully active; the target's motion is feed-forward.
  if (tasks.distance && in.has_target) {
    const TaskRow row = radial_distance_task(in.self, in.target.p, in.target.v, in.target_accel, in.alpha_m);
    levels[1].add(row.jacobian, -params.distance_kp * row.value - params.distance_kd * row.rate - row.drift, 1.0);
    out.distance_activation = 1.0;
  }

  // Task 3: one row per obstacle near the cone. The damping of the UAV's own velocity is applied
  // in Cartesian space along the rows' projected directions (after the solve), not through the
  // damped pseudo-inverse: where a row is nearly dependent on Task 2 (the best it can do on the
  // distance sphere is a clearance maximum, still inside the threshold), the pseudo-inverse
  // passes the spring term scaled by |J N| but the damping term by |J N|^2, and the UAV swung
  // undamped about that maximum. With a well-conditioned row the two forms are the same.
  std::vector<Vec3> los_jacobian;
  std::vector<double> los_weight;
  if (tasks.los && target_apart) {
    PriorityLevel& level = levels[2];
    out.los_clearance_m.resize(in.obstacles.size());
    out.los_row_activation.assign(in.obstacles.size(), 0.0);
    for (size_t j = 0; j < in.obstacles.size(); ++j) {
      const Obstacle& obstacle = in.obstacles[j];
      const TaskRow row = los_clearance_task(in.self, in.target, in.target_accel, obstacle, in.fov_half_angle_rad);
      out.los_clearance_m[j] = row.value;
      const double x = row.value - los_threshold_m(in, params, obstacle.radius);
      const double h = activation_weight(x, params.los_buffer_m);
      out.los_row_activation[j] = h;
      if (!(h > 0.0)) continue;
      const double other_bodies_rate = row.rate - row.jacobian.dot(in.self.v);
      double desired =
          inequality_desired(x, other_bodies_rate, params.los_buffer_m, params.los_kp, params.los_kd) - row.drift;
      if (los_integral != nullptr && j < los_integral->size()) desired += params.los_ki * (*los_integral)[j];
      level.add(row.jacobian, desired, h);
      los_jacobian.push_back(row.jacobian);
      los_weight.push_back(h);
      out.los_activation = std::max(out.los_activation, h);
    }
    out.los_rows = level.rows();
  }

  const PriorityResult result = solve_priority(levels, task4_accel, params.damping);
  out.accel = result.accel;
  for (int i = 0; i < 4; ++i) out.task_accel[i] = result.level_accel[i];
  if (!los_jacobian.empty()) {
    const Mat3 n = result.level_null_space[2].transpose();
    for (Vec3& j : los_jacobian) j = n * j;  // as solve_priority projects the rows
    const Vec3 own_velocity_damping =
        -params.los_kd * activation_projector(los_jacobian, los_weight, params.damping.projector_regularization) *
        in.self.v;
    out.accel += own_velocity_damping;
    out.task_accel[2] += own_velocity_damping;
  }
  for (int l = 0; l < 3; ++l)
    for (int j = 0; j < levels[l].rows(); ++j)
      out.level_residual[l] = std::hypot(out.level_residual[l], levels[l].activation[j] *
                                         (levels[l].desired[j] - levels[l].jacobian[j].dot(out.accel)));
  out.level_residual[3] = (task4_accel - out.accel).norm();
  return out;
}

}  // namespace

double activation_weight(double x, double buffer_m) {
  if (!(x < buffer_m)) return 0.0;
  if (x <= 0.0) return 1.0;
  const double u = 1.0 - x / buffer_m;
  return u * u * (3.0 - 2.0 * u);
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
}

ThcOutput compose(const ThcInput& in, const Vec3& task4_accel, const ThcTasks& tasks, const ThcParams& params) {
  return compose_impl(in, task4_accel, tasks, params, nullptr);
}

ThcController::ThcController(ThcParams params, ThcTasks tasks) : params_(params), tasks_(tasks) {
  params_.validate();
}

ThcOutput ThcController::step(const ThcInput& in, const Vec3& task4_accel, double dt) {
  if (los_integral_.size() != in.obstacles.size()) los_integral_.assign(in.obstacles.size(), 0.0);
  ThcOutput out = compose_impl(in, task4_accel, tasks_, params_, &los_integral_);
  // Integral of the Task 3 error toward the zone's edge, only while the row is active.
  for (size_t j = 0; j < los_integral_.size(); ++j) {
    const double h = j < out.los_row_activation.size() ? out.los_row_activation[j] : 0.0;
    if (!(h > 0.0)) {
      los_integral_[j] = 0.0;
      continue;
    }
    const double x = out.los_clearance_m[j] - los_threshold_m(in, params_, in.obstacles[j].radius);
    los_integral_[j] = std::clamp(los_integral_[j] + h * (params_.los_buffer_m - x) * dt, -params_.los_integral_limit,
                                  params_.los_integral_limit);
  }
  return out;
}

void ThcController::reset() { los_integral_.clear(); }

}  // namespace sightline::thc
