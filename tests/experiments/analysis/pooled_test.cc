// A study's pooled blocks: a study with two factors (K x H) on two random families, run by the
// CLI, pools each level's runs and pairs them with the baseline level exactly as a direct
// computation from runs.jsonl does; the levels are read from the configurations the runs flew;
// and every bad block is one line naming the file and the JSON path, exit 2, nothing written.

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "experiments/analysis/pooled.h"
#include "experiments/analysis/study.h"
#include "experiments/config/study_file.h"
#include "tests/experiments/support.h"

namespace sightline {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Four levels K x H of the full controller on two random families, a baseline and a figure.
json kh_study() {
  return json::parse(R"({
    "schema": "sightline.study/1",
    "name": "kh",
    "seeds": 2,
    "scenarios": ["s1_trees_random", "s2_flying_obstacles_random"],
    "config": {"sampler": {"samples": 16, "horizon": 5}},
    "factors": {"K": "/sampler/samples", "H": "/sampler/horizon"},
    "variants": [
      "full",
      {"name": "k32", "from": "full", "config": {"sampler": {"samples": 32}}},
      {"name": "h8", "from": "full", "config": {"sampler": {"horizon": 8}}},
      {"name": "k32_h8", "from": "full", "config": {"sampler": {"samples": 32, "horizon": 8}}}
    ],
    "pooled": [{"name": "kh", "over": "instances",
                "metrics": ["occluded_percent", {"metric": "path_length_m", "uavs": "aux", "reduce": "mean"},
                            {"metric": "min_clearance_m", "uavs": "all", "reduce": "min"}],
                "baseline": {"K": 16, "H": 5},
                "figure": {"x": "K", "series": "H", "log_x": true}},
               {"name": "by_h", "over": "instances", "metrics": ["collisions"],
                "baseline": {"H": 5}}]
  })");
}

// Mean and 95% half-width of xs, from first principles (t quantiles of the few df used here).
std::pair<double, double> mean_and_half(const std::vector<double>& xs) {
  const std::map<int, double> t975 = {{1, 12.7062}, {2, 4.30265}, {3, 3.18245}, {4, 2.77645}};
  double m = 0;
  for (double x : xs) m += x;
  m /= static_cast<double>(xs.size());
  double ss = 0;
  for (double x : xs) ss += (x - m) * (x - m);
  const double n = static_cast<double>(xs.size());
  return {m, t975.at(static_cast<int>(xs.size()) - 1) * std::sqrt(ss / (n - 1)) / std::sqrt(n)};
}

double aux_mean(const json& r, const std::string& metric) {
  double sum = 0;
  int n = 0;
  for (int i = 1; r.contains("aux" + std::to_string(i) + "_" + metric); ++i, ++n) sum += r.at("aux" + std::to_string(i) + "_" + metric).get<double>();
  return sum / n;
}

double all_min(const json& r, const std::string& metric) {
  double least = r.at("main_" + metric).get<double>();
  for (int i = 1; r.contains("aux" + std::to_string(i) + "_" + metric); ++i) least = std::min(least, r.at("aux" + std::to_string(i) + "_" + metric).get<double>());
  return least;
}

void expect_summary(const json& s, const std::vector<double>& xs, const std::string& what) {
  ASSERT_FALSE(s.is_null()) << what;
  const auto [m, half] = mean_and_half(xs);
  EXPECT_EQ(s.at("n").get<int>(), static_cast<int>(xs.size())) << what;
  EXPECT_NEAR(s.at("mean").get<double>(), m, 1e-9 * (1 + std::abs(m))) << what;
  // The tables' t quantiles carry three decimals: the half-width agrees to 1e-3 of itself.
  EXPECT_NEAR(s.at("mean").get<double>() - s.at("ci95_low").get<double>(), half, 1e-3 * half + 1e-12) << what;
  EXPECT_NEAR(s.at("ci95_high").get<double>() - s.at("mean").get<double>(), half, 1e-3 * half + 1e-12) << what;
}

