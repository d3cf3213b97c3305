// One sample's scalar rollout of the UAV model (pic/double_integrator_model.h) with each cost
// term also summed on its own, for the diagnostics. It is the reference sampler's rollout
// (pic/model_rollout.h), so it agrees bitwise with both samplers on every sample's cost (tested).
#pragma once

#include <array>
#include <vector>

#include "core/types.h"
#include "pic/config.h"
#include "pic/normal.h"
#include "pic/sampling_strategy.h"

namespace sightline::pic {

/// The parts of one sample's cost S_k; they add up to S_k.
struct CostTerms {
  std::array<double, UavCostTerms::kCount> model{};  ///< the model's terms, by UavCostTerms::Term
  double importance = 0;                             ///< gamma * sum_t u_nom_t^T Sigma^-1 eps_t
  double smoothness = 0;                             ///< w J_k of the smooth strategy, else 0
};

/// One sample re-rolled: its cost as the sampler computed it, split into terms.
struct SampleRollout {
  double state_cost = 0;  ///< C_k, accumulated in the sampler's order
  double is_sum = 0;      ///< G_k
  double total = 0;       ///< S_k = C_k + gamma G_k (+ w J_k), as the sampler computed it
  CostTerms terms;
  int clamped = 0;      ///< sampled control components (step, axis) clamped at the bound
  std::vector<Vec3> p;  ///< positions p_0 (the start) .. p_H, when asked for
};

/// Rolls out sample k of the iteration keyed by `stream` around `nominal` (and the smooth
/// strategy's `rate`, else empty) with the UAV model `params` names
/// (pic/double_integrator_model.h) in the configuration's precision, its noise shaped by
/// `strategy` (make_strategy_tables(config)). Fills `p` when keep_positions.
SampleRollout scalar_rollout(const PicConfig& config, const StrategyTables& strategy, const UavModelParams& params,
                             const std::vector<Vec3>& nominal, const std::vector<Vec3>& rate,
                             const PicProblem& problem, const noise::Stream& stream, int k, bool keep_positions);

}  // namespace sightline::pic
