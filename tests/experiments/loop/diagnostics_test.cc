// Per-step diagnostics: the scalar re-roll reproduces the samplers' costs bitwise, the summary
// reads the samplers' weights, and the closed loop's lines are the same for any thread count and
// leave the run unchanged.
#include "experiments/loop/diagnostics.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "core/scenario.h"
#include "experiments/records/run_output.h"
#include "experiments/loop/simulation.h"
#include "pic/benchmark_problem.h"
#include "tests/experiments/support.h"

namespace sightline {
namespace {

using nlohmann::json;

double sum(const pic::CostTerms& t) {
  double s = 0;
  for (double term : t.model) s += term;  // in the order the model adds them
  return s + t.importance + t.smoothness;
}

// A sampler one iteration in, so the nominal is not zero (the importance term and clamping
// matter); `config` with a large sigma so that some samples hit the bound.
struct Iterated {
  std::unique_ptr<pic::Sampler> sampler;
  std::vector<Vec3> nominal;  // before the second iteration
  std::vector<Vec3> rate;     // the smooth strategy's, before the second iteration
  pic::PicProblem problem = pic::benchmark_problem();
  pic::NoiseKey key{11, 1, 5};
  pic::IterationStats stats;
};

pic::PicConfig test_config() {
  pic::PicConfig c = pic::benchmark_config(200, 24);
  c.sigma = {2.5, 2.0, 1.5};
  c.adaptive_ess_fraction = 0.2;
  return c;
}

// Every term weighted; `drag`: the drag model.
pic::UavModelParams test_model(bool drag = false) {
  pic::UavModelParams m;
  m.weights[pic::UavCostTerms::kTerminal] = 3.0;
  m.weights[pic::UavCostTerms::kOcclusion] = 50.0;
  if (drag) {
    m.model = pic::UavModel::kDoubleIntegratorDrag;
    m.drag_per_m = 0.2;
  }
  return m;
}

Iterated iterated(std::unique_ptr<pic::Sampler> sampler) {
  Iterated it;
  it.sampler = std::move(sampler);
  it.problem.has_view_target = true;
  it.problem.view_target.p = Vec3(15, 12, 8);
  it.problem.view_target.v = Vec3(-0.3, 0.2, 0);
  it.problem.obstacles[1].velocity = Vec3(0.2, -0.1, 0);
  it.problem.obstacles.push_back({Vec3(4.0, 3.5, 4.5), 0.8, Vec3(-0.2, 0, 0)});  // within reach
  it.sampler->iterate(it.problem, pic::NoiseKey{11, 1, 4});
  it.sampler->shift();
  it.nominal = it.sampler->nominal();
  it.rate = it.sampler->rate();
  it.stats = it.sampler->iterate(it.problem, it.key);
  return it;
}

TEST(Diagnostics, RerollGivesEverySamplersCostBitwise) {
  for (const pic::SamplingStrategy strategy : pic::kSamplingStrategies)
  for (const bool drag : {false, true})
  for (const bool fast : {false, true}) {
    pic::PicConfig config = test_config();
    config.strategy = strategy;
    const pic::StrategyTables tables = pic::make_strategy_tables(config);
    const pic::UavModelParams model = test_model(drag);
    const Iterated it =
        iterated(fast ? pic::make_fast_sampler(config, model, 2) : pic::make_reference_sampler(config, model));
    const auto costs = it.sampler->costs();
    ASSERT_EQ(costs.size(), static_cast<std::size_t>(config.samples));
    const pic::noise::Stream stream = pic::noise::make_stream(it.key);
    long clamped = 0;
    bool obstacle = false, occlusion = false;
    for (int k = 0; k < config.samples; ++k) {
      const pic::SampleRollout r =
          pic::scalar_rollout(config, tables, model, it.nominal, it.rate, it.problem, stream, k, false);
      ASSERT_EQ(r.total, costs[k]) << pic::to_string(strategy) << (fast ? " fast" : " reference")
                                   << (drag ? ", drag" : "") << " k " << k;
      if (strategy != pic::SamplingStrategy::kSmooth) {
        ASSERT_EQ(r.state_cost + config.importance_sampling_scale * r.is_sum, costs[k]);
      }
      EXPECT_NEAR(sum(r.terms), costs[k], 1e-9 * std::abs(costs[k]));
      clamped += r.clamped;
      obstacle |= r.terms.model[pic::UavCostTerms::kObstacle] > 0;
      occlusion |= r.terms.model[pic::UavCostTerms::kOcclusion] > 0;
    }
    EXPECT_GT(clamped, 0);   // the test covers the clamp,
    EXPECT_TRUE(obstacle);   // the obstacle term
    EXPECT_TRUE(occlusion);  // and the occlusion term
  }
}

TEST(Diagnostics, SummaryUsesTheSamplersWeightsAndOrdersRollouts) {
  const pic::PicConfig config = test_config();
  const Iterated it = iterated(pic::make_fast_sampler(config, test_model(), 2));
  const SamplerDiagnostics d =
      summarise_iteration(*it.sampler, test_model(), it.nominal, it.rate, it.problem, it.key, it.stats, 6);
  const auto w = it.sampler->weights();
  const auto costs = it.sampler->costs();
  double expected = 0, top = 0;
  for (int k = 0; k < config.samples; ++k) {
    expected += w[k] * costs[k];
    top = std::max(top, w[k]);
  }
  EXPECT_NEAR(d.weighted_cost, expected, 1e-9 * std::abs(expected));
  EXPECT_NEAR(sum(d.weighted_terms), d.weighted_cost, 1e-9 * std::abs(d.weighted_cost));
  EXPECT_GT(d.clamped_fraction, 0.0);
  EXPECT_LT(d.clamped_fraction, 1.0);
  EXPECT_EQ(d.stats.effective_sample_size, it.stats.effective_sample_size);
  ASSERT_EQ(d.rollouts.size(), 6u);
  EXPECT_EQ(d.rollouts[0].weight, top);
  for (std::size_t i = 0; i < d.rollouts.size(); ++i) {
    const auto& r = d.rollouts[i];
    EXPECT_EQ(r.weight, w[r.sample]);
    if (i > 0) {
      EXPECT_LE(r.weight, d.rollouts[i - 1].weight);
    }
    ASSERT_EQ(r.p.size(), static_cast<std::size_t>(config.horizon + 1));
    EXPECT_EQ(r.p.front(), it.problem.start.p);
  }
}

Scenario short_s1(int steps) {
  Scenario s = load_scenario("s1_trees");
  s.steps = steps;
  return s;
}

RunConfig small_config() { return test::small_config(128, 16); }

TEST(Diagnostics, ClosedLoopLinesAreTheSameForAnyThreadCountAndChangeNothing) {
  const Scenario s = short_s1(25);
  DiagnosticsCollector one(3, s.dt), three(3, s.dt);
  const RunResult a = simulate(s, parse_builtin_variant("full"), 4, 1, small_config(), &one);
  const RunResult b = simulate(s, parse_builtin_variant("full"), 4, 3, small_config(), &three);
  const RunResult off = simulate(s, parse_builtin_variant("full"), 4, 2, small_config());
  EXPECT_EQ(one.jsonl(), three.jsonl());
  const std::string traj = trajectory_json(s, parse_builtin_variant("full"), 4, off).dump();
  EXPECT_EQ(trajectory_json(s, parse_builtin_variant("full"), 4, a).dump(), traj);
  EXPECT_EQ(trajectory_json(s, parse_builtin_variant("full"), 4, b).dump(), traj);

  std::istringstream in(one.jsonl());
  std::string line;
  int lines = 0;
  while (std::getline(in, line)) {
    const json j = json::parse(line);
    const int uav = lines % 3;
    EXPECT_EQ(j["schema"], "sightline.diagnostics/2");
    EXPECT_EQ(j["step"], lines / 3);
    EXPECT_EQ(j["uav"], uav_name(uav));
    EXPECT_GE(j["sampler"]["ess"].get<double>(), 1.0);
    EXPECT_EQ(j["rollouts"].size(), 3u);
    EXPECT_EQ(j["rollouts"][0]["p"].size(), 17u);
    // Task 2 is on for aux UAVs only; Task 1 has a row per obstacle, per other UAV (aux UAVs
    // only: the main UAV does not yield) and per wall.
    EXPECT_EQ(j["thc"]["activation"]["distance"].get<double>(), uav == 0 ? 0.0 : 1.0);
    EXPECT_EQ(j["thc"]["activation"]["collision"].size(), s.obstacles.size() + (uav == 0 ? 0 : 2) + 6);
    if (uav > 0) {
      EXPECT_EQ(j["thc"]["activation"]["los"].size(), s.obstacles.size());
    }
    // The stack, keyed by task name: the main UAV runs Tasks 1 and 4 only; the contributions
    // add up to the composed acceleration.
    EXPECT_EQ(j["thc"]["tasks"], uav == 0 ? json({"collision", "reach"}) : json({"collision", "distance", "los", "reach"}));
    Vec3 sum = Vec3::Zero();
    for (const auto& [task, a] : j["thc"]["task_accel"].items()) sum += Vec3(a[0], a[1], a[2]);
    const json& accel = j["thc"]["accel"];
    EXPECT_EQ(sum, Vec3(accel[0], accel[1], accel[2])) << "step " << lines / 3;
    ++lines;
  }
  EXPECT_EQ(lines, 25 * 3);
}

TEST(Diagnostics, AVariantsDroppedTaskIsNotInTheStack) {
  const Scenario s = short_s1(3);
  DiagnosticsCollector d(0, s.dt);
  simulate(s, parse_builtin_variant("no_los"), 1, 1, small_config(), &d);
  std::istringstream in(d.jsonl());
  std::string line;
  for (int lines = 0; std::getline(in, line); ++lines) {
    const json j = json::parse(line);
    EXPECT_EQ(j["thc"]["tasks"], lines % 3 == 0 ? json({"collision", "reach"}) : json({"collision", "distance", "reach"}));
    EXPECT_TRUE(j["thc"]["activation"]["los"].empty());
    EXPECT_EQ(j["thc"]["task_accel"]["los"], json({0.0, 0.0, 0.0}));
  }
}

TEST(Diagnostics, PidVariantHasNoSamplerState) {
  const Scenario s = short_s1(5);
  DiagnosticsCollector d(0, s.dt);
  simulate(s, parse_builtin_variant("pid"), 1, 1, small_config(), &d);
  std::istringstream in(d.jsonl());
  std::string line;
  int lines = 0;
  while (std::getline(in, line)) {
    const json j = json::parse(line);
    EXPECT_TRUE(j["sampler"].is_null());
    EXPECT_TRUE(j["rollouts"].empty());
    EXPECT_GE(j["thc"]["residual"]["reach"].get<double>(), 0.0);
    ++lines;
  }
  EXPECT_EQ(lines, 5 * 3);
}

}  // namespace
}  // namespace sightline
