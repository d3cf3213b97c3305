// `sightline validate` and `sightline scenarios` through the real binary: exit codes and the
// one-line error on stderr (docs/usage.md, "Exit codes and errors").
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/geometry.h"
#include "core/scenario.h"
#include "tests/experiments/support.h"

namespace sightline {
namespace {

namespace fs = std::filesystem;

struct Outcome {
  int exit_code = -1;
  std::string out, err;
};

using test::read_file;

// Single-quotes an argument for /bin/sh.
std::string quoted(const std::string& arg) {
  std::string out(1, '\'');
  for (char c : arg) {
    if (c == '\'') {
      out.append("'\\''");
    } else {
      out.push_back(c);
    }
  }
  out.push_back('\'');
  return out;
}

class CliValidate : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("sightline_cli_validate_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  Outcome run(const std::vector<std::string>& args) const {
    std::string cmd = quoted((fs::path(SIGHTLINE_BIN_DIR) / "sightline").string());
    for (const auto& a : args) cmd.append(" ").append(quoted(a));
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    cmd.append(" >").append(quoted(out.string())).append(" 2>").append(quoted(err.string()));
    const int status = std::system(cmd.c_str());
    Outcome o;
    o.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    o.out = read_file(out);
    o.err = read_file(err);
    return o;
  }

  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }

  // Each (body, message): a configuration file whose `section` holds `body` is refused by run,
  // sweep and config with "<file>: <message>", exit 2, and no output folder.
  void expect_section_refused(const std::string& section, std::span<const std::pair<const char*, const char*>> cases) const {
    for (const auto& [body, message] : cases) {
      const fs::path file =
          write("bad.json", R"({"schema": "sightline.controller/1", ")" + section + R"(": {)" + body + "}}");
      for (const char* cmd : {"run", "sweep", "config"}) {
        std::vector<std::string> args = {cmd, "--config", file.string()};
        if (std::string(cmd) != "config") args.insert(args.end(), {"--out", (dir_ / "out").string()});
        if (std::string(cmd) == "run") args.insert(args.end(), {"--scenario", "s1_trees"});
        const Outcome o = run(args);
        EXPECT_EQ(o.exit_code, 2) << cmd << " " << body;
        EXPECT_EQ(o.err, file.string() + ": " + message + "\n") << cmd << " " << body;
        EXPECT_FALSE(fs::exists(dir_ / "out")) << cmd << " " << body;
      }
    }
  }

  fs::path dir_;
};

std::string s1_text() { return read_file(fs::path(SIGHTLINE_SOURCE_DIR) / "experiments/scenarios/s1_trees.json"); }

// The built-in s1_trees with the first occurrence of a snippet replaced.
std::string s1_with(const std::string& find, const std::string& replace) {
  std::string text = s1_text();
  const auto pos = text.find(find);
  EXPECT_NE(pos, std::string::npos) << find;
  if (pos != std::string::npos) text.replace(pos, find.size(), replace);
  return text;
}

TEST_F(CliValidate, BuiltinsAreAccepted) {
  for (const auto& name : builtin_scenario_names()) {
    const Outcome o = run({"validate", "--scenario", name});
    EXPECT_EQ(o.exit_code, 0) << name << ": " << o.err;
  }
  for (const auto& name : paper_scenario_names()) {
    const Outcome o = run({"validate", "--scenario", name});
    EXPECT_EQ(o.exit_code, 0) << name << ": " << o.err;
    EXPECT_EQ(o.err, "");
    EXPECT_EQ(o.out.rfind(name + ": ok (", 0), 0u) << o.out;
    EXPECT_NE(o.out.find("2 aux UAVs, 3 obstacles"), std::string::npos) << o.out;
  }
  // By path too.
  const std::string path = std::string(SIGHTLINE_SOURCE_DIR) + "/experiments/scenarios/s5_figure_eight.json";
  const Outcome o = run({"validate", "--scenario", path});
  EXPECT_EQ(o.exit_code, 0) << o.err;
  EXPECT_NE(o.out.find("900 steps"), std::string::npos) << o.out;
}

TEST_F(CliValidate, ScenariosListsTheBuiltins) {
  const Outcome names = run({"scenarios", "--names"});
  EXPECT_EQ(names.exit_code, 0) << names.err;
  const std::string paper = "s1_trees\ns2_flying_obstacles\ns3_tall_trees\ns4_task_switch\ns5_figure_eight\n";
  // Every file of the folder: the paper's five, then the others by name.
  EXPECT_EQ(names.out, paper + "forest\nforest_trunks\ns1_trees_random\ns2_flying_obstacles_random\ns3_tall_trees_random\n"
                               "s4_task_switch_random\ns5_figure_eight_random\nurban\n");
  EXPECT_EQ(run({"scenarios", "--names", "--paper"}).out, paper);
  const Outcome full = run({"scenarios"});
  EXPECT_EQ(full.exit_code, 0) << full.err;
  EXPECT_NE(full.out.find("s4_task_switch: Paper Section V, scenario 4"), std::string::npos) << full.out;
}

