// THC's task stack is data: `thc/task_order` reorders the tasks, a variant drops its task from
// that order, and an unknown or repeated task name is an input error naming it.
#include <gtest/gtest.h>

#include <string>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/scenario.h"
#include "experiments/config/controller_config.h"
#include "experiments/loop/simulation.h"
#include "experiments/loop/variant.h"
#include "tests/experiments/support.h"

namespace sightline {
namespace {

using nlohmann::json;
using thc::TaskId;

RunConfig with_order(const json& order) {
  return apply_controller_config({{"thc", {{"task_order", order}}}}, "config", test::small_config(64, 15), false);
}

bool same_flight(const RunResult& a, const RunResult& b) {
  return a.trajectory.p == b.trajectory.p && a.trajectory.v == b.trajectory.v;
}

TEST(TaskStack, ThePapersOrderIsTheDefaultAndAnotherOrderFliesDifferently) {
  const Scenario s = load_scenario("s1_trees");
  const RunConfig defaults = test::small_config(64, 15);
  EXPECT_EQ(defaults.thc.task_order, thc::paper_task_order());
  const RunResult base = simulate(s, parse_builtin_variant("full"), 3, 1, defaults);
  const RunConfig paper = with_order({"collision", "distance", "los", "reach"});
  EXPECT_TRUE(same_flight(simulate(s, parse_builtin_variant("full"), 3, 1, paper), base));
  // LoS above distance: the aux UAVs fly otherwise; the main UAV (collision and reach only) not.
  const RunConfig los_first = with_order({"collision", "los", "distance", "reach"});
  EXPECT_EQ(los_first.thc.task_order,
            (thc::TaskStack{TaskId::kCollision, TaskId::kLos, TaskId::kDistance, TaskId::kReach}));
  const RunResult reordered = simulate(s, parse_builtin_variant("full"), 3, 1, los_first);
  EXPECT_FALSE(same_flight(reordered, base));
  EXPECT_EQ(reordered.trajectory.p[0], base.trajectory.p[0]);
  // A variant drops its task from the configured order: no_los under either order flies alike.
  EXPECT_TRUE(same_flight(simulate(s, parse_builtin_variant("no_los"), 3, 1, los_first), simulate(s, parse_builtin_variant("no_los"), 3, 1, defaults)));
}

TEST(TaskStack, ReachAboveATaskLeavesItNothing) {
  thc::ThcInput in;
  in.self.p = Vec3(0, 0, 5);
  in.has_target = true;
  in.target.p = Vec3(5, 0, 5);
  in.alpha_m = 3.0;  // Task 2 wants to move the UAV 2 m closer
  const Vec3 task4(0.5, -0.25, 0.0);
  const thc::ThcOutput reach_first =
      thc::compose(in, task4, {TaskId::kReach, TaskId::kDistance}, thc::ThcParams{});
  EXPECT_NEAR((reach_first.accel - task4).norm(), 0.0, 1e-5);  // damped by the 1e-6 floor only
  EXPECT_NEAR(reach_first.of(TaskId::kDistance).accel.norm(), 0.0, 1e-5);
  EXPECT_EQ(reach_first.stack, (thc::TaskStack{TaskId::kReach, TaskId::kDistance}));
  const thc::ThcOutput distance_first =
      thc::compose(in, task4, {TaskId::kDistance, TaskId::kReach}, thc::ThcParams{});
  EXPECT_GT(distance_first.of(TaskId::kDistance).accel.norm(), 1.0);
}

TEST(TaskStack, UnknownOrRepeatedTaskNamesAreInputErrors) {
  const auto error = [](const json& order) {
    try {
      with_order(order);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error({"collision", "lso", "distance", "reach"}),
            "config: /thc/task_order/1: unknown task (expected one of collision, distance, los, reach) (got \"lso\")");
  EXPECT_EQ(error({"collision", "los", "los"}), "config: /thc/task_order/2: task given twice (got \"los\")");
  EXPECT_EQ(error("collision"), "config: /thc/task_order: expected a list of task names (got \"collision\")");
  // An order of every task, not a selection: dropping one is a variant's.
  EXPECT_EQ(error({"collision", "distance", "los"}),
            "config: /thc/task_order: must name every task once (reach is missing; the tasks: collision, distance, "
            "los, reach) (got [\"collision\",\"distance\",\"los\"])");
  EXPECT_NE(error(json::array()).find("collision is missing"), std::string::npos);
  thc::ThcParams twice;
  twice.task_order = {TaskId::kLos, TaskId::kLos};
  EXPECT_THROW(thc::ThcController{twice}, InputError);
  EXPECT_THROW(thc::compose(thc::ThcInput{}, Vec3::Zero(), twice.task_order, thc::ThcParams{}), InputError);
  // A controller runs its parameters' order unless given a stack.
  thc::ThcParams reordered;
  reordered.task_order = {TaskId::kLos, TaskId::kCollision, TaskId::kDistance, TaskId::kReach};
  EXPECT_EQ(thc::ThcController{reordered}.stack(), reordered.task_order);
}

TEST(TaskStack, TheOrderIsPrintedAndReadBack) {
  const RunConfig c = with_order({"los", "collision", "reach", "distance"});
  const json doc = controller_config_json(c);
  EXPECT_EQ(doc["thc"]["task_order"], json({"los", "collision", "reach", "distance"}));
  const RunConfig defaults;
  EXPECT_EQ(apply_controller_config(doc, "config", defaults, true).thc.task_order, c.thc.task_order);
}

}  // namespace
}  // namespace sightline