TEST(PooledCli, AStudyWithTwoFactorsPoolsAndPairsAsRunsJsonlSays) {
  const fs::path dir = test::fresh_dir("pooled_cli");
  std::ofstream(dir / "kh.json") << kh_study().dump(2);
  std::string err;
  ASSERT_EQ(test::run_cli("sweep --study " + (dir / "kh.json").string() + " --threads 2 --quiet --out " + (dir / "out").string(), &err), 0) << err;

  // runs.jsonl: variant -> (family, seed) -> record.
  std::map<std::string, std::map<std::pair<std::string, int>, json>> runs;
  std::ifstream in(dir / "out" / "runs.jsonl");
  for (std::string line; std::getline(in, line);) {
    const json r = json::parse(line);
    runs[r.at("variant")][{r.at("scenario"), r.at("seed").get<int>()}] = r;
  }
  ASSERT_EQ(runs.size(), 4u);
  const json pooled = json::parse(test::read_file(dir / "out" / "pooled_kh.json"));
  EXPECT_EQ(pooled.at("schema"), kPooledSchema);
  EXPECT_EQ(pooled.at("scenarios"), json({"s1_trees_random", "s2_flying_obstacles_random"}));
  const std::map<std::string, std::function<double(const json&)>> value = {
      {"occluded_percent", [](const json& r) { return r.at("occluded_percent").get<double>(); }},
      {"aux_mean_path_length_m", [](const json& r) { return aux_mean(r, "path_length_m"); }},
      {"all_min_min_clearance_m", [](const json& r) { return all_min(r, "min_clearance_m"); }}};
  const std::map<std::string, std::pair<int, int>> kh = {{"full", {16, 5}}, {"k32", {32, 5}}, {"h8", {16, 8}}, {"k32_h8", {32, 8}}};
  ASSERT_EQ(pooled.at("levels").size(), 4u);
  for (const json& level : pooled.at("levels")) {
    const std::string name = level.at("variant");
    EXPECT_EQ(level.at("factors"), json({{"K", kh.at(name).first}, {"H", kh.at(name).second}})) << name;
    EXPECT_EQ(level.at("baseline"), name == "full" ? json(nullptr) : json("full")) << name;
    for (const auto& [key, f] : value) {
      std::vector<double> xs, ds;
      for (const auto& [instance, r] : runs.at(name)) {
        xs.push_back(f(r));
        ds.push_back(f(r) - f(runs.at("full").at(instance)));
      }
      const json& cell = level.at("metrics").at(key);
      expect_summary(cell.at("mean"), xs, name + " " + key);
      if (name == "full") EXPECT_TRUE(cell.at("minus_baseline").is_null());
      else expect_summary(cell.at("minus_baseline"), ds, name + " " + key + " - full");
    }
  }
  // Each family alone: its two seeds.
  for (const auto& [family, rows] : pooled.at("by_scenario").items()) {
    ASSERT_EQ(rows.size(), 4u);
    for (const json& level : rows) {
      std::vector<double> xs;
      for (const auto& [instance, r] : runs.at(level.at("variant")))
        if (instance.first == family) xs.push_back(r.at("occluded_percent").get<double>());
      expect_summary(level.at("metrics").at("occluded_percent").at("mean"), xs, family);
    }
  }
  // The second block pairs each level with H = 5 at its own K: k32_h8 with k32.
  const json by_h = json::parse(test::read_file(dir / "out" / "pooled_by_h.json"));
  std::map<std::string, json> baselines;
  for (const json& level : by_h.at("levels")) baselines[level.at("variant")] = level.at("baseline");
  EXPECT_EQ(baselines, (std::map<std::string, json>{{"full", nullptr}, {"k32", nullptr}, {"h8", "full"}, {"k32_h8", "k32"}}));
  // The section is in the study's report, beside its own file.
  const std::string section = test::read_file(dir / "out" / "pooled_kh.md");
  EXPECT_NE(section.find("| k32_h8 | 8 | 32 |"), std::string::npos) << section;
  EXPECT_NE(test::read_file(dir / "out" / "report.md").find(section), std::string::npos);
  fs::remove_all(dir);
}

