// A study as data (`sightline.study/1`, docs/experiments.md, "Studies"): the scenarios, the
// variants (built-in or derived from one), the seeds, the comparisons that make its tables and
// report, and its pooled blocks, in one file. This is what the analysis reads of it, with no
// controller in sight: the file's reader, which checks each variant against the controllers,
// is experiments/config/study_file.h, and `sightline sweep --study FILE` runs it.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace sightline {

inline constexpr const char* kStudySchema = "sightline.study/1";

/// A scenario of the study: a built-in name, a path, or a family with parameters
/// ("forest[density=0.004]"); `seeds` replaces the study's for it.
struct StudyScenario {
  std::string name;           ///< as the study file gives it (its hash, study.json)
  /// What a sweep loads: `name`, or a relative path resolved from the study file's folder (as
  /// `from` is), with its family parameters kept.
  std::string path;
  std::optional<int> seeds;
};

/// One comparison: `treated` against `ablated` on each metric, per row UAV, paired by seed.
/// Its rows go to table_<table>.json (fixed scenarios) and, unless `families` is off,
/// table_robustness.json (random families' instances).
struct Comparison {
  std::string table;
  std::string treated, ablated;
  std::vector<std::string> metrics;
  /// "all" (the run's aggregate), "main", "aux" (every aux UAV, one row each) or a UAV's name
  /// ("aux3"); rows in this order.
  std::vector<std::string> uavs;
  bool families = true;
  std::string text;          ///< report prose before its table ("" for none)
  std::string if_disagrees;  ///< said in the report when its direction disagrees with the paper's
};

/// A table's heading and the paper's published values of its rows:
/// paper[scenario][uav or "all"][metric][variant].
/// The most seeds a study, or one of its scenarios, may ask for.
inline constexpr int kMaxSeeds = 1'000'000;

/// A named value of every variant, the axis a pooled block groups and pairs by: read from the
/// variant's effective configuration at a JSON pointer ("/sampler/samples"), the built-in the
/// variant is or derives from (`built_in`), or given by each derived variant's own `factors`
/// (`given`, with `fallback` for the variants that give none).
struct StudyFactor {
  enum class Source { kPointer, kBuiltIn, kGiven };
  std::string name;
  Source source = Source::kPointer;
  std::string pointer;                     ///< kPointer's
  nlohmann::json fallback = nullptr;       ///< kGiven's, for a variant without a value
};

/// One metric a pooled block reports: a run-level metric, or a UAV metric reduced over the UAVs
/// `uavs` ("aux", "all" or "main") of each run by `reduce` (mean, sum, min or max).
struct PooledMetric {
  std::string key;     ///< its name in the block's files: the metric, or "<uavs>_<reduce>_<metric>"
  std::string metric;
  std::string uavs;    ///< "" for a run-level metric
  std::string reduce;  ///< "" for a run-level metric
  std::string label;   ///< column heading (default: the key)
  int digits = 2;      ///< decimals the tables print
};

/// A pooled block: every level (variant) of the study's runs pooled over (scenario, seed), its
/// mean and 95% interval per metric, and its paired difference against its baseline level: the
/// variant with the baseline's factor values and the level's own values of the `match` factors.
struct PooledBlock {
  std::string name;
  std::string path;   ///< "/pooled/<i>", for messages
  std::string title;  ///< the report section's heading
  std::string text;   ///< the report section's prose before its table
  /// "instances": every scenario is a random family, paired by (family, seed); "seeds": any
  /// scenario, paired by (scenario, seed).
  std::string over = "seeds";
  std::vector<PooledMetric> metrics;
  nlohmann::json baseline = nullptr;  ///< factor -> value, or null: level means alone
  std::vector<std::string> match;     ///< default: every factor the baseline does not fix
  nlohmann::json only = nullptr;      ///< factor -> [values]: the block's levels (default: every variant)
  struct Figure {
    std::string x, series;
    std::vector<std::string> metrics;  ///< metric keys; default: every one of the block
    bool log_x = false;
  };
  std::optional<Figure> figure;
  bool by_scenario = false;  ///< also each scenario's own rows, in the study's report.md
  /// The factors its table shows beside each level; empty: every factor whose value varies
  /// over the block's levels.
  std::vector<std::string> show;
};

struct StudyTable {
  std::string name;
  std::string title;
  nlohmann::json paper = nlohmann::json::object();
};

/// A variant of the study as the analysis sees it: its name, the built-in it is or derives
/// from, what it changes, and its spelled-out form (a built-in's name, or the derived variant
/// with every change from its built-in: experiments/loop/variant.h, VariantSpec::to_json).
struct StudyVariant {
  std::string name;
  std::string built_in;
  std::string what;
  nlohmann::json spec;
};

struct Study {
  std::string name;
  std::string source;  ///< the file it was read from, as messages show it
  std::string description;
  int seeds = 1;
  std::vector<StudyScenario> scenarios;
  std::vector<StudyVariant> variants;   ///< every one resolved (built-in or derived)
  std::vector<Comparison> comparisons;
  std::vector<StudyTable> tables;       ///< every table a comparison names, in first-use order
  std::vector<StudyFactor> factors;
  std::vector<PooledBlock> pooled;
  /// Each variant's own `factors` (variant name -> {factor: value}), for the kGiven factors.
  nlohmann::json given_factors = nlohmann::json::object();
  /// Each variant's factor values under the study's own configuration ({variant: {factor:
  /// value}}); a sweep's flags may change a value, so its tables read them from the
  /// configurations its runs flew (experiments/analysis/pooled.h).
  nlohmann::json levels = nlohmann::json::object();
  nlohmann::json config = nlohmann::json::object();  ///< study-wide sightline.controller/1 keys

  const StudyVariant* variant(const std::string& name) const;
  const StudyTable* table(const std::string& name) const;
  /// The paper's value of a row, if the study carries one.
  std::optional<double> paper_value(const std::string& table, const std::string& scenario, const std::string& uav,
                                    const std::string& metric, const std::string& variant) const;
  /// The effective study: every variant spelled out, defaults filled in (DIR/study.json).
  nlohmann::json to_json() const;
  nlohmann::json factors_json() const;
  nlohmann::json pooled_json() const;
  /// Hash of to_json() without the seeds and the analysis (factors, pooled blocks): in every
  /// record of a sweep of this study, so that a study's analysis can change over its runs.
  std::string hash() const;
};

/// Throws InputError (naming `source` and /comparisons/i/uavs/j) when a comparison names a UAV
/// that no scenario of the study has; `aux_counts` holds each scenario's number of aux UAVs.
void check_study_uavs(const Study& study, const std::string& source, const std::vector<int>& aux_counts);

}  // namespace sightline
