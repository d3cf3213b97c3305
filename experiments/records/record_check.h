// Never mixed (docs/reproducibility.md, "Never mixed"): the runs of one runs file or one merge
// share their controller configuration, scenario content and build revision. Records are fed in
// file order; the first one that differs from what came before (or from what the sweep expects)
// is an InputError naming its file, line and the hash that differs.
#pragma once

#include <map>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

namespace sightline {

class RecordCheck {
 public:
  /// `allow_mixed_revisions`: records of other revisions are accepted (the flag
  /// `--allow-mixed-revisions`); the configuration and scenario hashes must still agree.
  explicit RecordCheck(bool allow_mixed_revisions) : allow_mixed_revisions_(allow_mixed_revisions) {}

  /// What every record must carry, as `source` names it (e.g. "this sweep").
  void expect_revision(const std::string& revision, const std::string& source);
  void expect_base_config(const std::string& hash, const std::string& source);
  void expect_config(const std::string& variant, const std::string& hash, const std::string& source);
  void expect_scenario(const std::string& scenario, const std::string& hash, const std::string& source);
  /// The study's hash ("" for runs of no study file: a record without study_hash).
  void expect_study(const std::string& hash, const std::string& source);

  /// Checks one record, read from `file` at `line`; its values become the expectation for what
  /// follows where none was set.
  void check(const nlohmann::json& record, const std::string& file, std::size_t line);

  /// Every revision seen, sorted.
  const std::set<std::string>& revisions() const { return revisions_; }

 private:
  struct Seen {
    std::string value;
    std::string source;
  };
  void check_field(const nlohmann::json& record, const char* field, std::map<std::string, Seen>& seen,
                   const std::string& group, const std::string& where, const std::string& what, const char* hint);

  bool allow_mixed_revisions_;
  std::map<std::string, Seen> revision_, base_config_, config_, scenario_, study_;
  std::set<std::string> revisions_;
};

}  // namespace sightline
