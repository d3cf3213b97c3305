// Studies as data: the paper's study reads back from the study.json a sweep writes, a study's
// own variants run (a task order, a Task 4 law per role, a configuration key), every aux UAV of
// a three-aux scenario gets its rows, another study is never mixed into a runs file, and every
// bad study is one line naming the file, the JSON path and the value, with exit 2 and nothing
// written.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/scenario.h"
#include "experiments/records/run_identity.h"
#include "experiments/analysis/study.h"
#include "experiments/config/controller_config.h"
#include "experiments/config/study_file.h"
#include "experiments/sweep/sweep.h"
#include "tests/experiments/support.h"

namespace sightline {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::fresh_dir;
using test::read_file;


// The issue's example study: full, no_distance and three variants of a user's own.
json user_study(const std::string& scenario) {
  return json::parse(R"({
    "schema": "sightline.study/1",
    "name": "my_study",
    "seeds": 2,
    "scenarios": [")" + scenario + R"("],
    "variants": [
      "full", "no_distance",
      {"name": "los_first", "from": "full", "task_order": ["collision", "los", "distance", "reach"]},
      {"name": "pid_no_distance", "from": "pid", "tasks_off": ["distance"]},
      {"name": "pic_main_pid_aux", "from": "full", "reach_law": {"main": "pic", "aux": "pid"}},
      {"name": "k256", "from": "full", "config": {"sampler": {"samples": 256}}}
    ],
    "comparisons": [
      {"table": "distance", "treated": "full", "ablated": "no_distance",
       "metrics": ["distance_error_mean_m", "distance_error_max_m"], "uavs": "aux"},
      {"table": "pic", "treated": "full", "ablated": "pid_no_distance", "metrics": ["path_length_m"],
       "uavs": ["main", "aux"]},
      {"table": "order", "treated": "los_first", "ablated": "full", "metrics": ["occluded_percent"], "uavs": "all"}
    ],
    "config": {"sampler": {"samples": 64, "horizon": 10}}
  })");
}

TEST(Study, PaperReadsBackFromItsStudyJson) {
  const Study paper = load_study("paper");
  EXPECT_EQ(paper.name, "paper");
  EXPECT_EQ(paper.variants.size(), 6u);
  EXPECT_EQ(paper.tables.size(), 3u);
  EXPECT_EQ(paper.paper_value("los", "s1_trees", "", "occluded_percent", "no_los"), 40.25);
  EXPECT_EQ(paper.paper_value("distance", "s4_task_switch", "aux1", "distance_error_max_m", "full"), 1.66);
  EXPECT_FALSE(paper.paper_value("distance", "s4_task_switch", "aux3", "distance_error_max_m", "full"));
  const Study again = parse_study(paper.to_json(), "study.json");
  EXPECT_EQ(again.to_json(), paper.to_json());
  EXPECT_EQ(again.hash(), paper.hash());
}

TEST(Study, AStudyFromAnotherTakesItsKeysAndReplacesWhatItNames) {
  const Study paper = load_study("paper");
  const Study fl = load_study("float");
  EXPECT_EQ(fl.name, "float");
  EXPECT_EQ(fl.scenarios.size(), 5u);  // its own list replaces the paper's (arrays are replaced whole)
  EXPECT_EQ(fl.variants.size(), paper.variants.size());
  EXPECT_EQ(fl.to_json()["comparisons"], paper.to_json()["comparisons"]);
  EXPECT_EQ(fl.to_json()["tables"], paper.to_json()["tables"]);
  EXPECT_EQ(study_sweep(fl, RunConfig{}, std::nullopt).config.pic.precision, pic::Precision::kFloat);
  EXPECT_EQ(parse_study(fl.to_json(), "study.json").hash(), fl.hash());  // study.json needs no parent
  // A study file beside its parent names it by a relative path.
  const fs::path dir = fresh_dir("study_from");
  std::ofstream(dir / "base.json") << user_study("s1_trees").dump();
  std::ofstream(dir / "child.json") << R"({"schema": "sightline.study/1", "from": "base.json", "name": "child", "seeds": 3})";
  const Study child = load_study((dir / "child.json").string());
  EXPECT_EQ(child.seeds, 3);
  EXPECT_EQ(child.variants.size(), 6u);
  std::ofstream(dir / "loop.json") << R"({"schema": "sightline.study/1", "from": "loop.json", "name": "loop"})";
  std::ofstream(dir / "orphan.json") << R"({"schema": "sightline.study/1", "from": "nowhere.json", "name": "o"})";
  for (const char* bad : {"loop.json", "orphan.json"}) {
    try {
      (void)load_study((dir / bad).string());
      ADD_FAILURE() << bad << ": accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(": /from: "), std::string::npos) << e.what();
    }
  }
  fs::remove_all(dir);
}