// A flag that changes a factor of some variants: the levels are what the runs flew, and a flag
// that removes a baseline level is refused before any run.
TEST(PooledCli, LevelsAreTheConfigurationsTheRunsFlew) {
  const fs::path dir = test::fresh_dir("pooled_flags");
  json doc = kh_study();
  doc["scenarios"] = {"s1_trees_random"};
  doc["seeds"] = 1;
  doc["config"] = {{"sampler", {{"samples", 16}}}};  // the horizon is the flag's
  doc["pooled"] = json::parse(R"([{"name": "by_h", "over": "instances", "metrics": ["collisions"], "baseline": {"H": 8}}])");
  std::ofstream(dir / "kh.json") << doc.dump(2);
  std::string err;
  ASSERT_EQ(test::run_cli("sweep --study " + (dir / "kh.json").string() + " --horizon 6 --quiet --out " + (dir / "out").string(), &err), 0) << err;
  const json pooled = json::parse(test::read_file(dir / "out" / "pooled_by_h.json"));
  std::map<std::string, std::pair<json, json>> h;  // variant -> (H, baseline)
  for (const json& level : pooled.at("levels")) h[level.at("variant")] = {level.at("factors").at("H"), level.at("baseline")};
  EXPECT_EQ(h, (std::map<std::string, std::pair<json, json>>{
                   {"full", {6, "h8"}}, {"k32", {6, "k32_h8"}}, {"h8", {8, nullptr}}, {"k32_h8", {8, nullptr}}}));
  doc["pooled"][0]["baseline"] = {{"H", 30}};  // the default horizon: the flag's 6 leaves no variant there
  std::ofstream(dir / "kh30.json") << doc.dump(2);
  EXPECT_EQ(test::run_cli("sweep --study " + (dir / "kh30.json").string() + " --horizon 6 --quiet --out " + (dir / "out30").string(), &err), 2);
  EXPECT_NE(err.find("kh30.json: /pooled/0/baseline: no variant of the study has this level"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "out30"));
  fs::remove_all(dir);
}

struct BadBlock {
  const char* name;
  const char* pointer;  ///< where in kh_study the bad value goes
  const char* value;    ///< JSON
  const char* path;     ///< the JSON path the error names
  const char* shown;    ///< text the error holds
  const char* pointer2 = nullptr;  ///< a second edit, where one needs two
  const char* value2 = nullptr;
};

class BadBlocks : public ::testing::TestWithParam<BadBlock> {};

TEST_P(BadBlocks, AreOneLineNamingTheFileAndPath) {
  const BadBlock& c = GetParam();
  json doc = kh_study();
  doc[json::json_pointer(c.pointer)] = json::parse(c.value);
  if (c.pointer2 != nullptr) doc[json::json_pointer(c.pointer2)] = json::parse(c.value2);
  test::expect_input_error([&] { (void)parse_study(doc, "kh.json"); }, std::string("kh.json: ") + c.path, c.shown, c.name);
}

