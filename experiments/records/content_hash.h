// The hash every identity in the records is made of (configurations, scenarios, studies).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace sightline {

/// 16 hex digits of the 64-bit FNV-1a hash of the document's canonical text (keys sorted,
/// no spaces, doubles in shortest round-trip form).
std::string content_hash(const nlohmann::json& doc);

}  // namespace sightline