TEST_F(CliValidate, BadFilesExitTwoWithOneLineNamingFileAndField) {
  struct Case {
    const char* file;
    std::string text;
    std::vector<std::string> expected;  // besides the file path
  };
  // The main UAV starting at the center of obstacle 0 (re-serialised, so line numbers change).
  nlohmann::json in_obstacle = nlohmann::json::parse(s1_text());
  in_obstacle["main"]["start"] = in_obstacle["obstacles"][0]["center"];
  const std::vector<Case> cases = {
      // The comma is missing at the end of line 5; the parser trips on the next key, line 6.
      {"malformed.json", s1_with("\"dt\": 0.1,", "\"dt\": 0.1"), {"invalid JSON", "expected '}'", "(line 6)"}},
      {"unknown_key.json", s1_with("\"radius\": ", "\"raduis\": "), {"/obstacles/0/raduis", "did you mean 'radius'?"}},
      {"overflow.json", s1_with("\"dt\": 0.1", "\"dt\": 1e999"), {"/dt", "(got 1e999)"}},
      {"negative_radius.json", s1_with("\"radius\": ", "\"radius\": -"), {"/obstacles/0/radius", "must be > 0", "(got -"}},
      {"zero_steps.json", s1_with("\"steps\": 400", "\"steps\": 0"), {"/steps", "(got 0)"}},
      {"start_in_obstacle.json", in_obstacle.dump(2), {"/main/start", "inside obstacle /obstacles/0", "at t = 0 (got ["}},
      {"short_vector.json", s1_with("\"velocity\": [0.0, 0.0, 0.0]", "\"velocity\": [0.0, 0.0]"),
       {"/obstacles/0/velocity", "expected 3 numbers", "(got [0.0,0.0])"}},
      {"unknown_schema.json", s1_with("sightline.scenario/1", "sightline.scenario/9"),
       {"/schema", "(got \"sightline.scenario/9\")"}},
      {"empty.json", "", {"invalid JSON", "(line 1)"}},
  };
  for (const Case& c : cases) {
    const fs::path path = write(c.file, c.text);
    const Outcome o = run({"validate", "--scenario", path.string()});
    EXPECT_EQ(o.exit_code, 2) << c.file << ": " << o.out << o.err;
    EXPECT_EQ(o.out, "") << c.file;
    ASSERT_FALSE(o.err.empty()) << c.file;
    EXPECT_EQ(o.err.find('\n'), o.err.size() - 1) << c.file << ": not exactly one line: " << o.err;
    EXPECT_EQ(o.err.rfind(path.string() + ": ", 0), 0u) << c.file << ": " << o.err;
    for (const auto& part : c.expected) {
      EXPECT_NE(o.err.find(part), std::string::npos) << c.file << ": '" << part << "' not in: " << o.err;
    }
  }
}

// One rule for every body where a configuration meets a scenario: the same 0.5 m body 0.1 m from
// s1's main start, once a sphere and once a box, validates alone (the loader knows no UAV radius)
// and is refused by run, sweep, tune and validate --config alike (a 0.25 m UAV would start in
// it), with one line naming the file and the start, exit 2, nothing written.
TEST_F(CliValidate, AStartWithinTheUavRadiusOfAnyBodyIsRefusedBeforeAnything) {
  nlohmann::json sphere = nlohmann::json::parse(s1_text()), box = sphere;
  sphere["obstacles"].push_back({{"center", {5.1, 5.5, 5.0}}, {"radius", 0.5}});
  box["shapes"] = nlohmann::json::array({{{"type", "box"}, {"center", {5.1, 5.5, 5.0}}, {"half_extents_m", {0.5, 0.5, 0.5}}}});
  const fs::path config = write("default.json", R"({"schema": "sightline.controller/1"})");
  const fs::path out = dir_ / "out";
  for (const auto& [name, doc] : {std::pair{"sphere.json", &sphere}, std::pair{"box.json", &box}}) {
    const std::string file = write(name, doc->dump(2)).string();
    EXPECT_EQ(run({"validate", "--scenario", file}).exit_code, 0) << name;
    const std::vector<std::vector<std::string>> commands = {
        {"validate", "--scenario", file, "--config", config.string()},
        {"run", "--scenario", file, "--out", out.string()},
        {"sweep", "--scenarios", file, "--variants", "full", "--seeds", "1", "--out", out.string()},
        {"tune", "--scenario", file, "--samples", "64", "--seeds", "1", "--out", out.string()}};
    for (const auto& args : commands) {
      const Outcome o = run(args);
      EXPECT_EQ(o.exit_code, 2) << name << " " << args[0] << ": " << o.err;
      EXPECT_EQ(o.err.rfind(file + ": /main/start: within uav_radius_m 0.25 of ", 0), 0u) << args[0] << ": " << o.err;
      EXPECT_NE(o.err.find("(its surface 0.1 m away) (got [4.5, 5.5, 5])"), std::string::npos) << args[0] << ": " << o.err;
      EXPECT_EQ(o.err.find('\n'), o.err.size() - 1) << args[0] << ": " << o.err;
      EXPECT_EQ(o.out, "") << args[0];
      EXPECT_FALSE(fs::exists(out)) << name << " " << args[0];
    }
  }
  // Values whose derived quantities would overflow are refused at load, by validate as by run.
  const std::vector<std::pair<std::string, std::string>> huge = {
      {"yaw.json", R"({"type": "box", "center": [14, 17, 3], "half_extents_m": [1, 0.3, 3], "yaw_deg": 1e308})"},
      {"speed.json", R"({"type": "box", "center": [14, 17, 3], "half_extents_m": [1, 0.3, 3], "velocity": [1e308, 0, 0]})"}};
  for (const auto& [name, shape] : huge) {
    nlohmann::json doc = nlohmann::json::parse(s1_text());
    doc["shapes"] = nlohmann::json::array({nlohmann::json::parse(shape)});
    const std::string file = write(name, doc.dump(2)).string();
    for (const std::vector<std::string>& args : {std::vector<std::string>{"validate", "--scenario", file},
                                                 std::vector<std::string>{"run", "--scenario", file, "--out", out.string()}}) {
      const Outcome o = run(args);
      EXPECT_EQ(o.exit_code, 2) << name << " " << args[0];
      EXPECT_EQ(o.err.rfind(file + ": /shapes/0/", 0), 0u) << o.err;
      EXPECT_NE(o.err.find("must be within +-1000000 (got 1e+308)"), std::string::npos) << o.err;
      EXPECT_FALSE(fs::exists(out)) << name;
    }
  }
}

