// Scalar reference MPPI sampler: plain loops, one thread. The fast kernel (pic/fast_sampler.cc)
// performs the same IEEE operations per sample in the same order, so rollout costs agree
// bitwise and only the order of the sums over samples differs.
#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "core/dynamics.h"
#include "core/error.h"
#include "pic/nominal.h"
#include "pic/normal.h"
#include "pic/sampler.h"
#include "pic/weights.h"

namespace sightline::pic {
namespace {

class ReferenceSampler final : public NominalSampler {
 public:
  explicit ReferenceSampler(const PicConfig& config) : NominalSampler(config) {
    const std::size_t k = static_cast<std::size_t>(config_.samples);
    const std::size_t h = static_cast<std::size_t>(config_.horizon);
    eps_.assign(k * h * 3, 0.0);
    state_cost_.assign(k, 0.0);
    is_sum_.assign(k, 0.0);
    cost_.assign(k, 0.0);
    weights_.assign(k, 0.0);
    delta_.assign(3 * h, 0.0);
  }

  IterationStats iterate(const PicProblem& problem, const NoiseKey& key) override {
    validate_problem(problem);
    rollouts(problem, key);
    const int k_count = config_.samples;
    const int h = config_.horizon;
    double min_cost = 0, max_cost = 0;
    for (int k = 0; k < k_count; ++k) {
      cost_[k] = state_cost_[k] + config_.importance_sampling_scale * is_sum_[k];
      min_cost = k == 0 ? cost_[k] : std::min(min_cost, cost_[k]);
      max_cost = k == 0 ? cost_[k] : std::max(max_cost, cost_[k]);
    }
    double temperature = config_.lambda;
    if (config_.adaptive_ess_fraction > 0.0) {
      temperature = adapt_lambda(max_cost - min_cost, ess_target(config_), config_.lambda,
                                 [&](double lam) {
                                   const WeightSums s = sums(lam);
                                   return s.z * s.z / s.sum_sq;
                                 });
    }
    const WeightSums s = sums(temperature);
    for (int k = 0; k < k_count; ++k) {
      weights_[k] = exp_weight(cost_[k], s.min_cost, temperature) / s.z;
    }
    std::fill(delta_.begin(), delta_.end(), 0.0);
    for (int k = 0; k < k_count; ++k) {
      for (int t = 0; t < h; ++t) {
        for (int i = 0; i < 3; ++i) {
          delta_[i * h + t] += weights_[k] * eps_[(static_cast<std::size_t>(k) * h + t) * 3 + i];
        }
      }
    }
    apply_update(config_, delta_.data(), nominal_);
    return stats_from_sums(s, temperature, k_count);
  }

  std::span<const double> weights() const override { return weights_; }
  std::span<const double> costs() const override { return cost_; }

 private:
  static double exp_weight(double cost, double min_cost, double temperature) {
    return noise::exp_nonpositive<double>(-((cost - min_cost) / temperature));
  }

