// The ablation matrix of the paper's Section V: which parts of the controller are on.
#pragma once

#include <string>
#include <vector>

namespace sightline {

enum class Variant {
  kFull,        ///< THC with all four tasks, Task 4 by PIC (the paper's method)
  kNoLos,       ///< Task 3 (LoS obstacle avoidance) off      -> Table II
  kNoDistance,  ///< Task 2 (distance keeping) off             -> Table III
  kPid,         ///< Task 4 by PID for every UAV, main included -> Table IV
};

const char* to_string(Variant v);
/// Parses "full", "no_los", "no_distance", "pid"; throws InputError naming `field` otherwise.
Variant parse_variant(const std::string& text, const std::string& field = "--variant");
std::vector<Variant> all_variants();

}  // namespace sightline