// A bad shape is refused before anything is written; a good one flies, and its trajectory holds
// the shape once, as a shape, with its covering spheres.
TEST_F(CliValidate, ShapesAreCheckedAndRecordedAsShapes) {
  nlohmann::json good = nlohmann::json::parse(s1_text());
  good["name"] = "walled";
  good["steps"] = 20;
  good["shapes"] = nlohmann::json::array({{{"type", "box"}, {"center", {14, 17, 3}}, {"half_extents_m", {1, 0.3, 3}}, {"yaw_deg", 30}}});
  struct Case {
    const char* file;
    nlohmann::json::json_pointer at;
    nlohmann::json value;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {"zero_extent.json", nlohmann::json::json_pointer("/shapes/0/half_extents_m/2"), 0, "/shapes/0/half_extents_m/2: must be > 0 (got 0)"},
      {"unknown_type.json", nlohmann::json::json_pointer("/shapes/0/type"), "pyramid", "/shapes/0/type: unknown shape type"},
      {"tolerance.json", nlohmann::json::json_pointer("/sphere_tolerance_m"), -0.1, "/sphere_tolerance_m: must be > 0 (got -0.1)"},
      {"too_many.json", nlohmann::json::json_pointer("/sphere_tolerance_m"), 0.01, "/shapes/0: its covering set of"},
      {"start_inside.json", nlohmann::json::json_pointer("/main/start"), {14, 17, 3}, "/main/start: inside shape /shapes/0"},
  };
  for (const Case& c : cases) {
    nlohmann::json bad = good;
    bad[c.at] = c.value;
    const fs::path path = write(c.file, bad.dump(2));
    const fs::path out = dir_ / (std::string(c.file) + ".out");
    const Outcome o = run({"run", "--scenario", path.string(), "--seed", "1", "--out", out.string()});
    EXPECT_EQ(o.exit_code, 2) << c.file << ": " << o.err;
    EXPECT_EQ(o.err.find('\n'), o.err.size() - 1) << c.file << ": not exactly one line: " << o.err;
    EXPECT_EQ(o.err.rfind(path.string() + ": " + c.expected, 0), 0u) << c.file << ": " << o.err;
    EXPECT_FALSE(fs::exists(out / "trajectory.json")) << c.file;
  }
  const fs::path path = write("walled.json", good.dump(2));
  const Outcome o = run({"run", "--scenario", path.string(), "--seed", "1", "--out", (dir_ / "walled").string()});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  std::ifstream in(dir_ / "walled" / "trajectory.json");
  const nlohmann::json traj = nlohmann::json::parse(in);
  ASSERT_EQ(traj.at("shapes").size(), 1u);
  EXPECT_EQ(traj.at("shapes")[0].at("type"), "box");
  EXPECT_EQ(traj.at("shapes")[0].at("yaw_deg"), 30);
  EXPECT_EQ(traj.at("sphere_tolerance_m"), 0.3);
  EXPECT_FALSE(traj.at("shape_spheres")[0].empty());
  EXPECT_EQ(traj.at("obstacles").size(), 3u);  // the listed spheres only
  EXPECT_EQ(traj.at("uavs")[1].at("intersection_volume_error_m3").size(), 21u);
}

