#include "experiments/records/record_check.h"

#include "core/error.h"
#include "core/json_reader.h"

namespace sightline {

void RecordCheck::expect_revision(const std::string& revision, const std::string& source) {
  revision_[""] = {revision, source};
}
void RecordCheck::expect_base_config(const std::string& hash, const std::string& source) {
  base_config_[""] = {hash, source};
}
void RecordCheck::expect_config(const std::string& variant, const std::string& hash, const std::string& source) {
  config_[variant] = {hash, source};
}
void RecordCheck::expect_scenario(const std::string& scenario, const std::string& hash, const std::string& source) {
  scenario_[scenario] = {hash, source};
}

void RecordCheck::expect_study(const std::string& hash, const std::string& source) { study_[""] = {hash, source}; }

void RecordCheck::check_field(const nlohmann::json& record, const char* field, std::map<std::string, Seen>& seen,
                              const std::string& group, const std::string& where, const std::string& what,
                              const char* hint) {
  const auto it = record.find(field);
  if (it == record.end() || !it->is_string())
    throw InputError(concat(where, ": ", field, ": missing (a record written before runs carried their ",
                            what, "; rerun it into a new --out)"));
  const std::string value = it->get<std::string>();
  const auto [at, fresh] = seen.emplace(group, Seen{value, where});
  if (fresh || at->second.value == value) return;
  throw InputError(concat(where, ": ", field, ": differs from ", at->second.source, " (got '",
                          jsonio::one_line(value), "', expected '", at->second.value, "'): runs of another ", what,
                          " are never mixed", hint));
}

void RecordCheck::check(const nlohmann::json& record, const std::string& file, std::size_t line) {
  const std::string where = concat(file, ":", line);
  const std::string variant = record.value("variant", "");
  const std::string scenario = record.value("scenario", "");
  check_field(record, "base_config_hash", base_config_, "", where, "controller configuration", "");
  check_field(record, "config_hash", config_, variant, where, "controller configuration", "");
  check_field(record, "scenario_hash", scenario_, scenario, where, "scenario content", "");
  // A run of no study file has no study_hash: it is never mixed with a study's runs either.
  const std::string study = record.value("study_hash", "");
  const auto [at, fresh] = study_.emplace("", Seen{study, where});
  if (!fresh && at->second.value != study)
    throw InputError(concat(where, ": study_hash: differs from ", at->second.source, " (got '", jsonio::one_line(study),
                            "', expected '", at->second.value, "'): runs of another study are never mixed"));
  if (allow_mixed_revisions_) {
    const auto it = record.find("git_revision");
    if (it != record.end() && it->is_string()) revisions_.insert(it->get<std::string>());
    return;
  }
  check_field(record, "git_revision", revision_, "", where, "revision",
              " (unless --allow-mixed-revisions)");
  revisions_.insert(record.at("git_revision").get<std::string>());
}

}  // namespace sightline
