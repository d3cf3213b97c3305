// A rollout model with two controls per step (a point mass in the plane among discs): the control
// dimension comes from the model, and its fast sampler equals its scalar reference bitwise, for
// 1, 2 and 8 threads, in double and float.
#include <gtest/gtest.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "core/error.h"
#include "pic/model_fast_sampler.h"
#include "pic/model_reference_sampler.h"
#include "sampler_equality.h"

namespace sightline::pic {
namespace {

struct PlanarProblem {
  double p[2] = {0, 0}, v[2] = {0, 0};
  double goal[2] = {4, 3};
  std::vector<std::array<double, 3>> discs;  // x, y, radius
};

struct PlanarTerms {
  enum Term : int { kGoal, kControl, kDisc, kCount };
  static constexpr std::array<CostTermInfo, kCount> kTable = [] {
    std::array<CostTermInfo, kCount> t{};
    t[kGoal] = {"goal", 1.0, "|p - goal|^2 per step"};
    t[kControl] = {"control", 0.05, "|u|^2 per step"};
    t[kDisc] = {"disc", 500.0, "per step inside a disc"};
    return t;
  }();
  static_assert(every_term_declared(kTable));
};

template <class E = double>
class PlanarModel {
 public:
  using Scalar = E;
  using Problem = PlanarProblem;
  static constexpr int kControlDim = 2;
  using Terms = PlanarTerms;
  using enum PlanarTerms::Term;
  static constexpr int kTermCount = Terms::kCount;
  template <class T>
  struct State {
    T p[2], v[2];
  };

  void validate(const Problem&) const {}
  void prepare(const PicConfig& c, const Problem& problem) {
    dt_ = simd::narrow<E>(c.dt);
    for (int i = 0; i < 2; ++i) {
      p0_[i] = simd::narrow<E>(problem.p[i]);
      v0_[i] = simd::narrow<E>(problem.v[i]);
      goal_[i] = simd::narrow<E>(problem.goal[i]);
    }
    discs_.clear();
    for (const auto& d : problem.discs)
      discs_.push_back({simd::narrow<E>(d[0]), simd::narrow<E>(d[1]), simd::narrow<E>(d[2] * d[2])});
  }
  template <class T>
  State<T> start() const {
    State<T> s;
    for (int i = 0; i < 2; ++i) {
      s.p[i] = simd::splat<T>(p0_[i]);
      s.v[i] = simd::splat<T>(v0_[i]);
    }
    return s;
  }
  template <class T>
  void step(State<T>& s, const T u[2]) const {
    for (int i = 0; i < 2; ++i) {
      s.v[i] = s.v[i] + u[i] * dt_;
      s.p[i] = s.p[i] + s.v[i] * dt_;
    }
  }
  template <class T, class Add>
  void running_cost(const State<T>& s, const T u[2], int /*t*/, Add&& add) const {
    const T dx = s.p[0] - goal_[0], dy = s.p[1] - goal_[1];
    add(kGoal, weight(kGoal) * (dx * dx + dy * dy));
    add(kControl, weight(kControl) * (u[0] * u[0] + u[1] * u[1]));
    simd::Mask<T> inside{};
    for (const auto& d : discs_) {
      const T ex = s.p[0] - d[0], ey = s.p[1] - d[1];
      inside = inside | (ex * ex + ey * ey < d[2]);
    }
    add(kDisc, weight_where<T>(inside, weight(kDisc)));
  }
  template <class T, class Add>
  void terminal_cost(const State<T>&, Add&&) const {}

