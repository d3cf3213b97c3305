// Validation of the sampler configuration and problem: every bad value is rejected with a message
// naming the field and the value.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "core/error.h"
#include "pic/benchmark_problem.h"
#include "pic/config.h"
#include "pic/sampler.h"

namespace sightline::pic {
namespace {

struct BadCase {
  std::string field;
  std::function<void(PicConfig&)> spoil;
};

template <class Config>
std::string error_of(const Config& config) {
  try {
    config.validate();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(PicConfig, DefaultsAndBenchmarkAreValid) {
  EXPECT_NO_THROW(PicConfig{}.validate());
  EXPECT_NO_THROW(benchmark_config(4096, 50).validate());
  PicConfig edge;
  edge.samples = 1;
  edge.horizon = 1;
  edge.adaptive_ess_fraction = 1.0;
  EXPECT_NO_THROW(edge.validate());
  UavModelParams model;
  model.obstacle_margin_m = 0.0;
  model.weights = CostWeights::zero();
  EXPECT_NO_THROW(model.validate());
  model.model = UavModel::kDoubleIntegratorDrag;
  model.drag_per_m = 0.2;
  EXPECT_NO_THROW(model.validate());
}

TEST(UavModelParams, RejectsEveryBadValueNamingTheField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const struct {
    std::string field;
    std::function<void(UavModelParams&)> spoil;
  } cases[] = {
      {"obstacle_margin_m", [](UavModelParams& m) { m.obstacle_margin_m = -0.1; }},
      {"max_speed", [](UavModelParams& m) { m.max_speed = 0.0; }},
      {"max_speed", [=](UavModelParams& m) { m.max_speed = nan; }},
      {"weights.goal", [=](UavModelParams& m) { m.weights[UavCostTerms::kGoal] = nan; }},
      {"weights.velocity", [](UavModelParams& m) { m.weights[UavCostTerms::kVelocity] = -1.0; }},
      {"weights.control", [=](UavModelParams& m) { m.weights[UavCostTerms::kControl] = inf; }},
      {"weights.terminal", [](UavModelParams& m) { m.weights[UavCostTerms::kTerminal] = -2.0; }},
      {"weights.obstacle", [=](UavModelParams& m) { m.weights[UavCostTerms::kObstacle] = nan; }},
      {"weights.occlusion", [](UavModelParams& m) { m.weights[UavCostTerms::kOcclusion] = -1.0; }},
      {"drag_per_m", [](UavModelParams& m) { m.model = UavModel::kDoubleIntegratorDrag; m.drag_per_m = -0.1; }},
      {"drag_per_m", [=](UavModelParams& m) { m.model = UavModel::kDoubleIntegratorDrag; m.drag_per_m = inf; }},
      // The model without drag refuses a drag rather than ignore it.
      {"drag_per_m", [](UavModelParams& m) { m.drag_per_m = 0.1; }},
  };
  for (const auto& bad : cases) {
    UavModelParams model;
    bad.spoil(model);
    const std::string message = error_of(model);
    EXPECT_EQ(message.rfind("uav model: " + bad.field + ": ", 0), 0u) << bad.field << " -> \"" << message << "\"";
    EXPECT_THROW(make_reference_sampler(PicConfig{}, model), InputError) << bad.field;
    EXPECT_THROW(make_fast_sampler(PicConfig{}, model, 1), InputError) << bad.field;
  }
}

TEST(PicConfig, RejectsEveryBadValueNamingTheField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<BadCase> cases = {
      {"samples", [](PicConfig& c) { c.samples = 0; }},
      {"samples", [](PicConfig& c) { c.samples = -5; }},
      {"samples", [](PicConfig& c) { c.samples = PicConfig::kMaxSamples + 1; }},
      {"horizon", [](PicConfig& c) { c.horizon = 0; }},
      {"horizon", [](PicConfig& c) { c.horizon = PicConfig::kMaxHorizon + 1; }},
      {"samples * horizon", [](PicConfig& c) { c.samples = 1 << 20; c.horizon = 1000; }},
      {"dt", [](PicConfig& c) { c.dt = 0.0; }},
      {"dt", [](PicConfig& c) { c.dt = -0.1; }},
      {"dt", [=](PicConfig& c) { c.dt = nan; }},
      {"lambda", [](PicConfig& c) { c.lambda = 0.0; }},
      {"lambda", [](PicConfig& c) { c.lambda = -1.0; }},
      {"lambda", [=](PicConfig& c) { c.lambda = inf; }},
      {"sigma[0]", [](PicConfig& c) { c.sigma[0] = 0.0; }},
      {"sigma[1]", [](PicConfig& c) { c.sigma[1] = -1.0; }},
      {"sigma[2]", [=](PicConfig& c) { c.sigma[2] = nan; }},
      {"max_accel", [](PicConfig& c) { c.max_accel = 0.0; }},
      {"max_accel", [=](PicConfig& c) { c.max_accel = inf; }},
      {"adaptive_ess_fraction", [](PicConfig& c) { c.adaptive_ess_fraction = -0.1; }},
      {"adaptive_ess_fraction", [](PicConfig& c) { c.adaptive_ess_fraction = 1.5; }},
      {"adaptive_ess_fraction", [=](PicConfig& c) { c.adaptive_ess_fraction = nan; }},
      {"smoothing", [](PicConfig& c) { c.smoothing = 1.0; }},
      {"smoothing", [](PicConfig& c) { c.smoothing = -0.5; }},
      {"smoothing", [=](PicConfig& c) { c.smoothing = nan; }},
  };
  for (const BadCase& bad : cases) {
    PicConfig config;
    bad.spoil(config);
    const std::string message = error_of(config);
    EXPECT_NE(message.find("pic config: " + bad.field + ":"), std::string::npos)
        << bad.field << " -> \"" << message << "\"";
    EXPECT_NE(message.find("(got "), std::string::npos) << message;
    // Both samplers refuse to be built from it.
    EXPECT_THROW(make_reference_sampler(config), InputError) << bad.field;
    EXPECT_THROW(make_fast_sampler(config, 1), InputError) << bad.field;
  }
}

TEST(PicConfig, MessageCarriesTheValue) {
  PicConfig config;
  config.lambda = -2.5;
  EXPECT_EQ(error_of(config), "pic config: lambda: must be > 0 (got -2.5)");
  config = PicConfig{};
  config.samples = 0;
  EXPECT_EQ(error_of(config), "pic config: samples: must be >= 1 (got 0)");
}

TEST(PicProblem, RejectsNonFiniteStateAndBadObstacles) {
  EXPECT_NO_THROW(validate_problem(benchmark_problem()));
  PicProblem p = benchmark_problem();
  p.goal[1] = std::nan("");
  EXPECT_THROW(validate_problem(p), InputError);
  p = benchmark_problem();
  p.obstacles[2].radius = -1.0;
  try {
    validate_problem(p);
    ADD_FAILURE() << "negative radius accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("obstacles[2].radius"), std::string::npos) << e.what();
  }
  p = benchmark_problem();
  p.has_view_target = true;
  p.view_target.v[0] = INFINITY;
  EXPECT_THROW(validate_problem(p), InputError);
  auto sampler = make_reference_sampler(benchmark_config(16, 5));
  EXPECT_THROW(sampler->iterate(p, NoiseKey{}), InputError);
  EXPECT_THROW(sampler->set_nominal(std::vector<Vec3>(4, Vec3::Zero())), InputError);
}

}  // namespace
}  // namespace sightline::pic
