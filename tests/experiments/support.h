// What several experiment tests share: reading a file whole, a fresh temporary folder, built-in
// scenarios to edit or shorten, and a sampler small enough for closed-loop runs in milliseconds.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <functional>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/scenario.h"
#include "experiments/loop/simulation.h"

namespace sightline::test {

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// An empty folder of its own under the temporary directory, named by `name` and the process.
inline std::filesystem::path fresh_dir(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("sightline_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// A built-in scenario's JSON document, to be edited by a test.
inline nlohmann::json builtin_doc(const std::string& name) {
  return nlohmann::json::parse(read_file(std::filesystem::path(builtin_scenario_dir()) / (name + ".json")));
}

/// A built-in scenario cut to `steps` (its task switches past the end moved to it).
inline Scenario shortened(const std::string& name, int steps) {
  nlohmann::json doc = builtin_doc(name);
  doc["steps"] = steps;
  for (auto& sw : doc["main"]["task_schedule"])
    if (sw["step"].get<int>() > steps) sw["step"] = steps;
  return parse_scenario(doc.dump(), name + " (shortened)");
}

/// The default configuration with K samples and an H-step horizon.
inline RunConfig small_config(int samples, int horizon) {
  RunConfig c;
  c.pic.samples = samples;
  c.pic.horizon = horizon;
  return c;
}

/// Runs the built `sightline` with `args` (and VAR=value words in `env`); returns its exit code,
/// and its stderr in *err.
inline int run_cli(const std::string& args, std::string* err = nullptr, const std::string& env = "") {
  const std::filesystem::path log =
      std::filesystem::temp_directory_path() / ("sightline_cli_" + std::to_string(::getpid()) + ".txt");
  const std::string cmd =
      "env " + env + " " + std::string(SIGHTLINE_BIN_DIR) + "/sightline " + args + " >/dev/null 2>" + log.string();
  const int status = std::system(cmd.c_str());
  if (err != nullptr) *err = read_file(log);
  std::filesystem::remove(log);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// `load()` throws one InputError line that starts with "<prefix>: " and holds `shown`.
inline void expect_input_error(const std::function<void()>& load, const std::string& prefix, const std::string& shown,
                               const std::string& name) {
  try {
    load();
    ADD_FAILURE() << name << ": accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_EQ(what.rfind(prefix + ": ", 0), 0u) << what;
    EXPECT_NE(what.find(shown), std::string::npos) << what;
  }
}

}  // namespace sightline::test