TEST_F(CliValidate, MissingFileAndUnknownName) {
  const std::string missing = (dir_ / "nope.json").string();
  const Outcome a = run({"validate", "--scenario", missing});
  EXPECT_EQ(a.exit_code, 2);
  EXPECT_EQ(a.err.rfind(missing + ": cannot read file", 0), 0u) << a.err;
  EXPECT_EQ(a.err.find('\n'), a.err.size() - 1) << a.err;
  const Outcome b = run({"validate", "--scenario", "s6_moon"});
  EXPECT_EQ(b.exit_code, 2);
  EXPECT_EQ(b.err.rfind("s6_moon: cannot read file", 0), 0u) << b.err;
  EXPECT_NE(b.err.find("s5_figure_eight"), std::string::npos) << b.err;
  const Outcome c = run({"validate", "--scenario", dir_.string()});
  EXPECT_EQ(c.exit_code, 2);
  EXPECT_EQ(c.err, dir_.string() + ": cannot read file\n");
}


// `sightline config` prints a complete file that --config reads back to the same runs.
TEST_F(CliValidate, ConfigOutputPassedBackGivesIdenticalTrajectories) {
  const Outcome printed = run({"config"});
  ASSERT_EQ(printed.exit_code, 0) << printed.err;
  const fs::path file = write("c.json", printed.out);
  const Outcome again = run({"config", "--config", file.string()});
  EXPECT_EQ(again.out, printed.out);
  for (const auto& name : paper_scenario_names()) {
    const fs::path a = dir_ / (name + "_a"), b = dir_ / (name + "_b");
    ASSERT_EQ(run({"run", "--scenario", name, "--samples", "64", "--threads", "1", "--out", a.string()}).exit_code, 0);
    ASSERT_EQ(run({"run", "--scenario", name, "--config", file.string(), "--samples", "64", "--threads", "1",
                   "--out", b.string()}).exit_code, 0);
    EXPECT_EQ(read_file(a / "trajectory.json"), read_file(b / "trajectory.json")) << name;
    const nlohmann::json metrics = nlohmann::json::parse(read_file(b / "metrics.json"));
    EXPECT_EQ(metrics["config"]["sampler"]["samples"], 64);  // the flag overrides the file
    EXPECT_EQ(metrics["config_hash"].get<std::string>().size(), 16u);
  }
}

TEST_F(CliValidate, BadConfigFileExitsTwoAndWritesNothing) {
  const fs::path file = write("bad.json", R"({"schema": "sightline.controller/1", "thc": {"los_buffer_m": -1}})");
  for (const char* cmd : {"run", "sweep", "tune"}) {
    std::vector<std::string> args = {cmd, "--config", file.string(), "--out", (dir_ / "out").string()};
    if (std::string(cmd) == "run") args.insert(args.end(), {"--scenario", "s1_trees"});
    if (std::string(cmd) == "tune") args.insert(args.end(), {"--scenario", "s1_trees", "--samples", "8", "--lambda", "1"});
    const Outcome o = run(args);
    EXPECT_EQ(o.exit_code, 2) << cmd;
    EXPECT_EQ(o.err, file.string() + ": /thc/los_buffer_m: must be > 0 (got -1)\n") << cmd;
    EXPECT_FALSE(fs::exists(dir_ / "out")) << cmd;
  }
}

// thc/los_prediction_s (the predictive_los variant's horizon): negative, NaN, infinite or not a
// number exits 2 with one line naming the key and the value, before any output exists.
TEST_F(CliValidate, BadPredictionHorizonExitsTwoAndWritesNothing) {
  const std::pair<const char*, const char*> cases[] = {
      {"-0.5", "/thc/los_prediction_s: must be >= 0 (got -0.5)"},
      {"\"soon\"", "/thc/los_prediction_s: expected a number (got \"soon\")"},
      {"1e999", "/thc/los_prediction_s: number outside the finite double range (got 1e999)"},
      {"NaN", "invalid JSON: syntax error while parsing value - invalid literal; last read: "
              "'\"los_prediction_s\": N' (line 1)"}};
  for (const auto& [value, message] : cases) {
    const fs::path file =
        write("bad.json", std::string(R"({"schema": "sightline.controller/1", "thc": {"los_prediction_s": )") + value + "}}");
    for (const char* cmd : {"run", "sweep", "config"}) {
      std::vector<std::string> args = {cmd, "--config", file.string()};
      if (std::string(cmd) != "config") args.insert(args.end(), {"--variants", "predictive_los", "--out", (dir_ / "out").string()});
      if (std::string(cmd) == "run") args = {cmd, "--config", file.string(), "--scenario", "s2_flying_obstacles",
                                             "--variant", "predictive_los", "--out", (dir_ / "out").string()};
      const Outcome o = run(args);
      EXPECT_EQ(o.exit_code, 2) << cmd << " " << value;
      EXPECT_EQ(o.err, file.string() + ": " + message + "\n") << cmd << " " << value;
      EXPECT_EQ(o.out, "") << cmd << " " << value;
      EXPECT_FALSE(fs::exists(dir_ / "out")) << cmd << " " << value;
    }
  }
}