TEST(Study, DerivedVariantsSpellOutTheirChangesAndReadBack) {
  const Study s = parse_study(user_study("s1_trees"), "my.json");
  const VariantSpec mixed = variant_spec(s, "pic_main_pid_aux");
  EXPECT_EQ(mixed.reach_main, ReachLaw::kPic);
  EXPECT_EQ(mixed.reach_aux, ReachLaw::kPid);
  const VariantSpec pid_nd = variant_spec(s, "pid_no_distance");
  EXPECT_EQ(pid_nd.from, "pid");
  EXPECT_EQ(pid_nd.aux_tasks_off, std::vector<thc::TaskId>{thc::TaskId::kDistance});
  EXPECT_EQ(pid_nd.reach_aux, ReachLaw::kPid);
  const RunConfig base;
  EXPECT_EQ(effective_config(base, variant_spec(s, "k256")).pic.samples, 256);
  EXPECT_EQ(effective_config(base, variant_spec(s, "los_first")).thc.task_order,
            (thc::TaskStack{thc::TaskId::kCollision, thc::TaskId::kLos, thc::TaskId::kDistance, thc::TaskId::kReach}));
  EXPECT_EQ(parse_study(s.to_json(), "study.json").to_json(), s.to_json());
  // Another comparison is another study: its hash differs.
  json other = user_study("s1_trees");
  other["comparisons"].erase(2);
  EXPECT_NE(parse_study(other, "o.json").hash(), s.hash());
  // More seeds are the same study, resumed.
  other = user_study("s1_trees");
  other["seeds"] = 9;
  EXPECT_EQ(parse_study(other, "o.json").hash(), s.hash());
}

// A built-in scenario cut to a few steps, with a third aux UAV.
fs::path three_aux_scenario(const fs::path& dir) {
  json doc = json::parse(read_file(fs::path(builtin_scenario_dir()) / "s1_trees.json"));
  doc["name"] = "s1_three_aux";
  doc["steps"] = 20;
  doc["aux"].push_back(json::object({{"start", json::array({12.0, 3.0, 8.0})}}));
  const fs::path path = dir / "s1_three_aux.json";
  std::ofstream(path) << doc.dump(2);
  return path;
}

