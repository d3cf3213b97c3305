// Every metric a run reports, one row each: its name, scope, unit, type and meaning, and how it
// is read from a run's metrics (core/metrics.h). metrics.json, the runs.jsonl records, the
// SQLite export, a study's metric checks and the metric list in docs/model.md ("Metrics",
// `sightline metrics`) all come from this table. Adding a metric is adding its row.
#pragma once

#include <cstddef>
#include <span>
#include <string>

#include "core/metrics.h"

namespace sightline {

enum class MetricScope {
  kRun,       ///< one value per run
  kEveryUav,  ///< one per UAV, the main UAV included
  kAuxUav,    ///< one per aux UAV
};

struct MetricRow {
  const char* name;
  MetricScope scope;
  const char* unit;  ///< "" for a count or a dimensionless value
  bool integer;      ///< a count: written as an integer
  const char* meaning;
  /// Records written before the metric existed lack it, and flew where it is 0 (perfect
  /// sensing, no shapes): they read as 0.
  bool added_later;
  /// Its value in a run's metrics; `uav` is the UAV's index (0 the main UAV) for a UAV scope.
  double (*of)(const RunMetrics& m, std::size_t uav);
};

std::span<const MetricRow> metric_table();
/// The row named `name` in `scope`'s rows (kEveryUav and kAuxUav are one namespace), or null.
const MetricRow* find_metric(const std::string& name, bool per_uav);
/// docs/model.md's metric table: name, scope, unit, type, meaning.
std::string metric_table_markdown();

}  // namespace sightline
