// The sweep: tables agree with the runs they summarize, resuming gives identical tables, a
// corrupt runs file is named by line, bad flags exit 2.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/scenario.h"
#include "experiments/config/controller_config.h"
#include "experiments/records/run_identity.h"
#include "experiments/records/run_output.h"
#include "experiments/records/run_record.h"
#include "experiments/sweep/sweep.h"
#include "experiments/analysis/tables.h"
#include "tests/experiments/support.h"

namespace sightline {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using test::fresh_dir;
using test::read_file;

// A built-in scenario cut to a few steps, written to `dir`, so a sweep takes seconds.
fs::path short_scenario(const fs::path& dir, const std::string& name, int steps) {
  json doc = json::parse(read_file(fs::path(builtin_scenario_dir()) / (name + ".json")));
  doc["steps"] = steps;
  if (doc.contains("main") && doc["main"].contains("task_schedule"))
    for (auto& sw : doc["main"]["task_schedule"])
      if (sw["step"].get<int>() > steps) sw["step"] = steps;
  const fs::path path = dir / (name + ".json");
  std::ofstream(path) << doc.dump(2);
  return path;
}


SweepSpec tiny_spec(const fs::path& dir) {
  SweepSpec spec;
  spec.scenarios = {short_scenario(dir, "s1_trees", 25).string(),
                    short_scenario(dir, "s2_flying_obstacles", 20).string()};
  spec.seeds = 2;
  spec.threads = 2;
  spec.out = dir / "out";
  spec.progress = false;
  spec.config.pic.samples = 64;
  spec.config.pic.horizon = 10;
  return spec;
}

TEST(Sweep, TablesAgreeWithTheRuns) {
  const fs::path dir = fresh_dir("tables");
  const SweepSpec spec = tiny_spec(dir);
  run_sweep(spec);
  const auto records = read_run_records(spec.out / "runs.jsonl", false);
  ASSERT_EQ(records.size(), 2u * builtin_variants().size() * 2u);
  const json los = json::parse(read_file(spec.out / "table_los.json"));
  const json pic = json::parse(read_file(spec.out / "table_pic.json"));
  int checked = 0;
  for (const json* table : {&los, &pic})
    for (const auto& row : *table) {
      const std::string field = row["uav"].is_null()
                                    ? row["metric"].get<std::string>()
                                    : row["uav"].get<std::string>() + "_" + row["metric"].get<std::string>();
      std::vector<double> xs;
      for (const auto& r : records)
        if (r["scenario"] == row["scenario"] && r["variant"] == row["variant"]) xs.push_back(r[field]);
      ASSERT_EQ(xs.size(), 2u);
      const double mean = (xs[0] + xs[1]) / 2;
      const double half = 12.706 * std::abs(xs[0] - xs[1]) / std::sqrt(2.0) / std::sqrt(2.0);
      EXPECT_DOUBLE_EQ(row["mean"].get<double>(), mean) << row.dump();
      EXPECT_NEAR(row["ci95_high"].get<double>() - mean, half, 1e-9 * (1 + half)) << row.dump();
      EXPECT_EQ(row["n"], 2);
      ++checked;
    }
  EXPECT_EQ(checked, 2 * 4 + 2 * (3 * 2 + 2));  // los: 2 scenarios x 4 variants; pic: 8 rows each
  const std::string report = read_file(spec.out / "report.md");
  EXPECT_NE(report.find("reconstructions"), std::string::npos);
  EXPECT_NE(report.find("Table II"), std::string::npos);
  fs::remove_all(dir);
}

// A scenario with three aux UAVs: Tables III and IV (and the report) have a row for each, none
// left out, for the fixed scenario and for a random family's instances alike.
TEST(Sweep, EveryAuxUavHasItsRowsInEveryPerUavTable) {
  const fs::path dir = fresh_dir("three_aux");
  // The family merge-patches s1_trees (arrays are replaced whole): it gets the same three.
  json aux = json::parse(read_file(fs::path(builtin_scenario_dir()) / "s1_trees.json"))["aux"];
  aux.push_back(json::object({{"start", json::array({12.0, 3.0, 8.0})}}));
  for (const std::string name : {"s1_trees", "s1_trees_random"}) {
    json doc = json::parse(read_file(fs::path(builtin_scenario_dir()) / (name + ".json")));
    doc["name"] = name + "_three_aux";
    doc["steps"] = 20;
    doc["aux"] = aux;
    std::ofstream(dir / (name + "_three_aux.json")) << doc.dump(2);
  }
  SweepSpec spec = tiny_spec(dir);
  spec.scenarios = {(dir / "s1_trees_three_aux.json").string()};
  spec.variants = {parse_builtin_variant("full"), parse_builtin_variant("no_distance"), parse_builtin_variant("pid")};
  run_sweep(spec);
  const auto uav_metrics = [](const json& table) {
    std::set<std::pair<std::string, std::string>> out;
    for (const auto& row : table)
      if (!row["uav"].is_null()) out.insert({row["uav"].get<std::string>(), row["metric"].get<std::string>()});
    return out;
  };
  using Set = std::set<std::pair<std::string, std::string>>;
  EXPECT_EQ(uav_metrics(json::parse(read_file(spec.out / "table_distance.json"))),
            (Set{{"aux1", "distance_error_max_m"}, {"aux1", "distance_error_mean_m"},
                 {"aux2", "distance_error_max_m"}, {"aux2", "distance_error_mean_m"},
                 {"aux3", "distance_error_max_m"}, {"aux3", "distance_error_mean_m"}}));
  EXPECT_EQ(uav_metrics(json::parse(read_file(spec.out / "table_pic.json"))),
            (Set{{"main", "path_length_m"}, {"aux1", "path_length_m"}, {"aux2", "path_length_m"},
                 {"aux3", "path_length_m"}}));
  EXPECT_NE(read_file(spec.out / "report.md").find("| aux3 | distance_error_mean_m |"), std::string::npos);
  const std::vector<RunRecord> records = [&] {
    std::vector<RunRecord> out;
    for (const json& r : read_run_records(spec.out / "runs.jsonl", false)) out.push_back(RunRecord::from_json(r, "runs"));
    return out;
  }();
  std::vector<const RunRecord*> pointers;
  for (const RunRecord& r : records) pointers.push_back(&r);
  EXPECT_EQ(uav_rows(pointers, {"aux"}), (std::vector<std::string>{"aux1", "aux2", "aux3"}));
  EXPECT_EQ(uav_rows(pointers, {"main", "aux"}), (std::vector<std::string>{"main", "aux1", "aux2", "aux3"}));
  EXPECT_EQ(uav_rows(pointers, {"all"}), std::vector<std::string>{""});
  EXPECT_EQ(uav_rows(pointers, {"aux3", "aux4"}), std::vector<std::string>{"aux3"});  // only UAVs the runs have

  SweepSpec family = spec;
  family.scenarios = {(dir / "s1_trees_random_three_aux.json").string()};
  family.out = dir / "family";
  run_sweep(family);
  std::set<std::string> robust_uavs;
  for (const auto& row : json::parse(read_file(family.out / "table_robustness.json")))
    if (!row["uav"].is_null() && row["table"] == "distance") robust_uavs.insert(row["uav"].get<std::string>());
  EXPECT_EQ(robust_uavs, (std::set<std::string>{"aux1", "aux2", "aux3"}));
  fs::remove_all(dir);
}

// A drag that would reverse a UAV's velocity within one step is refused before anything is
// written, naming the key; so is a negative one set through the library.
TEST(Sweep, TooMuchDragIsRefusedBeforeAnythingIsWritten) {
  const fs::path dir = fresh_dir("drag");
  SweepSpec spec = tiny_spec(dir);
  spec.config.plant.drag_per_m = 4.0;  // 4 per m * 3 m/s * 0.1 s = 1.2
  try {
    run_sweep(spec);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("plant/drag_per_m: 4 per m reverses a 3 m/s UAV's velocity within one 0.1 s "
                                          "step of s1_trees (c v_max dt = 1.2000000000000002, must be < 1)", 0),
              0u)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(spec.out));
  spec.config.plant.drag_per_m = 0.0;
  spec.config.uav_model.model = pic::UavModel::kDoubleIntegratorDrag;
  spec.config.uav_model.drag_per_m = -0.5;
  EXPECT_THROW(check_flyable(spec.config, load_scenario(spec.scenarios[0])), InputError);
  spec.config.uav_model.drag_per_m = 0.2;
  EXPECT_NO_THROW(check_flyable(spec.config, load_scenario(spec.scenarios[0])));
  fs::remove_all(dir);
}

