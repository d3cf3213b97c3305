// What several experiment tests share: reading a file whole, and a sampler small enough for
// closed-loop runs in milliseconds.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "experiments/simulation.h"

namespace sightline::test {

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The default configuration with K samples and an H-step horizon.
inline ControllerConfig small_config(int samples, int horizon) {
  ControllerConfig c;
  c.pic.samples = samples;
  c.pic.horizon = horizon;
  return c;
}

}  // namespace sightline::test