// The perception section: a negative range or sd, a probability outside [0, 1], a non-boolean
// `shared`, and a miss burst the scenario's step cannot realise: one line naming the key and the
// value, exit 2, before any output directory exists.
// Every bad sampling strategy key is one line naming the key and the value, exit 2, nothing written;
// the chosen strategy's range checks include the horizon.
TEST_F(CliValidate, BadSamplingStrategyExitsTwoAndWritesNothing) {
  const std::pair<const char*, const char*> cases[] = {
      {R"("strategy": "pink")",
       "/sampler/strategy: unknown strategy (expected one of white, smooth, kernel, colored) (got \"pink\")"},
      {R"("strategy": "kernel", "support_points": 1)", "/sampler/support_points: must be in [2, 256] (got 1)"},
      {R"("strategy": "kernel", "support_points": 40)",
       "/sampler: support_points: must be in [2, 30] (the horizon 30, at most 256) (got 40)"},
      {R"("strategy": "kernel", "kernel_width_steps": 0)", "/sampler/kernel_width_steps: must be in [0.01, 1000] (got 0)"},
      {R"("strategy": "kernel", "kernel_width_steps": 1e300)", "/sampler/kernel_width_steps: must be in [0.01, 1000] (got 1e+300)"},
      {R"("strategy": "kernel", "kernel_width_steps": 1e-300)", "/sampler/kernel_width_steps: must be in [0.01, 1000] (got 1e-300)"},
      {R"("strategy": "colored", "cutoff_hz": -1)", "/sampler/cutoff_hz: must be > 0 (got -1)"},
      {R"("strategy": "smooth", "rate_dt_s": 0)", "/sampler/rate_dt_s: must be > 0 (got 0)"},
      {R"("strategy": "smooth", "smoothness_weight": -1)", "/sampler/smoothness_weight: must be >= 0 (got -1)"}};
  expect_section_refused("sampler", cases);
}

TEST_F(CliValidate, BadPerceptionExitsTwoAndWritesNothing) {
  const std::pair<const char*, const char*> cases[] = {
      {R"("range_m": -8)", "/perception/range_m: must be > 0 (got -8)"},
      {R"("position_sd_m": -0.5)", "/perception/position_sd_m: must be in [0, 1000000] (got -0.5)"},
      {R"("position_sd_per_m": -1)", "/perception/position_sd_per_m: must be in [0, 1000000] (got -1)"},
      {R"("detection_probability": 1.2)", "/perception/detection_probability: must be in [0, 1] (got 1.2)"},
      {R"("detection_probability": -0.1)", "/perception/detection_probability: must be in [0, 1] (got -0.1)"},
      {R"("shared": "yes")", "/perception/shared: expected true or false (got \"yes\")"}};
  expect_section_refused("perception", cases);
  const fs::path burst = write("burst.json", R"({"schema": "sightline.controller/1",
      "perception": {"detection_probability": 0.2, "miss_burst_s": 0.1}})");
  for (const char* cmd : {"run", "sweep"}) {
    std::vector<std::string> args = {cmd, "--config", burst.string(), "--out", (dir_ / "out").string(), "--scenarios", "s1_trees"};
    if (std::string(cmd) == "run") args[5] = "--scenario";
    const Outcome o = run(args);
    EXPECT_EQ(o.exit_code, 2) << cmd;
    EXPECT_EQ(o.err, burst.string() + ": /perception/miss_burst_s: must be 0 or at least 0.4 s with detection_probability "
                     "0.2 and the 0.1 s step of s1_trees (got 0.1)\n")
        << cmd;
    EXPECT_FALSE(fs::exists(dir_ / "out")) << cmd;
  }
  // A study variant's own perception is checked as the configuration's, naming the variant.
  const fs::path study = write("bursty.json", R"({"schema": "sightline.study/1", "name": "bursty", "seeds": 1,
      "scenarios": ["s1_trees"], "variants": ["full", {"name": "bursty", "from": "full",
        "config": {"perception": {"detection_probability": 0.2, "miss_burst_s": 0.1}}}],
      "comparisons": [{"table": "los", "treated": "bursty", "ablated": "full", "metrics": ["occluded_percent"],
                       "uavs": "all"}]})");
  const Outcome o = run({"sweep", "--study", study.string(), "--out", (dir_ / "out").string()});
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_EQ(o.err, "variant bursty: " + study.string() +
                       ": /variants/1/config/perception/miss_burst_s: must be 0 or at least 0.4 s with detection_probability "
                       "0.2 and the 0.1 s step of s1_trees (got 0.1)\n");
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

