// Per-step diagnostics of a closed-loop run (`sightline.diagnostics/2`, one JSON line per step
// and UAV): what the sampler and the task hierarchy did, for `sightline run --diagnostics` and
// the replay page.
//
// The sampler's per-sample cost terms, clamping and rollout positions are not kept by the fast
// kernel (it only needs the total cost). They are recomputed here by the reference sampler's own
// rollout (pic/scalar_rollout.h) of each sample from the same NoiseKey around the nominal the
// iteration started from, so the re-rolled total cost of sample k equals Sampler::costs()[k]
// bitwise (tested). The weights are the sampler's own. Everything
// runs on the calling thread in sample order: the lines are identical for any thread count.
#pragma once

#include <array>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/types.h"
#include "pic/config.h"
#include "pic/normal.h"
#include "pic/scalar_rollout.h"
#include "pic/sampler.h"
#include "thc/controller.h"

namespace sightline {

/// The schema of diagnostics.jsonl's lines (2: the THC object keyed by task name, with the stack).
inline constexpr const char* kDiagnosticsSchema = "sightline.diagnostics/2";

/// The sampler's own term of S_k beside a model's: gamma * sum_t u_nom_t^T Sigma^-1 eps_t.
inline constexpr const char* kImportanceTerm = "importance";

/// The smooth sampling strategy's term of S_k: w sum_t |u_{t+1} - u_t|^2 (pic/sampling_strategy.h).
inline constexpr const char* kSmoothnessTerm = "smoothness";

/// `weighted_terms` of a diagnostics line: each term of `table` by its name, then importance, then
/// smoothness when given (the smooth strategy).
nlohmann::json cost_terms_json(std::span<const pic::CostTermInfo> table, std::span<const double> values,
                               double importance, const double* smoothness = nullptr);
/// The names `cost_terms_json` writes, in the table's order: what the replay page reads.
std::vector<std::string> cost_term_names(std::span<const pic::CostTermInfo> table);

/// One sampler iteration summarised.
struct SamplerDiagnostics {
  pic::IterationStats stats;
  double weighted_cost = 0;     ///< sum_k w_k S_k
  pic::CostTerms weighted_terms;     ///< sum_k w_k (term of S_k), per term
  double clamped_fraction = 0;  ///< of the K * H * 3 sampled control components
  bool smooth = false;          ///< the smooth strategy: weighted_terms has its smoothness
  struct Rollout {
    int sample = 0;
    double weight = 0;
    std::vector<Vec3> p;
  };
  std::vector<Rollout>
      rollouts;  ///< the highest-weighted, by decreasing weight (ties: lower index)
};

/// Summarises the iteration the sampler just ran (its weights are read from it).
SamplerDiagnostics summarise_iteration(const pic::Sampler& sampler, const pic::UavModelParams& model,
                                       const std::vector<Vec3>& nominal, const std::vector<Vec3>& rate,
                                       const pic::PicProblem& problem, const pic::NoiseKey& key,
                                       const pic::IterationStats& stats, int rollouts);

/// The sink the closed loop writes to when diagnostics are on. For each step and UAV the loop
/// calls before_iterate and after_iterate around the sampler (not for the pid variant), then
/// record once THC has composed the acceleration; record appends that UAV's line.
class DiagnosticsCollector {
 public:
  /// `rollouts`: how many of the highest-weighted rollouts each line carries. dt: the step, s.
  DiagnosticsCollector(int rollouts, double dt);

  void before_iterate(const pic::Sampler& sampler);
  /// `model`: what the sampler planned with.
  void after_iterate(const pic::Sampler& sampler, const pic::UavModelParams& model, const pic::PicProblem& problem,
                     const pic::NoiseKey& key, const pic::IterationStats& stats);
  /// `goal`: where Task 4 steered the UAV (a waypoint, or an aux UAV's best viewpoint).
  void record(int step, int uav, const Vec3& goal, const thc::ThcOutput& thc);

  /// Every line so far, each ending in a newline.
  const std::string& jsonl() const { return lines_; }

 private:
  int rollouts_;
  double dt_;
  std::vector<Vec3> nominal_;
  std::vector<Vec3> rate_;  // the smooth strategy's, else empty
  bool has_sampler_ = false;
  SamplerDiagnostics sampler_;
  std::string lines_;
};

}  // namespace sightline
