#include "pic/scalar_rollout.h"

#include <array>
#include <cstdint>

#include "core/dynamics.h"

namespace sightline::pic {

SampleRollout scalar_rollout(const PicConfig& config, const std::vector<Vec3>& nominal, const PicProblem& problem,
                             const noise::Stream& stream, int k, bool keep_positions, double* eps) {
  const int h = config.horizon;
  const double dt = config.dt;
  const double a = config.max_accel;
  const CostWeights& w = config.weights;
  const bool occlusion = problem.has_view_target && w.occlusion > 0.0;
  SampleRollout out;
  double p[3], v[3];
  for (int i = 0; i < 3; ++i) {
    p[i] = problem.start.p[i];
    v[i] = problem.start.v[i];
  }
  if (keep_positions) out.p.push_back(problem.start.p);
  double cost = 0.0;
  double z_pair[6];
  // Obstacle centers predicted along their velocity, radii inflated by the margin.
  auto predicted = [&](const Obstacle& o, double time_s) {
    return std::array<double, 4>{
        o.center[0] + o.velocity[0] * time_s, o.center[1] + o.velocity[1] * time_s,
        o.center[2] + o.velocity[2] * time_s, o.radius + config.obstacle_margin_m};
  };
  for (int t = 0; t < h; ++t) {
    if (t % 2 == 0)
      noise::normals_step_pair(stream, static_cast<std::uint32_t>(k),
                                    static_cast<std::uint32_t>(t / 2), z_pair);
    const double* z = z_pair + 3 * (t % 2);
    double u[3], e[3];
    for (int i = 0; i < 3; ++i) {
      const double nom = nominal[t][i];
      const double raw = nom + config.sigma[i] * z[i];
      if (raw < -a || raw > a) ++out.clamped;
      u[i] = clamp_axis(raw, a);
      e[i] = u[i] - nom;
      if (eps != nullptr) eps[3 * t + i] = e[i];
    }
    step_model(p, v, u, dt, config.max_speed);
    if (keep_positions) out.p.emplace_back(p[0], p[1], p[2]);
    const double time_s = static_cast<double>(t + 1) * dt;
    const Vec3& gv = problem.goal_velocity;
    const double gx = p[0] - (problem.goal[0] + gv[0] * time_s),
                 gy = p[1] - (problem.goal[1] + gv[1] * time_s),
                 gz = p[2] - (problem.goal[2] + gv[2] * time_s);
    const double goal_term = w.goal * (gx * gx + gy * gy + gz * gz);
    const double ex = v[0] - gv[0], ey = v[1] - gv[1], ez = v[2] - gv[2];
    const double velocity_term = w.velocity * (ex * ex + ey * ey + ez * ez);
    const double control_term = w.control * (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    cost = cost + goal_term;
    cost = cost + velocity_term;
    cost = cost + control_term;
    out.terms.goal += goal_term;
    out.terms.velocity += velocity_term;
    out.terms.control += control_term;
    bool inside = false;
    for (const Obstacle& o : problem.obstacles) {
      const auto [cx, cy, cz, r] = predicted(o, time_s);
      const double dx = p[0] - cx, dy = p[1] - cy, dz = p[2] - cz;
      if (dx * dx + dy * dy + dz * dz < r * r) inside = true;
    }
    if (inside) {
      cost = cost + w.obstacle;
      out.terms.obstacle += w.obstacle;
    }
    if (occlusion) {
      const UavState& tg = problem.view_target;
      const double sx = tg.p[0] + tg.v[0] * time_s - p[0], sy = tg.p[1] + tg.v[1] * time_s - p[1],
                   sz = tg.p[2] + tg.v[2] * time_s - p[2];
      const double ss = sx * sx + sy * sy + sz * sz;
      bool blocked = false;
      for (const Obstacle& o : problem.obstacles) {
        const auto [cx, cy, cz, r] = predicted(o, time_s);
        const double wx = cx - p[0], wy = cy - p[1], wz = cz - p[2];
        double f = ss > 0.0 ? (wx * sx + wy * sy + wz * sz) / ss : 0.0;
        f = f < 0.0 ? 0.0 : f;
        f = f > 1.0 ? 1.0 : f;
        const double dx = wx - f * sx, dy = wy - f * sy, dz = wz - f * sz;
        if (dx * dx + dy * dy + dz * dz < r * r) blocked = true;
      }
      if (blocked) {
        cost = cost + w.occlusion;
        out.terms.occlusion += w.occlusion;
      }
    }
    const double sig2[3] = {config.sigma[0] * config.sigma[0], config.sigma[1] * config.sigma[1],
                            config.sigma[2] * config.sigma[2]};
    out.is_sum = out.is_sum + ((nominal[t][0] / sig2[0]) * e[0] + (nominal[t][1] / sig2[1]) * e[1] +
                               (nominal[t][2] / sig2[2]) * e[2]);
  }
  const double end_s = static_cast<double>(h) * dt;
  const Vec3& gv = problem.goal_velocity;
  const double gx = p[0] - (problem.goal[0] + gv[0] * end_s),
               gy = p[1] - (problem.goal[1] + gv[1] * end_s),
               gz = p[2] - (problem.goal[2] + gv[2] * end_s);
  const double terminal_term = w.terminal * (gx * gx + gy * gy + gz * gz);
  cost = cost + terminal_term;
  out.terms.terminal = terminal_term;
  out.state_cost = cost;
  out.terms.importance = config.importance_sampling_scale * out.is_sum;
  return out;
}

}  // namespace sightline::pic