TEST(Study, AUsersStudyOverThreeAuxUavsRunsEveryVariantAndRowsEveryUav) {
  const fs::path dir = fresh_dir("study_three_aux");
  const Study study = parse_study(user_study(three_aux_scenario(dir).string()), "my.json");
  SweepSpec spec = study_sweep(study, RunConfig{}, std::nullopt);
  spec.threads = 2;
  spec.progress = false;
  spec.out = dir / "out";
  run_sweep(spec);

  const auto records = read_run_records(spec.out / "runs.jsonl", false);
  ASSERT_EQ(records.size(), 6u * 2u);
  std::map<std::string, std::string> config_of;
  std::set<std::string> variants;
  for (const json& r : records) {
    variants.insert(r.at("variant").get<std::string>());
    config_of[r.at("variant")] = r.at("config_hash");
    EXPECT_EQ(r.at("study_hash"), study.hash());
    EXPECT_TRUE(r.contains("aux3_distance_error_mean_m"));
  }
  EXPECT_EQ(variants, (std::set<std::string>{"full", "no_distance", "los_first", "pid_no_distance",
                                             "pic_main_pid_aux", "k256"}));
  // k256 runs K = 256 (the study's K is 64): its configuration, and so its hash, is its own.
  EXPECT_NE(config_of.at("k256"), config_of.at("full"));
  RunConfig k256 = spec.config;
  k256.pic.samples = 256;
  EXPECT_EQ(config_of.at("k256"), config_hash(k256));
  EXPECT_NE(config_of.at("los_first"), config_of.at("full"));
  // configs.json holds each of them whole, keyed by its hash; an edited one is refused.
  const json configs = read_configs(spec.out);
  for (const auto& [variant, hash] : config_of) EXPECT_TRUE(configs.contains(hash)) << variant;
  EXPECT_EQ(configs.at(config_of.at("k256")).at("sampler").at("samples"), 256);
  json edited = configs;
  edited[config_of.at("k256")]["sampler"]["samples"] = 512;
  std::ofstream(dir / "configs.json") << edited.dump();
  EXPECT_THROW(read_configs(dir), InputError);

  // Tables III and IV's rows: every aux UAV, aux3 included; the study's own table too.
  std::set<std::string> uavs;
  for (const json& row : json::parse(read_file(spec.out / "table_distance.json"))) uavs.insert(row.at("uav"));
  EXPECT_EQ(uavs, (std::set<std::string>{"aux1", "aux2", "aux3"}));
  uavs.clear();
  for (const json& row : json::parse(read_file(spec.out / "table_pic.json"))) {
    uavs.insert(row.at("uav"));
    EXPECT_TRUE(row.at("variant") == "full" || row.at("variant") == "pid_no_distance") << row.dump();
  }
  EXPECT_EQ(uavs, (std::set<std::string>{"main", "aux1", "aux2", "aux3"}));
  EXPECT_EQ(json::parse(read_file(spec.out / "table_order.json")).size(), 2u);  // los_first and full, one scenario
  EXPECT_FALSE(fs::exists(spec.out / "table_los.json"));  // not this study's
  const std::string report = read_file(spec.out / "report.md");
  EXPECT_NE(report.find("| aux3 | distance_error_mean_m |"), std::string::npos);
  EXPECT_NE(report.find("# sightline: study `my_study`"), std::string::npos);
  EXPECT_EQ(load_study((spec.out / "study.json").string()).hash(), study.hash());

  // Resuming the directory with another study is refused and changes nothing.
  const std::string before = read_file(spec.out / "runs.jsonl");
  json other_doc = user_study(three_aux_scenario(dir).string());
  other_doc["comparisons"].erase(2);
  SweepSpec other = study_sweep(parse_study(other_doc, "other.json"), RunConfig{}, std::nullopt);
  other.out = spec.out;
  other.progress = false;
  try {
    run_sweep(other);
    ADD_FAILURE() << "another study was resumed";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("study_hash: differs"), std::string::npos) << e.what();
  }
  EXPECT_EQ(read_file(spec.out / "runs.jsonl"), before);
  // A sweep without a study is another study too.
  SweepSpec plain;
  plain.scenarios = spec.scenarios;
  plain.seeds = 1;
  plain.out = spec.out;
  plain.progress = false;
  plain.config = spec.config;
  EXPECT_THROW(run_sweep(plain), InputError);
  EXPECT_EQ(read_file(spec.out / "runs.jsonl"), before);
  fs::remove_all(dir);
}

TEST(Study, ShardsOfAStudyMergeIntoTheUnshardedTables) {
  const fs::path dir = fresh_dir("study_shards");
  json doc = user_study(three_aux_scenario(dir).string());
  doc["variants"] = json::array({"full", "no_distance", doc["variants"][3]});
  doc["comparisons"].erase(2);
  const Study study = parse_study(doc, "my.json");
  SweepSpec whole = study_sweep(study, RunConfig{}, std::nullopt);
  whole.threads = 2;
  whole.progress = false;
  whole.out = dir / "whole";
  run_sweep(whole);
  SweepSpec shard = whole;
  shard.out = dir / "shards";
  shard.num_shards = 3;
  for (int i = 0; i < 3; ++i) {
    shard.shard = i;
    run_sweep(shard);
  }
  EXPECT_EQ(load_study((shard.out / "study.json").string()).hash(), study.hash());  // each shard's directory says it
  const std::string merge = std::string(SIGHTLINE_BIN_DIR) + "/sightline merge " + shard.out.string() + " --out " +
                            (dir / "merged").string() + " >/dev/null 2>&1";
  ASSERT_EQ(std::system(merge.c_str()), 0);
  for (const char* file : {"table_distance.json", "table_pic.json", "table_robustness.json", "report.md", "study.json"})
    EXPECT_EQ(read_file(dir / "merged" / file), read_file(whole.out / file)) << file;
  fs::remove_all(dir);
}

