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

/// What the samplers need of one sample.
struct SampleSums {
  double state_cost = 0;  ///< C_k, the model's terms added in order
  double is_sum = 0;      ///< G_k = sum_t u_nom_t^T Sigma^-1 eps_t
  int clamped = 0;        ///< sampled control components (step, axis) clamped at the bound
};

/// Rolls out sample k of the iteration keyed by `stream` around `nominal` with the prepared
/// model. Writes the clamped noise to eps[3 t + axis] when eps is given; calls on_term(term,
/// value) for every cost term as it is added and on_state(state) for the start and after every
/// step.
template <class Model, class OnTerm, class OnState>
SampleSums rollout_sample(const Model& model, const PicConfig& config, const std::vector<Vec3>& nominal,
                          const noise::Stream& stream, int k, double* eps, OnTerm&& on_term, OnState&& on_state) {
  static_assert(Model::kControlDim == 3, "the samplers draw three normals per step");
  const double a = config.max_accel;
  const double sig2[3] = {config.sigma[0] * config.sigma[0], config.sigma[1] * config.sigma[1],
                          config.sigma[2] * config.sigma[2]};
  SampleSums out;
  auto state = model.template start<double>();
  on_state(state);
  double cost = 0.0;
  auto add = [&](int term, double value) {
    cost = cost + value;
    on_term(term, value);
  };
  double z_pair[6];
  for (int t = 0; t < config.horizon; ++t) {
    if (t % 2 == 0)
      noise::normals_step_pair(stream, static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(t / 2), z_pair);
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
    model.step(state, u);
    on_state(state);
    model.running_cost(state, u, t, add);
    out.is_sum = out.is_sum + ((nominal[t][0] / sig2[0]) * e[0] + (nominal[t][1] / sig2[1]) * e[1] +
                               (nominal[t][2] / sig2[2]) * e[2]);
  }
  model.terminal_cost(state, add);
  out.state_cost = cost;
  return out;
}

}  // namespace sightline::pic