TEST(Sweep, ResumedSweepGivesIdenticalTables) {
  const fs::path dir = fresh_dir("resume");
  SweepSpec spec = tiny_spec(dir);
  run_sweep(spec);
  const std::string tables = read_file(spec.out / "table_los.json") + read_file(spec.out / "table_distance.json") +
                             read_file(spec.out / "table_pic.json") + read_file(spec.out / "report.md");
  // Cut the runs file as a kill would: drop the last five records, leave half a line.
  const fs::path runs = spec.out / "runs.jsonl";
  std::string text = read_file(runs);
  std::size_t cut = text.size();
  for (int i = 0; i < 5; ++i) cut = text.rfind('\n', cut - 2) + 1;
  const std::string torn = text.substr(cut, 40);
  std::ofstream(runs, std::ios::trunc) << text.substr(0, cut) << torn;
  for (const char* t : {"table_los.json", "table_distance.json", "table_pic.json", "report.md"})
    fs::remove(spec.out / t);
  spec.threads = 1;  // a different schedule must not matter either
  run_sweep(spec);
  const auto records = read_run_records(runs, false);
  EXPECT_EQ(records.size(), 4u * builtin_variants().size());  // nothing lost, nothing twice
  const std::string again = read_file(spec.out / "table_los.json") + read_file(spec.out / "table_distance.json") +
                            read_file(spec.out / "table_pic.json") + read_file(spec.out / "report.md");
  EXPECT_EQ(tables, again);
  fs::remove_all(dir);
}

