// What several experiment tests share: reading a file whole, a fresh temporary folder, and a
// sampler small enough for closed-loop runs in milliseconds.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

#include "experiments/simulation.h"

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

/// The default configuration with K samples and an H-step horizon.
inline ControllerConfig small_config(int samples, int horizon) {
  ControllerConfig c;
  c.pic.samples = samples;
  c.pic.horizon = horizon;
  return c;
}

}  // namespace sightline::test