TEST(Study, AComparisonOfAUavNoScenarioHasIsRefusedBeforeAnyRun) {
  const fs::path dir = fresh_dir("study_absent_uav");
  json doc = user_study("s1_trees");
  doc["comparisons"][0]["uavs"] = json::array({"aux1", "aux3"});
  SweepSpec spec = study_sweep(parse_study(doc, "my.json"), RunConfig{}, std::nullopt);
  spec.out = dir / "out";
  spec.progress = false;
  try {
    run_sweep(spec);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/comparisons/0/uavs/1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("aux3"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(spec.out / "runs.jsonl"));
  fs::remove_all(dir);
}

struct BadStudy {
  const char* name;
  const char* patch;  ///< a JSON merge patch on user_study, or a JSON-pointer edit "PTR=VALUE"
  const char* path;   ///< the JSON path the error names
  const char* value;  ///< text the error shows (the value, or what is wrong)
};

json apply(const BadStudy& c) {
  json doc = user_study("s1_trees");
  const std::string p = c.patch;
  const std::size_t eq = p.find('=');
  if (p[0] == '/') {
    const json::json_pointer at(p.substr(0, eq));
    if (eq == std::string::npos) {
      doc[at.parent_pointer()].erase(doc[at.parent_pointer()].is_array() ? doc[at.parent_pointer()].begin() + std::stoi(at.back())
                                                                         : doc[at.parent_pointer()].find(at.back()));
    } else {
      doc[at] = json::parse(p.substr(eq + 1));
    }
  } else {
    doc.merge_patch(json::parse(p));
  }
  return doc;
}

class BadStudies : public ::testing::TestWithParam<BadStudy> {};

TEST_P(BadStudies, AreOneLineNamingTheFilePathAndValue) {
  const BadStudy& c = GetParam();
  test::expect_input_error([&] { (void)parse_study(apply(c), "bad.json"); }, std::string("bad.json: ") + c.path, c.value, c.name);
}

INSTANTIATE_TEST_SUITE_P(
    Rejections, BadStudies,
    ::testing::Values(
        BadStudy{"wrong_schema", R"({"schema": "sightline.study/2"})", "/schema", "sightline.study/2"},
        BadStudy{"unknown_top_key", R"({"seed": 3})", "/seed", "did you mean 'seeds'"},
        BadStudy{"seeds_not_a_number", R"({"seeds": "two"})", "/seeds", "\"two\""},
        BadStudy{"zero_seeds", R"({"seeds": 0})", "/seeds", "must be in [1,"},
        BadStudy{"empty_scenarios", R"({"scenarios": []})", "/scenarios", "must not be empty"},
        BadStudy{"empty_variants", R"({"variants": []})", "/variants", "must not be empty"},
        BadStudy{"unknown_builtin", "/variants/1=\"no_distanse\"", "/variants/1", "no_distanse"},
        BadStudy{"unknown_from", "/variants/2/from=\"fuIl\"", "/variants/2/from", "fuIl"},
        BadStudy{"unknown_variant_key", "/variants/3/task_off=[\"distance\"]", "/variants/3/task_off",
                 "did you mean 'tasks_off'"},
        BadStudy{"unknown_task", "/variants/3/tasks_off/0=\"distanc\"", "/variants/3/tasks_off/0", "distanc"},
        BadStudy{"order_missing_task", "/variants/2/task_order=[\"collision\",\"los\",\"reach\"]",
                 "/variants/2/task_order", "distance is missing"},
        BadStudy{"unknown_law", "/variants/4/reach_law/aux=\"lqr\"", "/variants/4/reach_law/aux", "lqr"},
        BadStudy{"duplicate_variant", "/variants/5/name=\"los_first\"", "/variants/5", "given twice"},
        BadStudy{"bad_config_type", "/variants/5/config/sampler/samples=\"many\"", "/variants/5/config/sampler/samples",
                 "\"many\""},
        BadStudy{"bad_config_key", "/variants/5/config/sampler/sample=256", "/variants/5/config/sampler/sample",
                 "did you mean 'samples'"},
        BadStudy{"bad_study_config", "/config/sampler/horizon=-1", "/config/sampler/horizon", "-1"},
        BadStudy{"absent_ablated", "/comparisons/0/ablated=\"no_los\"", "/comparisons/0/ablated", "no_los"},
        BadStudy{"same_variant_twice", "/comparisons/0/ablated=\"full\"", "/comparisons/0/ablated", "two"},
        // A variant that flies exactly as the one it is compared with: by name only, by a key set
        // to the study's own value, by the default task order.
        BadStudy{"unchanged_copy", "/variants/2={\"name\": \"los_first\", \"from\": \"full\"}", "/comparisons/2/ablated",
                 "flies exactly as the treated variant los_first"},
        BadStudy{"copy_by_the_study_config",
                 "/variants/2={\"name\": \"los_first\", \"from\": \"full\", \"config\": {\"sampler\": {\"samples\": 64}}}",
                 "/comparisons/2/ablated", "flies exactly as"},
        BadStudy{"copy_by_the_default_order",
                 "/variants/2={\"name\": \"los_first\", \"from\": \"full\", \"task_order\": [\"collision\", \"distance\", \"los\", \"reach\"]}",
                 "/comparisons/2/ablated", "flies exactly as"},
        BadStudy{"unknown_metric", "/comparisons/0/metrics/1=\"distance_error_median_m\"", "/comparisons/0/metrics/1",
                 "distance_error_median_m"},
        BadStudy{"main_has_no_distance", "/comparisons/0/uavs=[\"main\",\"aux\"]", "/comparisons/0/metrics/0",
                 "main UAV has no such metric"},
        BadStudy{"empty_metrics", "/comparisons/1/metrics=[]", "/comparisons/1/metrics", "must not be empty"},
        BadStudy{"unknown_uav", "/comparisons/1/uavs=[\"main\",\"helper\"]", "/comparisons/1/uavs/1", "helper"},
        BadStudy{"unknown_comparison_key", "/comparisons/2/tabel=\"x\"", "/comparisons/2/tabel", "did you mean 'table'"},
        BadStudy{"reserved_table", "/comparisons/2/table=\"robustness\"", "/comparisons/2/table", "robustness"},
        BadStudy{"missing_treated", "/comparisons/2/treated", "/comparisons/2", "missing required key 'treated'"},
        BadStudy{"table_without_comparison", R"({"tables": {"los": {"title": "x"}}})", "/tables/los", "no comparison"},
        BadStudy{"paper_value_not_a_number", R"({"tables": {"order": {"paper": {"s1_trees": {"all": {"occluded_percent": {"full": "low"}}}}}}})",
                 "/tables/order/paper/s1_trees/all/occluded_percent/full", "\"low\""}),
    [](const ::testing::TestParamInfo<BadStudy>& info) { return std::string(info.param.name); });

using test::run_cli;

TEST(StudyCli, ABadStudyExitsTwoWithOneLineAndWritesNothing) {
  const fs::path dir = fresh_dir("study_cli");
  json doc = user_study("s1_trees");
  doc["variants"][5]["config"]["sampler"]["samples"] = "many";
  std::ofstream(dir / "bad.json") << doc.dump(2);
  std::string err;
  EXPECT_EQ(run_cli("sweep --study " + (dir / "bad.json").string() + " --out " + (dir / "out").string(), &err), 2);
  EXPECT_NE(err.find("bad.json: /variants/5/config/sampler/samples: "), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_FALSE(fs::exists(dir / "out" / "runs.jsonl"));
  std::ofstream(dir / "torn.json") << "{\"schema\": \"sightline.study/1\", ";
  EXPECT_EQ(run_cli("sweep --study " + (dir / "torn.json").string() + " --out " + (dir / "out").string(), &err), 2);
  EXPECT_NE(err.find("torn.json"), std::string::npos) << err;
  EXPECT_EQ(run_cli("sweep --study no_such_study --out " + (dir / "out").string(), &err), 2);
  EXPECT_NE(err.find("not a built-in study ("), std::string::npos) << err;  // listing them
  EXPECT_NE(err.find("paper"), std::string::npos) << err;
  // The study names what runs: --variants beside it is refused, not merged.
  EXPECT_EQ(run_cli("sweep --study paper --variants full --out " + (dir / "out").string(), &err), 2);
  EXPECT_NE(err.find("--study"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "out" / "runs.jsonl"));
  fs::remove_all(dir);
}

// Every path in a study file is resolved from the file, as `from` is: a study and its scene in
// a folder of their own sweep alike from any working directory.
TEST(StudyCli, ScenarioPathsAreResolvedFromTheStudyFile) {
  const fs::path dir = fresh_dir("study_paths");
  fs::create_directories(dir / "mine" / "scenes");
  json scene = test::builtin_doc("s1_trees");
  scene["name"] = "my_scene";
  scene["steps"] = 20;
  scene["main"]["task_schedule"] = json::array({{{"step", 0}, {"task", "reachability"}}});
  std::ofstream(dir / "mine" / "scenes" / "scene.json") << scene.dump(2);
  json doc = user_study("scenes/scene.json");
  doc["seeds"] = 1;
  doc["variants"] = json::array({"full", "no_distance"});
  doc["comparisons"] = json::array({doc["comparisons"][0]});
  std::ofstream(dir / "mine" / "study.json") << doc.dump(2);
  std::string err;
  // From the folder above the study's (the scene is not at ./scenes/scene.json there).
  const std::string cd = "cd " + dir.string() + " && ";
  const std::string bin = std::string(SIGHTLINE_BIN_DIR) + "/sightline";
  const int code = std::system((cd + bin + " sweep --study mine/study.json --quiet --out out >/dev/null 2>" + (dir / "err").string()).c_str());
  EXPECT_EQ(WEXITSTATUS(code), 0) << read_file(dir / "err");
  const std::string runs = read_file(dir / "out" / "runs.jsonl");
  EXPECT_EQ(std::count(runs.begin(), runs.end(), '\n'), 2) << runs;
  EXPECT_NE(runs.find("\"scenario\":\"my_scene\""), std::string::npos) << runs;
  // study.json keeps the path as the study gives it.
  EXPECT_EQ(json::parse(read_file(dir / "out" / "study.json"))["scenarios"][0], "scenes/scene.json");
  fs::remove_all(dir);
}

// A plain sweep's tables are the paper study's comparisons whose variants ran, and no other; a
// sweep with nothing left to run says so; SIGHTLINE_MAX_SEEDS caps the seeds and is checked.
TEST(StudyCli, APlainSweepReportsWhatRanAndSaysWhenNothingIsLeft) {
  const fs::path dir = fresh_dir("plain_sweep");
  const std::string out = (dir / "out").string();
  const std::string sweep = "sweep --scenarios s1_trees --variants full,no_los --seeds 3 --samples 64 --threads 2 --out " + out;
  std::string err;
  ASSERT_EQ(run_cli(sweep, &err, "SIGHTLINE_MAX_SEEDS=2"), 0)
      << err;
  const std::string runs = read_file(dir / "out" / "runs.jsonl");
  EXPECT_EQ(std::count(runs.begin(), runs.end(), '\n'), 4) << runs;  // 2 variants x 2 seeds, not 3
  EXPECT_TRUE(fs::exists(dir / "out" / "table_los.json"));
  EXPECT_FALSE(fs::exists(dir / "out" / "table_distance.json"));  // full against no_distance: not run
  EXPECT_FALSE(fs::exists(dir / "out" / "table_pic.json"));
  const std::string report = read_file(dir / "out" / "report.md");
  EXPECT_EQ(report.find("0/0"), std::string::npos) << report;
  EXPECT_EQ(report.find("Table III"), std::string::npos) << report;
  EXPECT_NE(report.find("Table II"), std::string::npos) << report;
  ASSERT_EQ(run_cli(sweep, &err, "SIGHTLINE_MAX_SEEDS=2"), 0)
      << err;
  EXPECT_EQ(err, "sweep: 0 runs to run, 4 recorded\n");
  EXPECT_EQ(run_cli(sweep, &err, "SIGHTLINE_MAX_SEEDS=0"), 2);
  EXPECT_EQ(err, "SIGHTLINE_MAX_SEEDS: must be an integer in [1, 1000000] (got '0')\n");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sightline
