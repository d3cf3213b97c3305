#include "experiments/sweep/sweep.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/json_reader.h"
#include "core/randomize.h"
#include "core/scenario.h"
#include "experiments/config/controller_config.h"
#include "experiments/records/durable_file.h"
#include "experiments/sweep/progress.h"
#include "experiments/records/record_check.h"
#include "experiments/records/run_identity.h"
#include "experiments/records/run_output.h"
#include "experiments/records/run_record.h"
#include "experiments/analysis/pooled.h"
#include "experiments/analysis/tables.h"
#include "experiments/sweep/tune.h"

namespace sightline {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

std::string key_string(const std::string& scenario, const std::string& variant, std::uint64_t seed) {
  return scenario + "|" + variant + "|" + std::to_string(seed);
}

std::string key_string(const json& record) {
  return key_string(record.at("scenario").get<std::string>(),
                    record.at("variant").get<std::string>(), record.at("seed").get<std::uint64_t>());
}


}  // namespace

std::string runs_file_name(const SweepSpec& spec) {
  return spec.num_shards > 1 ? "runs-shard-" + std::to_string(spec.shard) + ".jsonl" : "runs.jsonl";
}

std::vector<std::string> expand_scenario_params(const std::vector<std::string>& scenarios,
                                                const std::vector<std::string>& params) {
  std::vector<ScenarioParams> combos{{}};
  for (const std::string& p : params) {
    const std::size_t eq = p.find('=');
    SIGHTLINE_CHECK(eq != std::string::npos && eq > 0, "--param: expected NAME=v1,v2,... (got '", p, "')");
    const TuneAxis axis = parse_tune_axis("--param " + jsonio::one_line(p.substr(0, eq)), p.substr(0, eq), p.substr(eq + 1));
    std::vector<ScenarioParams> next;
    for (const ScenarioParams& c : combos)
      for (double v : axis.values) {
        next.push_back(c);
        next.back().emplace_back(axis.key, v);
      }
    combos = std::move(next);
  }
  if (params.empty()) return scenarios;
  std::vector<std::string> out;
  for (const std::string& s : scenarios) {
    SIGHTLINE_CHECK(s.find('[') == std::string::npos, "--param: scenario '", s, "' already sets parameters");
    for (const ScenarioParams& c : combos) out.push_back(scenario_with_params(s, c));
  }
  return out;
}

std::optional<int> max_seeds_from_environment() {
  const char* text = std::getenv("SIGHTLINE_MAX_SEEDS");
  if (text == nullptr || *text == '\0') return std::nullopt;
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  SIGHTLINE_CHECK(*end == '\0' && v >= 1 && v <= kMaxSeeds, "SIGHTLINE_MAX_SEEDS: must be an integer in [1, ", kMaxSeeds,
                  "] (got '", jsonio::one_line(text), "')");
  return static_cast<int>(v);
}

std::vector<RunKey> plan_runs(const SweepSpec& spec) {
  SIGHTLINE_CHECK(spec.seeds >= 1, "--seeds: must be at least 1 (got ", spec.seeds, ")");
  SIGHTLINE_CHECK(spec.num_shards >= 1, "--num-shards: must be at least 1 (got ", spec.num_shards, ")");
  SIGHTLINE_CHECK(spec.shard >= 0 && spec.shard < spec.num_shards,
                  "--shard: must be in [0, ", spec.num_shards, ") (got ", spec.shard, ")");
  std::vector<RunKey> all;
  const std::optional<int> cap = max_seeds_from_environment();
  for (const auto& s : spec.scenarios) {
    const auto own = spec.scenario_seeds.find(s);
    const int seeds = std::min(own == spec.scenario_seeds.end() ? spec.seeds : own->second, cap.value_or(kMaxSeeds));
    for (const VariantSpec& v : spec.variants)
      for (int seed = 1; seed <= seeds; ++seed) all.push_back({s, v.name, static_cast<std::uint64_t>(seed)});
  }
  std::vector<RunKey> mine;
  for (std::size_t i = 0; i < all.size(); ++i)
    if (static_cast<int>(i % spec.num_shards) == spec.shard) mine.push_back(all[i]);
  return mine;
}

SweepSpec study_sweep(const Study& study, const RunConfig& base, std::optional<int> seeds_override) {
  SweepSpec spec;
  spec.study = study;
  spec.variants = variant_specs(study);
  spec.seeds = seeds_override ? *seeds_override : study.seeds;
  for (const StudyScenario& s : study.scenarios) {
    spec.scenarios.push_back(s.path);
    if (s.seeds && !seeds_override) spec.scenario_seeds[s.path] = *s.seeds;
  }
  spec.config = apply_controller_config(study.config, study.source.empty() ? "study " + study.name : study.source, base,
                                        false, "/config");
  return spec;
}