// predictive_los runs every built-in scenario (the random families draw seed 1's instance), and
// its trajectory.json keeps the schema: the occlusion recomputed from the file's positions and
// obstacles alone is the one metrics.json reports.
TEST_F(CliValidate, PredictiveLosRunsEveryBuiltinScenario) {
  for (const auto& name : builtin_scenario_names()) {
    const fs::path out = dir_ / name;
    const Outcome o = run({"run", "--scenario", name, "--variant", "predictive_los", "--samples", "16", "--threads",
                           "2", "--out", out.string()});
    ASSERT_EQ(o.exit_code, 0) << name << ": " << o.err;
    const nlohmann::json t = nlohmann::json::parse(read_file(out / "trajectory.json"));
    const nlohmann::json m = nlohmann::json::parse(read_file(out / "metrics.json"));
    EXPECT_EQ(m["variant"], "predictive_los") << name;
    EXPECT_EQ(m["config"]["thc"]["los_prediction_s"], 0.5) << name;
    ASSERT_TRUE(t.contains("uavs") && t.contains("obstacles")) << name;
    const double half_angle = load_scenario(name).fov_half_angle_rad();
    const auto at = [](const nlohmann::json& v) { return Vec3(v[0].get<double>(), v[1].get<double>(), v[2].get<double>()); };
    const nlohmann::json& main = t["uavs"][0]["p"];
    const std::size_t n = main.size();
    std::vector<bool> any(n, false);
    for (std::size_t i = 1; i < t["uavs"].size(); ++i) {
      const nlohmann::json& u = t["uavs"][i];
      int occluded = 0;
      for (std::size_t k = 0; k < n; ++k) {
        bool hidden = false;
        const Vec3 aux = at(u["p"][k]), target = at(main[k]);
        for (const auto& ob : t["obstacles"]) {
          const Vec3 c = at(ob["c"][k]);
          const double r = ob["radius"].get<double>();
          hidden = hidden || (aux == target ? (c - aux).norm() <= r
                                            : cone_intersects_sphere(make_fov_cone(aux, target, half_angle), c, r));
        }
        EXPECT_EQ(hidden, u["occluded"][k].get<bool>()) << name << " " << u["name"] << " k " << k;
        occluded += hidden;
        if (hidden) any[k] = true;
      }
      EXPECT_EQ(m["uavs"][i]["name"], u["name"]) << name;
      EXPECT_DOUBLE_EQ(m["uavs"][i]["occluded_percent"].get<double>(), 100.0 * occluded / static_cast<double>(n))
          << name << " " << u["name"];
    }
    EXPECT_DOUBLE_EQ(m["occluded_percent"].get<double>(),
                     100.0 * static_cast<double>(std::count(any.begin(), any.end(), true)) / n) << name;
  }
}