  // Samples, rolls out and costs every sample: fills eps_, state_cost_ and is_sum_.
  void rollouts(const PicProblem& problem, const NoiseKey& key) {
    const noise::Stream stream = noise::make_stream(key);
    const int h = config_.horizon;
    const double dt = config_.dt;
    const double a = config_.max_accel;
    const CostWeights& w = config_.weights;
    const bool occlusion = problem.has_view_target && w.occlusion > 0.0;
    for (int k = 0; k < config_.samples; ++k) {
      double p[3], v[3];
      for (int i = 0; i < 3; ++i) {
        p[i] = problem.start.p[i];
        v[i] = problem.start.v[i];
      }
      double cost = 0.0;
      double is_sum = 0.0;
      double z_pair[6];
      for (int t = 0; t < h; ++t) {
        if (t % 2 == 0) {
          noise::normals_step_pair(stream, static_cast<std::uint32_t>(k),
                                   static_cast<std::uint32_t>(t / 2), z_pair);
        }
        const double* z = z_pair + 3 * (t % 2);
        double u[3], e[3];
        for (int i = 0; i < 3; ++i) {
          const double nom = nominal_[t][i];
          u[i] = clamp_axis(nom + config_.sigma[i] * z[i], a);
          e[i] = u[i] - nom;
          eps_[(static_cast<std::size_t>(k) * h + t) * 3 + i] = e[i];
        }
        step_model(p, v, u, dt, config_.max_speed);
        const double time_s = static_cast<double>(t + 1) * dt;
        const Vec3& gv = problem.goal_velocity;
        const double gx = p[0] - (problem.goal[0] + gv[0] * time_s),
                     gy = p[1] - (problem.goal[1] + gv[1] * time_s),
                     gz = p[2] - (problem.goal[2] + gv[2] * time_s);
        cost = cost + w.goal * (gx * gx + gy * gy + gz * gz);
        const double ex = v[0] - gv[0], ey = v[1] - gv[1], ez = v[2] - gv[2];
        cost = cost + w.velocity * (ex * ex + ey * ey + ez * ez);
        cost = cost + w.control * (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
        // Obstacle centers predicted along their velocity, radii inflated by the margin.
        auto predicted = [&](const Obstacle& o) {
          return std::array<double, 4>{o.center[0] + o.velocity[0] * time_s,
                                       o.center[1] + o.velocity[1] * time_s,
                                       o.center[2] + o.velocity[2] * time_s,
                                       o.radius + config_.obstacle_margin_m};
        };
        bool inside = false;
        for (const Obstacle& o : problem.obstacles) {
          const auto [cx, cy, cz, r] = predicted(o);
          const double dx = p[0] - cx, dy = p[1] - cy, dz = p[2] - cz;
          if (dx * dx + dy * dy + dz * dz < r * r) inside = true;
        }
        if (inside) cost = cost + w.obstacle;
        if (occlusion) {
          const UavState& tg = problem.view_target;
          const double qx = tg.p[0] + tg.v[0] * time_s;
          const double qy = tg.p[1] + tg.v[1] * time_s;
          const double qz = tg.p[2] + tg.v[2] * time_s;
          const double sx = qx - p[0], sy = qy - p[1], sz = qz - p[2];
          const double ss = sx * sx + sy * sy + sz * sz;
          bool blocked = false;
          for (const Obstacle& o : problem.obstacles) {
            const auto [cx, cy, cz, r] = predicted(o);
            const double wx = cx - p[0], wy = cy - p[1], wz = cz - p[2];
            // Closest point of the segment p -> q to the center.
            double f = ss > 0.0 ? (wx * sx + wy * sy + wz * sz) / ss : 0.0;
            f = f < 0.0 ? 0.0 : f;
            f = f > 1.0 ? 1.0 : f;
            const double dx = wx - f * sx, dy = wy - f * sy, dz = wz - f * sz;
            if (dx * dx + dy * dy + dz * dz < r * r) blocked = true;
          }
          if (blocked) cost = cost + w.occlusion;
        }
        const double sig2[3] = {config_.sigma[0] * config_.sigma[0],
                                config_.sigma[1] * config_.sigma[1],
                                config_.sigma[2] * config_.sigma[2]};
        is_sum = is_sum + ((nominal_[t][0] / sig2[0]) * e[0] + (nominal_[t][1] / sig2[1]) * e[1] +
                           (nominal_[t][2] / sig2[2]) * e[2]);
      }
      const double end_s = static_cast<double>(h) * dt;
      const Vec3& gv = problem.goal_velocity;
      const double gx = p[0] - (problem.goal[0] + gv[0] * end_s),
                   gy = p[1] - (problem.goal[1] + gv[1] * end_s),
                   gz = p[2] - (problem.goal[2] + gv[2] * end_s);
      cost = cost + w.terminal * (gx * gx + gy * gy + gz * gz);
      state_cost_[k] = cost;
      is_sum_[k] = is_sum;
    }
  }

  // Sums over the samples at temperature T, in sample order.
  WeightSums sums(double temperature) const {
    WeightSums s;
    s.min_cost = cost_[0];
    for (int k = 1; k < config_.samples; ++k) s.min_cost = std::min(s.min_cost, cost_[k]);
    for (int k = 0; k < config_.samples; ++k) {
      const double e = exp_weight(cost_[k], s.min_cost, temperature);
      s.sum_cost += cost_[k];
      s.z += e;
      s.sum_sq += e * e;
      s.sum_e_delta += e * (cost_[k] - s.min_cost);
    }
    return s;
  }

  std::vector<double> eps_;         // [k][t][axis], clamped noise
  std::vector<double> state_cost_;  // C_k
  std::vector<double> is_sum_;      // G_k = sum_t u_nom_t^T Sigma^-1 eps_t
  std::vector<double> cost_;        // S_k = C_k + gamma * G_k
  std::vector<double> weights_;
  std::vector<double> delta_;       // [axis][t]
};

}  // namespace

std::unique_ptr<Sampler> make_reference_sampler(const PicConfig& config) {
  return std::make_unique<ReferenceSampler>(config);
}

}  // namespace sightline::pic