 private:
  static E weight(int term) { return static_cast<E>(Terms::kTable[term].default_weight); }
  E dt_ = E(0.1), p0_[2] = {}, v0_[2] = {}, goal_[2] = {};
  std::vector<std::array<E, 3>> discs_;  // x, y, radius^2
};

static_assert(RolloutModel<PlanarModel<double>>);
static_assert(RolloutModel<PlanarModel<float>>);
static_assert(std::is_same_v<SamplerOf<PlanarModel<>>::Control, Eigen::Vector2d>);

PicConfig planar_config(Precision precision, int samples) {
  PicConfig c;
  c.samples = samples;
  c.horizon = 14;  // not a multiple of the four steps of a draw
  c.lambda = 5.0;
  c.sigma = {1.0, 0.6};
  c.smoothing = 0.2;
  c.precision = precision;
  return c;
}

PlanarProblem planar_problem() {
  PlanarProblem p;
  p.v[0] = 0.3;
  p.discs = {{2.0, 1.5, 0.8}, {1.0, 2.5, 0.5}};
  return p;
}

TEST(PlanarModel, FastSamplerEqualsReferenceForOneTwoAndEightThreads) {
  const PicConfig c = planar_config(Precision::kDouble, 301);
  for (const int threads : {1, 2, 8}) {
    auto fast = make_fast_sampler(c, PlanarModel{}, threads);
    auto ref = make_reference_sampler(c, PlanarModel{});
    testing::expect_fast_equals_reference(*fast, *ref, planar_problem(), 4);
  }
  PicConfig adaptive = c;
  adaptive.adaptive_ess_fraction = 0.2;
  auto fast = make_fast_sampler(adaptive, PlanarModel{}, 2);
  auto ref = make_reference_sampler(adaptive, PlanarModel{});
  testing::expect_fast_equals_reference(*fast, *ref, planar_problem(), 4);
}

TEST(PlanarModel, BitwiseIdenticalAcrossThreadsInDoubleAndFloat) {
  {
    const PicConfig c = planar_config(Precision::kDouble, 1111);
    std::vector<std::unique_ptr<SamplerOf<PlanarModel<>>>> samplers;
    for (const int threads : {1, 2, 8}) samplers.push_back(make_fast_sampler(c, PlanarModel{}, threads));
    testing::expect_bitwise_identical(samplers, planar_problem(), 3);
  }
  const PicConfig c = planar_config(Precision::kFloat, 1111);
  std::vector<std::unique_ptr<SamplerOf<PlanarModel<float>>>> samplers;
  for (const int threads : {1, 2, 8}) samplers.push_back(make_fast_sampler(c, PlanarModel<float>{}, threads));
  testing::expect_bitwise_identical(samplers, planar_problem(), 3);
  // And the float kernel's costs are its float reference's, bit for bit.
  auto ref = make_reference_sampler(c, PlanarModel<float>{});
  auto fast = make_fast_sampler(c, PlanarModel<float>{}, 2);
  const NoiseKey key{4, 0, 1};
  fast->iterate(planar_problem(), key);
  ref->iterate(planar_problem(), key);
  for (int k = 0; k < c.samples; ++k) ASSERT_EQ(fast->costs()[k], ref->costs()[k]) << k;
}

// Both axes are planned: from rest at the origin, the first control heads for the goal (4, 3).
TEST(PlanarModel, BothControlAxesHeadForTheGoal) {
  PicConfig c = planar_config(Precision::kDouble, 2048);
  c.adaptive_ess_fraction = 0.2;
  PlanarProblem problem = planar_problem();
  problem.v[0] = 0.0;
  problem.discs.clear();
  auto sampler = make_fast_sampler(c, PlanarModel{}, 2);
  for (std::uint64_t it = 0; it < 10; ++it) sampler->iterate(problem, NoiseKey{8, 0, it});
  const Eigen::Vector2d u = sampler->first_control();
  EXPECT_GT(u.x(), 0.5) << u.transpose();
  EXPECT_GT(u.y(), 0.3) << u.transpose();
  EXPECT_GT(u.x(), u.y()) << u.transpose();  // the goal is farther along x
}

TEST(PlanarModel, ConfigurationMustGiveOneNoiseStdPerControl) {
  PicConfig c = planar_config(Precision::kDouble, 16);
  c.sigma = {1.0, 1.0, 1.0};
  for (const bool fast : {false, true}) {
    try {
      if (fast) {
        make_fast_sampler(c, PlanarModel{}, 1);
      } else {
        make_reference_sampler(c, PlanarModel{});
      }
      FAIL() << "no error";
    } catch (const InputError& e) {
      EXPECT_STREQ(e.what(), "pic sampler: sigma: the model has 2 controls per step but the configuration gives 3 noise stds");
    }
  }
}

}  // namespace
}  // namespace sightline::pic