TEST_F(CliValidate, IntegerFlagsSayWhatIsWrong) {
  const fs::path out = dir_ / "out";
  EXPECT_EQ(run({"run", "--scenario", "s1_trees", "--seed", "-1", "--out", out.string()}).err,
            "--seed: must be at least 0 (got -1)\n");
  EXPECT_EQ(run({"sweep", "--seeds", "0", "--out", out.string()}).err, "--seeds: must be at least 1 (got 0)\n");
  const Outcome big = run({"run", "--scenario", "s1_trees", "--samples", "100000000", "--out", out.string()});
  EXPECT_EQ(big.exit_code, 2);
  EXPECT_EQ(big.err, "--samples: /sampler/samples: must be in [1, 16777216] (got 100000000)\n");
  EXPECT_EQ(run({"run", "--scenario", "s1_trees", "--sigma", "-1", "--out", out.string()}).exit_code, 2);
  const Outcome product = run({"run", "--scenario", "s1_trees", "--samples", "1000000", "--horizon", "1000", "--out", out.string()});
  EXPECT_EQ(product.exit_code, 2);
  EXPECT_EQ(product.err, "--samples: /sampler: samples * horizon: must be <= 100000000 (got 1000000 * 1000 = 1000000000)\n");
  // K * H is judged on the final pair: a large K with a small H is fine.
  const Outcome pair = run({"config", "--samples", "4000000", "--horizon", "10"});
  EXPECT_EQ(pair.exit_code, 0) << pair.err;
  EXPECT_NE(pair.out.find("\"samples\": 4000000"), std::string::npos) << pair.out;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(CliValidate, PrecisionFlagIsCheckedAndRecorded) {
  const fs::path out = dir_ / "out";
  const Outcome bad = run({"run", "--scenario", "s1_trees", "--precision", "half", "--out", out.string()});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(bad.err, "--precision: /sampler/precision: unknown precision (expected \"double\" or \"float\") (got \"half\")\n");
  EXPECT_FALSE(fs::exists(out));
  for (const char* precision : {"float", "double"}) {
    const fs::path dir = dir_ / precision;
    ASSERT_EQ(run({"run", "--scenario", "s1_trees", "--samples", "64", "--threads", "1", "--precision", precision,
                   "--out", dir.string()})
                  .exit_code,
              0);
    const auto metrics = nlohmann::json::parse(read_file(dir / "metrics.json"));
    EXPECT_EQ(metrics["config"]["sampler"]["precision"], precision);
  }
  // The two precisions fly different trajectories.
  const std::string float_run = read_file(dir_ / "float" / "trajectory.json");
  EXPECT_FALSE(float_run.empty());
  EXPECT_NE(float_run, read_file(dir_ / "double" / "trajectory.json"));
}

// The best cell written by tune is the configuration `run --config` reproduces.
TEST_F(CliValidate, TuneWritesTheBestCellAsAConfigurationFile) {
  const fs::path best = dir_ / "best.json", tune = dir_ / "tune";
  const Outcome t = run({"tune", "--scenario", "s1_trees", "--samples", "16,32", "--lambda", "0.5,2", "--seeds", "1",
                         "--threads", "1", "--quiet", "--out", tune.string(), "--write-best", best.string()});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  const nlohmann::json grid = nlohmann::json::parse(read_file(tune / "tune.json"));
  const fs::path r = dir_ / "r";
  ASSERT_EQ(run({"run", "--scenario", "s1_trees", "--seed", "1", "--threads", "1", "--config", best.string(),
                 "--out", r.string()}).exit_code, 0);
  const nlohmann::json m = nlohmann::json::parse(read_file(r / "metrics.json"));
  const nlohmann::json* cell = nullptr;
  for (const auto& c : grid["cells"])
    if (c["config_hash"] == m["config_hash"]) cell = &c;
  ASSERT_NE(cell, nullptr) << m["config"].dump();
  for (const auto& c : grid["cells"])
    EXPECT_LE((*cell)["occluded_percent"]["mean"].get<double>(), c["occluded_percent"]["mean"].get<double>());
  EXPECT_EQ(m["config_hash"], (*cell)["config_hash"]);
  EXPECT_EQ(m["occluded_percent"], (*cell)["occluded_percent"]["mean"]);
  const double aux_path = (m["uavs"][1]["path_length_m"].get<double>() + m["uavs"][2]["path_length_m"].get<double>()) / 2;
  EXPECT_EQ(aux_path, (*cell)["path_length_m"]["mean"].get<double>());
}

// Every bad tune axis is one line naming the flag and the value, exit 2, nothing written.
TEST_F(CliValidate, BadTuneAxesExitTwoAndWriteNothing) {
  const fs::path out = dir_ / "out";
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--samples", ""}, "--samples: empty list"},
      {{"--samples", "16,abc"}, "--samples: not a finite number (got 'abc' in '16,abc')"},
      {{"--ess-target", "0.1,,0.3"}, "--ess-target: not a finite number (got '' in '0.1,,0.3')"},
      {{"--sigma", "inf"}, "--sigma: not a finite number (got 'inf' in 'inf')"},
      {{"--samples", "0"}, "--samples: /sampler/samples: must be in [1, 16777216] (got 0)"},
      {{"--lambda", "1", "--ess-target", "0.3"},
       "--ess-target: a second temperature axis (already given by --lambda; a cell has a fixed lambda or an ESS target)"},
      {{"--set", "aux_weights/velocity="}, "--set aux_weights/velocity: empty list"},
      {{"--set", "aux_weights/velocity=2,x"}, "--set aux_weights/velocity: not a finite number (got 'x' in '2,x')"},
      {{"--set", "velocity"}, "--set: expected key=v1,v2,... (got 'velocity')"},
      {{"--set", "sampler/smoothing=0.5,1"}, "--set sampler/smoothing: /sampler/smoothing: must be in [0, 1) (got 1)"},
      {{"--set", "sampler/samples=8", "--samples", "16"},
       "--set sampler/samples: a second axis for sampler/samples (already given by --samples)"},
  };
  for (const auto& [flags, expected] : cases) {
    std::vector<std::string> args = {"tune", "--scenario", "s1_trees", "--seeds", "1", "--quiet", "--out", out.string()};
    args.insert(args.end(), flags.begin(), flags.end());
    const Outcome o = run(args);
    EXPECT_EQ(o.exit_code, 2) << flags[0];
    EXPECT_EQ(o.err, expected + "\n");
    EXPECT_FALSE(fs::exists(out)) << flags[0];
  }
  // An unknown key gets the reader's did-you-mean; an unknown axis flag is refused by the parser.
  const Outcome typo = run({"tune", "--scenario", "s1_trees", "--set", "sampler/smoothng=0.1", "--out", out.string()});
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_EQ(typo.err.rfind("--set sampler/smoothng: /sampler/smoothng: unknown key", 0), 0u) << typo.err;
  EXPECT_NE(typo.err.find("smoothing"), std::string::npos) << typo.err;
  EXPECT_EQ(std::count(typo.err.begin(), typo.err.end(), '\n'), 1);
  const Outcome axis = run({"tune", "--scenario", "s1_trees", "--temperature", "1", "--out", out.string()});
  EXPECT_EQ(axis.exit_code, 2);
  EXPECT_NE(axis.err.find("--temperature"), std::string::npos) << axis.err;
  EXPECT_EQ(std::count(axis.err.begin(), axis.err.end(), '\n'), 1);
  EXPECT_FALSE(fs::exists(out));
}

