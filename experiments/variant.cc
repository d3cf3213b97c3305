#include "experiments/variant.h"

#include "core/error.h"

namespace sightline {

const char* to_string(Variant v) {
  switch (v) {
    case Variant::kFull: return "full";
    case Variant::kNoLos: return "no_los";
    case Variant::kNoDistance: return "no_distance";
    case Variant::kPid: return "pid";
  }
  return "?";
}

std::vector<Variant> all_variants() {
  return {Variant::kFull, Variant::kNoLos, Variant::kNoDistance, Variant::kPid};
}

Variant parse_variant(const std::string& text, const std::string& field) {
  for (Variant v : all_variants())
    if (text == to_string(v)) return v;
  throw InputError(concat(field, ": unknown variant (got '", text,
                          "'; expected full, no_los, no_distance or pid)"));
}

}  // namespace sightline
