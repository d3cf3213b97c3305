#include "experiments/cli/export_sqlite.h"

#include <sqlite3.h>

#include <filesystem>
#include <memory>
#include <set>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "experiments/records/run_output.h"
#include "experiments/config/study_file.h"
#include "experiments/records/run_record.h"
#include "experiments/sweep/sweep.h"
#include "experiments/analysis/tables.h"

namespace sightline::cli {
namespace {

using nlohmann::json;

// The schema, one statement per table. `metrics` has a row per (run, UAV or the whole run,
// metric); `comparisons` the tables' rows (kind "table": a variant's mean and interval) and the
// robustness rows (kind "robustness": treated against ablated, the paired effect).
constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS studies (name TEXT PRIMARY KEY, sources TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS runs (
  id INTEGER PRIMARY KEY, study TEXT NOT NULL, scenario TEXT NOT NULL, variant TEXT NOT NULL,
  seed INTEGER NOT NULL, instance_redraws INTEGER, config_hash TEXT, base_config_hash TEXT,
  scenario_hash TEXT, revision TEXT, wall_s REAL, UNIQUE (study, scenario, variant, seed));
CREATE TABLE IF NOT EXISTS metrics (
  run_id INTEGER NOT NULL REFERENCES runs (id), uav TEXT, role TEXT NOT NULL, metric TEXT NOT NULL,
  value REAL NOT NULL);
CREATE INDEX IF NOT EXISTS metrics_by_run ON metrics (run_id);
CREATE TABLE IF NOT EXISTS comparisons (
  study TEXT NOT NULL, kind TEXT NOT NULL, tbl TEXT NOT NULL, scenario TEXT NOT NULL, uav TEXT,
  metric TEXT NOT NULL, variant TEXT, treated TEXT, ablated TEXT, mean REAL, ci95_low REAL,
  ci95_high REAL, n INTEGER, paper REAL, effect_mean REAL, effect_ci95_low REAL,
  effect_ci95_high REAL, treated_lower_fraction REAL, tie_fraction REAL);
CREATE TABLE IF NOT EXISTS configs (
  study TEXT NOT NULL, hash TEXT NOT NULL, config TEXT NOT NULL, PRIMARY KEY (study, hash));
)sql";

struct DbCloser {
  void operator()(sqlite3* db) const { sqlite3_close(db); }
};
struct StatementFinalizer {
  void operator()(sqlite3_stmt* s) const { sqlite3_finalize(s); }
};

class Database {
 public:
  explicit Database(const std::filesystem::path& file) : file_(file.string()) {
    sqlite3* db = nullptr;
    const int rc = sqlite3_open_v2(file_.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
    db_.reset(db);
    if (rc != SQLITE_OK) {
      throw InputError(concat(file_, ": cannot open the database (", db ? sqlite3_errmsg(db) : "out of memory", ")"));
    }
  }
  void exec(const char* sql) {
    char* error = nullptr;
    if (sqlite3_exec(db_.get(), sql, nullptr, nullptr, &error) != SQLITE_OK) {
      const std::string what = error ? error : sqlite3_errmsg(db_.get());
      sqlite3_free(error);
      fail(what);
    }
  }
  /// Ends a transaction that failed; its own error would hide the first one, so it is ignored.
  void rollback() noexcept { sqlite3_exec(db_.get(), "ROLLBACK", nullptr, nullptr, nullptr); }
  [[noreturn]] void fail(const std::string& what) const {
    // A file that is not a database is the user's input; anything else failed mid-write.
    if (sqlite3_errcode(db_.get()) == SQLITE_NOTADB) throw InputError(concat(file_, ": not an SQLite database"));
    throw IoError(concat(file_, ": ", what));
  }

  class Statement {
   public:
    Statement(Database& db, const char* sql) : db_(db) {
      sqlite3_stmt* s = nullptr;
      if (sqlite3_prepare_v2(db.db_.get(), sql, -1, &s, nullptr) != SQLITE_OK) db.fail(sqlite3_errmsg(db.db_.get()));
      stmt_.reset(s);
    }
    Statement& bind(int i, const std::string& v) {
      check(sqlite3_bind_text(stmt_.get(), i, v.c_str(), -1, SQLITE_TRANSIENT));
      return *this;
    }
    Statement& bind(int i, double v) {
      check(sqlite3_bind_double(stmt_.get(), i, v));
      return *this;
    }
    Statement& bind(int i, long long v) {
      check(sqlite3_bind_int64(stmt_.get(), i, v));
      return *this;
    }
    Statement& bind_null(int i) {
      check(sqlite3_bind_null(stmt_.get(), i));
      return *this;
    }
    // A JSON value as what it holds: null, a string, or a number.
    Statement& bind_json(int i, const json& v) {
      if (v.is_null()) return bind_null(i);
      if (v.is_string()) return bind(i, v.get<std::string>());
      if (v.is_number_integer()) return bind(i, v.get<long long>());
      return bind(i, v.get<double>());
    }
    /// Runs it; true while it yields rows.
    bool step() {
      const int rc = sqlite3_step(stmt_.get());
      if (rc == SQLITE_ROW) return true;
      if (rc != SQLITE_DONE) db_.fail(sqlite3_errmsg(db_.db_.get()));
      sqlite3_reset(stmt_.get());
      sqlite3_clear_bindings(stmt_.get());
      return false;
    }
    std::string text(int column) const {
      const unsigned char* t = sqlite3_column_text(stmt_.get(), column);
      return t ? reinterpret_cast<const char*>(t) : "";
    }

   private:
    void check(int rc) {
      if (rc != SQLITE_OK) db_.fail(sqlite3_errmsg(db_.db_.get()));
    }
    Database& db_;
    std::unique_ptr<sqlite3_stmt, StatementFinalizer> stmt_;
  };

  long long last_id() const { return sqlite3_last_insert_rowid(db_.get()); }

 private:
  std::string file_;
  std::unique_ptr<sqlite3, DbCloser> db_;
};

// The metrics of one record: the whole run's, then each UAV's (the main UAV first).
struct MetricRow {
  std::optional<std::string> uav;
  std::string role;
  std::string metric;
  double value;
};
std::vector<MetricRow> metric_rows(const RunRecord& r) {
  std::vector<MetricRow> out;
  for (const std::string& metric : RunRecord::run_metrics()) out.push_back({std::nullopt, "run", metric, *r.metric("", metric)});
  for (std::size_t i = 0; i < r.uavs.size(); ++i) {
    const std::string name = uav_name(static_cast<int>(i));
    const std::string role = i == 0 ? "main" : "aux";
    for (const std::string& metric : RunRecord::uav_metrics())
      if (const auto x = r.metric(name, metric)) out.push_back({name, role, metric, *x});
  }
  return out;
}

void insert_comparisons(Database& db, const std::string& study, const Tables& tables) {
  Database::Statement table_row(db,
                                "INSERT INTO comparisons (study, kind, tbl, scenario, uav, metric, variant, mean, "
                                "ci95_low, ci95_high, n, paper) VALUES (?, 'table', ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  for (const auto& [name, rows] : tables.fixed)
    for (const json& row : rows) {
      table_row.bind(1, study);
      int i = 2;
      for (const char* key : {"table", "scenario", "uav", "metric", "variant", "mean", "ci95_low", "ci95_high", "n",
                              "paper"})
        table_row.bind_json(i++, row.at(key));
      table_row.step();
    }
  Database::Statement robust_row(
      db,
      "INSERT INTO comparisons (study, kind, tbl, scenario, uav, metric, treated, ablated, n, effect_mean, "
      "effect_ci95_low, effect_ci95_high, treated_lower_fraction, tie_fraction) "
      "VALUES (?, 'robustness', ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  for (const json& row : tables.robustness) {
    robust_row.bind(1, study);
    int i = 2;
    for (const char* key : {"table", "scenario", "uav", "metric", "treated", "ablated", "n", "effect_mean"})
      robust_row.bind_json(i++, row.at(key));
    const json& ci = row.at("effect_ci95");
    robust_row.bind_json(i++, ci.is_null() ? json(nullptr) : ci[0]);
    robust_row.bind_json(i++, ci.is_null() ? json(nullptr) : ci[1]);
    robust_row.bind_json(i++, row.at("treated_lower_fraction"));
    robust_row.bind_json(i++, row.at("tie_fraction"));
    robust_row.step();
  }
}

}  // namespace

std::string sqlite_tables_markdown() {
  // Each CREATE TABLE statement's name and the first word of each column definition.
  const std::string schema = kSchema;
  std::string out;
  for (std::size_t at = schema.find("CREATE TABLE"); at != std::string::npos; at = schema.find("CREATE TABLE", at + 1)) {
    const std::size_t open = schema.find('(', at), close = schema.find(");", at);
    std::string name = schema.substr(at, open - at);
    name = name.substr(name.find_last_of(' ', name.size() - 2) + 1);
    while (!name.empty() && name.back() == ' ') name.pop_back();
    std::string columns;
    std::istringstream defs(schema.substr(open + 1, close - open - 1));
    for (std::string def; std::getline(defs, def, ',');) {
      std::istringstream words(def);
      std::string word;
      words >> word;
      if (word == "UNIQUE" || word == "PRIMARY") break;  // the table's constraints come last
      if (word.empty()) continue;
      columns += (columns.empty() ? "`" : ", `") + word + "`";
    }
    out += (out.empty() ? "`" : "; `") + name + "` (" + columns + ")";
  }
  return out;
}

std::size_t export_sqlite(const ExportSpec& spec) {
  SIGHTLINE_CHECK(!spec.study.empty(), "--study: must not be empty");
  const std::vector<json> docs = collect_run_records(spec.dirs, spec.allow_mixed_revisions);
  SIGHTLINE_CHECK(!docs.empty(), "export: no run records found in the given directories");
  std::vector<RunRecord> records;
  for (const json& d : docs) records.push_back(RunRecord::from_json(d, "export"));
  const std::optional<Study> study = study_of_dirs(spec.dirs);
  const Tables tables = build_tables(records, study ? *study : load_study("paper"));
  json configs = json::object();
  for (const auto& dir : spec.dirs) configs.update(read_configs(dir));
  std::string sources;
  for (const auto& d : spec.dirs) {
    if (!sources.empty()) sources += '\n';
    sources += d.string();
  }

  Database db(spec.file);
  db.exec(kSchema);
  {
    Database::Statement others(db, "SELECT name FROM studies WHERE name <> ? ORDER BY name");
    others.bind(1, spec.study);
    if (others.step() && !spec.append) {
      throw InputError(concat(spec.file.string(), ": holds the study '", others.text(0), "'; --append files '",
                              spec.study, "' beside it"));
    }
  }
  // One transaction: a reader sees the old study or the new one, never a part.
  db.exec("BEGIN IMMEDIATE");
  try {
    for (const char* sql : {"DELETE FROM metrics WHERE run_id IN (SELECT id FROM runs WHERE study = ?)",
                            "DELETE FROM runs WHERE study = ?", "DELETE FROM comparisons WHERE study = ?",
                            "DELETE FROM configs WHERE study = ?",
                            "DELETE FROM studies WHERE name = ?"}) {
      Database::Statement s(db, sql);
      s.bind(1, spec.study);
      s.step();
    }
    Database::Statement study(db, "INSERT INTO studies (name, sources) VALUES (?, ?)");
    study.bind(1, spec.study).bind(2, sources);
    study.step();
    Database::Statement run(db,
                            "INSERT INTO runs (study, scenario, variant, seed, instance_redraws, config_hash, "
                            "base_config_hash, scenario_hash, revision, wall_s) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
    Database::Statement metric(db, "INSERT INTO metrics (run_id, uav, role, metric, value) VALUES (?, ?, ?, ?, ?)");
    for (const RunRecord& r : records) {
      run.bind(1, spec.study).bind(2, r.scenario).bind(3, r.variant);
      run.bind(4, static_cast<long long>(r.seed));
      if (r.instance_redraws) {
        run.bind(5, static_cast<long long>(*r.instance_redraws));
      } else {
        run.bind_null(5);
      }
      run.bind(6, r.config_hash).bind(7, r.base_config_hash).bind(8, r.scenario_hash).bind(9, r.git_revision);
      run.bind(10, r.wall_s);
      run.step();
      const long long id = db.last_id();
      for (const MetricRow& m : metric_rows(r)) {
        metric.bind(1, id);
        if (m.uav) {
          metric.bind(2, *m.uav);
        } else {
          metric.bind_null(2);
        }
        metric.bind(3, m.role).bind(4, m.metric).bind(5, m.value);
        metric.step();
      }
    }
    insert_comparisons(db, spec.study, tables);
    // Each configuration a run names, as its sweep recorded it (configs.json); a directory from
    // before sweeps wrote them has none to give.
    std::set<std::string> named;
    for (const RunRecord& r : records) named.insert({r.config_hash, r.base_config_hash});
    Database::Statement config(db, "INSERT INTO configs (study, hash, config) VALUES (?, ?, ?)");
    for (const auto& [hash, doc] : configs.items())
      if (named.count(hash)) {
        config.bind(1, spec.study).bind(2, hash).bind(3, doc.dump());
        config.step();
      }
    db.exec("COMMIT");
  } catch (...) {
    db.rollback();
    throw;
  }
  return records.size();
}

}  // namespace sightline::cli
