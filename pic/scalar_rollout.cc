#include "pic/scalar_rollout.h"

#include "pic/double_integrator_model.h"
#include "pic/model_rollout.h"

namespace sightline::pic {

SampleRollout scalar_rollout(const PicConfig& config, const std::vector<Vec3>& nominal, const PicProblem& problem,
                             const noise::Stream& stream, int k, bool keep_positions, double* eps) {
  using Model = DoubleIntegratorModel;
  Model model;
  model.prepare(config, problem);
  SampleRollout out;
  double* const fields[Model::kTermCount] = {&out.terms.goal,     &out.terms.velocity,  &out.terms.control,
                                             &out.terms.obstacle, &out.terms.occlusion, &out.terms.terminal};
  const SampleSums sums = rollout_sample(
      model, config, nominal, stream, k, eps, [&](int term, double value) { *fields[term] += value; },
      [&](const Model::State<double>& s) {
        if (keep_positions) out.p.emplace_back(s.p[0], s.p[1], s.p[2]);
      });
  out.state_cost = sums.state_cost;
  out.is_sum = sums.is_sum;
  out.clamped = sums.clamped;
  out.terms.importance = config.importance_sampling_scale * out.is_sum;
  return out;
}

}  // namespace sightline::pic
