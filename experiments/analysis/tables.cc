#include "experiments/analysis/tables.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include "experiments/records/run_record.h"

namespace sightline {
namespace {

using nlohmann::json;

// Group key (scenario, variant) -> records sorted by seed.
using Groups = std::map<std::pair<std::string, std::string>, std::vector<const RunRecord*>>;

// The fixed scenarios' records only: the random families' go to the robustness table.
Groups group_records(const std::vector<RunRecord>& records) {
  Groups groups;
  for (const auto& r : records)
    if (!r.random_family) groups[{r.scenario, r.variant}].push_back(&r);
  for (auto& [key, rs] : groups)
    std::sort(rs.begin(), rs.end(), [](const RunRecord* a, const RunRecord* b) { return a->seed < b->seed; });
  return groups;
}

std::vector<std::string> scenario_order(const Groups& groups) {
  std::vector<std::string> out;
  for (const auto& [key, rs] : groups)
    if (std::find(out.begin(), out.end(), key.first) == out.end()) out.push_back(key.first);
  return out;  // std::map order: s1_..., s2_..., which is the paper's order
}

// The records of every variant of `scenario`.
std::vector<const RunRecord*> scenario_records(const Groups& groups, const std::string& scenario) {
  std::vector<const RunRecord*> out;
  for (const auto& [key, rs] : groups)
    if (key.first == scenario) out.insert(out.end(), rs.begin(), rs.end());
  return out;
}

void add_rows(json& table, const std::string& table_name, const Groups& groups, const std::vector<std::string>& uavs,
              const std::vector<std::string>& metrics, const std::vector<std::string>& variants, const Study& study) {
  for (const auto& scenario : scenario_order(groups))
    for (const auto& uav : uav_rows(scenario_records(groups, scenario), uavs))
      for (const auto& metric : metrics)
        for (const auto& variant : variants) {
          const auto it = groups.find({scenario, variant});
          if (it == groups.end()) continue;
          std::vector<double> xs;
          for (const RunRecord* r : it->second)
            if (const auto x = r->metric(uav, metric)) xs.push_back(*x);
          if (xs.empty()) continue;
          const Summary s = summarize(xs);
          json row;
          row["table"] = table_name;
          row["scenario"] = scenario;
          row["uav"] = uav.empty() ? json(nullptr) : json(uav);
          row["metric"] = metric;
          row["variant"] = variant;
          row["mean"] = s.mean;
          row["ci95_low"] = s.n >= 2 ? json(s.ci95_low) : json(nullptr);
          row["ci95_high"] = s.n >= 2 ? json(s.ci95_high) : json(nullptr);
          row["n"] = s.n;
          const auto paper = study.paper_value(table_name, scenario, uav, metric, variant);
          row["paper"] = paper ? json(*paper) : json(nullptr);
          table.push_back(std::move(row));
        }
}

// One table's rows: a block per distinct UAV list of its comparisons, in first-use order, each
// with the union of their metrics (by name) and of their variants (in the study's order).
json table_rows(const std::string& name, const Groups& groups, const Study& study) {
  std::vector<std::vector<std::string>> blocks;
  for (const Comparison& c : study.comparisons)
    if (c.table == name && std::find(blocks.begin(), blocks.end(), c.uavs) == blocks.end()) blocks.push_back(c.uavs);
  json table = json::array();
  for (const auto& uavs : blocks) {
    std::set<std::string> metrics, named;
    for (const Comparison& c : study.comparisons)
      if (c.table == name && c.uavs == uavs) {
        metrics.insert(c.metrics.begin(), c.metrics.end());
        named.insert(c.treated);
        named.insert(c.ablated);
      }
    std::vector<std::string> variants;
    for (const StudyVariant& v : study.variants)
      if (named.count(v.name)) variants.push_back(v.name);
    add_rows(table, name, groups, uavs, {metrics.begin(), metrics.end()}, variants, study);
  }
  return table;
}

}  // namespace

std::vector<std::string> uav_rows(const std::vector<const RunRecord*>& records, const std::vector<std::string>& tokens) {
  std::size_t uavs = 0;
  for (const RunRecord* r : records) uavs = std::max(uavs, r->uavs.size());
  std::vector<std::string> out;
  for (const std::string& t : tokens) {
    if (t == "all") {
      out.push_back("");
    } else if (t == "aux") {
      for (std::size_t i = 1; i < uavs; ++i) out.push_back(uav_name(static_cast<int>(i)));
    } else {
      for (std::size_t i = 0; i < uavs; ++i)
        if (uav_name(static_cast<int>(i)) == t) out.push_back(t);
    }
  }
  return out;
}

double student_t_975(int df) {
  static const double table[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262,
                                 2.228,  2.201, 2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101,
                                 2.093,  2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052,
                                 2.048,  2.045, 2.042};
  if (df < 1) return NAN;
  if (df <= 30) return table[df - 1];
  // Beyond the table: the Cornish-Fisher expansion around the normal quantile, good to 1e-4.
  const double z = 1.959963984540054, d = df;
  const double z3 = z * z * z, z5 = z3 * z * z;
  return z + (z3 + z) / (4 * d) + (5 * z5 + 16 * z3 + 3 * z) / (96 * d * d);
}

std::string fixed_digits(double x, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, x);
  return buf;
}

PairedEffect paired_effect(const std::vector<RunRecord>& records, const std::string& scenario,
                           const std::string& uav, const std::string& metric, const std::string& treated,
                           const std::string& ablated) {
  std::map<std::uint64_t, double> full, other;
  for (const auto& r : records) {
    const auto x = r.metric(uav, metric);
    if (r.scenario != scenario || !x) continue;
    if (r.variant == treated) full[r.seed] = *x;
    if (r.variant == ablated) other[r.seed] = *x;
  }
  PairedEffect e;
  for (const auto& [seed, x] : full)
    if (other.count(seed)) e.differences.push_back(x - other.at(seed));
  e.summary = summarize(e.differences);
  return e;
}

Summary summarize(const std::vector<double>& xs) {
  Summary s;
  s.n = static_cast<int>(xs.size());
  if (s.n == 0) return s;
  double sum = 0;
  for (double x : xs) sum += x;
  s.mean = sum / s.n;
  s.ci95_low = s.ci95_high = s.mean;
  if (s.n < 2) return s;
  double ss = 0;
  for (double x : xs) ss += (x - s.mean) * (x - s.mean);
  const double half = student_t_975(s.n - 1) * std::sqrt(ss / (s.n - 1)) / std::sqrt(s.n);
  s.ci95_low = s.mean - half;
  s.ci95_high = s.mean + half;
  return s;
}

Tables build_tables(const std::vector<RunRecord>& records, const Study& study) {
  const Groups groups = group_records(records);
  Tables t;
  for (const StudyTable& table : study.tables) t.fixed.emplace_back(table.name, table_rows(table.name, groups, study));
  t.robustness = build_robustness_table(records, study);
  return t;
}

}  // namespace sightline