double mean_of(const nlohmann::json& cell, const char* metric) { return cell[metric]["mean"].get<double>(); }

// A grid over K, the ESS target and a cost weight: the base configuration is the reference cell
// (here inside the grid), every cell records its ESS target, and the paired differences are
// taken seed by seed against it.
TEST_F(CliValidate, TuneGridsOverEssTargetsAndConfigKeysAgainstTheReference) {
  const fs::path base = write("base.json", R"({"schema": "sightline.controller/1", "sampler": {"samples": 16, "horizon": 10}})");
  const fs::path tune = dir_ / "tune";
  const Outcome t = run({"tune", "--scenario", "s1_trees", "--config", base.string(), "--samples", "8,16",
                         "--ess-target", "0.1,0.3", "--set", "aux_weights/velocity=5,2", "--seeds", "2",
                         "--threads", "1", "--quiet", "--out", tune.string()});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  const nlohmann::json grid = nlohmann::json::parse(read_file(tune / "tune.json"));
  ASSERT_EQ(grid["cells"].size(), 8u);  // the reference is the grid's (16, 0.3, 5) cell, not run twice
  const nlohmann::json* reference = nullptr;
  std::set<std::string> hashes;
  for (const auto& c : grid["cells"]) {
    EXPECT_FALSE(c.contains("lambda"));
    EXPECT_EQ(c["values"].size(), 3u);
    EXPECT_EQ(c["sample_steps_per_control_step"], c["samples"].get<int>() * 10 * 3);  // main + 2 aux UAVs plan
    hashes.insert(c["config_hash"].get<std::string>());
    if (c["reference"].get<bool>()) {
      EXPECT_EQ(reference, nullptr) << "one reference cell";
      reference = &c;
    }
  }
  EXPECT_EQ(hashes.size(), 8u);
  ASSERT_NE(reference, nullptr);
  EXPECT_EQ((*reference)["config_hash"], grid["base_config_hash"]);
  EXPECT_EQ((*reference)["samples"], 16);
  EXPECT_EQ((*reference)["ess_target"], 0.3);
  EXPECT_EQ((*reference)["paired_difference"]["occluded_percent"]["ci95_high"], 0.0);
  for (const auto& c : grid["cells"])
    for (const char* m : {"path_length_m", "occluded_percent", "control_step_ms"}) {
      const nlohmann::json& d = c["paired_difference"][m];
      EXPECT_NEAR(d["mean"].get<double>(), mean_of(c, m) - mean_of(*reference, m), 1e-9) << m;
      EXPECT_EQ(d["n"], 2);
      EXPECT_LE(d["ci95_low"].get<double>(), d["ci95_high"].get<double>());
    }
}

// With fixed temperatures the default (adaptive) configuration is not in the grid: it runs as an
// added reference cell, and the fixed-temperature cells record lambda.
TEST_F(CliValidate, TuneAddsTheBaseConfigurationAsReference) {
  const fs::path base = write("base.json", R"({"schema": "sightline.controller/1", "sampler": {"samples": 16, "horizon": 10}})");
  const fs::path tune = dir_ / "tune";
  ASSERT_EQ(run({"tune", "--scenario", "s1_trees", "--config", base.string(), "--lambda", "0.5,2", "--seeds", "1",
                 "--threads", "1", "--quiet", "--out", tune.string()}).exit_code, 0);
  const nlohmann::json grid = nlohmann::json::parse(read_file(tune / "tune.json"));
  ASSERT_EQ(grid["cells"].size(), 3u);
  EXPECT_TRUE(grid["cells"][0]["reference"].get<bool>());
  EXPECT_EQ(grid["cells"][0]["ess_target"], 0.3);
  EXPECT_TRUE(grid["cells"][0]["values"].empty());
  for (int i : {1, 2}) {
    EXPECT_FALSE(grid["cells"][i]["reference"].get<bool>());
    EXPECT_FALSE(grid["cells"][i].contains("ess_target"));
  }
  EXPECT_EQ(grid["cells"][1]["lambda"], 0.5);
  EXPECT_EQ(grid["cells"][2]["lambda"], 2.0);
}

}  // namespace
}  // namespace sightline
