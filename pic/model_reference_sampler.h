// Scalar reference MPPI sampler of any rollout model (pic/model.h): plain loops, one thread,
// every sample rolled out by rollout_sample (pic/model_rollout.h) in the model's precision. The
// fast kernel (pic/model_fast_sampler.h) performs the same IEEE operations per sample in the same
// order, so rollout costs agree bitwise and only the order of the sums over samples differs. The
// weights and the update are in double for either precision.
#pragma once

#include <algorithm>
#include <memory>
#include <utility>
#include <vector>

#include "core/error.h"
#include "pic/model.h"
#include "pic/model_rollout.h"
#include "pic/nominal.h"
#include "pic/sampler.h"
#include "pic/weights.h"

namespace sightline::pic {

template <RolloutModel Model>
class ReferenceSampler final : public NominalSampler<typename Model::Problem, Model::kControlDim> {
  using Problem = typename Model::Problem;
  static constexpr int D = Model::kControlDim;  // controls per step
  using Base = NominalSampler<Problem, D>;
  using Base::config_;
  using Base::nominal_;
  using Base::rate_;
  using Base::strategy_;

 public:
  ReferenceSampler(const PicConfig& config, Model model)
      : Base(config, kPrecisionOf<typename Model::Scalar>), model_(std::move(model)) {
    const std::size_t k = static_cast<std::size_t>(config_.samples);
    const std::size_t h = static_cast<std::size_t>(config_.horizon);
    eps_.assign(k * h * D, 0);
    cost_.assign(k, 0.0);
    weights_.assign(k, 0.0);
    delta_.assign(D * h, 0.0);
  }

  IterationStats iterate(const Problem& problem, const NoiseKey& key) override {
    model_.validate(problem);
    model_.prepare(config_, problem);
    rollouts(key);
    const int k_count = config_.samples;
    const int h = config_.horizon;
    double min_cost = 0, max_cost = 0;
    for (int k = 0; k < k_count; ++k) {
      min_cost = k == 0 ? cost_[k] : std::min(min_cost, cost_[k]);
      max_cost = k == 0 ? cost_[k] : std::max(max_cost, cost_[k]);
    }
    double temperature = config_.lambda;
    if (config_.adaptive_ess_fraction > 0.0) {
      temperature = adapt_lambda(max_cost - min_cost, ess_target(config_), config_.lambda,
                                 [&](double lam) { return sums(lam); });
    }
    const WeightSums s = sums(temperature);
    for (int k = 0; k < k_count; ++k) {
      weights_[k] = exp_weight(cost_[k], s.min_cost, temperature) / s.z;
    }
    std::fill(delta_.begin(), delta_.end(), 0.0);
    for (int k = 0; k < k_count; ++k) {
      for (int t = 0; t < h; ++t) {
        for (int i = 0; i < D; ++i) {
          delta_[i * h + t] += weights_[k] * static_cast<double>(eps_[(static_cast<std::size_t>(k) * h + t) * D + i]);
        }
      }
    }
    this->update_nominal(delta_.data());
    return stats_from_sums(s, temperature, k_count);
  }

  std::span<const double> weights() const override { return weights_; }
  std::span<const double> costs() const override { return cost_; }

 private:
  static double exp_weight(double cost, double min_cost, double temperature) {
    return noise::exp_nonpositive<double>(-((cost - min_cost) * (1.0 / temperature)));
  }

  // Samples, rolls out and costs every sample: fills eps_ and cost_.
  void rollouts(const NoiseKey& key) {
    const noise::Stream stream = noise::make_stream(key);
    const std::size_t h = static_cast<std::size_t>(config_.horizon);
    for (int k = 0; k < config_.samples; ++k) {
      cost_[k] = rollout_sample(
                     model_, config_, strategy_, nominal_, rate_, stream, k, &eps_[k * h * D], [](int, auto) {}, [](const auto&) {})
                     .total;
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
      s.sum_sq_delta += e * e * (cost_[k] - s.min_cost);
    }
    return s;
  }

  Model model_;
  std::vector<typename Model::Scalar> eps_;  // [k][t][axis], clamped noise
  std::vector<double> cost_;        // S_k = C_k + gamma * G_k
  std::vector<double> weights_;
  std::vector<double> delta_;       // [axis][t]
};

/// The scalar reference sampler of `model`.
template <RolloutModel Model>
std::unique_ptr<SamplerOf<Model>> make_reference_sampler(const PicConfig& config, Model model) {
  return std::make_unique<ReferenceSampler<Model>>(config, std::move(model));
}

}  // namespace sightline::pic
