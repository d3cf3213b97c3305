#include "experiments/diagnostics.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <numeric>

#include "core/dynamics.h"
#include "experiments/run_output.h"

namespace sightline {
namespace {

nlohmann::json vec_json(const Vec3& x) { return nlohmann::json::array({x.x(), x.y(), x.z()}); }

nlohmann::json terms_json(const CostTerms& t) {
  return {{"goal", t.goal},
          {"velocity", t.velocity},
          {"control", t.control},
          {"obstacle", t.obstacle},
          {"occlusion", t.occlusion},
          {"terminal", t.terminal},
          {"importance", t.importance}};
}

void add_weighted(CostTerms& sum, const CostTerms& t, double w) {
  sum.goal += w * t.goal;
  sum.velocity += w * t.velocity;
  sum.control += w * t.control;
  sum.obstacle += w * t.obstacle;
  sum.occlusion += w * t.occlusion;
  sum.terminal += w * t.terminal;
  sum.importance += w * t.importance;
}

nlohmann::json sampler_json(const SamplerDiagnostics& d) {
  nlohmann::json j = {{"min_cost", d.stats.min_cost},
                      {"mean_cost", d.stats.mean_cost},
                      {"ess", d.stats.effective_sample_size},
                      {"weight_entropy", d.stats.weight_entropy},
                      {"lambda", d.stats.lambda},
                      {"weighted_cost", d.weighted_cost},
                      {"weighted_terms", terms_json(d.weighted_terms)},
                      {"clamped_fraction", d.clamped_fraction}};
  return j;
}

nlohmann::json thc_json(const thc::ThcOutput& out) {
  const auto& r = out.level_residual;
  nlohmann::json task_accel = nlohmann::json::array();
  for (const Vec3& a : out.task_accel) task_accel.push_back(vec_json(a));
  return {{"activation",
           {{"collision", out.collision_row_activation},
            {"distance", out.distance_activation},
            {"los", out.los_row_activation}}},
          {"residual", {{"collision", r[0]}, {"distance", r[1]}, {"los", r[2]}, {"reach", r[3]}}},
          {"task_accel", std::move(task_accel)},
          {"accel", vec_json(out.accel)}};
}

}  // namespace

void rollout_step(const pic::PicConfig& config, double p[3], double v[3], const double u[3]) {
  step_model(p, v, u, config.dt, config.max_speed);
}

// The arithmetic is pic/reference_sampler.cc's, in its order, with each term also summed on
// its own.
SampleRollout reroll_sample(const pic::PicConfig& config, const std::vector<Vec3>& nominal,
                            const pic::PicProblem& problem, const pic::noise::Stream& stream, int k,
                            bool keep_positions) {
  const int h = config.horizon;
  const double dt = config.dt;
  const double a = config.max_accel;
  const pic::CostWeights& w = config.weights;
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
      pic::noise::normals_step_pair(stream, static_cast<std::uint32_t>(k),
                                    static_cast<std::uint32_t>(t / 2), z_pair);
    const double* z = z_pair + 3 * (t % 2);
    double u[3], e[3];
    for (int i = 0; i < 3; ++i) {
      const double nom = nominal[t][i];
      const double raw = nom + config.sigma[i] * z[i];
      if (raw < -a || raw > a) ++out.clamped;
      u[i] = clamp_axis(raw, a);
      e[i] = u[i] - nom;
    }
    rollout_step(config, p, v, u);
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

SamplerDiagnostics summarise_iteration(const pic::Sampler& sampler,
                                       const std::vector<Vec3>& nominal,
                                       const pic::PicProblem& problem, const pic::NoiseKey& key,
                                       const pic::IterationStats& stats, int rollouts) {
  const pic::PicConfig& config = sampler.config();
  const std::span<const double> weights = sampler.weights();
  const pic::noise::Stream stream = pic::noise::make_stream(key);
  SamplerDiagnostics d;
  d.stats = stats;
  long clamped = 0;
  for (int k = 0; k < config.samples; ++k) {
    const SampleRollout r = reroll_sample(config, nominal, problem, stream, k, false);
    const double wk = weights[k];
    d.weighted_cost += wk * (r.state_cost + config.importance_sampling_scale * r.is_sum);
    add_weighted(d.weighted_terms, r.terms, wk);
    clamped += r.clamped;
  }
  d.clamped_fraction = static_cast<double>(clamped) / (3.0 * config.samples * config.horizon);

  std::vector<int> order(static_cast<std::size_t>(config.samples));
  std::iota(order.begin(), order.end(), 0);
  const int n = std::min(rollouts, config.samples);
  std::partial_sort(order.begin(), order.begin() + n, order.end(), [&](int a, int b) {
    return weights[a] > weights[b] || (weights[a] == weights[b] && a < b);
  });
  for (int i = 0; i < n; ++i) {
    const int k = order[i];
    d.rollouts.push_back(
        {k, weights[k], reroll_sample(config, nominal, problem, stream, k, true).p});
  }
  return d;
}

DiagnosticsCollector::DiagnosticsCollector(int rollouts, double dt)
    : rollouts_(rollouts), dt_(dt) {}

void DiagnosticsCollector::before_iterate(const pic::Sampler& sampler) {
  nominal_ = sampler.nominal();
}

void DiagnosticsCollector::after_iterate(const pic::Sampler& sampler,
                                         const pic::PicProblem& problem, const pic::NoiseKey& key,
                                         const pic::IterationStats& stats) {
  sampler_ = summarise_iteration(sampler, nominal_, problem, key, stats, rollouts_);
  has_sampler_ = true;
}

void DiagnosticsCollector::record(int step, int uav, const Vec3& goal, const thc::ThcOutput& thc) {
  nlohmann::json j = {{"schema", "sightline.diagnostics/1"},
                      {"step", step},
                      {"t", step * dt_},
                      {"uav", uav_name(uav)},
                      {"goal", vec_json(goal)},
                      {"sampler", nullptr},
                      {"thc", thc_json(thc)}};
  nlohmann::json rollouts = nlohmann::json::array();
  if (has_sampler_) {
    j["sampler"] = sampler_json(sampler_);
    for (const auto& r : sampler_.rollouts) {
      nlohmann::json p = nlohmann::json::array();
      for (const Vec3& x : r.p) p.push_back(vec_json(x));
      rollouts.push_back({{"sample", r.sample}, {"weight", r.weight}, {"p", std::move(p)}});
    }
  }
  j["rollouts"] = std::move(rollouts);
  lines_ += j.dump();
  lines_ += '\n';
  has_sampler_ = false;
}

}  // namespace sightline
