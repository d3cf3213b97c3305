// `sightline export DIR... --sqlite FILE`: a sweep's runs, their metrics per UAV and the tables'
// rows as an SQLite database (its tables after OMPL's benchmark database: runs, their metrics,
// the comparisons; not a file Planner Arena reads), for queries across runs (docs/experiments.md,
// "Results as a database").
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace sightline::cli {

struct ExportSpec {
  std::vector<std::filesystem::path> dirs;  ///< sweep directories (runs*.jsonl), as `merge` reads them
  std::filesystem::path file;               ///< the database, created when missing
  std::string study;                        ///< the name the rows are filed under
  bool append = false;                      ///< allow a file that already holds another study
  bool allow_mixed_revisions = false;
};

/// Writes the study's rows in one transaction: an existing study of the same name is replaced
/// (re-exporting gives the same rows), another study in the file is an InputError unless
/// `append`. Returns the number of runs written.
std::size_t export_sqlite(const ExportSpec& spec);

/// The database's tables with their columns, from its schema: "`runs` (`id`, ...); ...".
std::string sqlite_tables_markdown();

}  // namespace sightline::cli
