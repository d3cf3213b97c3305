// A study's tables from run records, with 95% confidence intervals over seeds, and the report
// (report.md) that sets them beside the paper's.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiments/records/run_record.h"
#include "experiments/analysis/study.h"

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

/// The row UAVs of a comparison's `uavs` tokens (experiments/analysis/study.h) for a scenario whose
/// records are `records`: "all" gives "" (the whole run), "aux" every aux UAV any of them holds
/// (aux1 .. auxN: a three-aux scenario gets aux3 rows), a name itself where some record has it.
/// Never a fixed list: every UAV of every run is in the tables.
std::vector<std::string> uav_rows(const std::vector<const RunRecord*>& records, const std::vector<std::string>& tokens);

/// `x` with `digits` decimals, as the report prints numbers.
std::string fixed_digits(double x, int digits = 2);

struct Tables {
  /// Each table of the study's comparisons over the fixed scenarios, in the study's order:
  /// (name, rows {table, scenario, uav, metric, variant, mean, ci95_low, ci95_high, n, paper}).
  std::vector<std::pair<std::string, nlohmann::json>> fixed;
  /// The same comparisons over random families' instances: per family and row, the paired
  /// effect and the fraction of instances in which treated is lower (experiments/analysis/robustness.cc).
  nlohmann::json robustness;
};

/// Builds the tables of `study`'s comparisons from flat run records (see sweep.h). A table
/// holds, per block of comparisons with the same UAVs (in first-use order), per scenario, row
/// UAV, metric (by name) and variant (in the study's order), one row; the random families' runs
/// go to `robustness`. Records are grouped by (scenario, variant) and reduced in seed order, so
/// the tables do not depend on the order of the records. Rows whose variant has no runs are
/// left out.
Tables build_tables(const std::vector<RunRecord>& records, const Study& study);

/// The robustness table of the random families' records (fixed scenarios' records are ignored).
nlohmann::json build_robustness_table(const std::vector<RunRecord>& records, const Study& study);

/// report.md's "Robustness over random instances" section ("" without family runs); `records`
/// may hold the fixed scenarios too, whose effects it shows beside their families'.
std::string render_robustness(const nlohmann::json& robustness, const std::vector<RunRecord>& records,
                              const Study& study);

/// report.md: each table of the study, ours (mean +/- CI) beside the paper's where the study
/// carries its values, whether the direction of each effect agrees, and one summary line per
/// comparison.
std::string render_report(const Tables& tables, const std::vector<RunRecord>& records, const Study& study);

}  // namespace sightline
