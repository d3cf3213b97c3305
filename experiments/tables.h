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

struct Tables {
  nlohmann::json los;       ///< Table II: occluded_percent, no_los vs paper_los and full
  nlohmann::json distance;  ///< Table III: distance errors per aux UAV, no_distance vs full
  nlohmann::json pic;       ///< Table IV: path lengths per UAV and occluded_percent, pid vs full
};

/// Builds the three tables from flat run records (see sweep.h). Records are grouped by
/// (scenario, variant) and reduced in seed order, so the tables do not depend on the order of
/// the records. Rows whose variant has no runs are left out.
Tables build_tables(const std::vector<RunRecord>& records);

/// report.md: the three tables in the paper's layout, ours (mean +/- CI) beside the paper's,
/// whether the direction of each effect agrees, and one summary line per table.
std::string render_report(const Tables& tables, const std::vector<RunRecord>& records);

}  // namespace sightline
