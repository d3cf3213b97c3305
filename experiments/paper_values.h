// The paper's published numbers (Tables II-IV), one run per cell.
#pragma once

#include <optional>
#include <string>

namespace sightline {

/// The paper's value for (table, scenario, uav, metric, variant), if it published one.
/// table: "los" | "distance" | "pic"; uav: "" (whole run), "main", "aux1", "aux2";
/// variant: the sightline variant name ("full" is the paper's complete method).
std::optional<double> paper_value(const std::string& table, const std::string& scenario,
                                  const std::string& uav, const std::string& metric,
                                  const std::string& variant);

}  // namespace sightline
