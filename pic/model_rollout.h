// One sample's scalar rollout of any rollout model (pic/model.h): the reference sampler's
// arithmetic, written once. The SIMD kernel (pic/model_fast_sampler.h) performs the same IEEE
// operations per lane in the same order.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "core/dynamics.h"
#include "core/error.h"
#include "pic/config.h"
#include "pic/model.h"
#include "pic/normal.h"
#include "pic/sampling_strategy.h"

namespace sightline::pic {

/// What the samplers need of one sample (computed in the model's precision, held as double).
struct SampleSums {
  double state_cost = 0;  ///< C_k, the model's terms added in order
  double is_sum = 0;      ///< G_k = sum_t u_nom_t^T Sigma^-1 eps_t (the nominal rate's with smooth)
  double roughness = 0;   ///< J_k = sum_t |u_{t+1} - u_t|^2 (smooth only, else 0)
  double total = 0;       ///< S_k = C_k + gamma G_k (+ w J_k with smooth)
  int clamped = 0;        ///< sampled control components (step, axis) clamped at the bound
};

/// The model's part of one rollout, in its precision E: from the start, for each step t < horizon,
/// control(t, u) writes the step's control u, then the model steps and adds its running cost;
/// then the terminal cost. Calls on_term(term, value) for every cost term as it is added and
/// on_state(state) for the start and after every step. Returns C, the terms added in order.
template <class Model, class Control, class OnTerm, class OnState>
typename Model::Scalar rollout_controls(const Model& model, int horizon, Control&& control, OnTerm&& on_term,
                                        OnState&& on_state) {
  using E = typename Model::Scalar;
  auto state = model.template start<E>();
  on_state(state);
  E cost = 0;
  auto add = [&](int term, E value) {
    cost = cost + value;
    on_term(term, value);
  };
  for (int t = 0; t < horizon; ++t) {
    E u[Model::kControlDim];
    control(t, u);
    model.step(state, u);
    on_state(state);
    model.running_cost(state, u, t, add);
  }
  model.terminal_cost(state, add);
  return cost;
}

/// Rolls out sample k of the iteration keyed by `stream` around `nominal` (and, with the smooth
/// strategy, the nominal `rate`; otherwise empty) with the prepared model, in the model's
/// precision E, its noise shaped by `strategy` (pic/sampling_strategy.h; D = the model's
/// kControlDim controls per step). Writes the noise e (see sample_axis) to eps[D t + axis] when
/// eps is given; calls on_term(term, value) for every cost term as it is added and
/// on_state(state) for the start and after every step. The nominal, rate, sigma, the box, gamma,
/// dt_r and w enter rounded to E, and the importance-sampling coefficient (u_nom, or the rate with
/// smooth, over sigma^2) is formed in double, then rounded.
template <class Model, class Control, class OnTerm, class OnState>
SampleSums rollout_sample(const Model& model, const PicConfig& config, const StrategyTables& strategy,
                          const std::vector<Control>& nominal, const std::vector<Control>& rate,
                          const noise::Stream& stream, int k, typename Model::Scalar* eps, OnTerm&& on_term,
                          OnState&& on_state) {
  constexpr int D = Model::kControlDim;
  static_assert(Control::RowsAtCompileTime == D, "a nominal control per model control axis");
  using E = typename Model::Scalar;
  const E a = simd::narrow<E>(config.max_accel);
  const bool smooth = strategy.smooth();
  SIGHTLINE_ASSERT(rate.size() == (smooth ? nominal.size() : 0), "a nominal rate with the smooth strategy only");
  const E rate_dt = simd::narrow<E>(strategy.rate_dt), inv_rate_dt = simd::narrow<E>(1.0 / strategy.rate_dt);
  double sig2[D];
  E sigma[D];
  for (int i = 0; i < D; ++i) {
    sig2[i] = config.sigma[i] * config.sigma[i];
    sigma[i] = simd::narrow<E>(config.sigma[i]);
  }
  // The shaped normals of every step (kernel, colored), or white ones drawn four steps at a time.
  std::vector<float> shaped;
  if (strategy.shapes()) {
    const int quads = (strategy.draws + noise::kStepsPerDraw - 1) / noise::kStepsPerDraw;
    std::vector<float> drawn(static_cast<std::size_t>(noise::kNormalsPerDrawOf<D>) * quads);
    for (int q = 0; q < quads; ++q) {
      float z[noise::kNormalsPerDrawOf<D>];
      noise::normals_step_quad<float, D>(stream, static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(q), z);
      std::copy(z, z + noise::kNormalsPerDrawOf<D>, drawn.begin() + noise::kNormalsPerDrawOf<D> * q);
    }
    shaped.resize(static_cast<std::size_t>(D) * config.horizon);
    shape_normals<float, D>(strategy, config.horizon, drawn.data(), [&](int r, float v) { shaped[r] = v; });
  }
  SampleSums out;
  E is_sum = 0, roughness = 0;
  E previous[D];
  float z_draw[noise::kNormalsPerDrawOf<D>];
  // The noisy control of step t, clamped to the box; its importance-sampling and smoothness terms
  // are added here (their own sums: the order of the cost's additions is unchanged).
  const auto control = [&](int t, E u[D]) {
    const float* z = nullptr;
    if (strategy.shapes()) {
      z = shaped.data() + D * t;
    } else {
      if (t % noise::kStepsPerDraw == 0) {
        noise::normals_step_quad<float, D>(stream, static_cast<std::uint32_t>(k),
                                           static_cast<std::uint32_t>(t / noise::kStepsPerDraw), z_draw);
      }
      z = z_draw + D * (t % noise::kStepsPerDraw);
    }
    E e[D], is_coef[D];
    for (int i = 0; i < D; ++i) {
      const E nom = simd::narrow<E>(nominal[t][i]);
      const E r = smooth ? simd::narrow<E>(rate[t][i]) : E(0);
      const AxisSample<E, E> s = smooth ? sample_axis<true>(E(z[i]), nom, r, sigma[i], rate_dt, inv_rate_dt, a)
                                        : sample_axis<false>(E(z[i]), nom, r, sigma[i], rate_dt, inv_rate_dt, a);  // float normals widen exactly
      if (s.raw < -a || s.raw > a) ++out.clamped;
      u[i] = s.u;
      e[i] = s.e;
      is_coef[i] = simd::narrow<E>((smooth ? rate[t][i] : nominal[t][i]) / sig2[i]);
      if (eps != nullptr) eps[D * t + i] = e[i];
    }
    is_sum = is_sum + weighted_axis_sum<D>(is_coef, e);
    if (smooth) {
      if (t > 0) roughness = roughness + squared_change<D>(u, previous);
      std::copy(u, u + D, previous);
    }
  };
  const E cost = rollout_controls(model, config.horizon, control, on_term, on_state);
  out.state_cost = cost;
  out.is_sum = is_sum;
  E total = cost + simd::narrow<E>(config.importance_sampling_scale) * is_sum;
  if (smooth) {
    out.roughness = roughness;
    total = total + simd::narrow<E>(strategy.smoothness_weight) * roughness;
  }
  out.total = total;
  return out;
}

}  // namespace sightline::pic
