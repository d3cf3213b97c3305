// Where the files installed beside the libraries are: the built-in scenarios and the replay
// viewer's bundle (<prefix>/share/sightline/...; the build tree has the same layout).
#pragma once

#include <string>

namespace sightline {

/// The nearest folder `subdir` (a path relative to a prefix, e.g. "share/sightline/scenarios")
/// above the executable or shared object that holds this library: an installed prefix, moved or
/// not, or the build tree. Empty when there is none.
std::string data_dir_above_binary(const std::string& subdir);

}  // namespace sightline