TEST(Sweep, CorruptRecordIsNamedByFileAndLine) {
  const fs::path dir = fresh_dir("corrupt");
  const fs::path runs = dir / "runs.jsonl";
  RunRecord good;
  good.scenario = "a";
  good.uavs.resize(3);
  good.sampler = json::object();
  json missing = good.to_json();
  missing.erase("aux1_occluded_percent");
  std::ofstream(runs) << good.to_json().dump() << "\n"
                      << "{not json\n"
                      << missing.dump() << "\n";
  try {
    read_run_records(runs, false);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(runs.string() + ":2:"), std::string::npos) << e.what();
  }
  std::ofstream(runs, std::ios::trunc) << good.to_json().dump() << "\n" << missing.dump() << "\n";
  try {
    read_run_records(runs, false);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), runs.string() + ":2: /: missing required key 'aux1_occluded_percent'");
  }
  EXPECT_EQ(RunRecord::from_json(good.to_json(), "x").to_json(), good.to_json());
  fs::remove_all(dir);
}

TEST(Sweep, ShardsPartitionThePlan) {
  SweepSpec spec;
  spec.scenarios = {"a", "b", "c"};
  spec.seeds = 7;
  spec.num_shards = 1;
  const auto all = plan_runs(spec);
  std::vector<std::string> seen;
  spec.num_shards = 4;
  for (int i = 0; i < 4; ++i) {
    spec.shard = i;
    for (const auto& k : plan_runs(spec)) seen.push_back(k.scenario + k.variant + std::to_string(k.seed));
  }
  ASSERT_EQ(seen.size(), all.size());
  std::sort(seen.begin(), seen.end());
  EXPECT_EQ(std::adjacent_find(seen.begin(), seen.end()), seen.end());
  spec.shard = 4;
  EXPECT_THROW(plan_runs(spec), InputError);
}

TEST(Statistics, StudentIntervalMatchesClosedForm) {
  EXPECT_DOUBLE_EQ(student_t_975(1), 12.706);
  EXPECT_NEAR(student_t_975(1000), 1.9623, 1e-3);
  EXPECT_NEAR(student_t_975(60), 2.0003, 1e-3);
  const Summary s = summarize({1.0, 2.0, 3.0, 4.0});
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_NEAR(s.ci95_high - s.mean, 3.182 * std::sqrt(5.0 / 3.0) / 2.0, 1e-12);
}

using test::run_cli;

