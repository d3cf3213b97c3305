// What a run of the closed loop changes from the full controller: the paper's ablations as
// built-in rows, and variants of a study (experiments/config/study_file.h) derived from them as data.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "thc/controller.h"

namespace sightline {

/// The law that drives Task 4 (reaching the best viewpoint, or the main UAV's waypoint).
enum class ReachLaw { kPic, kPid };
const char* to_string(ReachLaw law);
std::optional<ReachLaw> parse_reach_law(const std::string& name);

/// What a variant runs. The main UAV is flown by its operator in every variant (Task 1 against
/// obstacles and walls, then Task 4 toward its waypoint) and does not yield to the aux UAVs, so
/// its flight is the same in every variant that shares its Task 4 law and configuration.
struct VariantSpec {
  std::string name;
  std::string from;                        ///< the built-in it derives from ("" for a built-in)
  std::string what;                        ///< what it changes, for help texts and the report
  std::vector<thc::TaskId> aux_tasks_off;  ///< dropped from the aux UAVs' stack (thc/task_order)
  /// Task 3's zone when the variant sets it; unset keeps the configuration's (`los_margin`).
  std::optional<thc::LosMargin> los_margin;
  ReachLaw reach_main = ReachLaw::kPic;    ///< Task 4's law for the main UAV
  ReachLaw reach_aux = ReachLaw::kPic;     ///< and for every aux UAV
  /// Task 3 looks ahead (thc::ThcParams::los_predictive, horizon `thc/los_prediction_s`).
  bool los_predictive = false;
  /// `sightline.controller/1` keys (without the schema) set on top of the run's configuration.
  nlohmann::json config = nlohmann::json::object();
  /// Where a study declared it (its file, and "/variants/<i>"), for messages; empty in code.
  std::string source, path;

  ReachLaw reach(int uav) const { return uav == 0 ? reach_main : reach_aux; }
  /// Some UAV plans with a sampler (the ones whose Task 4 is PIC).
  bool samples() const { return reach_main == ReachLaw::kPic || reach_aux == ReachLaw::kPic; }
  /// The variant as a study file writes it (study.json): a built-in's name, or a derived
  /// variant with every change spelled out from its built-in, so that reading it back gives it.
  nlohmann::json to_json() const;
};

/// The built-in variant of that name, if there is one.
const VariantSpec* find_builtin_variant(const std::string& name);
/// Parses a built-in variant name; throws InputError naming `field` and listing the names otherwise.
const VariantSpec& parse_builtin_variant(const std::string& text, const std::string& field = "--variant");
/// Every built-in variant, in table order (a sweep without a study): full, then the paper's
/// one-factor ablations (no_los, paper_los, predictive_los: Table II; no_distance: Table III;
/// pid: Table IV), each differing from full in exactly one factor.
std::vector<VariantSpec> builtin_variants();
/// "full, no_los, ..." for help texts and errors.
std::string variant_names();

}  // namespace sightline
