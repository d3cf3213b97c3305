// Subcommands of the sightline binary.
#pragma once

#include <CLI/CLI.hpp>

namespace sightline::cli {

/// Adds every subcommand and its options to `app`.
void register_commands(CLI::App& app);

/// Runs the subcommand that was parsed; returns the exit code.
int run_selected(CLI::App& app);

}  // namespace sightline::cli
