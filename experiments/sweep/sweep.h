// The ablation sweep: every (scenario, variant, seed) run, in parallel, recorded durably in
// runs.jsonl, then the tables and the report.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "experiments/loop/simulation.h"
#include "experiments/config/study_file.h"
#include "experiments/loop/variant.h"

namespace sightline {

struct RunKey {
  std::string scenario;
  std::string variant = "full";  ///< a name of SweepSpec::variants
  std::uint64_t seed = 1;
};

struct SweepSpec {
  std::vector<std::string> scenarios;   ///< built-in names or paths
  std::vector<VariantSpec> variants = builtin_variants();
  int seeds = 20;                       ///< seeds 1..seeds
  std::map<std::string, int> scenario_seeds;  ///< a scenario's own seeds, replacing `seeds` for it
  /// The study whose comparisons make the tables. A sweep from a study file (study_sweep)
  /// records its hash in every run and writes it to `out`/study.json; without one the built-in
  /// `paper` study's comparisons make the tables.
  std::optional<Study> study;
  int threads = 1;                      ///< runs in flight at once
  int shard = 0;                        ///< this shard's index in [0, num_shards)
  int num_shards = 1;
  std::filesystem::path out;
  RunConfig config;
  bool progress = true;                 ///< progress on stderr
  bool allow_mixed_revisions = false;   ///< resume into runs of another build revision
};

/// The scenarios of `scenarios` (names or paths) at every combination of the family parameters'
/// values in `params` (each "NAME=v1,v2,...", as `--param` takes them; the first varies slowest):
/// "forest[density=0.002]", ... Without params, `scenarios` as given.
std::vector<std::string> expand_scenario_params(const std::vector<std::string>& scenarios,
                                                const std::vector<std::string>& params);

/// $SIGHTLINE_MAX_SEEDS when set: the most seeds any scenario of a sweep, or any cell of a tune,
/// flies (a quick look, or a long example of the docs at a small scale; docs/usage.md,
/// "Environment"). Unset or empty: no cap. Not an integer in [1, kMaxSeeds]: an InputError.
std::optional<int> max_seeds_from_environment();

/// Every run of the spec in a fixed order (scenario, variant, seed), then this shard's part:
/// the runs whose index is congruent to `shard` modulo `num_shards`.
std::vector<RunKey> plan_runs(const SweepSpec& spec);

/// Reads a runs file. A last line without its newline (a run torn by a kill) is dropped and,
/// when `repair` is set, cut from the file so it is redone; any other bad line is an
/// InputError naming the file and line. A missing file reads as empty. `line_numbers`, when
/// given, receives each record's line.
std::vector<nlohmann::json> read_run_records(const std::filesystem::path& path, bool repair,
                                             std::vector<std::size_t>* line_numbers = nullptr);

/// The runs file name: runs.jsonl, or runs-shard-I.jsonl when sharded.
std::string runs_file_name(const SweepSpec& spec);

/// Runs what is not yet recorded in the runs file, appending each finished run (flushed and
/// fsynced), then writes table_*.json and report.md atomically from every record in `out`.
void run_sweep(const SweepSpec& spec);

/// Every record of the runs*.jsonl files in `dirs`, deduplicated by (scenario, variant, seed)
/// and ordered by that key (`sightline merge`). Records of different configurations, scenario
/// contents or revisions (unless `allow_mixed_revisions`) are an InputError (RecordCheck).
std::vector<nlohmann::json> collect_run_records(const std::vector<std::filesystem::path>& dirs,
                                                bool allow_mixed_revisions = false);

/// The sweep of a study: its scenarios, variants and seeds (every scenario `seeds_override`
/// seeds when given), its study-wide `config` on top of `base`.
SweepSpec study_sweep(const Study& study, const RunConfig& base, std::optional<int> seeds_override);

/// DIR/configs.json: every configuration the sweep's runs name (the base one and each variant's
/// effective one), as `sightline.controller/1` documents keyed by their hash; {} when missing.
/// A document that does not hash to its key is an InputError.
nlohmann::json read_configs(const std::filesystem::path& dir);
/// Adds `configs` to DIR/configs.json (atomically; the same hash is the same document).
void write_configs(const std::filesystem::path& dir, const nlohmann::json& configs);

/// The study sweep directories' runs belong to: the study.json of the first that has one (the
/// records check makes them agree), or none for runs of no study file.
std::optional<Study> study_of_dirs(const std::vector<std::filesystem::path>& dirs);

/// Writes table_<table>.json for each table of the study's comparisons, table_robustness.json
/// and report.md into `out`, each atomically, and the study itself to study.json when the runs
/// are a study's. They hold no timings: the same runs give byte-identical files.
void write_tables(const std::vector<nlohmann::json>& records, const std::filesystem::path& out, const Study& study,
                  bool write_study);

}  // namespace sightline
