// Random families in the closed loop and the sweep: every variant of a seed flies the same
// instance, runs do not depend on threads or shards, `sample` writes an instance that replays
// the family's seed, and a family that cannot be drawn fails before anything is written.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/randomize.h"
#include "core/scenario.h"
#include "experiments/records/run_record.h"
#include "experiments/loop/simulation.h"
#include "experiments/sweep/sweep.h"
#include "experiments/analysis/study.h"
#include "experiments/config/study_file.h"
#include "experiments/analysis/tables.h"
#include "tests/experiments/support.h"

namespace sightline {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using test::read_file;

class RandomFamily : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("sightline_random_family_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A built-in family cut to `steps` steps, written to the test's folder.
  fs::path short_family(const std::string& name, int steps, const json& patch = json::object()) const {
    json doc = json::parse(read_file(fs::path(builtin_scenario_dir()) / (name + ".json")));
    doc["steps"] = steps;
    doc.merge_patch(patch);
    const fs::path p = dir_ / (name + ".json");
    std::ofstream(p) << doc.dump(2);
    return p;
  }

  // Runs the binary; returns its exit code, stderr in `err`.
  int cli(const std::string& args, std::string* err = nullptr) const {
    const fs::path e = dir_ / "stderr.txt";
    const std::string cmd = (fs::path(SIGHTLINE_BIN_DIR) / "sightline").string() + " " + args + " >/dev/null 2>" + e.string();
    const int status = std::system(cmd.c_str());
    if (err) *err = read_file(e);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  fs::path dir_;
};

RunConfig small_config() { return test::small_config(64, 12); }

TEST_F(RandomFamily, EveryVariantOfASeedFliesTheSameInstanceAtEveryStep) {
  const Scenario family = load_scenario(short_family("s2_flying_obstacles_random", 60).string());
  for (std::uint64_t seed : {1, 2}) {
    const Scenario instance = draw_instance(family, seed);
    const RunResult full = simulate(family, parse_builtin_variant("full"), seed, 1, small_config());
    ASSERT_EQ(full.trajectory.obstacle_centers.size(), instance.obstacles.size());
    EXPECT_EQ(full.trajectory.p[0][0], instance.main.start);
    for (const VariantSpec& v : builtin_variants()) {
      const RunResult r = simulate(family, v, seed, 1, small_config());
      ASSERT_TRUE(r.instance_redraws.has_value());
      EXPECT_EQ(*r.instance_redraws, *full.instance_redraws);
      EXPECT_EQ(r.trajectory.obstacle_radius, full.trajectory.obstacle_radius) << v.name;
      for (std::size_t o = 0; o < instance.obstacles.size(); ++o) {
        ASSERT_EQ(r.trajectory.obstacle_centers[o].size(), full.trajectory.obstacle_centers[o].size());
        for (std::size_t k = 0; k < r.trajectory.obstacle_centers[o].size(); ++k)
          ASSERT_EQ(r.trajectory.obstacle_centers[o][k], full.trajectory.obstacle_centers[o][k])
              << v.name << " obstacle " << o << " step " << k;
      }
      for (std::size_t i = 1; i < instance.aux.size() + 1; ++i) EXPECT_EQ(r.trajectory.p[i][0], instance.aux[i - 1].start);
    }
  }
  // Another seed, another instance.
  EXPECT_NE(draw_instance(family, 1).obstacles[0].center, draw_instance(family, 2).obstacles[0].center);
}

TEST_F(RandomFamily, ThreadCountDoesNotChangeARun) {
  const Scenario family = load_scenario(short_family("forest", 40).string() + "[density=0.008]");
  const RunResult one = simulate(family, parse_builtin_variant("full"), 3, 1, small_config());
  const RunResult two = simulate(family, parse_builtin_variant("full"), 3, 2, small_config());
  ASSERT_EQ(one.trajectory.p.size(), two.trajectory.p.size());
  for (std::size_t i = 0; i < one.trajectory.p.size(); ++i) EXPECT_EQ(one.trajectory.p[i], two.trajectory.p[i]);
  EXPECT_EQ(one.trajectory.obstacle_centers, two.trajectory.obstacle_centers);
}

// Each record's metrics (timings aside) are the same whether the sweep ran whole or in shards.
TEST_F(RandomFamily, ShardsGiveTheRecordsOfTheWholeSweep) {
  auto strip = [](json r) {
    for (const char* k : {"control_step_ms_mean", "control_step_ms_max", "wall_s"}) r.erase(k);
    return r;
  };
  SweepSpec spec;
  spec.scenarios = expand_scenario_params({short_family("forest", 30).string()}, {"density=0.002,0.008"});
  ASSERT_EQ(spec.scenarios.size(), 2u);
  spec.variants = {parse_builtin_variant("no_los"), parse_builtin_variant("full")};
  spec.seeds = 3;
  spec.threads = 2;
  spec.progress = false;
  spec.config = small_config();
  spec.out = dir_ / "whole";
  run_sweep(spec);
  std::map<std::string, json> whole;
  for (const json& r : read_run_records(spec.out / "runs.jsonl", false))
    whole[r.at("scenario").get<std::string>() + r.at("variant").get<std::string>() + r.at("seed").dump()] = strip(r);
  ASSERT_EQ(whole.size(), 12u);
  spec.out = dir_ / "shards";
  spec.num_shards = 3;
  std::size_t seen = 0;
  for (int shard = 0; shard < 3; ++shard) {
    spec.shard = shard;
    run_sweep(spec);
    for (const json& r : read_run_records(spec.out / runs_file_name(spec), false)) {
      const std::string key = r.at("scenario").get<std::string>() + r.at("variant").get<std::string>() + r.at("seed").dump();
      ASSERT_TRUE(whole.count(key)) << key;
      EXPECT_EQ(strip(r), whole.at(key)) << key;
      EXPECT_TRUE(r.contains("instance_redraws"));
      EXPECT_EQ(r.at("random_family"), true);  // the mark, not instance_redraws' presence
      json older = r;
      older.erase("random_family");
      EXPECT_TRUE(RunRecord::from_json(older, "older").random_family);  // written before the mark: its redraws say
      older["random_family"] = false;
      EXPECT_FALSE(RunRecord::from_json(older, "marked").random_family);
      ++seen;
    }
  }
  EXPECT_EQ(seen, whole.size());

  // The robustness table pairs these runs by seed: its effect is the mean paired difference.
  std::vector<RunRecord> records;
  for (const json& r : read_run_records(dir_ / "whole" / "runs.jsonl", false)) records.push_back(RunRecord::from_json(r, "runs"));
  const Study paper = load_study("paper");
  const json table = build_robustness_table(records, paper);
  bool found = false;
  const std::string dense = "forest[density=0.008]";  // the family's name, with its parameter
  for (const json& row : table) {
    if (row.at("scenario") != dense || row.at("metric") != "occluded_percent" || row.at("ablated") != "no_los")
      continue;
    found = true;
    const PairedEffect e = paired_effect(records, dense, "", "occluded_percent", "full", "no_los");
    ASSERT_EQ(e.differences.size(), 3u);
    EXPECT_DOUBLE_EQ(row.at("effect_mean").get<double>(), (e.differences[0] + e.differences[1] + e.differences[2]) / 3);
    int lower = 0;
    for (double d : e.differences) lower += d < -1e-9;
    EXPECT_DOUBLE_EQ(row.at("treated_lower_fraction").get<double>(), lower / 3.0);
  }
  EXPECT_TRUE(found);
  for (const auto& [name, rows] : build_tables(records, paper).fixed)
    EXPECT_TRUE(rows.empty()) << name;  // the paper's tables hold fixed scenarios only
}

TEST_F(RandomFamily, SampleIsDeterministicAndItsInstanceReplaysTheSeed) {
  const std::string family = short_family("forest", 40).string() + "[density=0.008]";
  const fs::path a = dir_ / "a.json", b = dir_ / "b.json";
  ASSERT_EQ(cli("sample --scenario '" + family + "' --seed 4 --out " + a.string()), 0);
  ASSERT_EQ(cli("sample --scenario '" + family + "' --seed 4 --out " + b.string()), 0);
  EXPECT_EQ(read_file(a), read_file(b));
  ASSERT_EQ(cli("sample --scenario '" + family + "' --seed 5 --out " + b.string()), 0);
  EXPECT_NE(read_file(a), read_file(b));

  const Scenario instance = load_scenario(a.string());
  EXPECT_EQ(instance.family, nullptr);
  EXPECT_EQ(instance.name, "forest_seed4");
  for (const VariantSpec& v : {parse_builtin_variant("full"), parse_builtin_variant("no_los")}) {
    const RunResult from_file = simulate(instance, v, 4, 1, small_config());
    const RunResult from_family = simulate(load_scenario(family), v, 4, 1, small_config());
    EXPECT_EQ(from_file.trajectory.p, from_family.trajectory.p) << v.name;
    EXPECT_EQ(from_file.trajectory.v, from_family.trajectory.v) << v.name;
    EXPECT_EQ(from_file.trajectory.obstacle_centers, from_family.trajectory.obstacle_centers);
    EXPECT_EQ(from_file.trajectory.obstacle_radius, from_family.trajectory.obstacle_radius);
  }
}

TEST_F(RandomFamily, BadInputExitsTwoWithNothingWritten) {
  std::string err;
  const fs::path out = dir_ / "out";
  // A fixed scenario is not a family; an unknown parameter; a malformed --param.
  EXPECT_EQ(cli("sample --scenario s1_trees --seed 1 --out " + (dir_ / "x.json").string(), &err), 2);
  EXPECT_NE(err.find("--scenario: s1_trees is not a random family"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir_ / "x.json"));
  EXPECT_EQ(cli("sweep --scenarios forest --param depth=1,2 --seeds 1 --out " + out.string(), &err), 2);
  EXPECT_NE(err.find("/randomize/parameters/depth: not a parameter of this family (declared: density)"), std::string::npos) << err;
  EXPECT_EQ(cli("sweep --scenarios forest --param density=0.1,x --seeds 1 --out " + out.string(), &err), 2);
  EXPECT_NE(err.find("--param density: not a finite number (got 'x'"), std::string::npos) << err;
  EXPECT_EQ(cli("sweep --scenarios forest --param density= --seeds 1 --out " + out.string(), &err), 2);
  EXPECT_NE(err.find("--param density: empty list"), std::string::npos) << err;
  EXPECT_EQ(cli("sweep --scenarios s1_trees --param density=1 --seeds 1 --out " + out.string(), &err), 2);
  EXPECT_NE(err.find("/randomize: missing: a fixed scenario has no parameters"), std::string::npos) << err;
  // A bad distribution in a file: exit 2 naming the file and the JSON path, for every command.
  const fs::path bad = short_family("s1_trees_random", 20, {{"randomize", {{"main", {{"operator_noise_mps2", {0.1, 0.05}}}}}}});
  for (const std::string& cmd : std::vector<std::string>{"validate --scenario ", "sample --seed 1 --out " + (dir_ / "y.json").string() + " --scenario ",
                                "run --seed 1 --out " + (dir_ / "r").string() + " --scenario "}) {
    EXPECT_EQ(cli(cmd + bad.string(), &err), 2) << cmd;
    EXPECT_EQ(err, bad.string() + ": /randomize/main/operator_noise_mps2: lo must be <= hi (got [0.1, 0.05])\n") << cmd;
  }
  EXPECT_FALSE(fs::exists(dir_ / "y.json"));
  EXPECT_FALSE(fs::exists(dir_ / "r"));
  // A family whose every instance fails (aux1 starts inside the region's dense trees, no redraws)
  // fails at the first such seed, naming scenario and seed, before the output exists.
  const fs::path dense = short_family("forest", 20, {{"randomize", {{"max_redraws", 0}}}});
  EXPECT_EQ(cli("sweep --scenarios '" + dense.string() + "[density=0.015]' --seeds 20 --out " + out.string(), &err), 2);
  EXPECT_NE(err.find("scenario forest[density=0.015], seed "), std::string::npos) << err;
  EXPECT_NE(err.find("no valid instance in 1 draws (max_redraws 0"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace sightline

namespace sightline {
namespace {

// The robustness section says, for families of shapes only, how often the covering spheres judged
// the view otherwise than the shapes, per variant; and it always reports collisions.
TEST(RobustnessReport, SphereSetDisagreementsForFamiliesOfShapesOnly) {
  std::vector<RunRecord> records;
  for (const char* family : {"urban", "s1_trees_random"})
    for (const char* variant : {"full", "no_los"})
      for (std::uint64_t seed = 1; seed <= 2; ++seed) {
        RunRecord r;
        r.scenario = family;
        r.variant = variant;
        r.seed = seed;
        r.random_family = true;
        r.instance_redraws = 0;
        r.run["occluded_percent"] = std::string(variant) == "full" ? 0.0 : 2.0 * seed;
        r.uavs.resize(3);
        if (std::string(family) == "urban") {
          r.uavs[1]["sphere_set_disagreement_steps"] = std::string(variant) == "full" ? 1 : 10 * seed;
          r.uavs[2]["sphere_set_disagreement_steps"] = 2;
        }
        if (std::string(family) == "urban" && std::string(variant) == "no_los" && seed == 2) r.run["collisions"] = 3;
        records.push_back(r);
      }
  const Study study = load_study("paper");
  const std::string md = render_robustness(build_robustness_table(records, study), records, study);
  // urban: full (1 + 2) per run, no_los (10 + 2 + 20 + 2) / 2 = 17.
  EXPECT_NE(md.find("summed over the aux UAVs): urban: full 3.0, no_los 17.0. The spheres"), std::string::npos) << md;
  EXPECT_EQ(md.find("s1_trees_random: full"), std::string::npos) << md;
  EXPECT_NE(md.find("Collision states over instances (states at which some UAV's clearance is negative, once per state, "
                    "summed over a variant's runs): urban: no_los 3 states in 1 runs;"), std::string::npos) << md;
}

}  // namespace
}  // namespace sightline
