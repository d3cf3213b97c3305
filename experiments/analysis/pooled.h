// A study's pooled blocks (docs/experiments.md, "Pooled blocks"): each level (variant) of the
// study pooled over its (scenario, seed) instances, per metric its mean with a 95% Student-t
// interval and its paired difference against its baseline level. One engine for every study:
// its numbers are DIR/pooled_<name>.json, its report section DIR/pooled_<name>.md, and plotting
// reads the numbers (scripts/plot.py study DIR), never recomputing them.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiments/analysis/study.h"
#include "experiments/records/run_record.h"

namespace sightline {

inline constexpr const char* kPooledSchema = "sightline.pooled/1";

/// Each variant's factor values, {variant: {factor: value}}, `config_of(v)` giving the variant's
/// effective configuration (a sightline.controller/1 document). A pointer that resolves in no
/// variant is an InputError naming the study file and /factors/<name>.
nlohmann::json factor_levels(const Study& study, const std::function<nlohmann::json(const StudyVariant&)>& config_of);

/// Throws an InputError naming the study file and the block's JSON path where a block selects no
/// variant (`only`), its baseline level is no variant's, a level's baseline is ambiguous (two
/// variants match it), or two levels are the same point of its figure.
void check_pooled(const Study& study, const nlohmann::json& levels);

/// The variants a block pools, in the study's order (every variant unless `only` narrows them).
std::vector<std::string> block_levels(const PooledBlock& block, const Study& study, const nlohmann::json& levels);

/// The variant `variant` is paired against in `block`: the one with the baseline's factor values
/// and `variant`'s own values of the matched factors; nullopt without a baseline or without such
/// a variant, and for a level that is its own baseline.
std::optional<std::string> baseline_of(const PooledBlock& block, const Study& study, const nlohmann::json& levels,
                                       const std::string& variant);

/// A run's value of a block metric: the run-level metric, or the UAV metric reduced over the
/// run's UAVs; nullopt where the run lacks it.
std::optional<double> pooled_value(const RunRecord& record, const PooledMetric& metric);

/// DIR/pooled_<name>.json of `block` from flat run records (see experiments/sweep/sweep.h):
/// per level its factor values, its baseline, and per metric {"mean": {mean, ci95_low, ci95_high,
/// n}, "minus_baseline": the paired difference's, or null}; the same per scenario under
/// "by_scenario". Instances are summed in (scenario, seed) order, so the numbers do not depend on
/// the order of the records.
nlohmann::json build_pooled(const PooledBlock& block, const Study& study, const nlohmann::json& levels,
                            const std::vector<RunRecord>& records);

/// The block's report section: its heading, text, table of levels, how many instances each cell
/// pools, and one sentence per metric counting the differences whose interval excludes 0; with
/// `by_scenario`, each scenario's table after it.
std::string render_pooled(const nlohmann::json& pooled, bool by_scenario);

}  // namespace sightline
