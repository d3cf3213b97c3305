// Softmax weights of MPPI samples and the adaptive temperature, shared by both samplers.
//
// With the state cost C_k and the importance-sampling sum G_k = sum_t u_nom_t^T Sigma^-1 eps_t of
// sample k, the total cost is S_k = C_k + gamma * G_k (gamma = PicConfig::importance_sampling_scale)
// and the weights at temperature T are
//   e_k = exp(-(S_k - min S) / T),   w_k = e_k / Z,   Z = sum e_k.
// T is PicConfig::lambda, or chosen each iteration for an ESS target. gamma does not move with T,
// so for fixed costs ESS(T) is monotone and any target in [1, K] is reachable.
// Both samplers form the exponent as -(S_k - min S) * (1 / T): one division per temperature, not
// per sample and bisection step.
// ESS = 1 / sum w_k^2 = Z^2 / sum e_k^2 and the entropy -sum w log w = log Z + sum e_k d_k / (T Z)
// with d_k = S_k - min S, so no per-sample log is needed.
#pragma once

#include <cmath>

#include "pic/config.h"

namespace sightline::pic {

/// The sums over samples that define the weights at one temperature.
struct WeightSums {
  double min_cost = 0;      ///< min S
  double sum_cost = 0;      ///< sum S
  double z = 0;             ///< sum e
  double sum_sq = 0;        ///< sum e^2
  double sum_e_delta = 0;   ///< sum e * (S - min S)
};

/// Diagnostics of one iteration from its sums.
inline IterationStats stats_from_sums(const WeightSums& s, double lambda, int samples) {
  IterationStats st;
  st.min_cost = s.min_cost;
  st.mean_cost = s.sum_cost / samples;
  st.effective_sample_size = s.z * s.z / s.sum_sq;
  st.weight_entropy = std::log(s.z) + s.sum_e_delta / (lambda * s.z);
  st.lambda = lambda;
  return st;
}

/// Bisection steps on log(lambda) of the adaptive temperature and its bracket relative to the
/// spread D = max S - min S of the costs: [D * 1e-12, D * 1e3]. At D * 1e3 every weight is within
/// 0.1% of uniform; 24 steps leave a relative width of 2.1e-6 (ln 1e15 / 2^24), far inside the
/// ESS's change from one iteration to the next.
inline constexpr int kAdaptiveSteps = 24;
inline constexpr double kAdaptiveLow = 1e-12;
inline constexpr double kAdaptiveHigh = 1e3;

/// Temperature whose ESS is closest from above to target_ess: ESS grows monotonically with the
/// temperature for fixed costs (log ESS = 2 log Z(1/lambda) - log Z(2/lambda)), so bisection on
/// log(lambda) converges; the upper end of the bracket is returned. `ess_at(lambda)` evaluates the
/// ESS over the costs already computed. Deterministic: a fixed number of steps, a fixed bracket.
/// When all costs are equal (D == 0) every temperature gives ESS = K and `fallback` is returned.
template <class EssAt>
double adapt_lambda(double cost_spread, double target_ess, double fallback, EssAt&& ess_at) {
  if (!(cost_spread > 0.0) || !std::isfinite(cost_spread)) return fallback;
  double log_lo = std::log(cost_spread * kAdaptiveLow);
  double log_hi = std::log(cost_spread * kAdaptiveHigh);
  for (int i = 0; i < kAdaptiveSteps; ++i) {
    const double log_mid = 0.5 * (log_lo + log_hi);
    if (ess_at(std::exp(log_mid)) < target_ess) {
      log_lo = log_mid;
    } else {
      log_hi = log_mid;
    }
  }
  return std::exp(log_hi);
}

/// The ESS target of a configuration: fraction * K, at least 1.
inline double ess_target(const PicConfig& config) {
  const double target = config.adaptive_ess_fraction * config.samples;
  return target < 1.0 ? 1.0 : target;
}

}  // namespace sightline::pic
