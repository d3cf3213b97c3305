// sightline: the command line. Every subcommand maps bad input to one stderr line and exit 2,
// an I/O failure mid-run or a broken invariant to one line and exit 1 (core/error.h).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <iostream>

#include "core/error.h"
#include "experiments/cli/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"sightline: multi-UAV best-viewpoint coordination (THC + PIC) benchmarking harness"};
  app.require_subcommand(1);
  sightline::cli::register_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ValidationError& e) {
    std::cerr << e.what() << "\n";  // "--flag: what is wrong (got value)", as InputError says it
    return 2;
  } catch (const CLI::ParseError& e) {
    std::cerr << "sightline: " << e.what() << "\n";
    return 2;
  }
  try {
    return sightline::cli::run_selected(app);
  } catch (const sightline::InputError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  } catch (const sightline::IoError& e) {
    std::cerr << "sightline: I/O error: " << e.what() << "\n";
    return 1;
  } catch (const sightline::InvariantError& e) {
    std::cerr << "sightline: internal error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "sightline: error: " << e.what() << "\n";
    return 1;
  }
}