INSTANTIATE_TEST_SUITE_P(
    Rejections, BadBlocks,
    ::testing::Values(
        BadBlock{"unknown_factor", "/pooled/0/baseline", R"({"N": 16})", "/pooled/0/baseline/N", "not a factor of the study (its factors: H, K)"},
        BadBlock{"pointer_in_no_variant", "/factors/K", R"("/sampler/sample")", "/factors/K", "resolves in no variant"},
        BadBlock{"not_a_pointer", "/factors/K", R"("sampler/samples")", "/factors/K", "expected a JSON pointer"},
        BadBlock{"baseline_no_variant_has", "/pooled/0/baseline", R"({"K": 1024, "H": 5})", "/pooled/0/baseline", "no variant of the study has this level"},
        BadBlock{"unknown_metric", "/pooled/0/metrics/0", R"("occluded_percentage")", "/pooled/0/metrics/0", "unknown metric of the whole run"},
        BadBlock{"uav_metric_as_run_metric", "/pooled/0/metrics/0", R"("path_length_m")", "/pooled/0/metrics/0", "a UAV metric: give"},
        BadBlock{"unknown_uav_metric", "/pooled/0/metrics/1/metric", R"("path_m")", "/pooled/0/metrics/1/metric", "unknown UAV metric"},
        BadBlock{"unknown_reduction", "/pooled/0/metrics/1/reduce", R"("median")", "/pooled/0/metrics/1/reduce", "\"median\""},
        BadBlock{"main_has_no_such_metric", "/pooled/0/metrics/1", R"({"metric": "distance_error_mean_m", "uavs": "all"})",
                 "/pooled/0/metrics/1/uavs", "the main UAV has no such metric"},
        BadBlock{"figure_axis_not_a_factor", "/pooled/0/figure/x", R"("samples")", "/pooled/0/figure/x", "not a factor of the study"},
        BadBlock{"figure_series_not_a_factor", "/pooled/0/figure/series", R"("horizon")", "/pooled/0/figure/series", "not a factor"},
        BadBlock{"figure_metric_not_the_blocks", "/pooled/0/figure/metrics", R"(["collisions"])", "/pooled/0/figure/metrics/0",
                 "not a metric of the block"},
        BadBlock{"figure_points_collide", "/pooled/0/figure", R"({"x": "K"})", "/pooled/0/figure", "are the same point"},
        BadBlock{"ambiguous_baseline", "/pooled/1/match", R"([])", "/pooled/1/baseline", "is ambiguous: full, k32"},
        BadBlock{"matched_and_fixed", "/pooled/1/match", R"(["H"])", "/pooled/1/match/0", "the baseline fixes this factor"},
        BadBlock{"match_without_baseline", "/pooled/1", R"({"name": "x", "metrics": ["collisions"], "match": ["K"]})", "/pooled/1/match",
                 "give \"baseline\" too"},
        BadBlock{"only_selects_nothing", "/pooled/1/only", R"({"K": [1024]})", "/pooled/1/only", "selects no variant"},
        BadBlock{"unknown_over", "/pooled/0/over", R"("families")", "/pooled/0/over", "\"families\""},
        BadBlock{"duplicate_block", "/pooled/1/name", R"("kh")", "/pooled/1/name", "block name given twice"},
        BadBlock{"unknown_block_key", "/pooled/0/baselines", R"({})", "/pooled/0/baselines", "did you mean 'baseline'"},
        BadBlock{"given_value_of_a_pointer_factor", "/variants/1/factors", R"({"K": 32})", "/variants/1/factors/K",
                 "read from the variant"},
        BadBlock{"log_axis_of_a_text_factor", "/factors/tag", R"({"default": "many"})", "/pooled/0/figure/log_x", "not a positive number",
                 "/pooled/0/figure/x", R"("tag")"}),
    [](const ::testing::TestParamInfo<BadBlock>& info) { return std::string(info.param.name); });

// Without pooled blocks a study is its comparisons; with them, comparisons are optional.
TEST(Pooled, ComparisonsAreOptionalBesidePooledBlocks) {
  json doc = kh_study();
  EXPECT_NO_THROW((void)parse_study(doc, "kh.json"));
  doc.erase("pooled");
  EXPECT_THROW((void)parse_study(doc, "kh.json"), InputError);
}

// The analysis is not the runs' identity: a block added to a finished study keeps its hash.
TEST(Pooled, TheStudyHashLeavesTheAnalysisOut) {
  json doc = kh_study();
  doc["comparisons"] = json::parse(R"([{"table": "k", "treated": "k32", "ablated": "full", "metrics": ["collisions"], "uavs": "all"}])");
  const std::string with = parse_study(doc, "kh.json").hash();
  doc.erase("pooled");
  doc.erase("factors");
  EXPECT_EQ(parse_study(doc, "kh.json").hash(), with);
  // study.json reads back with its analysis.
  doc = kh_study();
  const Study s = parse_study(doc, "kh.json");
  const Study back = parse_study(s.to_json(), "study.json");
  EXPECT_EQ(back.to_json(), s.to_json());
}

TEST(PooledCli, ABadBlockExitsTwoWithOneLineAndWritesNothing) {
  const fs::path dir = test::fresh_dir("pooled_bad");
  json doc = kh_study();
  doc["pooled"][0]["figure"]["x"] = "samples";
  std::ofstream(dir / "bad.json") << doc.dump(2);
  std::string err;
  EXPECT_EQ(test::run_cli("sweep --study " + (dir / "bad.json").string() + " --out " + (dir / "out").string(), &err), 2);
  EXPECT_NE(err.find("bad.json: /pooled/0/figure/x: "), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  // Pooling a fixed scenario's seeds as random instances is refused before any run.
  doc = kh_study();
  doc["scenarios"] = {"s1_trees"};
  std::ofstream(dir / "fixed.json") << doc.dump(2);
  EXPECT_EQ(test::run_cli("sweep --study " + (dir / "fixed.json").string() + " --out " + (dir / "out").string(), &err), 2);
  EXPECT_NE(err.find("fixed.json: /pooled/0/over: "), std::string::npos) << err;
  EXPECT_NE(err.find("s1_trees is a fixed scenario"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sightline
