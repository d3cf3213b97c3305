// One sample's scalar rollout of any rollout model (pic/model.h): the reference sampler's
// arithmetic, written once. The SIMD kernel (pic/model_fast_sampler.h) performs the same IEEE
// operations per lane in the same order.
#pragma once

#include <cstdint>
#include <vector>

#include "core/dynamics.h"
#include "pic/config.h"
#include "pic/model.h"
#include "pic/normal.h"

namespace sightline::pic {

/// What the samplers need of one sample (computed in the model's precision, held as double).
struct SampleSums {
  double state_cost = 0;  ///< C_k, the model's terms added in order
  double is_sum = 0;      ///< G_k = sum_t u_nom_t^T Sigma^-1 eps_t
  double total = 0;       ///< S_k = C_k + gamma G_k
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

/// Rolls out sample k of the iteration keyed by `stream` around `nominal` (D = the model's
/// kControlDim controls per step) with the prepared model, in the model's precision E. Writes the
/// clamped noise to eps[D t + axis] when eps is given; calls on_term(term, value) for every cost
/// term as it is added and on_state(state) for the start and after every step. The nominal,
/// sigma, the box and gamma enter rounded to E, and the importance-sampling coefficient
/// u_nom / sigma^2 is formed in double, then rounded.
template <class Model, class Control, class OnTerm, class OnState>
SampleSums rollout_sample(const Model& model, const PicConfig& config, const std::vector<Control>& nominal,
                          const noise::Stream& stream, int k, typename Model::Scalar* eps, OnTerm&& on_term,
                          OnState&& on_state) {
  constexpr int D = Model::kControlDim;
  static_assert(Control::RowsAtCompileTime == D, "a nominal control per model control axis");
  using E = typename Model::Scalar;
  const E a = simd::narrow<E>(config.max_accel);
  double sig2[D];
  E sigma[D];
  for (int i = 0; i < D; ++i) {
    sig2[i] = config.sigma[i] * config.sigma[i];
    sigma[i] = simd::narrow<E>(config.sigma[i]);
  }
  SampleSums out;
  E is_sum = 0;
  float z_draw[noise::kNormalsPerDrawOf<D>];
  // The noisy control of step t, clamped to the box; its importance-sampling term is added here
  // (its own sum: the order of the cost's additions is unchanged).
  const auto control = [&](int t, E u[D]) {
    if (t % noise::kStepsPerDraw == 0) {
      noise::normals_step_quad<float, D>(stream, static_cast<std::uint32_t>(k),
                                         static_cast<std::uint32_t>(t / noise::kStepsPerDraw), z_draw);
    }
    const float* z = z_draw + D * (t % noise::kStepsPerDraw);
    E e[D], is_coef[D];
    for (int i = 0; i < D; ++i) {
      const E nom = simd::narrow<E>(nominal[t][i]);
      const E raw = nom + sigma[i] * E(z[i]);  // float normals widen exactly
      if (raw < -a || raw > a) ++out.clamped;
      u[i] = clamp_axis(raw, a);
      e[i] = u[i] - nom;
      is_coef[i] = simd::narrow<E>(nominal[t][i] / sig2[i]);
      if (eps != nullptr) eps[D * t + i] = e[i];
    }
    is_sum = is_sum + weighted_axis_sum<D>(is_coef, e);
  };
  const E cost = rollout_controls(model, config.horizon, control, on_term, on_state);
  out.state_cost = cost;
  out.is_sum = is_sum;
  out.total = cost + simd::narrow<E>(config.importance_sampling_scale) * is_sum;
  return out;
}

}  // namespace sightline::pic
