#include "pic/scalar_rollout.h"

#include <utility>

#include "pic/double_integrator_model.h"
#include "pic/model_rollout.h"

namespace sightline::pic {
namespace {

template <class Model>
SampleRollout scalar_rollout_in(const PicConfig& config, const StrategyTables& strategy, Model model,
                                const std::vector<Vec3>& nominal, const std::vector<Vec3>& rate,
                                const PicProblem& problem, const noise::Stream& stream, int k, bool keep_positions) {
  using E = typename Model::Scalar;
  model.prepare(config, problem);
  SampleRollout out;
  static_assert(Model::kTermCount == UavCostTerms::kCount);
  const SampleSums sums = rollout_sample(
      model, config, strategy, nominal, rate, stream, k, nullptr, [&](int term, E value) { out.terms.model[term] += value; },
      [&](const typename Model::template State<E>& s) {
        if (keep_positions) out.p.emplace_back(s.p[0], s.p[1], s.p[2]);
      });
  out.state_cost = sums.state_cost;
  out.is_sum = sums.is_sum;
  out.total = sums.total;
  out.clamped = sums.clamped;
  // In the rollouts' precision, as the sampler's total: the terms add up to it.
  out.terms.importance = simd::narrow<E>(config.importance_sampling_scale) * simd::narrow<E>(out.is_sum);
  out.terms.smoothness = simd::narrow<E>(strategy.smoothness_weight) * simd::narrow<E>(sums.roughness);
  return out;
}

}  // namespace

SampleRollout scalar_rollout(const PicConfig& config, const StrategyTables& strategy, const UavModelParams& params,
                             const std::vector<Vec3>& nominal, const std::vector<Vec3>& rate,
                             const PicProblem& problem, const noise::Stream& stream, int k, bool keep_positions) {
  return with_uav_model(config.precision, params, [&](auto model) {
    return scalar_rollout_in(config, strategy, std::move(model), nominal, rate, problem, stream, k, keep_positions);
  });
}

}  // namespace sightline::pic
