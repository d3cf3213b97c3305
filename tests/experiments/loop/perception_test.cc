// Sensed obstacles in the closed loop: perfect sensing is the paper's loop byte for byte, the
// noise does not depend on the thread count or the variant, the controller acts on its belief
// while the metrics judge the truth, and the outputs say what each aux UAV believed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/scenario.h"
#include "experiments/config/controller_config.h"
#include "experiments/loop/diagnostics.h"
#include "experiments/records/run_output.h"
#include "experiments/loop/simulation.h"
#include "tests/experiments/support.h"

namespace sightline {
namespace {

using nlohmann::json;

using test::shortened;

RunConfig with_perception(const json& section) {
  return apply_controller_config({{"perception", section}}, "test", test::small_config(256, 20), false);
}

TEST(SensedObstacles, PerfectSensingIsTheLoopWithoutPerception) {
  const Scenario s = shortened("s2_flying_obstacles", 80);
  const RunResult plain = simulate(s, parse_builtin_variant("full"), 3, 2, test::small_config(256, 20));
  EXPECT_TRUE(plain.beliefs.empty());
  // Keys that matter only for imperfect sensing change nothing while sensing is perfect.
  const RunResult perfect = simulate(
      s, parse_builtin_variant("full"), 3, 2,
      with_perception({{"range_m", nullptr}, {"inflation_sd", 3}, {"track_memory_s", 2}, {"shared", true}}));
  EXPECT_TRUE(perfect.beliefs.empty());
  EXPECT_EQ(trajectory_json(s, parse_builtin_variant("full"), 3, plain).dump(), trajectory_json(s, parse_builtin_variant("full"), 3, perfect).dump());
  EXPECT_FALSE(trajectory_json(s, parse_builtin_variant("full"), 3, plain)["uavs"][1].contains("believed_obstacles"));
  for (const AuxMetrics& a : plain.metrics.aux) {
    EXPECT_EQ(a.believed_clear_occluded_percent, 0.0);
    EXPECT_EQ(a.missed_obstacle_steps, 0);
  }
}

TEST(SensedObstacles, NoisySensingIsTheSameForOneAndTwoThreads) {
  const Scenario s = shortened("s2_flying_obstacles", 60);
  const RunConfig c = with_perception(
      {{"position_sd_m", 0.5}, {"position_sd_per_m", 0.05}, {"detection_probability", 0.8}, {"miss_burst_s", 0.5},
       {"radius_sd_m", 0.1}, {"track_memory_s", 0.3}, {"inflation_sd", 1}});
  const RunResult a = simulate(s, parse_builtin_variant("full"), 7, 1, c);
  const RunResult b = simulate(s, parse_builtin_variant("full"), 7, 2, c);
  ASSERT_FALSE(a.beliefs.empty());
  const json ja = trajectory_json(s, parse_builtin_variant("full"), 7, a);
  EXPECT_EQ(ja.dump(), trajectory_json(s, parse_builtin_variant("full"), 7, b).dump());
  ASSERT_TRUE(ja["uavs"][1].contains("believed_obstacles"));
  EXPECT_EQ(ja["uavs"][1]["believed_obstacles"].size(), static_cast<std::size_t>(s.steps + 1));
  EXPECT_EQ(metrics_json(s, parse_builtin_variant("full"), 7, a)["uavs"].dump(), metrics_json(s, parse_builtin_variant("full"), 7, b)["uavs"].dump());
}

// Common random numbers: every variant of a seed starts from the same states and so senses
// the same first belief; the noise is drawn from the seed alone.
TEST(SensedObstacles, VariantsOfOneSeedShareTheSensingNoise) {
  const Scenario s = shortened("s1_trees", 30);
  const RunConfig c = with_perception({{"position_sd_m", 0.5}, {"detection_probability", 0.8}});
  const RunResult full = simulate(s, parse_builtin_variant("full"), 4, 2, c);
  const RunResult no_los = simulate(s, parse_builtin_variant("no_los"), 4, 2, c);
  const RunResult other_seed = simulate(s, parse_builtin_variant("full"), 5, 2, c);
  for (std::size_t a = 0; a < full.beliefs.size(); ++a) {
    const Belief& x = full.beliefs[a][0];
    const Belief& y = no_los.beliefs[a][0];
    ASSERT_EQ(x.ids, y.ids);
    for (std::size_t t = 0; t < x.ids.size(); ++t) EXPECT_EQ(x.obstacles[t].center, y.obstacles[t].center);
    EXPECT_NE(x.obstacles.front().center, other_seed.beliefs[a][0].obstacles.front().center);
  }
}

// A range shorter than every obstacle's distance: the aux UAVs see nothing, believe every view
// clear, and the true-obstacle metrics show what that costs.
TEST(SensedObstacles, ARangeShorterThanEveryObstacleBlindsTheController) {
  const Scenario s = shortened("s1_trees", 250);
  const RunResult seeing = simulate(s, parse_builtin_variant("full"), 1, 2, test::small_config(256, 20));
  const RunResult blind = simulate(s, parse_builtin_variant("full"), 1, 2, with_perception({{"range_m", 0.01}}));
  const Trajectory& tr = blind.trajectory;
  double blind_occluded = 0, seeing_occluded = 0;
  for (std::size_t a = 0; a < blind.beliefs.size(); ++a) {
    int in_range = 0;
    for (int k = 0; k < tr.num_states(); ++k) {
      bool near = false;
      for (std::size_t o = 0; o < tr.obstacle_radius.size(); ++o)
        near |= (tr.p[a + 1][k] - tr.obstacle_centers[o][k]).norm() - tr.obstacle_radius[o] <= 0.01;
      if (!near) {
        EXPECT_TRUE(blind.beliefs[a][k].obstacles.empty()) << "aux " << a + 1 << " state " << k;
      }
      in_range += near;
    }
    const AuxMetrics& m = blind.metrics.aux[a];
    EXPECT_EQ(in_range, 0);
    EXPECT_EQ(m.missed_obstacle_steps, 0);  // nothing was in range to miss
    // Seeing nothing, it never believed its view blocked: every occluded state is a wrong belief.
    EXPECT_DOUBLE_EQ(m.believed_clear_occluded_percent, m.occluded_percent);
    blind_occluded += m.occluded_percent;
    seeing_occluded += seeing.metrics.aux[a].occluded_percent;
  }
  EXPECT_GT(blind_occluded, seeing_occluded + 5.0);
}

TEST(SensedObstacles, MissedObstaclesAreCountedAgainstTheTruth) {
  const Scenario s = shortened("s1_trees", 100);
  const RunResult r = simulate(s, parse_builtin_variant("full"), 2, 2, with_perception({{"detection_probability", 0.5}}));
  const Trajectory& tr = r.trajectory;
  for (std::size_t a = 0; a < r.beliefs.size(); ++a) {
    int missed = 0;
    for (int k = 0; k < tr.num_states(); ++k) missed += static_cast<int>(tr.obstacle_radius.size() - r.beliefs[a][k].ids.size());
    // Unlimited range: every obstacle is in range, so a missing one is a miss.
    EXPECT_EQ(r.metrics.aux[a].missed_obstacle_steps, missed);
    EXPECT_GT(missed, 0);
  }
}

// Task 1 gives one row per shape under noisy sensing as under perfect sensing: a wall 0.4 m from
// aux1's start is dozens of covering spheres, of which the believed ones keep their shape.
TEST(SensedObstacles, AShapeSeenThroughNoiseIsOneTask1Row) {
  nlohmann::json doc = test::builtin_doc("s1_trees");
  doc["steps"] = 30;
  doc["main"]["task_schedule"] = json::array({{{"step", 0}, {"task", "reachability"}}});
  doc["obstacles"] = json::array();
  doc["shapes"] = json::parse(R"([{"type": "box", "center": [8.7, 8.2, 6.7], "half_extents_m": [2, 0.2, 2]}])");
  const Scenario s = parse_scenario(doc.dump(), "wall");
  ASSERT_GT(s.shape_spheres.size(), 30u);
  const RunConfig perfect = test::small_config(256, 20);
  const RunConfig noisy = with_perception({{"position_sd_m", 0.05}});
  for (const RunConfig* c : {&perfect, &noisy}) {
    DiagnosticsCollector diagnostics(0, s.dt);
    const RunResult r = simulate(s, parse_builtin_variant("full"), 1, 2, *c, &diagnostics);
    EXPECT_EQ(r.beliefs.empty(), c != &noisy);
    // One row at most for the wall, the other two UAVs and the six walls of the world.
    std::size_t most = 0;
    std::istringstream lines(diagnostics.jsonl());
    for (std::string line; std::getline(lines, line);) {
      const json j = json::parse(line);
      if (j["uav"] == "aux1") most = std::max(most, j["thc"]["activation"]["collision"].size());
    }
    EXPECT_GE(most, 1u);  // the wall is within reach
    EXPECT_LE(most, 9u);
  }
}

TEST(SensedObstacles, ABurstTheScenarioStepCannotRealiseIsRefusedBeforeTheRun) {
  const Scenario s = shortened("s1_trees", 10);
  const RunConfig c = with_perception({{"detection_probability", 0.8}, {"miss_burst_s", 0.05}});
  EXPECT_THROW(check_flyable(c, s), InputError);
  EXPECT_THROW(simulate(s, parse_builtin_variant("full"), 1, 1, c), InputError);
}

}  // namespace
}  // namespace sightline
