// The data installed next to the libraries is looked for above the binary that holds this code
// (the installed CLI, the Python module, or any program built in the tree). That survives moving
// an installed prefix, and needs no path into the source tree.
#include "core/data_dir.h"

#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include "core/scenario.h"

#ifndef SIGHTLINE_SCENARIO_SUBDIR
#define SIGHTLINE_SCENARIO_SUBDIR "share/sightline/scenarios"
#endif
#ifndef SIGHTLINE_INSTALLED_SCENARIO_DIR
#define SIGHTLINE_INSTALLED_SCENARIO_DIR "/usr/local/share/sightline/scenarios"
#endif

namespace sightline {
namespace {

namespace fs = std::filesystem;

// The executable or shared object mapped at `address`, as an absolute path (from
// /proc/self/maps: unlike argv[0] or the loader's name it does not depend on the working
// directory). Empty when it cannot be told.
fs::path binary_holding(const void* address) {
  const auto target = reinterpret_cast<std::uintptr_t>(address);
  std::ifstream maps("/proc/self/maps");
  std::string line;
  while (std::getline(maps, line)) {
    std::uintptr_t low = 0, high = 0;
    if (std::sscanf(line.c_str(), "%" SCNxPTR "-%" SCNxPTR, &low, &high) != 2) continue;
    if (target < low || target >= high) continue;
    const auto slash = line.find('/');
    return slash == std::string::npos ? fs::path() : fs::path(line.substr(slash));
  }
  return {};
}

}  // namespace

std::string data_dir_above_binary(const std::string& subdir) {
  const fs::path binary = binary_holding(reinterpret_cast<const void*>(&data_dir_above_binary));
  std::error_code ec;
  for (fs::path dir = binary.parent_path(); !dir.empty(); dir = dir.parent_path()) {
    const fs::path candidate = dir / subdir;
    if (fs::is_directory(candidate, ec)) return candidate.string();
    if (dir == dir.root_path()) break;
  }
  return {};
}

std::string builtin_scenario_dir() {
  if (const char* dir = std::getenv("SIGHTLINE_SCENARIO_DIR"); dir != nullptr && *dir != '\0') return dir;
  const std::string found = data_dir_above_binary(SIGHTLINE_SCENARIO_SUBDIR);
  return found.empty() ? SIGHTLINE_INSTALLED_SCENARIO_DIR : found;
}

}  // namespace sightline
