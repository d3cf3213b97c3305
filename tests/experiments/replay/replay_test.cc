// `sightline replay`'s reading of run directories: what it encodes, and the one-line errors on
// bad files (the browser side is tests/viewer).
#include "experiments/replay/replay.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "core/scenario.h"
#include "experiments/loop/diagnostics.h"
#include "experiments/records/run_output.h"
#include "experiments/loop/simulation.h"

namespace sightline {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

void write(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A short s1 run with diagnostics written to a fresh directory.
class Replay : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("sightline-replay-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "run");
    Scenario s = load_scenario("s1_trees");
    s.steps = 12;
    RunConfig c;
    c.pic.samples = 64;
    c.pic.horizon = 10;
    DiagnosticsCollector d(2, s.dt);
    const RunResult r = simulate(s, parse_builtin_variant("no_los"), 1, 1, c, &d);
    trajectory_ = trajectory_json(s, parse_builtin_variant("no_los"), 1, r);
    write(run() / "trajectory.json", trajectory_.dump());
    write(run() / "diagnostics.jsonl", d.jsonl());
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path run() const { return dir_ / "run"; }

  // The InputError replay_run_data throws, or "" if none.
  std::string error_of() const {
    try {
      replay_run_data(run());
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }

  fs::path dir_;
  json trajectory_;
};

TEST_F(Replay, EncodesTheRunAndItsDiagnostics) {
  const json data = replay_run_data(run());
  EXPECT_EQ(data["states"], 13);
  EXPECT_EQ(data["label"], "s1_trees no_los seed 1");
  EXPECT_EQ(data["world"]["source"], "scenario");
  ASSERT_EQ(data["uavs"].size(), 3u);
  // 13 states x 3 floats x 4 bytes = 156 bytes: 208 base64 digits.
  EXPECT_EQ(data["uavs"][1]["p"].get<std::string>().size(), 208u);
  const json& diag = data["diagnostics"];
  ASSERT_TRUE(diag.is_object());
  EXPECT_EQ(diag["steps"], 12);
  EXPECT_EQ(diag["uavs"][1]["rollouts"], 2);
  EXPECT_EQ(diag["uavs"][1]["rollout_points"], 11);
}

TEST_F(Replay, WithoutDiagnosticsThePageHasNone) {
  fs::remove(run() / "diagnostics.jsonl");
  EXPECT_TRUE(replay_run_data(run())["diagnostics"].is_null());
}

TEST_F(Replay, BadTrajectoryNamesTheFileAndTheField) {
  const std::string file = (run() / "trajectory.json").string();
  fs::remove(run() / "trajectory.json");
  EXPECT_EQ(error_of(), file + ": cannot read file");

  json j = trajectory_;
  j["schema"] = "sightline.trajectory/2";
  write(file, j.dump());
  EXPECT_NE(error_of().find(file + ": /schema: must be sightline.trajectory/1"), std::string::npos)
      << error_of();

  write(file, trajectory_.dump().substr(0, 900));
  EXPECT_NE(error_of().find(file + ": invalid JSON"), std::string::npos) << error_of();

  j = trajectory_;
  j["uavs"][2]["p"].erase(3);
  write(file, j.dump());
  EXPECT_NE(error_of().find(file + ": /uavs/2/p: must have 13 entries"), std::string::npos)
      << error_of();

  j = trajectory_;
  j["obstacles"][0]["c"][4][1] = "x";
  write(file, j.dump());
  EXPECT_NE(error_of().find(file + ": /obstacles/0/c/4/1: expected a number"),
            std::string::npos)
      << error_of();
}

TEST_F(Replay, BadDiagnosticsNameTheFileAndTheLine) {
  const fs::path file = run() / "diagnostics.jsonl";
  const std::string lines = read(file);
  write(file, lines.substr(0, lines.size() / 2));  // cut inside a line
  EXPECT_NE(error_of().find(file.string() + ":" + std::to_string(std::count(lines.begin(), lines.begin() + lines.size() / 2, '\n') + 1) +
                            ": invalid JSON"),
            std::string::npos)
      << error_of();  // the file and the line, as runs.jsonl's errors name them

  write(file, lines.substr(0, lines.rfind('\n', lines.size() - 2) + 1));  // the last line dropped
  EXPECT_NE(error_of().find(file.string() + ": /: no line for step 11 of aux2"), std::string::npos)
      << error_of();

  write(file, lines + lines.substr(0, lines.find('\n') + 1));  // the first line again
  EXPECT_NE(error_of().find(file.string() + ":37: /: a second line for step 0 of main"),
            std::string::npos)
      << error_of();
}

TEST_F(Replay, PageInlinesDataAndScriptWithoutEndingTheDataEarly) {
  json j = trajectory_;
  j["scenario"] = "name</script><b>";
  write(run() / "trajectory.json", j.dump());
  const std::string html = replay_html(json::array({replay_run_data(run())}), "var bundle = 1;");
  std::size_t closes = 0;
  for (std::size_t at = html.find("</script>"); at != std::string::npos;
       at = html.find("</script>", at + 1))
    ++closes;
  EXPECT_EQ(closes, 2u);  // the data element's and the bundle's
  EXPECT_NE(html.find("var bundle = 1;"), std::string::npos);
  EXPECT_NE(html.find("default-src 'none'"), std::string::npos);
}

}  // namespace
}  // namespace sightline
