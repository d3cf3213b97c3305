// `sightline outputs`: every file the commands write, its writer, schema and keys, as the
// Markdown table of docs/usage.md ("Outputs"). The keys of run, metrics, diagnostics and record
// files come from a two-step example run with every optional part, so the table is the code's.
#pragma once

#include <string>

namespace sightline::cli {

std::string outputs_markdown();

}  // namespace sightline::cli