TEST(SweepCli, BadFlagsExitTwo) {
  const fs::path dir = fresh_dir("flags");
  const std::string out = " --out " + (dir / "o").string();
  EXPECT_EQ(run_cli("sweep --seeds 0" + out), 2);
  EXPECT_EQ(run_cli("sweep --variants full,bogus" + out), 2);
  EXPECT_EQ(run_cli("sweep --scenarios no_such_scenario" + out), 2);
  EXPECT_EQ(run_cli("sweep --shard 3 --num-shards 2" + out), 2);
  EXPECT_EQ(run_cli("sweep --seeds two" + out), 2);
  EXPECT_EQ(run_cli("sweep"), 2);  // --out is required
  EXPECT_EQ(run_cli("run --scenario s1_trees --variant full --threads -1" + out), 2);
  EXPECT_EQ(run_cli("tune --scenario s1_trees --samples 0 --lambda 1" + out), 2);
  EXPECT_EQ(run_cli("tune --scenario s1_trees --samples 64 --lambda -1" + out), 2);
  EXPECT_EQ(run_cli("run --scenario s1_trees --samples 0" + out), 2);
  EXPECT_EQ(run_cli("run --scenario s1_trees --lambda nan" + out), 2);
  EXPECT_EQ(run_cli("sweep --sigma -1" + out), 2);
  EXPECT_EQ(run_cli("sweep --ess-target 2" + out), 2);
  EXPECT_EQ(run_cli("nonsense"), 2);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sightline

namespace sightline {
namespace {

// Resuming or merging runs of another configuration, scenario content or revision is refused,
// naming the file, the line and the hash, and leaves the runs file as it was.
void expect_refused(const std::function<void()>& call, const fs::path& runs, const std::string& what) {
  const std::string before = read_file(runs);
  try {
    call();
    FAIL() << "accepted a mix of " << what;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(runs.string() + ":1: " + what + ": differs from ", 0), 0u) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos);
  }
  EXPECT_EQ(read_file(runs), before);
}

SweepSpec one_cell_spec(const fs::path& dir) {
  SweepSpec spec = tiny_spec(dir);
  spec.scenarios.resize(1);
  spec.variants = {parse_builtin_variant("full"), parse_builtin_variant("paper_los")};
  spec.seeds = 1;
  return spec;
}

TEST(NeverMixed, ResumeWithAnotherConfigurationIsRefused) {
  const fs::path dir = fresh_dir("mix_config");
  SweepSpec spec = one_cell_spec(dir);
  run_sweep(spec);
  const fs::path runs = spec.out / "runs.jsonl";
  spec.seeds = 2;
  spec.config.pic.samples = 32;
  expect_refused([&] { run_sweep(spec); }, runs, "base_config_hash");
  fs::remove_all(dir);
}

TEST(NeverMixed, ResumeWithAnotherScenarioContentIsRefused) {
  const fs::path dir = fresh_dir("mix_scenario");
  SweepSpec spec = one_cell_spec(dir);
  run_sweep(spec);
  const fs::path runs = spec.out / "runs.jsonl";
  json doc = json::parse(read_file(spec.scenarios[0]));
  doc["obstacles"][0]["radius"] = doc["obstacles"][0]["radius"].get<double>() + 0.1;
  std::ofstream(spec.scenarios[0]) << doc.dump(2);
  expect_refused([&] { run_sweep(spec); }, runs, "scenario_hash");
  fs::remove_all(dir);
}

TEST(NeverMixed, AnotherRevisionNeedsTheExplicitFlag) {
  const fs::path dir = fresh_dir("mix_revision");
  SweepSpec spec = one_cell_spec(dir);
  run_sweep(spec);
  const fs::path runs = spec.out / "runs.jsonl";
  std::string text = read_file(runs);
  const std::string field = "\"git_revision\":\"" + git_revision() + "\"";
  for (std::size_t at = text.find(field); at != std::string::npos; at = text.find(field, at))
    text.replace(at, field.size(), "\"git_revision\":\"0123456789ab\"");
  std::ofstream(runs, std::ios::trunc) << text;
  spec.seeds = 2;
  expect_refused([&] { run_sweep(spec); }, runs, "git_revision");
  spec.allow_mixed_revisions = true;
  run_sweep(spec);
  EXPECT_EQ(read_run_records(runs, false).size(), 4u);
  const std::string report = read_file(spec.out / "report.md");
  EXPECT_NE(report.find("0123456789ab"), std::string::npos);
  EXPECT_NE(report.find(git_revision()), std::string::npos);
  fs::remove_all(dir);
}

TEST(NeverMixed, MergeOfShardsWithAnotherConfigurationIsRefused) {
  const fs::path dir = fresh_dir("mix_merge");
  SweepSpec a = one_cell_spec(dir);
  a.out = dir / "a";
  run_sweep(a);
  SweepSpec b = a;
  b.out = dir / "b";
  b.seeds = 2;
  b.config.thc.los_buffer_m = 2.0;
  run_sweep(b);
  EXPECT_EQ(collect_run_records({a.out}).size(), 2u);
  expect_refused([&] { collect_run_records({a.out, b.out}); }, b.out / "runs.jsonl", "base_config_hash");
  fs::remove_all(dir);
}

TEST(NeverMixed, RecordsCarryTheirHashes) {
  const fs::path dir = fresh_dir("hashes");
  SweepSpec spec = one_cell_spec(dir);
  run_sweep(spec);
  const auto records = read_run_records(spec.out / "runs.jsonl", false);
  ASSERT_EQ(records.size(), 2u);
  for (const auto& r : records) {
    const VariantSpec& v = parse_builtin_variant(r["variant"]);
    EXPECT_EQ(r["config_hash"], config_hash(effective_config(spec.config, v)));
    EXPECT_EQ(r["base_config_hash"], config_hash(spec.config));
    EXPECT_EQ(r["scenario_hash"], scenario_hash(load_scenario(spec.scenarios[0])));
    EXPECT_EQ(r["git_revision"], git_revision());
  }
  EXPECT_NE(records[0]["config_hash"], records[1]["config_hash"]);  // paper_los overrides the margin
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sightline
