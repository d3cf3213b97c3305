#include "experiments/loop/diagnostics.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <numeric>

#include "core/error.h"
#include "experiments/records/run_output.h"

namespace sightline {
namespace {

nlohmann::json vec_json(const Vec3& x) { return nlohmann::json::array({x.x(), x.y(), x.z()}); }

void add_weighted(pic::CostTerms& sum, const pic::CostTerms& t, double w) {
  for (std::size_t i = 0; i < t.model.size(); ++i) sum.model[i] += w * t.model[i];
  sum.importance += w * t.importance;
  sum.smoothness += w * t.smoothness;
}

nlohmann::json sampler_json(const SamplerDiagnostics& d) {
  nlohmann::json j = {{"min_cost", d.stats.min_cost},
                      {"mean_cost", d.stats.mean_cost},
                      {"ess", d.stats.effective_sample_size},
                      {"weight_entropy", d.stats.weight_entropy},
                      {"lambda", d.stats.lambda},
                      {"weighted_cost", d.weighted_cost},
                      {"weighted_terms", cost_terms_json(pic::UavCostTerms::kTable, d.weighted_terms.model,
                                                         d.weighted_terms.importance,
                                                         d.smooth ? &d.weighted_terms.smoothness : nullptr)},
                      {"clamped_fraction", d.clamped_fraction}};
  return j;
}

// Keyed by the tasks' names (thc/task_stack.h); `tasks` is the stack's order.
nlohmann::json thc_json(const thc::ThcOutput& out) {
  using thc::TaskId;
  nlohmann::json tasks = nlohmann::json::array(), residual, task_accel;
  for (TaskId t : out.stack) tasks.push_back(thc::to_string(t));
  for (const thc::TaskInfo& t : thc::kTaskTable) {
    residual[t.name] = out.of(t.id).residual;
    task_accel[t.name] = vec_json(out.of(t.id).accel);
  }
  // Rows of Tasks 1 and 3 one by one; Tasks 2 and 4 have one activation each.
  const nlohmann::json activation = {{thc::to_string(TaskId::kCollision), out.collision_row_activation},
                                     {thc::to_string(TaskId::kDistance), out.of(TaskId::kDistance).activation},
                                     {thc::to_string(TaskId::kLos), out.los_row_activation},
                                     {thc::to_string(TaskId::kReach), out.of(TaskId::kReach).activation}};
  return {{"tasks", std::move(tasks)},
          {"activation", activation},
          {"residual", std::move(residual)},
          {"task_accel", std::move(task_accel)},
          {"accel", vec_json(out.accel)}};
}

}  // namespace

nlohmann::json cost_terms_json(std::span<const pic::CostTermInfo> table, std::span<const double> values,
                               double importance, const double* smoothness) {
  SIGHTLINE_ASSERT(table.size() == values.size(), "a value per term");
  nlohmann::json out = nlohmann::json::object();
  for (std::size_t i = 0; i < table.size(); ++i) out[table[i].name] = values[i];
  out[kImportanceTerm] = importance;
  if (smoothness != nullptr) out[kSmoothnessTerm] = *smoothness;
  return out;
}

std::vector<std::string> cost_term_names(std::span<const pic::CostTermInfo> table) {
  std::vector<std::string> names;
  for (const pic::CostTermInfo& t : table) names.push_back(t.name);
  names.push_back(kImportanceTerm);
  return names;
}

SamplerDiagnostics summarise_iteration(const pic::Sampler& sampler, const pic::UavModelParams& model,
                                       const std::vector<Vec3>& nominal, const std::vector<Vec3>& rate,
                                       const pic::PicProblem& problem, const pic::NoiseKey& key,
                                       const pic::IterationStats& stats, int rollouts) {
  const pic::PicConfig& config = sampler.config();
  const std::span<const double> weights = sampler.weights();
  const pic::noise::Stream stream = pic::noise::make_stream(key);
  const pic::StrategyTables strategy = pic::make_strategy_tables(config);
  SamplerDiagnostics d;
  d.stats = stats;
  d.smooth = strategy.smooth();
  long clamped = 0;
  for (int k = 0; k < config.samples; ++k) {
    const pic::SampleRollout r = pic::scalar_rollout(config, strategy, model, nominal, rate, problem, stream, k, false);
    const double wk = weights[k];
    d.weighted_cost += wk * r.total;
    add_weighted(d.weighted_terms, r.terms, wk);
    clamped += r.clamped;
  }
  d.clamped_fraction = static_cast<double>(clamped) / (static_cast<double>(pic::Sampler::kControlDim) * config.samples * config.horizon);

  std::vector<int> order(static_cast<std::size_t>(config.samples));
  std::iota(order.begin(), order.end(), 0);
  const int n = std::min(rollouts, config.samples);
  std::partial_sort(order.begin(), order.begin() + n, order.end(), [&](int a, int b) {
    return weights[a] > weights[b] || (weights[a] == weights[b] && a < b);
  });
  for (int i = 0; i < n; ++i) {
    const int k = order[i];
    d.rollouts.push_back(
        {k, weights[k], pic::scalar_rollout(config, strategy, model, nominal, rate, problem, stream, k, true).p});
  }
  return d;
}

DiagnosticsCollector::DiagnosticsCollector(int rollouts, double dt)
    : rollouts_(rollouts), dt_(dt) {}

void DiagnosticsCollector::before_iterate(const pic::Sampler& sampler) {
  nominal_ = sampler.nominal();
  rate_ = sampler.rate();
}

void DiagnosticsCollector::after_iterate(const pic::Sampler& sampler, const pic::UavModelParams& model,
                                         const pic::PicProblem& problem, const pic::NoiseKey& key,
                                         const pic::IterationStats& stats) {
  sampler_ = summarise_iteration(sampler, model, nominal_, rate_, problem, key, stats, rollouts_);
  has_sampler_ = true;
}

void DiagnosticsCollector::record(int step, int uav, const Vec3& goal, const thc::ThcOutput& thc) {
  nlohmann::json j = {{"schema", kDiagnosticsSchema},
                      {"step", step},
                      {"t", step * dt_},
                      {"uav", uav_name(uav)},
                      {"goal", vec_json(goal)},
                      {"sampler", nullptr},
                      {"thc", thc_json(thc)}};
  nlohmann::json rollouts = nlohmann::json::array();
  if (has_sampler_) {
    j["sampler"] = sampler_json(sampler_);
    for (const auto& r : sampler_.rollouts) {
      nlohmann::json p = nlohmann::json::array();
      for (const Vec3& x : r.p) p.push_back(vec_json(x));
      rollouts.push_back({{"sample", r.sample}, {"weight", r.weight}, {"p", std::move(p)}});
    }
  }
  j["rollouts"] = std::move(rollouts);
  lines_ += j.dump();
  lines_ += '\n';
  has_sampler_ = false;
}

}  // namespace sightline
