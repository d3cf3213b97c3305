// Cost terms declared once. A rollout model numbers its terms with an enum and describes each in
// a table indexed by it: the name (the weight's configuration key and the diagnostics' field),
// the default weight and a one-line meaning. The configuration keys, the diagnostics, the replay
// panel, the Python dictionaries and docs/configuration.md all read the table, so adding a term
// is its cost function plus one enum value and one table row (docs/extending.md, "Adding a cost
// term").
#pragma once

#include <array>
#include <cstddef>
#include <string_view>

namespace sightline::pic {

/// One row of a model's term table.
struct CostTermInfo {
  const char* name = nullptr;  ///< "goal": the weight's key, the diagnostics' field
  double default_weight = 0;   ///< the model's default
  const char* what = nullptr;  ///< one line: "|p - goal|^2 per step"
};

/// Whether every row of a table built by index was filled: an enum value without a row, or a
/// name given twice, fails the table's static_assert.
template <std::size_t N>
constexpr bool every_term_declared(const std::array<CostTermInfo, N>& table) {
  for (std::size_t i = 0; i < N; ++i) {
    if (table[i].name == nullptr || table[i].what == nullptr) return false;
    for (std::size_t j = 0; j < i; ++j)
      if (std::string_view(table[i].name) == std::string_view(table[j].name)) return false;
  }
  return true;
}

/// The UAV model's terms (pic/double_integrator_model.h), numbered in the order it adds them.
/// The default weights are the benchmark's and the main UAV's; the aux UAVs' are the closed
/// loop's configuration (docs/configuration.md).
struct UavCostTerms {
  enum Term : int { kGoal, kVelocity, kControl, kObstacle, kOcclusion, kTerminal, kCount };

  static constexpr std::array<CostTermInfo, kCount> kTable = [] {
    std::array<CostTermInfo, kCount> t{};
    t[kGoal] = {"goal", 1.0, "|p - goal|^2 per step"};
    t[kVelocity] = {"velocity", 0.1, "|v - goal velocity|^2 per step"};
    t[kControl] = {"control", 0.01, "|u|^2 per step"};
    t[kObstacle] = {"obstacle", 1000.0, "per step inside an inflated obstacle"};
    t[kOcclusion] = {"occlusion", 0.0, "per step the rollout's view of the target is blocked"};
    t[kTerminal] = {"terminal", 0.0, "|p_H - goal|^2 once"};
    return t;
  }();
  static_assert(every_term_declared(kTable));
};

/// A weight per term of a table, indexed by its enum; the table's defaults unless set. Not an
/// aggregate, so weights cannot be given by position (a reordered enum would mislabel them).
template <class Terms>
struct TermWeights {
  TermWeights() = default;
  std::array<double, Terms::kCount> by_term = [] {
    std::array<double, Terms::kCount> w{};
    for (int i = 0; i < Terms::kCount; ++i) w[i] = Terms::kTable[i].default_weight;
    return w;
  }();
  double& operator[](int term) { return by_term[term]; }
  double operator[](int term) const { return by_term[term]; }
  bool operator==(const TermWeights&) const = default;
  /// Every weight zero.
  static TermWeights zero() {
    TermWeights w;
    w.by_term.fill(0.0);
    return w;
  }
};

}  // namespace sightline::pic
