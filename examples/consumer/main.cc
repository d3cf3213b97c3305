// Uses the installed sightline package: one PIC iteration on the benchmark problem, then a short
// closed loop on a built-in scenario.
#include <exception>
#include <iostream>
#include <string>

#include "core/error.h"
#include "core/metrics.h"
#include "core/scenario.h"
#include "experiments/loop/simulation.h"
#include "pic/benchmark_problem.h"
#include "pic/sampler.h"

int main() {
  using namespace sightline;
  try {
    auto sampler = pic::make_fast_sampler(pic::benchmark_config(1024, 40), 2);
    const pic::IterationStats stats = sampler->iterate(pic::benchmark_problem(), pic::NoiseKey{1, 0, 0});
    std::cout << "pic: K 1024, H 40: min cost " << stats.min_cost << ", ESS " << stats.effective_sample_size
              << ", first control " << sampler->first_control().transpose() << "\n";

    const Scenario scenario = load_scenario(std::string(CONSUMER_SCENARIO_DIR) + "/s1_trees.json");
    RunConfig config;
    config.pic.samples = 256;
    ClosedLoop loop(scenario, parse_builtin_variant("full"), 1, 2, config);
    constexpr int kSteps = 20;
    for (int k = 0; k < kSteps; ++k) loop.step();
    const Trajectory& tr = loop.trajectory();
    const RunMetrics m = compute_metrics(tr, scenario.fov_half_angle_rad(), scenario.viewpoint_distance_m,
                                         config.uav_radius_m);
    std::cout << "closed loop: " << scenario.name << ", " << loop.current_step() << " steps: main at "
              << tr.p[0].back().transpose() << ", aux1 at " << tr.p[1].back().transpose() << ", occluded "
              << m.occluded_percent << "%, collisions " << m.collisions << "\n";
    return 0;
  } catch (const InputError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "consumer: " << e.what() << "\n";
    return 1;
  }
}
