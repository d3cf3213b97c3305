// The paper's Tables II-IV from run records, with 95% confidence intervals over seeds, and the
// side-by-side report (report.md).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiments/run_record.h"

namespace sightline {

/// Mean and two-sided 95% Student-t confidence interval of `xs` (interval empty for n < 2).
struct Summary {
  double mean = 0;
  double ci95_low = 0;
  double ci95_high = 0;
  int n = 0;
};
Summary summarize(const std::vector<double>& xs);

/// 0.975 quantile of Student's t with `df` degrees of freedom (df >= 1).
double student_t_975(int df);

/// The paired differences treated - ablated of one metric over the seeds both variants ran
/// (seed order), and their summary.
struct PairedEffect {
  std::vector<double> differences;
  Summary summary;
};
PairedEffect paired_effect(const std::vector<RunRecord>& records, const std::string& scenario,
                           const std::string& uav, const std::string& metric, const std::string& treated,
                           const std::string& ablated);

/// Which UAVs a comparison has rows for.
enum class UavRows {
  kRun,         ///< one row for the whole run (uav "")
  kAux,         ///< a row per aux UAV
  kMainAndAux,  ///< a row for the main UAV, then one per aux UAV
};

/// The row UAVs of `rows` for a scenario whose records are `records`: "main", "aux1" ..
/// "auxN" with N the most aux UAVs any of them holds (a three-aux scenario gets aux3 rows), or
/// {""} for kRun. Never a fixed list: every UAV of every run is in the tables.
std::vector<std::string> uav_rows(const std::vector<const RunRecord*>& records, UavRows rows);

/// `x` with `digits` decimals, as the report prints numbers.
std::string fixed_digits(double x, int digits = 2);

struct Tables {
  nlohmann::json los;       ///< Table II: occluded_percent, no_los vs paper_los, predictive_los and full
  nlohmann::json distance;  ///< Table III: distance errors per aux UAV (every one), no_distance vs full
  nlohmann::json pic;       ///< Table IV: path lengths per UAV and occluded_percent, pid vs full
  /// The same comparisons over random families' instances: per family and row, the paired
  /// effect and the fraction of instances in which treated is lower (experiments/robustness.cc).
  nlohmann::json robustness;
};

/// Builds the tables from flat run records (see sweep.h). Tables II-IV hold the fixed
/// scenarios' runs, `robustness` the random families'. Records are grouped by (scenario,
/// variant) and reduced in seed order, so the tables do not depend on the order of the records.
/// Rows whose variant has no runs are left out.
Tables build_tables(const std::vector<RunRecord>& records);

/// The robustness table of the random families' records (fixed scenarios' records are ignored).
nlohmann::json build_robustness_table(const std::vector<RunRecord>& records);

/// report.md's "Robustness over random instances" section ("" without family runs); `records`
/// may hold the fixed scenarios too, whose effects it shows beside their families'.
std::string render_robustness(const nlohmann::json& robustness, const std::vector<RunRecord>& records);

/// report.md: the three tables in the paper's layout, ours (mean +/- CI) beside the paper's,
/// whether the direction of each effect agrees, and one summary line per table.
std::string render_report(const Tables& tables, const std::vector<RunRecord>& records);

}  // namespace sightline
