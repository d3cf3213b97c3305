#include "experiments/variant.h"

#include <array>

#include "core/error.h"

namespace sightline {
namespace {

using thc::LosMargin;
using thc::TaskId;

const std::array<VariantSpec, 6> kVariants = {{
    {Variant::kFull, "full", "the paper's method, with our cone-safe Task 3 margin", {},
     std::nullopt, ReachLaw::kPic},
    {Variant::kNoLos, "no_los", "Task 3 (LoS obstacle avoidance) off", {TaskId::kLos}, std::nullopt,
     ReachLaw::kPic},
    {Variant::kPaperLos, "paper_los", "Task 3 with the paper's margin (p2 only, driven to gamma)", {},
     LosMargin::kPaper, ReachLaw::kPic},
    {Variant::kPredictiveLos, "predictive_los",
     "Task 3 on the lesser of the current clearance and the one predicted thc/los_prediction_s ahead", {},
     std::nullopt, ReachLaw::kPic, true},
    {Variant::kNoDistance, "no_distance", "Task 2 (distance keeping) off", {TaskId::kDistance},
     std::nullopt, ReachLaw::kPic},
    {Variant::kPid, "pid", "Task 4 by PID instead of PIC, for every UAV", {}, std::nullopt,
     ReachLaw::kPid},
}};

}  // namespace

const VariantSpec& variant_spec(Variant v) {
  for (const VariantSpec& spec : kVariants)
    if (spec.variant == v) return spec;
  SIGHTLINE_ASSERT(false, "variant ", static_cast<int>(v), " has no row");
  return kVariants[0];
}

const char* to_string(Variant v) { return variant_spec(v).name; }

std::vector<Variant> all_variants() {
  std::vector<Variant> out;
  for (const VariantSpec& spec : kVariants) out.push_back(spec.variant);
  return out;
}

std::string variant_names() {
  std::string out;
  for (const VariantSpec& spec : kVariants) out += (out.empty() ? "" : ", ") + std::string(spec.name);
  return out;
}

Variant parse_variant(const std::string& text, const std::string& field) {
  for (const VariantSpec& spec : kVariants)
    if (text == spec.name) return spec.variant;
  throw InputError(concat(field, ": unknown variant (got '", text, "'; expected one of ", variant_names(), ")"));
}

}  // namespace sightline
