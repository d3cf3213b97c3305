#include "core/json_reader.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "core/scenario.h"  // kMaxJsonDepth

namespace sightline::jsonio {
namespace {

constexpr std::size_t kMaxShownChars = 80;


// Follows the parser's events to know the JSON pointer of the value being read, so that errors
// raised during parsing (duplicate keys, number overflow, nesting) can name it.
class PathTracker {
 public:
  explicit PathTracker(const std::string& source) : source_(source) {}

  bool on_event(json::parse_event_t event, const json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start:
        if (static_cast<int>(levels_.size()) >= kMaxJsonDepth) {
          throw InputError(concat(source_, ": ", pointer(), ": nesting deeper than ", kMaxJsonDepth,
                                  " levels"));
        }
        levels_.push_back({event == json::parse_event_t::array_start, 0, {}, {}});
        break;
      case json::parse_event_t::key: {
        Level& top = levels_.back();
        top.key = parsed.get<std::string>();
        if (std::find(top.seen.begin(), top.seen.end(), top.key) != top.seen.end()) {
          throw InputError(concat(source_, ": ", pointer(), ": duplicate key (got ", show(parsed), ")"));
        }
        top.seen.push_back(top.key);
        break;
      }
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        levels_.pop_back();
        element_done();
        break;
      case json::parse_event_t::value:
        element_done();
        break;
    }
    return true;
  }

  std::string pointer() const {
    std::string out;
    for (const Level& level : levels_) {
      out += "/";
      out += level.is_array ? std::to_string(level.index) : pointer_token(level.key);
    }
    return out.empty() ? "/" : one_line(out);
  }

 private:
  struct Level {
    bool is_array;
    std::size_t index;
    std::string key;
    std::vector<std::string> seen;  // objects here are small: a linear scan is enough
  };
  void element_done() {
    if (!levels_.empty() && levels_.back().is_array) ++levels_.back().index;
  }
  std::string source_;
  std::vector<Level> levels_;
};


}  // namespace

// Makes any text safe for a one-line message: control characters escaped, long text cut.
std::string one_line(const std::string& text) {
  std::string out;
  for (unsigned char c : text) {
    if (c < 0x20 || c == 0x7f) {
      static const char* hex = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    } else {
      out += static_cast<char>(c);
    }
  }
  if (out.size() > kMaxShownChars) out = out.substr(0, kMaxShownChars) + "...";
  return out;
}

std::string show_number(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  if (x == std::floor(x) && std::fabs(x) < 1e15) return std::to_string(static_cast<long long>(x));
  return json(x).dump();  // shortest round-trip form
}

std::string show(const json& v) {
  if (v.is_number_float()) return show_number(v.get<double>());
  return one_line(v.dump());
}

std::string show(const Vec3& p) {
  return concat("[", show_number(p.x()), ", ", show_number(p.y()), ", ", show_number(p.z()), "]");
}

// RFC 6901 escaping of one reference token.
std::string pointer_token(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}


std::string read_text_file(const std::string& path, std::uintmax_t max_bytes) {
  const std::string shown = one_line(path);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(concat(shown, ": cannot read file"));
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(concat(shown, ": cannot read file"));
  if (size > max_bytes) throw InputError(concat(shown, ": file larger than ", max_bytes, " bytes (got ", size, ")"));
  std::ifstream in(path, std::ios::binary);
  if (!in.is_open()) throw InputError(concat(shown, ": cannot read file"));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(concat(shown, ": cannot read file"));
  return text.str();
}

json parse_json(const std::string& text, const std::string& source) {
  PathTracker tracker(source);
  try {
    return json::parse(
        text, [&tracker](int, json::parse_event_t event, json& parsed) { return tracker.on_event(event, parsed); },
        /*allow_exceptions=*/true, /*ignore_comments=*/false);
  } catch (const json::parse_error& e) {
    // e.what() is "[json.exception.parse_error.N] parse error at line L, column C: <what>".
    std::string what = e.what();
    if (auto pos = what.find("]: "); pos != std::string::npos) what = what.substr(pos + 3);
    if (auto pos = what.find("] "); pos != std::string::npos) what = what.substr(pos + 2);
    if (what.rfind("parse error", 0) == 0) {
      if (auto pos = what.find(": "); pos != std::string::npos) what = what.substr(pos + 2);
    }
    const std::size_t end = std::min<std::size_t>(e.byte == 0 ? 0 : e.byte - 1, text.size());
    const long line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(end), '\n');
    std::string msg = what;
    for (char& c : msg) {
      if (static_cast<unsigned char>(c) < 0x20) c = ' ';
    }
    throw InputError(concat(source, ": invalid JSON: ", msg, " (line ", line, ")"));
  } catch (const json::out_of_range& e) {
    // The only out_of_range the parser raises: a number beyond double range, such as 1e999;
    // e.what() ends with "number overflow parsing '<token>'".
    const std::string what = e.what();
    const auto open = what.find('\'');
    const auto close = what.rfind('\'');
    const std::string token =
        open != std::string::npos && close > open ? what.substr(open + 1, close - open - 1) : "?";
    throw InputError(concat(source, ": ", tracker.pointer(),
                            ": number outside the finite double range (got ", one_line(token), ")"));
  }
}

}  // namespace sightline::jsonio
