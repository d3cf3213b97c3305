// The three kinds of failure, each caught once at the command-line boundary, which prints the
// one-line message:
//   InputError     bad user input (a scenario, a flag, a configuration, an output path the user
//                  named that cannot be written): exit 2, before anything is written;
//   IoError        reading or writing fails mid-run (disk full, a file vanished): exit 1;
//   InvariantError a broken internal invariant, a bug: exit 1, with the condition, file and line.
#pragma once

#include <charconv>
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

/// Reading or writing failed after the run started. what() names the file.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// An internal invariant does not hold. what() is "<file>:<line>: invariant '<cond>' failed: ...".
class InvariantError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

/// Streams all arguments into one string: concat("K = ", 3) == "K = 3".
template <typename... Args>
std::string concat(const Args&... args) {
  std::ostringstream out;
  out.precision(17);
  (out << ... << args);
  return out.str();
}

/// The shortest decimal that reads back as `value` ("0.1", not concat's "0.10000000000000001").
inline std::string shortest(double value) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, value);
  return std::string(buf, r.ptr);
}

}  // namespace sightline

/// Throws sightline::InputError with the streamed message when cond (about user input) is false.
#define SIGHTLINE_CHECK(cond, ...)                                                 \
  do {                                                                             \
    if (!(cond)) throw ::sightline::InputError(::sightline::concat(__VA_ARGS__)); \
  } while (0)

/// Throws sightline::InvariantError naming the condition, file and line when cond (an internal
/// invariant, not user input) is false; the streamed arguments add the values involved.
#define SIGHTLINE_ASSERT(cond, ...)                                                                 \
  do {                                                                                              \
    if (!(cond))                                                                                    \
      throw ::sightline::InvariantError(                                                           \
          ::sightline::concat(__FILE__, ":", __LINE__, ": invariant '", #cond, "' failed: " __VA_OPT__(, ) __VA_ARGS__)); \
  } while (0)