std::optional<Study> study_of_dirs(const std::vector<std::filesystem::path>& dirs) {
  for (const auto& dir : dirs) {
    std::error_code ec;
    if (std::filesystem::exists(dir / "study.json", ec)) return load_study((dir / "study.json").string());
  }
  return std::nullopt;
}

std::vector<json> read_run_records(const std::filesystem::path& path, bool repair,
                                   std::vector<std::size_t>* line_numbers) {
  std::vector<json> records;
  std::ifstream in(path, std::ios::binary);
  if (!in) return records;
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  std::size_t pos = 0, line_no = 0, good_end = 0;
  while (pos < text.size()) {
    ++line_no;
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) break;  // torn tail: no newline, the run was cut mid-write
    const std::string line = text.substr(pos, nl - pos);
    pos = nl + 1;
    if (line.empty()) continue;
    json r;
    try {
      r = json::parse(line);
    } catch (const std::exception& e) {
      throw InputError(concat(path.string(), ":", line_no, ": corrupt run record (", e.what(), ")"));
    }
    (void)RunRecord::from_json(r, concat(path.string(), ":", line_no));  // every field, typed
    records.push_back(std::move(r));
    if (line_numbers != nullptr) line_numbers->push_back(line_no);
    good_end = pos;
  }
  if (repair && good_end < text.size()) {
    if (::truncate(path.c_str(), static_cast<off_t>(good_end)) != 0)
      throw InputError(concat(path.string(), ": cannot cut a torn last line (", std::strerror(errno), ")"));
  }
  return records;
}

json read_configs(const std::filesystem::path& dir) {
  const std::filesystem::path file = dir / "configs.json";
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) return json::object();
  std::ifstream in(file, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  const std::string shown = jsonio::one_line(file.string());
  const json doc = jsonio::parse_json(text.str(), shown);
  const jsonio::Reader r(shown);
  if (!doc.is_object()) r.fail("", "expected an object: configuration hash -> sightline.controller/1 document", doc);
  for (const auto& [hash, config] : doc.items())
    if (content_hash(config) != hash)
      r.fail("/" + jsonio::pointer_token(hash), "the configuration does not hash to its key (edited by hand?)",
             json(content_hash(config)));
  return doc;
}

void write_configs(const std::filesystem::path& dir, const json& configs) {
  json all = read_configs(dir);
  all.update(configs);
  write_file_atomic(dir / "configs.json", all.dump(2) + "\n");
}

std::vector<json> collect_run_records(const std::vector<std::filesystem::path>& dirs, bool allow_mixed_revisions) {
  std::map<std::string, json> unique;  // deduplicated by (scenario, variant, seed)
  RecordCheck check(allow_mixed_revisions);
  // Every directory's study.json (where it has one) is the study its records name.
  for (const auto& dir : dirs) {
    std::error_code ec;
    if (std::filesystem::exists(dir / "study.json", ec))
      check.expect_study(load_study((dir / "study.json").string()).hash(), (dir / "study.json").string());
  }
  for (const auto& dir : dirs) {
    SIGHTLINE_CHECK(std::filesystem::is_directory(dir), dir.string(), ": not a directory");
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      const std::string name = entry.path().filename().string();
      if (name.rfind("runs", 0) == 0 && entry.path().extension() == ".jsonl")
        files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      std::vector<std::size_t> lines;
      std::vector<json> records = read_run_records(f, false, &lines);
      for (std::size_t i = 0; i < records.size(); ++i) {
        check.check(records[i], f.string(), lines[i]);
        unique.emplace(key_string(records[i]), std::move(records[i]));
      }
    }
  }
  std::vector<json> records;
  for (auto& [k, r] : unique) records.push_back(std::move(r));
  return records;
}

