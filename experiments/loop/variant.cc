#include "experiments/loop/variant.h"

#include <array>

#include "core/error.h"

namespace sightline {
namespace {

using thc::LosMargin;
using thc::TaskId;


VariantSpec make(const char* name, const char* what, std::vector<TaskId> off = {},
                 std::optional<LosMargin> margin = std::nullopt, ReachLaw reach = ReachLaw::kPic,
                 bool predictive = false) {
  VariantSpec s;
  s.name = name;
  s.what = what;
  s.aux_tasks_off = std::move(off);
  s.los_margin = margin;
  s.reach_main = s.reach_aux = reach;
  s.los_predictive = predictive;
  return s;
}

const std::array<VariantSpec, 6>& builtins() {
  static const std::array<VariantSpec, 6> table = {
      make("full", "the paper's method, with our cone-safe Task 3 margin"),
      make("no_los", "Task 3 (LoS obstacle avoidance) off", {TaskId::kLos}),
      make("paper_los", "Task 3 with the paper's margin (p2 only, driven to gamma)", {}, LosMargin::kPaper),
      make("predictive_los",
           "Task 3 on the lesser of the current clearance and the one predicted thc/los_prediction_s ahead", {},
           std::nullopt, ReachLaw::kPic, true),
      make("no_distance", "Task 2 (distance keeping) off", {TaskId::kDistance}),
      make("pid", "Task 4 by PID instead of PIC, for every UAV", {}, std::nullopt, ReachLaw::kPid),
  };
  return table;
}

}  // namespace

const char* to_string(ReachLaw law) { return law == ReachLaw::kPic ? "pic" : "pid"; }

std::optional<ReachLaw> parse_reach_law(const std::string& name) {
  for (ReachLaw law : {ReachLaw::kPic, ReachLaw::kPid})
    if (name == to_string(law)) return law;
  return std::nullopt;
}

nlohmann::json VariantSpec::to_json() const {
  if (from.empty()) return name;
  nlohmann::json out = {{"name", name}, {"from", from}, {"what", what}};
  const VariantSpec& base = *find_builtin_variant(from);
  if (aux_tasks_off != base.aux_tasks_off) {
    nlohmann::json off = nlohmann::json::array();
    for (TaskId t : aux_tasks_off) off.push_back(thc::to_string(t));
    out["tasks_off"] = off;
  }
  if (reach_main != base.reach_main || reach_aux != base.reach_aux)
    out["reach_law"] = {{"main", to_string(reach_main)}, {"aux", to_string(reach_aux)}};
  if (!config.empty()) out["config"] = config;
  return out;
}

const VariantSpec* find_builtin_variant(const std::string& name) {
  for (const VariantSpec& b : builtins())
    if (b.name == name) return &b;
  return nullptr;
}

std::vector<VariantSpec> builtin_variants() {
  return {builtins().begin(), builtins().end()};
}

std::string variant_names() {
  std::string out;
  for (const VariantSpec& b : builtins()) out += (out.empty() ? "" : ", ") + b.name;
  return out;
}

const VariantSpec& parse_builtin_variant(const std::string& text, const std::string& field) {
  if (const VariantSpec* s = find_builtin_variant(text)) return *s;
  throw InputError(concat(field, ": unknown variant (got '", text, "'; expected one of ", variant_names(), ")"));
}

}  // namespace sightline
