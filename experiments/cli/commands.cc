#include "experiments/cli/commands.h"

#include <functional>
#include <iostream>
#include <map>
#include <string>

#include "core/error.h"
#include "core/scenario.h"

namespace sightline::cli {
namespace {

struct Options {
  std::string scenario;
  bool names_only = false;
};
Options opts;
std::map<CLI::App*, std::function<int()>> handlers;

int cmd_scenarios() {
  for (const auto& name : builtin_scenario_names()) {
    if (opts.names_only) {
      std::cout << name << "\n";
      continue;
    }
    const Scenario s = load_scenario(name);
    std::cout << name << ": " << s.description << "\n";
  }
  return 0;
}

int cmd_validate() {
  const Scenario s = load_scenario(opts.scenario);
  std::cout << s.name << ": ok (" << s.steps << " steps of " << s.dt << " s, " << s.aux.size()
            << " aux UAVs, " << s.obstacles.size() << " obstacles, " << s.main.waypoints.size()
            << " main waypoints, fov " << s.fov_deg << " deg, alpha " << s.viewpoint_distance_m
            << " m)\n";
  return 0;
}

}  // namespace

void register_commands(CLI::App& app) {
  auto* scenarios = app.add_subcommand("scenarios", "List the built-in scenarios");
  scenarios->add_flag("--names", opts.names_only, "Print names only, one per line");
  handlers[scenarios] = cmd_scenarios;

  auto* validate = app.add_subcommand("validate", "Check a scenario file and print a summary");
  validate->add_option("--scenario", opts.scenario, "Built-in name or path to a JSON file")->required();
  handlers[validate] = cmd_validate;
}

int run_selected(CLI::App& app) {
  for (auto* sub : app.get_subcommands()) {
    auto it = handlers.find(sub);
    if (it != handlers.end()) return it->second();
  }
  return 2;
}

}  // namespace sightline::cli
