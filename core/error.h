// Errors for bad input and configuration. Thrown where the bad value is found, caught once at
// the command-line boundary, which prints the one-line message and exits 2.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace sightline {

/// Bad user input (scenario file, flag, configuration). what() is the whole one-line message:
/// "<file>: <json path or field>: <what is wrong> (got <value>)".
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Streams all arguments into one string: concat("K = ", 3) == "K = 3".
template <typename... Args>
std::string concat(const Args&... args) {
  std::ostringstream out;
  out.precision(17);
  (out << ... << args);
  return out.str();
}

}  // namespace sightline

/// Throws sightline::InputError with the streamed message when cond is false.
#define SIGHTLINE_CHECK(cond, ...)                                 \
  do {                                                             \
    if (!(cond)) throw ::sightline::InputError(::sightline::concat(__VA_ARGS__)); \
  } while (0)
