// Softmax weights of MPPI samples and the adaptive temperature, shared by both samplers.
//
// With the state cost C_k and the importance-sampling sum G_k = sum_t u_nom_t^T Sigma^-1 eps_t of
// sample k, the total cost is S_k = C_k + gamma * G_k (gamma = PicConfig::importance_sampling_scale)
// and the weights at temperature T are
//   e_k = exp(-(S_k - min S) / T),   w_k = e_k / Z,   Z = sum e_k.
// T is PicConfig::lambda, or chosen each iteration for an ESS target. gamma does not move with T,
// so for fixed costs ESS(T) is monotone and any target in [1, K] is reachable.
// Both samplers form the exponent as -(S_k - min S) * (1 / T): one division per temperature, not
// per sample and search step.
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
  double sum_sq_delta = 0;  ///< sum e^2 * (S - min S), for the adaptive temperature's slope only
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

/// The adaptive temperature's bracket relative to the spread D = max S - min S of the costs,
/// [D * 1e-12, D * 1e3] (at D * 1e3 every weight is within 0.1% of uniform), and the step in
/// log(lambda) below which its search has converged.
inline constexpr double kAdaptiveLow = 1e-12;
inline constexpr double kAdaptiveHigh = 1e3;
inline constexpr double kAdaptiveTolerance = 1e-9;
/// A bound on the search's evaluations: bisection alone would reach the tolerance in 36.
inline constexpr int kAdaptiveMaxEvaluations = 64;

/// log ESS at temperature lambda and its derivative with respect to x = log(lambda), from the
/// sums at lambda (with sum_sq_delta): with r = 1 / lambda, d = S - min S and Q = sum e^2,
///   log ESS = 2 log Z - log Q,   d log ESS / dx = 2 r (sum e d / Z - sum e^2 d / Q).
struct LogEss {
  double value = 0;
  double slope = 0;
};
inline LogEss log_ess(const WeightSums& s, double lambda) {
  return {2.0 * std::log(s.z) - std::log(s.sum_sq),
          (2.0 / lambda) * (s.sum_e_delta / s.z - s.sum_sq_delta / s.sum_sq)};
}

/// Temperature whose ESS equals target_ess. For fixed costs log ESS is a smooth increasing
/// function of x = log(lambda) (log_ess gives it and its slope), so Newton's method on x
/// converges quadratically; it is safeguarded by the bracket, which every evaluation narrows, and
/// a step that would leave the bracket bisects it instead. The search ends after a Newton step
/// shorter than kAdaptiveTolerance (the root is then exact to rounding, whatever path led there)
/// or when the bracket is narrower than that; if the target lies outside the bracket, the nearer
/// end is returned. `sums_at(lambda)` gives the WeightSums (with sum_sq_delta) over the costs
/// already computed. Deterministic: the same costs give the same temperature. When all costs are
/// equal (D == 0) every temperature gives ESS = K and `fallback` is returned.
template <class SumsAt>
double adapt_lambda(double cost_spread, double target_ess, double fallback, SumsAt&& sums_at) {
  if (!(cost_spread > 0.0) || !std::isfinite(cost_spread)) return fallback;
  const double log_target = std::log(target_ess);
  double lo = std::log(cost_spread * kAdaptiveLow);
  double hi = std::log(cost_spread * kAdaptiveHigh);
  double x = 0.5 * (lo + hi);
  for (int i = 0; i < kAdaptiveMaxEvaluations; ++i) {
    const double lambda = std::exp(x);
    const LogEss g = log_ess(sums_at(lambda), lambda);
    const double f = g.value - log_target;
    if (f < 0.0) {
      lo = x;
    } else {
      hi = x;
    }
    const double newton = x - f / g.slope;  // NaN or infinite where the slope vanishes
    if (newton >= lo && newton <= hi) {
      if (std::abs(newton - x) < kAdaptiveTolerance) return std::exp(newton);
      x = newton;
    } else {
      if (hi - lo < kAdaptiveTolerance) break;
      x = 0.5 * (lo + hi);
    }
  }
  return std::exp(hi);
}

/// The ESS target of a configuration: fraction * K, at least 1.
inline double ess_target(const PicConfig& config) {
  const double target = config.adaptive_ess_fraction * config.samples;
  return target < 1.0 ? 1.0 : target;
}

}  // namespace sightline::pic