void write_tables(const std::vector<json>& lines, const std::filesystem::path& out, const Study& study,
                  bool write_study) {
  std::vector<RunRecord> records;
  records.reserve(lines.size());
  for (const json& line : lines) records.push_back(RunRecord::from_json(line, (out / "runs").string()));
  Study shown = study;  // a sweep of no study file reports as itself, with the paper's comparisons
  if (!write_study) {
    shown.name = "sweep";
    shown.description = concat("A sweep without a study file: its tables are the comparisons of the built-in study `",
                               study.name, "` whose variants ran.");
    // Those alone, and the tables they make.
    std::set<std::string> ran;
    for (const RunRecord& r : records) ran.insert(r.variant);
    std::erase_if(shown.comparisons, [&](const Comparison& c) { return !ran.count(c.treated) || !ran.count(c.ablated); });
    std::erase_if(shown.tables, [&](const StudyTable& t) {
      return std::none_of(shown.comparisons.begin(), shown.comparisons.end(), [&](const Comparison& c) { return c.table == t.name; });
    });
  }
  const Tables t = build_tables(records, shown);
  // The pooled blocks' factors as the runs flew them (configs.json, by each run's
  // configuration hash), the study's own values for a variant without runs.
  const json configs = read_configs(out);
  const json levels = factor_levels(study, [&](const StudyVariant& v) {
    for (const RunRecord& r : records)
      if (r.variant == v.name && configs.contains(r.config_hash)) return configs.at(r.config_hash);
    json config = json::object();
    for (const StudyFactor& f : study.factors)
      if (f.source == StudyFactor::Source::kPointer) config[json::json_pointer(f.pointer)] = study.levels.at(v.name).at(f.name);
    return config;
  });
  check_pooled(study, levels);
  std::vector<std::pair<const PooledBlock*, json>> pooled;
  for (const PooledBlock& b : study.pooled) pooled.emplace_back(&b, build_pooled(b, study, levels, records));
  if (write_study) write_file_atomic(out / "study.json", study.to_json().dump(2) + "\n");
  for (const auto& [name, rows] : t.fixed) write_file_atomic(out / ("table_" + name + ".json"), rows.dump(2) + "\n");
  write_file_atomic(out / "table_robustness.json", t.robustness.dump(2) + "\n");
  std::string report = render_report(t, records, shown);
  for (const auto& [b, numbers] : pooled) {
    write_file_atomic(out / ("pooled_" + b->name + ".json"), numbers.dump(2) + "\n");
    write_file_atomic(out / ("pooled_" + b->name + ".md"), render_pooled(numbers, false));
    report += "\n" + render_pooled(numbers, b->by_scenario);
  }
  write_file_atomic(out / "report.md", report);
}

