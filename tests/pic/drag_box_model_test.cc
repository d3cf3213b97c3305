// The second rollout model (drag in a box world): its step and cost terms against closed forms,
// and both samplers instantiated from it: fast == reference bitwise per sample, identical for
// any thread count, rejecting bad parameters and problems.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "core/error.h"
#include "pic/benchmark_problem.h"
#include "pic/drag_box_model.h"
#include "pic/model_fast_sampler.h"
#include "pic/model_reference_sampler.h"
#include "tests/pic/sampler_equality.h"

#pragma GCC diagnostic ignored "-Wpsabi"

namespace sightline::pic {
namespace {

using simd::kLanes;
using simd::PackD;

BoxWorldProblem box_problem() {
  BoxWorldProblem p;
  p.start.p = Vec3(0.4, 2, 2);
  p.start.v = Vec3(-2, 0.5, 0);  // heading out of the room: the wall term bites
  p.goal = Vec3(17, 15, 6);
  p.room = AxisBox{Vec3(0, 0, 0), Vec3(20, 20, 10)};
  p.obstacles = {AxisBox{Vec3(3, 1, 0), Vec3(5, 6, 8)}, AxisBox{Vec3(9, 8, 3), Vec3(12, 13, 7)}};
  return p;
}

PicConfig box_config(int samples, int horizon) {
  PicConfig c = benchmark_config(samples, horizon);
  c.sigma = {1.5, 1.0, 0.6};
  c.lambda = 10.0;
  c.importance_sampling_scale = 0.5;
  c.smoothing = 0.2;
  return c;
}

DragBoxParams box_params() {
  DragBoxParams params;
  params.drag = 0.3;
  return params;
}

TEST(DragBoxModel, StepMatchesTheClosedForm) {
  double p[3] = {1, 2, 3}, v[3] = {3, 0, 4};
  const double u[3] = {1, 0, 0};
  drag_step(p, v, u, 0.1, 0.1);  // |v| = 5: v += (u - 0.5 v) 0.1
  EXPECT_DOUBLE_EQ(v[0], 3 + (1 - 1.5) * 0.1);
  EXPECT_DOUBLE_EQ(v[1], 0);
  EXPECT_DOUBLE_EQ(v[2], 4 + (0 - 2.0) * 0.1);
  EXPECT_DOUBLE_EQ(p[0], 1 + v[0] * 0.1);
  EXPECT_DOUBLE_EQ(p[2], 3 + v[2] * 0.1);
}

TEST(DragBoxModel, WallAndBoxTermsMatchTheirClosedForms) {
  const double lo[3] = {0, 0, 0}, hi[3] = {10, 10, 5};
  const double inside[3] = {5, 5, 2}, out[3] = {-1, 12, 5.5};
  EXPECT_EQ(wall_cost(3.0, inside, lo, hi), 0.0);
  EXPECT_EQ(wall_cost(3.0, out, lo, hi), 3.0 * (1 + 4 + 0.25));
  const double box_lo[6] = {0, 0, 0, 4, 4, 4}, box_hi[6] = {1, 1, 1, 6, 6, 6};
  const double in_second[3] = {5, 5, 5}, on_face[3] = {1, 0.5, 0.5}, between[3] = {2, 2, 2};
  EXPECT_EQ(box_hit_cost(9.0, in_second, box_lo, box_hi, 2), 9.0);
  EXPECT_EQ(box_hit_cost(9.0, on_face, box_lo, box_hi, 2), 0.0);  // strictly inside only
  EXPECT_EQ(box_hit_cost(9.0, between, box_lo, box_hi, 2), 0.0);
  // Packs compute lane by lane what scalars compute.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> coord(-2.0, 12.0);
  for (int round = 0; round < 200; ++round) {
    double p[3][kLanes], v[3][kLanes], u[3][kLanes];
    PackD pp[3], vp[3], up[3];
    for (int i = 0; i < 3; ++i) {
      for (int l = 0; l < kLanes; ++l) {
        p[i][l] = coord(rng);
        v[i][l] = coord(rng) - 5.0;
        u[i][l] = coord(rng) / 4.0;
      }
      pp[i] = simd::load(p[i]);
      vp[i] = simd::load(v[i]);
      up[i] = simd::load(u[i]);
    }
    const PackD wall = wall_cost(3.0, pp, lo, hi), hit = box_hit_cost(9.0, pp, box_lo, box_hi, 2);
    drag_step(pp, vp, up, 0.3, 0.1);
    for (int l = 0; l < kLanes; ++l) {
      double ps[3] = {p[0][l], p[1][l], p[2][l]}, vs[3] = {v[0][l], v[1][l], v[2][l]};
      const double us[3] = {u[0][l], u[1][l], u[2][l]};
      ASSERT_EQ(wall[l], wall_cost(3.0, ps, lo, hi));
      ASSERT_EQ(hit[l], box_hit_cost(9.0, ps, box_lo, box_hi, 2));
      drag_step(ps, vs, us, 0.3, 0.1);
      for (int i = 0; i < 3; ++i) {
        ASSERT_EQ(pp[i][l], ps[i]);
        ASSERT_EQ(vp[i][l], vs[i]);
      }
    }
  }
}

TEST(DragBoxModel, FastSamplerEqualsReference) {
  for (const auto& [samples, horizon, threads] : {std::tuple{1000, 20, 2}, std::tuple{203, 17, 1}, std::tuple{5, 9, 2}}) {
    SCOPED_TRACE(::testing::Message() << "K=" << samples << " H=" << horizon);
    const PicConfig c = box_config(samples, horizon);
    auto fast = make_fast_sampler(c, DragBoxModel(box_params()), threads);
    auto ref = make_reference_sampler(c, DragBoxModel(box_params()));
    testing::expect_fast_equals_reference(*fast, *ref, box_problem(), 6);
  }
  PicConfig adaptive = box_config(700, 12);
  adaptive.adaptive_ess_fraction = 0.1;
  auto fast = make_fast_sampler(adaptive, DragBoxModel(box_params()), 2);
  auto ref = make_reference_sampler(adaptive, DragBoxModel(box_params()));
  testing::expect_fast_equals_reference(*fast, *ref, box_problem(), 6);
}

TEST(DragBoxModel, BitwiseIdenticalForOneTwoAndEightThreads) {
  for (const double ess : {0.0, 0.2}) {
    PicConfig c = box_config(1111, 13);
    c.adaptive_ess_fraction = ess;
    std::vector<std::unique_ptr<BasicSampler<BoxWorldProblem>>> samplers;
    for (int threads : {1, 2, 8}) samplers.push_back(make_fast_sampler(c, DragBoxModel(box_params()), threads));
    testing::expect_bitwise_identical(samplers, box_problem(), 4);
  }
}

TEST(DragBoxModel, PlanningLowersTheCost) {
  auto sampler = make_fast_sampler(box_config(2048, 30), DragBoxModel(box_params()), 2);
  const BoxWorldProblem problem = box_problem();
  const double first = sampler->iterate(problem, NoiseKey{1, 0, 0}).mean_cost;
  double last = first;
  for (std::uint64_t it = 1; it < 15; ++it) last = sampler->iterate(problem, NoiseKey{1, 0, it}).mean_cost;
  EXPECT_LT(last, 0.5 * first);
}

void expect_input_error(const std::function<void()>& f, const std::string& field) {
  try {
    f();
    ADD_FAILURE() << "no InputError for " << field;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(DragBoxModel, BadParametersAndProblemsAreRejected) {
  DragBoxParams negative = box_params();
  negative.drag = -0.1;
  expect_input_error([&] { DragBoxModel m(negative); }, "drag: must be finite and >= 0 (got -0.1");
  DragBoxParams nan = box_params();
  nan.weights[DragBoxTerms::kStop] = std::nan("");
  expect_input_error([&] { DragBoxModel m(nan); }, "stop:");
  auto sampler = make_reference_sampler(box_config(16, 5), DragBoxModel(box_params()));
  BoxWorldProblem flat = box_problem();
  flat.obstacles[1].hi.z() = flat.obstacles[1].lo.z();
  expect_input_error([&] { sampler->iterate(flat, NoiseKey{}); }, "obstacles[1]: lo must be below hi");
  BoxWorldProblem far = box_problem();
  far.goal.x() = std::numeric_limits<double>::infinity();
  expect_input_error([&] { sampler->iterate(far, NoiseKey{}); }, "goal: must be finite");
}

}  // namespace
}  // namespace sightline::pic
