// What several experiment tests share: reading a file whole, a fresh temporary folder, built-in
// scenarios to edit or shorten, and a sampler small enough for closed-loop runs in milliseconds.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

#include <nlohmann/json.hpp>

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
inline ControllerConfig small_config(int samples, int horizon) {
  ControllerConfig c;
  c.pic.samples = samples;
  c.pic.horizon = horizon;
  return c;
}

}  // namespace sightline::test