void run_sweep(const SweepSpec& spec) {
  SIGHTLINE_CHECK(spec.threads >= 1, "threads: must be at least 1 (got ", spec.threads, ")");
  SIGHTLINE_CHECK(!spec.scenarios.empty(), "--scenarios: empty list");
  SIGHTLINE_CHECK(!spec.variants.empty(), "--variants: empty list");
  // Load every scenario first: a bad one fails before anything is written.
  std::map<std::string, Scenario> scenarios;
  for (const auto& s : spec.scenarios) scenarios.emplace(s, load_scenario(s));
  std::map<std::string, const VariantSpec*> variants;
  for (const VariantSpec& v : spec.variants) variants[v.name] = &v;
  const Study study = spec.study ? *spec.study : load_study("paper");
  if (spec.study) {
    std::vector<int> aux;
    for (const auto& [arg, s] : scenarios) aux.push_back(static_cast<int>(s.aux.size()));
    check_study_uavs(study, "study " + study.name, aux);
  }
  const std::string study_hash = spec.study ? study.hash() : "";
  spec.config.pic.validate();
  // The configuration, and every variant's own (its overrides applied), can fly every scenario,
  // and every random instance: each drawn first (a few microseconds each), so a family that
  // cannot give one for some seed, or gives a start within a variant's UAV radius of a body,
  // fails before anything is written.
  std::vector<std::pair<const VariantSpec*, RunConfig>> flown{{nullptr, spec.config}};
  for (const VariantSpec& v : spec.variants)
    if (!v.config.empty()) flown.emplace_back(&v, effective_config(spec.config, v));
  const auto check_all = [&](const Scenario& s) {
    for (const auto& [v, config] : flown) {
      try {
        check_flyable(config, s);
      } catch (const InputError& e) {
        if (v == nullptr) throw;
        throw InputError(concat("variant ", v->name, ": ", e.what()));
      }
    }
  };
  for (const auto& [arg, s] : scenarios) check_all(s);
  // A block pooled over "instances" pairs random families' draws: a fixed scenario has none.
  const std::string study_source = study.source.empty() ? "study " + study.name : study.source;
  for (const PooledBlock& b : study.pooled)
    for (const auto& [arg, s] : scenarios)
      if (b.over == "instances" && !s.family)
        jsonio::Reader(study_source).fail(b.path + "/over", concat("pairs random families' instances, and ", arg,
                                                                   " is a fixed scenario (pool over \"seeds\")"), json(b.over));
  // The blocks' levels as this sweep's flags make them: a flag that removes a baseline level is
  // refused before any run.
  if (spec.study)
    check_pooled(study, factor_levels(study, [&](const StudyVariant& v) {
      return controller_config_json(effective_config(spec.config, *variants.at(v.name)));
    }));
  const std::vector<RunKey> plan = plan_runs(spec);
  for (const RunKey& k : plan)
    if (k.variant == spec.variants.front().name && scenarios.at(k.scenario).family)
      check_all(draw_instance(scenarios.at(k.scenario), k.seed));
  prepare_output_dir(spec.out);

  const std::filesystem::path runs_path = spec.out / runs_file_name(spec);
  DurableAppender appender(runs_path);  // locked before reading, so no one else appends meanwhile
  {
    // Resuming never mixes: checked before the torn tail is cut, so a refusal changes nothing.
    RecordCheck check(spec.allow_mixed_revisions);
    const std::string self = "this sweep";
    check.expect_revision(git_revision(), self);
    check.expect_base_config(config_hash(spec.config), self);
    for (const VariantSpec& v : builtin_variants()) check.expect_config(v.name, config_hash(effective_config(spec.config, v)), self);
    for (const VariantSpec& v : spec.variants) check.expect_config(v.name, config_hash(effective_config(spec.config, v)), self);
    check.expect_study(study_hash, spec.study ? "this sweep's study" : "this sweep (no study file)");
    for (const auto& [arg, s] : scenarios) check.expect_scenario(s.name, scenario_hash(s), self);
    std::vector<std::size_t> lines;
    const std::vector<json> existing = read_run_records(runs_path, false, &lines);
    for (std::size_t i = 0; i < existing.size(); ++i) check.check(existing[i], runs_path.string(), lines[i]);
  }
  // Every configuration this sweep's runs name, by hash (sightline export's `configs` table).
  json configs = {{config_hash(spec.config), controller_config_json(spec.config)}};
  for (const VariantSpec& v : spec.variants) {
    const RunConfig c = effective_config(spec.config, v);
    configs[config_hash(c)] = controller_config_json(c);
  }
  write_configs(spec.out, configs);
  // Written before any run, so that every shard's directory says which study its runs are.
  if (spec.study) write_file_atomic(spec.out / "study.json", study.to_json().dump(2) + "\n");
  std::set<std::string> done;
  for (const auto& r : read_run_records(runs_path, true)) done.insert(key_string(r));
  std::vector<RunKey> todo;
  for (const auto& k : plan)
    if (!done.count(key_string(scenarios.at(k.scenario).name, k.variant, k.seed)))
      todo.push_back(k);

  // Nothing left: said, rather than a silent success (the tables are still rewritten).
  if (todo.empty() && spec.progress) std::cerr << "sweep: 0 runs to run, " << plan.size() << " recorded\n";
  Progress progress(todo.size(), spec.progress, "sweep", "runs");
  // Runs in parallel; each run's sampler is single-threaded so runs, not samples, fill the cores.
  // Results do not depend on this: every run is a pure function of its key.
  tbb::task_arena arena(spec.threads);
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, todo.size(), [&](std::size_t i) {
      const RunKey& k = todo[i];
      const Scenario& s = scenarios.at(k.scenario);
      const RunResult run = simulate(s, *variants.at(k.variant), k.seed, 1, spec.config, nullptr, nullptr, /*shape_volumes=*/false);
      RunRecord record = make_run_record(s, k.variant, k.seed, spec.config, run);
      record.study_hash = study_hash;
      appender.append(record.to_json().dump());
      progress.done_one();
    });
  });
  if (spec.num_shards > 1) return;  // a shard's tables would be partial: `sightline merge` writes them
  // The tables cover exactly this sweep's runs, whatever else the runs file holds.
  std::set<std::string> planned;
  for (const auto& k : plan) planned.insert(key_string(scenarios.at(k.scenario).name, k.variant, k.seed));
  // Each run once, as `sightline merge` does, even if the file was assembled by hand.
  std::vector<json> records;
  std::set<std::string> taken;
  for (auto& r : read_run_records(runs_path, false)) {
    const std::string key = key_string(r);
    if (planned.count(key) && taken.insert(key).second) records.push_back(std::move(r));
  }
  write_tables(records, spec.out, study, spec.study.has_value());
}

}  // namespace sightline
