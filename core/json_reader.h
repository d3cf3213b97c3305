// Reading user JSON files (scenarios, controller configurations, run records): a parser that
// knows the JSON pointer of the value it reads, and typed access whose every failure is one
// line naming the source, the pointer and the value, with a did-you-mean for unknown keys.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/types.h"

namespace sightline::jsonio {

using json = nlohmann::json;

/// Any text made safe for a one-line message: control characters escaped, long text cut.
std::string one_line(const std::string& text);
/// A number as a message shows it: integers without a fraction, nan and inf by name.
std::string show_number(double x);
std::string show(const json& v);
std::string show(const Vec3& p);
/// RFC 6901 escaping of one reference token.
std::string pointer_token(const std::string& key);
std::size_t edit_distance(const std::string& a, const std::string& b);

/// The text of the file at `path`, at most `max_bytes` long. A missing or unreadable file is an
/// InputError "<path>: cannot read file", a longer one "<path>: file larger than N bytes (got M)":
/// every file a user gives (scenarios, studies, configurations, runs to replay) is read by it.
std::string read_text_file(const std::string& path, std::uintmax_t max_bytes);

/// Parses `text`; syntax errors, duplicate keys, too deep nesting and numbers beyond the
/// double range are InputErrors naming `source` (and the JSON pointer where known).
json parse_json(const std::string& text, const std::string& source);

// Typed access to the parsed document; every failure names the source, the path and the value.
class Reader {
 public:
  /// `prefix` is where the document read sits in a larger one ("/variants/5/config"): every
  /// path a failure names starts with it.
  /// `max_magnitude` bounds every number read (a scenario's kMaxScenarioMagnitude).
  explicit Reader(std::string source, std::string prefix = "",
                  double max_magnitude = std::numeric_limits<double>::infinity())
      : source_(std::move(source)), prefix_(std::move(prefix)), max_magnitude_(max_magnitude) {}

  [[noreturn]] void fail(const std::string& path, const std::string& problem) const {
    const std::string full = prefix_ + path;
    throw InputError(concat(source_, ": ", full.empty() ? "/" : one_line(full), ": ", problem));
  }
  [[noreturn]] void fail(const std::string& path, const std::string& problem, const json& got) const {
    fail(path, concat(problem, " (got ", show(got), ")"));
  }

  // Rejects keys not in `known`, suggesting the closest known one.
  void object(const json& v, const std::string& path, std::initializer_list<const char*> known) const {
    object(v, path, std::vector<std::string>(known.begin(), known.end()));
  }
  void object(const json& v, const std::string& path, const std::vector<std::string>& known) const {
    if (!v.is_object()) fail(path, "expected an object", v);
    for (const auto& [key, value] : v.items()) {
      const std::string* best = nullptr;
      std::size_t best_d = 0;
      bool found = false;
      for (const std::string& k : known) {
        if (key == k) found = true;
        const std::size_t d = edit_distance(key, k);
        if (best == nullptr || d < best_d) best = &k, best_d = d;
      }
      if (found) continue;
      const std::string where = path + "/" + pointer_token(key);
      const std::string shown = one_line(key);
      // Close enough to be a typo: up to half the longer name (at least 2) edits away.
      if (best != nullptr && best_d <= std::max<std::size_t>(2, std::max(key.size(), best->size()) / 2)) {
        fail(where, concat("unknown key '", shown, "' (did you mean '", *best, "'?)"));
      }
      std::string list;
      for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
      fail(where, concat("unknown key '", shown, "' (known keys: ", list, ")"));
    }
  }

  double number(const json& v, const std::string& path) const {
    if (!v.is_number()) fail(path, "expected a number", v);
    const double x = v.get<double>();
    if (!std::isfinite(x)) fail(path, "must be a finite number", v);
    if (std::abs(x) > max_magnitude_) fail(path, concat("must be within +-", show_number(max_magnitude_)), v);
    return x;
  }
  double positive(const json& v, const std::string& path) const {
    const double x = number(v, path);
    if (!(x > 0)) fail(path, "must be > 0", v);
    return x;
  }
  double non_negative(const json& v, const std::string& path) const {
    const double x = number(v, path);
    if (!(x >= 0)) fail(path, "must be >= 0", v);
    return x;
  }
  // An integer in [lo, hi]; 4e2 counts as an integer, 1.5 does not.
  int integer(const json& v, const std::string& path, long long lo, long long hi) const {
    const double x = number(v, path);
    if (x != std::floor(x)) fail(path, "must be an integer", v);
    if (x < static_cast<double>(lo) || x > static_cast<double>(hi)) {
      fail(path, concat("must be in [", lo, ", ", hi, "]"), v);
    }
    return static_cast<int>(x);
  }
  std::string string(const json& v, const std::string& path) const {
    if (!v.is_string()) fail(path, "expected a string", v);
    return v.get<std::string>();
  }
  Vec3 vec3(const json& v, const std::string& path) const {
    if (!v.is_array()) fail(path, "expected an array of 3 numbers", v);
    if (v.size() != 3) fail(path, concat("expected 3 numbers, not ", v.size()), v);
    Vec3 out;
    for (int i = 0; i < 3; ++i) out[i] = number(v[i], concat(path, "/", i));
    return out;
  }
  // A non-empty array of at most `cap` elements.
  const json& array(const json& v, const std::string& path, std::size_t cap) const {
    if (!v.is_array()) fail(path, "expected an array", v);
    if (v.empty()) fail(path, "must not be empty", v);
    if (v.size() > cap) fail(path, concat("more than ", cap, " entries (got ", v.size(), ")"));
    return v;
  }

  const json* find(const json& obj, const char* key) const {
    auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
  }
  const json& require(const json& obj, const std::string& path, const char* key) const {
    const json* v = find(obj, key);
    if (v == nullptr) fail(path, concat("missing required key '", key, "'"));
    return *v;
  }

 private:
  std::string source_;
  std::string prefix_;
  double max_magnitude_;
};

inline void read_if(const Reader& r, const json& obj, const std::string& path, const char* key, double& out,
             double (Reader::*read)(const json&, const std::string&) const) {
  if (const json* v = r.find(obj, key)) out = (r.*read)(*v, path + "/" + key);
}
}  // namespace sightline::jsonio
