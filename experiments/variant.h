// The ablation matrix of the paper's Section V as data: each variant differs from `full` in
// exactly one factor, and the closed loop reads what to run from its VariantSpec.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "thc/controller.h"

namespace sightline {

enum class Variant {
  kFull,        ///< THC with all four tasks, Task 4 by PIC, our cone-safe Task 3 margin
  kNoLos,       ///< Task 3 (LoS obstacle avoidance) off                 -> Table II
  kPaperLos,    ///< Task 3 with the paper's margin (p2 only, switch at gamma) -> Table II
  kPredictiveLos,  ///< Task 3 on the clearance predicted thc/los_prediction_s ahead -> Table II
  kNoDistance,  ///< Task 2 (distance keeping) off                        -> Table III
  kPid,         ///< Task 4 by PID for every UAV, the main UAV included    -> Table IV
};

/// The law that drives Task 4 (reaching the best viewpoint, or the main UAV's waypoint).
enum class ReachLaw { kPic, kPid };

/// What a variant runs. The main UAV is flown by its operator in every variant (Task 1 against
/// obstacles and walls, then Task 4 toward its waypoint) and does not yield to the aux UAVs, so
/// its flight is the same in every variant that shares its Task 4 law.
struct VariantSpec {
  Variant variant;
  const char* name;
  const char* what;               ///< the one factor it changes, for help texts and the report
  std::vector<thc::TaskId> aux_tasks_off;  ///< dropped from the aux UAVs' stack (thc/task_order)
  /// Task 3's zone when the variant sets it; unset keeps the configuration's (`los_margin`).
  std::optional<thc::LosMargin> los_margin;
  ReachLaw reach;                 ///< Task 4's law, for every UAV
  /// Task 3 looks ahead (thc::ThcParams::los_predictive, horizon `thc/los_prediction_s`).
  bool los_predictive = false;
};

/// The spec of a variant (a row of one fixed table).
const VariantSpec& variant_spec(Variant v);
const char* to_string(Variant v);
/// Parses a variant name; throws InputError naming `field` and listing the names otherwise.
Variant parse_variant(const std::string& text, const std::string& field = "--variant");
/// Every variant, in table order (the default sweep).
std::vector<Variant> all_variants();
/// "full, no_los, ..." for help texts and errors.
std::string variant_names();

}  // namespace sightline
