// Sound ablations: each variant differs from `full` in one factor, the main UAV flies the same
// route in every variant that shares its Task 4 law, and no UAV leaves the world.
#include <gtest/gtest.h>

#include "core/metrics.h"
#include "core/scenario.h"
#include "experiments/config/controller_config.h"
#include "experiments/loop/simulation.h"
#include "experiments/loop/variant.h"
#include "tests/experiments/support.h"

namespace sightline {
namespace {

RunConfig small_config() { return test::small_config(64, 15); }

TEST(Variants, EachDiffersFromFullInOneFactor) {
  const VariantSpec& full = parse_builtin_variant("full");
  for (const VariantSpec& s : builtin_variants()) {
    EXPECT_EQ(parse_builtin_variant(s.name).what, s.what);
    ASSERT_TRUE(full.aux_tasks_off.empty());
    const int differences = static_cast<int>(s.aux_tasks_off.size()) + (s.los_margin != full.los_margin) +
                            (s.reach_main != full.reach_main || s.reach_aux != full.reach_aux) + (s.los_predictive != full.los_predictive);
    EXPECT_EQ(differences, s.name == "full" ? 0 : 1) << s.name;
  }
  EXPECT_EQ(parse_builtin_variant("no_los").aux_tasks_off, std::vector<thc::TaskId>{thc::TaskId::kLos});
  EXPECT_EQ(parse_builtin_variant("no_distance").aux_tasks_off, std::vector<thc::TaskId>{thc::TaskId::kDistance});
  EXPECT_TRUE(parse_builtin_variant("predictive_los").los_predictive);
  // Its one factor reaches the controller, with the configuration's horizon.
  RunConfig c;
  c.thc.los_prediction_s = 0.25;
  const RunConfig e = effective_config(c, parse_builtin_variant("predictive_los"));
  EXPECT_TRUE(e.thc.los_predictive);
  EXPECT_EQ(e.thc.los_prediction_s, 0.25);
  for (const VariantSpec& v : builtin_variants()) {
    if (v.name != "predictive_los") {
      EXPECT_FALSE(effective_config(c, v).thc.los_predictive) << v.name;
    }
  }
}

TEST(Variants, MainUavFliesTheSameRouteWhateverTheAuxUavsRun) {
  for (const std::string& name : builtin_scenario_names()) {
    const Scenario s = load_scenario(name);
    const RunResult full = simulate(s, parse_builtin_variant("full"), 2, 1, small_config());
    for (const VariantSpec& v : {parse_builtin_variant("no_los"), parse_builtin_variant("paper_los"), parse_builtin_variant("predictive_los"), parse_builtin_variant("no_distance")}) {
      const RunResult other = simulate(s, v, 2, 1, small_config());
      ASSERT_EQ(other.trajectory.p[0].size(), full.trajectory.p[0].size());
      for (std::size_t k = 0; k < full.trajectory.p[0].size(); ++k) {
        ASSERT_EQ(other.trajectory.p[0][k], full.trajectory.p[0][k]) << name << " " << v.name << " k " << k;
        ASSERT_EQ(other.trajectory.v[0][k], full.trajectory.v[0][k]) << name << " " << v.name << " k " << k;
      }
    }
  }
}

TEST(World, NoUavLeavesTheWorldBoxInAnyScenarioOrVariant) {
  const RunConfig config = small_config();
  for (const std::string& name : paper_scenario_names()) {
    const Scenario s = load_scenario(name);
    for (const VariantSpec& v : builtin_variants())
      for (std::uint64_t seed : {1, 2}) {
        const RunResult r = simulate(s, v, seed, 1, config);
        EXPECT_EQ(r.metrics.steps_outside_world, 0) << name << " " << v.name << " seed " << seed;
        EXPECT_EQ(steps_outside_box(r.trajectory, s.world_min, s.world_max, config.uav_radius_m),
                  r.metrics.steps_outside_world);
      }
  }
}

TEST(World, StepsOutsideTheBoxAreCounted) {
  Trajectory t;
  t.p = {{Vec3(1, 1, 1), Vec3(1, 1, 0.1), Vec3(5, 5, 5)}, {Vec3(2, 2, 2), Vec3(2, 2, 2), Vec3(9.9, 2, 2)}};
  EXPECT_EQ(steps_outside_box(t, Vec3::Zero(), Vec3::Constant(10), 0.25), 2);  // the floor, then a wall
  EXPECT_EQ(steps_outside_box(t, Vec3::Zero(), Vec3::Constant(10), 0.0), 0);
}

}  // namespace
}  // namespace sightline
