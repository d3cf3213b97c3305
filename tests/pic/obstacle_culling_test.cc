// Obstacle culling of the UAV model (pic/double_integrator_model.h): per step, prepare() keeps the
// spheres some sample could reach. Dropping the others must change no cost bit: culled and
// unculled models give bitwise the same rollouts and sampler outputs, in double and float, in
// both samplers, with spheres just inside and just outside the bound; and the culling does drop
// far spheres and keeps those the extreme rollout hits.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "pic/double_integrator_model.h"
#include "pic/model_fast_sampler.h"
#include "pic/model_reference_sampler.h"
#include "pic/model_rollout.h"
#include "sampler_equality.h"

namespace sightline::pic {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
using Terms = UavCostTerms;

// R_t of the drag-free model: |p - p0| after t + 1 steps of controls with |u_i| <= a.
std::vector<double> reach(const PicConfig& c, double max_speed, double v0) {
  std::vector<double> r;
  double b = v0, sum = 0;
  for (int t = 0; t < c.horizon; ++t) {
    b = std::min(max_speed, b + std::sqrt(3.0) * c.max_accel * c.dt);
    sum += b * c.dt;
    r.push_back(sum);
  }
  return r;
}

UavModelParams params_with(double max_speed, bool drag = false) {
  UavModelParams m = testing::rich_model(drag);
  m.max_speed = max_speed;
  return m;
}

// A sphere whose center is at `at` at step t (time (t + 1) dt), moving at `velocity`.
Obstacle sphere_at_step(const Vec3& at, int t, double dt, double radius, const Vec3& velocity) {
  return Obstacle{at - velocity * ((t + 1) * dt), radius, velocity};
}

const Vec3 kStart(1.0, 2.0, 3.0);
const Vec3 kDiagonal = Vec3(1, 1, 1).normalized();

// Start moving along the diagonal; spheres along it just inside (hit by the rollout that
// accelerates along it at the box's corner, which reaches R_t) and just outside R_t + r at
// several steps, static and moving; spheres just inside and outside the hull of the reachable
// ball and the view segment; a far sphere.
PicProblem bound_problem(const PicConfig& c, double max_speed) {
  PicProblem p;
  p.start.p = kStart;
  p.start.v = 0.3 * kDiagonal;
  p.goal = kStart + Vec3(10, 10, 10);
  p.has_view_target = true;
  p.view_target.p = kStart + Vec3(-4, 1, 0.5);
  p.view_target.v = Vec3(-0.2, 0.1, 0);
  const std::vector<double> r = reach(c, max_speed, p.start.v.norm());
  const double margin = params_with(max_speed).obstacle_margin_m;
  const Vec3 side = Vec3(1, -1, 0).normalized();
  for (const int t : {2, 7, 15, c.horizon - 1}) {
    for (const double radius : {0.3, 0.8}) {
      const double ri = radius + margin;
      const Vec3 moving(0.2 * (t % 3), -0.1, 0.05 * t);
      p.obstacles.push_back(sphere_at_step(kStart + kDiagonal * (r[t] + ri - 0.02), t, c.dt, radius, Vec3::Zero()));
      p.obstacles.push_back(sphere_at_step(kStart + kDiagonal * (r[t] + ri - 0.05), t, c.dt, radius, moving));
      p.obstacles.push_back(sphere_at_step(kStart + kDiagonal * (r[t] + ri + 0.02), t, c.dt, radius, moving));
      p.obstacles.push_back(sphere_at_step(kStart + side * (r[t] + ri + 0.01), t, c.dt, radius, Vec3::Zero()));
      p.obstacles.push_back(sphere_at_step(kStart - kDiagonal * (r[t] + ri + 0.01), t, c.dt, radius, moving));
      // Beside the view segment's middle, at R_t + r from it (either side of the bound).
      const Vec3 target = p.view_target.p + p.view_target.v * ((t + 1) * c.dt);
      const Vec3 middle = 0.5 * (kStart + target);
      const Vec3 normal = (target - kStart).cross(Vec3(0, 0, 1)).normalized();
      p.obstacles.push_back(sphere_at_step(middle + normal * (r[t] + ri - 0.02), t, c.dt, radius, Vec3::Zero()));
      p.obstacles.push_back(sphere_at_step(middle - normal * (r[t] + ri + 0.02), t, c.dt, radius, moving));
    }
  }
  p.obstacles.push_back(Obstacle{Vec3(500, -300, 40), 2.0, Vec3::Zero()});
  return p;
}

PicConfig bound_config(int samples, int horizon, Precision precision) {
  PicConfig c = testing::rich_config(samples, horizon);
  c.precision = precision;
  c.sigma = {1.5, 1.5, 1.5};
  return c;
}

// The nominal at 0.9 of the box's corner along the diagonal: many samples clamp there and fly
// close to the bound.
std::vector<Vec3> corner_nominal(const PicConfig& c) {
  return std::vector<Vec3>(c.horizon, Vec3::Constant(0.9 * c.max_accel));
}

// Culled and unculled samplers side by side: every iteration's costs, weights, statistics and
// nominal are bitwise equal.
void expect_same_outputs(Sampler& culled, Sampler& unculled, const PicProblem& problem, int iterations) {
  const std::vector<Vec3> nominal = corner_nominal(culled.config());
  culled.set_nominal(nominal);
  unculled.set_nominal(nominal);
  for (int it = 0; it < iterations; ++it) {
    const NoiseKey key{9, 1, static_cast<std::uint64_t>(it)};
    const IterationStats a = culled.iterate(problem, key);
    const IterationStats b = unculled.iterate(problem, key);
    ASSERT_EQ(a.min_cost, b.min_cost);
    ASSERT_EQ(a.mean_cost, b.mean_cost);
    ASSERT_EQ(a.effective_sample_size, b.effective_sample_size);
    ASSERT_EQ(a.lambda, b.lambda);
    ASSERT_EQ(culled.costs().size(), unculled.costs().size());
    for (std::size_t k = 0; k < culled.costs().size(); ++k) {
      ASSERT_EQ(culled.costs()[k], unculled.costs()[k]) << "iteration " << it << " k=" << k;
      ASSERT_EQ(culled.weights()[k], unculled.weights()[k]) << "iteration " << it << " k=" << k;
    }
    for (std::size_t t = 0; t < nominal.size(); ++t) {
      for (int i = 0; i < 3; ++i) ASSERT_EQ(culled.nominal()[t][i], unculled.nominal()[t][i]);
    }
    culled.shift();
    unculled.shift();
  }
}

template <class E, bool kDrag>
void check_samplers(double max_speed) {
  SCOPED_TRACE(::testing::Message() << (sizeof(E) == 4 ? "float" : "double") << (kDrag ? " drag" : "")
                                    << " max_speed " << max_speed);
  const PicConfig c = bound_config(701, 26, kPrecisionOf<E>);
  const PicProblem problem = bound_problem(c, max_speed);
  using Model = DoubleIntegratorModel<E, kDrag>;
  Model culled(params_with(max_speed, kDrag)), unculled(params_with(max_speed, kDrag));
  unculled.set_obstacle_culling(false);
  ASSERT_TRUE(culled.obstacle_culling());
  {
    // The problem is one where culling drops spheres, and the spheres matter to the costs.
    Model probe = culled;
    probe.prepare(c, problem);
    int dropped = 0;
    for (int t = 0; t < c.horizon; ++t) dropped += 2 * static_cast<int>(problem.obstacles.size()) -
                                                   probe.obstacle_spheres(t) - probe.occlusion_spheres(t);
    EXPECT_GT(dropped, 0);
  }
  auto fast = make_fast_sampler(c, culled, 2);
  auto fast_unculled = make_fast_sampler(c, unculled, 2);
  expect_same_outputs(*fast, *fast_unculled, problem, 3);
  auto ref = make_reference_sampler(c, culled);
  auto ref_unculled = make_reference_sampler(c, unculled);
  expect_same_outputs(*ref, *ref_unculled, problem, 2);
  // The spheres are hit: without them the costs differ.
  PicProblem empty = problem;
  empty.obstacles.clear();
  auto ref_empty = make_reference_sampler(c, culled);
  ref_empty->set_nominal(corner_nominal(c));
  ref->set_nominal(corner_nominal(c));
  ref->iterate(problem, NoiseKey{9, 1, 0});
  ref_empty->iterate(empty, NoiseKey{9, 1, 0});
  int differ = 0;
  for (std::size_t k = 0; k < ref->costs().size(); ++k) differ += ref->costs()[k] != ref_empty->costs()[k];
  EXPECT_GT(differ, 10);
}

TEST(ObstacleCulling, SamplersGiveBitwiseTheSameOutputsCulledAndUnculled) {
  for (const double max_speed : {1.5, kInf}) {
    check_samplers<double, false>(max_speed);
    check_samplers<float, false>(max_speed);
    check_samplers<double, true>(max_speed);
    check_samplers<float, true>(max_speed);
  }
}

// The rollout at the box's corner along the diagonal (the start moves along it too) reaches
// |p_t - p0| = R_t exactly (up to rounding): every cost term, per step, is the same culled and
// unculled, and the spheres just inside the bound are hit.
template <class E>
void check_extreme_rollout(double max_speed) {
  SCOPED_TRACE(::testing::Message() << (sizeof(E) == 4 ? "float" : "double") << " max_speed " << max_speed);
  const PicConfig c = bound_config(64, 26, kPrecisionOf<E>);
  const PicProblem problem = bound_problem(c, max_speed);
  DoubleIntegratorModel<E> culled(params_with(max_speed)), unculled(params_with(max_speed));
  unculled.set_obstacle_culling(false);
  culled.prepare(c, problem);
  unculled.prepare(c, problem);
  const E a = simd::narrow<E>(c.max_accel);
  for (const std::array<int, 3> sign : {std::array{1, 1, 1}, std::array{-1, -1, -1}, std::array{1, -1, 1}}) {
    const auto corner = [&](int, E u[3]) {
      for (int i = 0; i < 3; ++i) u[i] = sign[i] * a;
    };
    std::vector<std::array<E, Terms::kCount>> terms_culled, terms_unculled;
    const auto record = [](std::vector<std::array<E, Terms::kCount>>& per_step) {
      return [&per_step](int term, E value) {
        if (term == Terms::kGoal) per_step.emplace_back();
        per_step.back()[term] = value;
      };
    };
    const E cost_culled = rollout_controls(culled, c.horizon, corner, record(terms_culled), [](const auto&) {});
    const E cost_unculled = rollout_controls(unculled, c.horizon, corner, record(terms_unculled), [](const auto&) {});
    ASSERT_EQ(cost_culled, cost_unculled);
    ASSERT_EQ(terms_culled.size(), terms_unculled.size());
    int hits = 0;
    for (std::size_t t = 0; t < terms_culled.size(); ++t) {
      for (int term = 0; term < Terms::kCount; ++term) ASSERT_EQ(terms_culled[t][term], terms_unculled[t][term]);
      hits += terms_culled[t][Terms::kObstacle] > 0;
    }
    if (sign[1] == 1) {
      // Along the diagonal, the spheres placed just inside at steps 2, 7 and 15 are hit there.
      for (const int t : {2, 7, 15}) EXPECT_GT(terms_culled[t][Terms::kObstacle], 0) << "step " << t;
    }
    EXPECT_GT(hits, 0);
  }
}

TEST(ObstacleCulling, TheExtremeRolloutCostsTheSameAndHitsTheSpheresJustInside) {
  for (const double max_speed : {1.5, kInf}) {
    check_extreme_rollout<double>(max_speed);
    check_extreme_rollout<float>(max_speed);
  }
}

// One static sphere at a distance D along the diagonal: step t keeps it iff D <= R_t + r (+ the
// small rounding pad).
TEST(ObstacleCulling, KeepsASphereJustInsideTheBoundAndDropsOneOutside) {
  const PicConfig c = bound_config(64, 30, Precision::kDouble);
  for (const double max_speed : {1.5, kInf}) {
    const UavModelParams m = params_with(max_speed);
    const double ri = 0.5 + m.obstacle_margin_m;
    PicProblem p;
    p.start.p = kStart;
    p.start.v = Vec3(0.2, 0, 0);
    const std::vector<double> r = reach(c, max_speed, p.start.v.norm());
    for (const int t : {0, 4, 12, 28}) {
      for (const double offset : {-0.01, 0.0, 0.03}) {
        p.obstacles = {Obstacle{kStart + kDiagonal * (r[t] + ri + offset), 0.5, Vec3::Zero()}};
        DoubleIntegratorModel<> model(m);
        model.prepare(c, p);
        const bool kept = offset <= 0.0;
        EXPECT_EQ(model.obstacle_spheres(t), kept ? 1 : 0) << "step " << t << " offset " << offset;
        if (t > 0) {
          EXPECT_EQ(model.obstacle_spheres(t - 1), 0) << "step " << t << " offset " << offset;
        }
        if (!kept) {
          EXPECT_EQ(model.obstacle_spheres(t + 1), 1) << "step " << t;  // the bound grows
        }
        EXPECT_EQ(model.occlusion_spheres(t), 0);  // no view target
      }
    }
  }
}

TEST(ObstacleCulling, DropsFarSpheresAndKeepsThoseNearTheViewSegment) {
  const PicConfig c = bound_config(64, 20, Precision::kFloat);
  PicProblem p;
  p.start.p = kStart;
  p.has_view_target = true;
  p.view_target.p = kStart + Vec3(40, 0, 0);  // far: the segment reaches where no sample can
  p.obstacles = {Obstacle{kStart + Vec3(0, 200, 0), 1.0, Vec3::Zero()},   // far from everything
                 Obstacle{kStart + Vec3(20, 1.5, 0), 1.0, Vec3::Zero()},  // beside the view segment
                 Obstacle{kStart + Vec3(0.5, 0, 0), 0.2, Vec3::Zero()}};  // next to the start
  const UavModelParams m = params_with(3.0);
  DoubleIntegratorModel<float> culled(m), unculled(m);
  unculled.set_obstacle_culling(false);
  culled.prepare(c, p);
  unculled.prepare(c, p);
  for (int t = 0; t < c.horizon; ++t) {
    EXPECT_EQ(culled.obstacle_spheres(t), 1) << t;   // the near one only
    EXPECT_EQ(culled.occlusion_spheres(t), 2) << t;  // and the one beside the segment
    EXPECT_EQ(unculled.obstacle_spheres(t), 3);
    EXPECT_EQ(unculled.occlusion_spheres(t), 3);
  }
  // Without the occlusion weight the term and its table are off.
  UavModelParams no_view = m;
  no_view.weights[Terms::kOcclusion] = 0.0;
  DoubleIntegratorModel<float> plain(no_view);
  plain.prepare(c, p);
  EXPECT_EQ(plain.occlusion_spheres(0), 0);
}

// The tables grow only: a smaller scene after a larger one reuses them, and the culled costs are
// still the unculled ones.
TEST(ObstacleCulling, ASmallerSceneAfterALargerOneCostsTheSame) {
  const PicConfig c = bound_config(300, 20, Precision::kDouble);
  const PicProblem big = bound_problem(c, 1.5);
  PicProblem small = big;
  small.obstacles.resize(7);
  DoubleIntegratorModel<> culled(params_with(1.5)), unculled(params_with(1.5));
  unculled.set_obstacle_culling(false);
  auto a = make_reference_sampler(c, culled);
  auto b = make_reference_sampler(c, unculled);
  expect_same_outputs(*a, *b, big, 1);
  expect_same_outputs(*a, *b, small, 2);
}

}  // namespace
}  // namespace sightline::pic
