// The closed loop: reproducible for any thread count, more than two aux UAVs, sane runs.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/scenario.h"
#include "experiments/records/run_output.h"
#include "experiments/loop/simulation.h"
#include "tests/experiments/support.h"

namespace sightline {
namespace {

using nlohmann::json;

using test::builtin_doc;
using test::shortened;

RunConfig small_config() { return test::small_config(256, 20); }

TEST(ClosedLoop, SameSeedGivesByteIdenticalTrajectoryForOneAndTwoThreads) {
  const Scenario s = shortened("s2_flying_obstacles", 60);
  for (const VariantSpec& v : {parse_builtin_variant("full"), parse_builtin_variant("pid")}) {
    const RunResult a = simulate(s, v, 7, 1, small_config());
    const RunResult b = simulate(s, v, 7, 2, small_config());
    EXPECT_EQ(trajectory_json(s, v, 7, a).dump(), trajectory_json(s, v, 7, b).dump()) << v.name;
  }
}

TEST(ClosedLoop, DifferentSeedsDiffer) {
  const Scenario s = shortened("s1_trees", 40);
  const RunResult a = simulate(s, parse_builtin_variant("full"), 1, 2, small_config());
  const RunResult b = simulate(s, parse_builtin_variant("full"), 2, 2, small_config());
  EXPECT_NE(trajectory_json(s, parse_builtin_variant("full"), 1, a)["uavs"].dump(),
            trajectory_json(s, parse_builtin_variant("full"), 1, b)["uavs"].dump());
}

TEST(ClosedLoop, ThreeAuxUavsRunAndTakeDistinctViews) {
  json doc = builtin_doc("s1_trees");
  doc["steps"] = 150;
  json third = doc["aux"][0];
  third["start"] = {doc["main"]["start"][0].get<double>() - 4.0, doc["main"]["start"][1].get<double>(),
                    doc["main"]["start"][2].get<double>() + 1.0};
  doc["aux"].push_back(third);
  const Scenario s = parse_scenario(doc.dump(), "three_aux");
  ASSERT_EQ(s.aux.size(), 3u);
  const RunResult r = simulate(s, parse_builtin_variant("full"), 3, 2, small_config());
  ASSERT_EQ(r.trajectory.p.size(), 4u);
  ASSERT_EQ(r.metrics.aux.size(), 3u);
  const auto& last = r.trajectory.p;
  const int k = s.steps;
  for (int i = 1; i <= 3; ++i) {
    for (int j = i + 1; j <= 3; ++j) EXPECT_GT((last[i][k] - last[j][k]).norm(), 1.0);
    for (double x : r.metrics.aux[i - 1].intersection_volume_m3) EXPECT_TRUE(std::isfinite(x));
  }
}

TEST(ClosedLoop, TrajectoryFileFollowsTheContract) {
  const Scenario s = shortened("s1_trees", 30);
  const RunResult r = simulate(s, parse_builtin_variant("no_los"), 1, 1, small_config());
  const json t = trajectory_json(s, parse_builtin_variant("no_los"), 1, r);
  EXPECT_EQ(t["schema"], "sightline.trajectory/1");
  EXPECT_EQ(t["t"].size(), 31u);
  EXPECT_EQ(t["uavs"][0]["role"], "main");
  EXPECT_EQ(t["uavs"][1]["name"], "aux1");
  EXPECT_EQ(t["uavs"][1]["occluded"].size(), 31u);
  EXPECT_EQ(t["uavs"][2]["intersection_volume_m3"].size(), 31u);
  EXPECT_EQ(t["obstacles"][0]["c"].size(), 31u);
  const json m = metrics_json(s, parse_builtin_variant("no_los"), 1, r);
  EXPECT_EQ(m["schema"], "sightline.metrics/1");
  EXPECT_EQ(m["variant"], "no_los");
  EXPECT_TRUE(m["control_step_ms"].contains("mean"));
}

// A main UAV holding its last waypoint has no direction of travel: the direction to the waypoint
// is operator noise, and the viewpoints must not spin around it with that noise.
TEST(ClosedLoop, AuxUavsSettleWhileTheMainUavHoversAtItsLastWaypoint) {
  json doc = builtin_doc("s1_trees");
  doc["steps"] = 300;
  doc["main"]["waypoints"] = json::array({doc["main"]["start"]});
  for (auto& o : doc["obstacles"]) o["center"][2] = 20.0;  // out of every cone and path
  const Scenario s = parse_scenario(doc.dump(), "hover");
  for (const VariantSpec& v : {parse_builtin_variant("full"), parse_builtin_variant("pid")}) {
    const RunResult r = simulate(s, v, 1, 1, small_config());
    for (std::size_t i = 1; i < r.trajectory.p.size(); ++i) {
      double last_100_steps_m = 0.0;
      for (int k = 200; k < s.steps; ++k) last_100_steps_m += (r.trajectory.p[i][k + 1] - r.trajectory.p[i][k]).norm();
      EXPECT_LT(last_100_steps_m, 1.0) << v.name << " aux" << i;
    }
  }
}

// In s1 the main UAV hovers at its last waypoint from about step 340, with aux1's front viewpoint
// in the shadow of the third tree. Task 3 cannot clear the cone on the 5 m distance sphere, so
// the best the aux UAV can do is the edge of the shadow: it must settle there, not swing about it
// (it used to fly 6-7 m every 5 s there, with either Task 4 law), and keep its cone clear.
TEST(ClosedLoop, AuxUavSettlesAtTheEdgeOfAViewpointsShadow) {
  json doc = builtin_doc("s1_trees");
  doc["steps"] = 600;  // the main UAV reaches its last waypoint at about step 370
  const Scenario s = parse_scenario(doc.dump(), "s1_trees");
  for (const VariantSpec& v : {parse_builtin_variant("full"), parse_builtin_variant("pid")}) {
    const RunResult r = simulate(s, v, 1, 1, small_config());
    double last_50_steps_m = 0.0;
    for (int k = s.steps - 50; k < s.steps; ++k) last_50_steps_m += (r.trajectory.p[1][k + 1] - r.trajectory.p[1][k]).norm();
    EXPECT_LT(last_50_steps_m, 1.5) << v.name;
    EXPECT_EQ(r.metrics.occluded_percent, 0.0) << v.name;
  }
}

// Every UAV's commands are recorded once per step, and their smoothness is what the metrics say.
TEST(ClosedLoop, RecordsEveryCommandForTheSmoothnessMetrics) {
  const Scenario s = shortened("s1_trees", 50);
  const RunResult r = simulate(s, parse_builtin_variant("full"), 1, 2, small_config());
  ASSERT_EQ(r.trajectory.u.size(), r.trajectory.p.size());
  for (std::size_t i = 0; i < r.trajectory.u.size(); ++i) {
    const std::vector<Vec3>& u = r.trajectory.u[i];
    ASSERT_EQ(u.size(), 50u);
    double change = 0;
    for (std::size_t k = 0; k + 1 < u.size(); ++k) change += (u[k + 1] - u[k]).norm();
    EXPECT_DOUBLE_EQ(r.metrics.control_change_mean_mps2[i], change / 49) << i;
    EXPECT_GT(r.metrics.jerk_squared_mean_m2_per_s6[i], 0.0) << i;
  }
}

}  // namespace
}  // namespace sightline
