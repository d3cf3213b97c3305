// The sensing model and its tracks (core/perception.h): the noise is a pure function of its
// counter, the miss process has its stated rates, the Kalman filter's posterior sd is calibrated
// (the chi distribution's coverage), a static obstacle's velocity goes to zero, memory and the
// team map do what they say.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "core/error.h"
#include "core/perception.h"

namespace sightline {
namespace {

constexpr double kDt = 0.1;

// P(||n|| <= kappa) for a standard normal in 3-D: the chi distribution's CDF for 3 dof.
double chi3_cdf(double kappa) {
  return std::erf(kappa / std::sqrt(2.0)) - std::sqrt(2.0 / std::acos(-1.0)) * kappa * std::exp(-kappa * kappa / 2);
}

// Obstacles spread on a grid far apart, all static, radius 1.
std::vector<Obstacle> grid(int n) {
  std::vector<Obstacle> out(n);
  for (int o = 0; o < n; ++o) out[o].center = Vec3(10.0 + 3.0 * (o % 40), 10.0 + 3.0 * (o / 40), 5.0);
  return out;
}

TEST(Perception, DefaultsArePerfectAndAnyNoiseIsNot) {
  PerceptionParams p;
  EXPECT_TRUE(p.perfect());
  p.inflation_sd = 3;  // inflating an exact estimate changes nothing
  p.shared = true;
  p.track_memory_s = 2;
  EXPECT_TRUE(p.perfect());
  for (auto set : {+[](PerceptionParams& q) { q.range_m = 8; }, +[](PerceptionParams& q) { q.detection_probability = 0.99; },
                   +[](PerceptionParams& q) { q.position_sd_m = 0.1; }, +[](PerceptionParams& q) { q.position_sd_per_m = 0.01; },
                   +[](PerceptionParams& q) { q.radius_sd_m = 0.1; }}) {
    PerceptionParams q;
    set(q);
    EXPECT_FALSE(q.perfect());
  }
}

TEST(Perception, DrawsArePureFunctionsOfTheirCounter) {
  const SensingDraw a = sensing_draw(7, 1, 30, 4);
  const SensingDraw b = sensing_draw(7, 1, 30, 4);
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(a.radius, b.radius);
  EXPECT_EQ(a.uniform, b.uniform);
  for (const SensingDraw& c : {sensing_draw(8, 1, 30, 4), sensing_draw(7, 2, 30, 4), sensing_draw(7, 1, 31, 4),
                               sensing_draw(7, 1, 30, 5)})
    EXPECT_NE(a.position, c.position);
  EXPECT_GE(a.uniform, 0.0);
  EXPECT_LT(a.uniform, 1.0);
}

// Detected fraction and mean miss-run length, over many static obstacles in range, with memory
// 0 so that a track is in the belief exactly at the states it is detected.
struct MissStats {
  double detected_fraction = 0;
  double mean_miss_run = 0;  // in states
};
MissStats miss_stats(double p, double burst_s) {
  PerceptionParams params;
  params.detection_probability = p;
  params.miss_burst_s = burst_s;
  params.range_m = 1e9;  // not perfect: the tracks run
  const int n = 400, steps = 500;
  const std::vector<Obstacle> truth = grid(n);
  Perception perception(params, 1, n, kDt, 3);
  std::vector<int> run(n, 0);
  long long detected = 0, runs = 0, run_states = 0;
  for (int k = 0; k < steps; ++k) {
    perception.sense(k, {Vec3::Zero()}, truth);
    std::vector<char> seen(n, 0);
    for (int id : perception.belief(0).ids) seen[id] = 1;
    for (int o = 0; o < n; ++o) {
      detected += seen[o];
      if (!seen[o]) ++run[o];
      else if (run[o] > 0) ++runs, run_states += run[o], run[o] = 0;
    }
  }
  return {static_cast<double>(detected) / (n * steps), static_cast<double>(run_states) / runs};
}

TEST(Perception, IndependentMissesHaveTheDetectionProbability) {
  const MissStats s = miss_stats(0.8, 0.0);
  EXPECT_NEAR(s.detected_fraction, 0.8, 0.005);  // 200000 states: sd 0.0009
  EXPECT_NEAR(s.mean_miss_run, 1 / 0.8, 0.03);   // geometric with success probability p
}

TEST(Perception, MissBurstsKeepTheDetectionProbabilityAndLastTheirMean) {
  const MissStats s = miss_stats(0.8, 1.0);
  // Bursts correlate the states: 400 chains of 500 states, each with about 10 bursts.
  EXPECT_NEAR(s.detected_fraction, 0.8, 0.015);
  EXPECT_NEAR(s.mean_miss_run, 1.0 / kDt, 0.6);  // mean burst 1 s = 10 states
}

TEST(Perception, ABurstTheStepCannotRealiseIsRefused) {
  PerceptionParams p;
  p.detection_probability = 0.8;
  p.miss_burst_s = 0.05;
  EXPECT_THROW(p.check_step(kDt, "s1"), InputError);
  p.miss_burst_s = 0.1;
  EXPECT_NO_THROW(p.check_step(kDt, "s1"));
  p.detection_probability = 0.2;  // entering a miss: (dt / burst) (1 - p) / p = 4 per step
  try {
    p.check_step(kDt, "s1");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "/perception/miss_burst_s: must be 0 or at least 0.4 s with detection_probability 0.2 and "
                           "the 0.1 s step of s1 (got 0.1)");
  }
}

// The filter's model made true: each obstacle starts with a velocity drawn from the new track's
// prior and accelerates by white noise of the filter's sd, held over each step. Then its
// posterior is exact, and kappa posterior sds cover the true center with the chi distribution's
// frequency for 3 dof.
TEST(Perception, InflationByKappaPosteriorSdCoversTheTrueCenterAtTheChiFrequency) {
  PerceptionParams params;
  params.position_sd_m = 0.5;
  params.radius_sd_m = 0.2;  // the radius error must not disturb the centers
  params.accel_sd_mps2 = 0.3;
  params.inflation_sd = 2;
  const int n = 4000, steps = 40;
  std::vector<Obstacle> truth = grid(n);
  std::vector<Vec3> v(n);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal;
  for (Vec3& x : v) x = kNewTrackSpeedSd * Vec3(normal(rng), normal(rng), normal(rng));
  Perception perception(params, 1, n, kDt, 5);
  for (int k = 0; k < steps; ++k) {
    perception.sense(k, {Vec3::Zero()}, truth);
    for (int o = 0; o < n; ++o) {
      const Vec3 a = params.accel_sd_mps2 * Vec3(normal(rng), normal(rng), normal(rng));
      truth[o].center += v[o] * kDt + a * (kDt * kDt / 2);
      v[o] += a * kDt;
    }
  }
  // The belief of the last sense() is of the centers before the last move: undo it.
  perception.sense(steps, {Vec3::Zero()}, truth);
  const Belief& b = perception.belief(0);
  ASSERT_EQ(static_cast<int>(b.ids.size()), n);
  for (double kappa : {1.0, 2.0, 3.0}) {
    int covered = 0, radius_covered = 0;
    for (int t = 0; t < n; ++t) {
      const int o = b.ids[t];
      covered += (b.obstacles[t].center - truth[o].center).norm() <= kappa * b.position_sd_m[t];
      const double radius_estimate = b.obstacles[t].radius - params.inflation_sd * (b.position_sd_m[t] + b.radius_sd_m[t]);
      radius_covered += std::abs(radius_estimate - truth[o].radius) <= kappa * b.radius_sd_m[t];
    }
    // 4000 obstacles: binomial sd at most 0.008; the bound is about 4 sd.
    EXPECT_NEAR(static_cast<double>(covered) / n, chi3_cdf(kappa), 0.03) << "kappa " << kappa;
    EXPECT_NEAR(static_cast<double>(radius_covered) / n, std::erf(kappa / std::sqrt(2.0)), 0.03) << "kappa " << kappa;
  }
  // The inflation is the one stated: kappa (center sd + radius sd) on top of the estimate.
  EXPECT_NEAR(b.radius_sd_m[0], params.radius_sd_m / std::sqrt(steps + 1.0), 1e-12);
}

TEST(Perception, AStaticObstacleStopsDriftingAcrossTheHorizon) {
  PerceptionParams params;
  params.position_sd_m = 0.5;
  const int n = 500;
  const std::vector<Obstacle> truth = grid(n);
  Perception perception(params, 1, n, kDt, 9);
  const auto rms_speed = [&] {
    double sum = 0;
    for (const Obstacle& o : perception.belief(0).obstacles) sum += o.velocity.squaredNorm();
    return std::sqrt(sum / n);
  };
  double early = 0;
  for (int k = 0; k <= 300; ++k) {
    perception.sense(k, {Vec3::Zero()}, truth);
    if (k == 5) early = rms_speed();
  }
  const double late = rms_speed();
  EXPECT_LT(late, early / 3);
  // Over the samplers' 3 s horizon the believed drift stays within the sensor's own noise.
  EXPECT_LT(3.0 * late, params.position_sd_m);
}

// Without noise the centers are the true ones; without process noise either, the velocity is the
// finite difference of two states, exact for constant velocity.
TEST(Perception, NoiseFreeSensingRecoversCentersAndVelocities) {
  PerceptionParams params;
  params.range_m = 1e9;
  params.accel_sd_mps2 = 0;
  std::vector<Obstacle> truth = grid(20);
  for (int o = 0; o < 20; ++o) truth[o].velocity = Vec3(0.1 * o, -0.5, 0.2);
  Perception perception(params, 1, 20, kDt, 1);
  for (int k = 0; k < 10; ++k) {
    std::vector<Obstacle> now = truth;
    for (Obstacle& o : now) o.center = o.center_at(k * kDt);
    perception.sense(k, {Vec3::Zero()}, now);
    const Belief& b = perception.belief(0);
    ASSERT_EQ(b.ids.size(), 20u);
    for (int t = 0; t < 20; ++t) {
      EXPECT_LT((b.obstacles[t].center - now[t].center).norm(), 1e-9);
      EXPECT_EQ(b.obstacles[t].radius, now[t].radius);
      if (k >= 1) {
        EXPECT_LT((b.obstacles[t].velocity - now[t].velocity).norm(), 1e-9) << k;
      }
    }
  }
}

// A shape's covering spheres are believed as spheres of that shape (Task 1's one row per shape),
// listed ones as listed, under noise and misses.
TEST(Perception, BelievedSpheresKeepTheirShape) {
  PerceptionParams params;
  params.position_sd_m = 0.2;
  params.detection_probability = 0.7;
  std::vector<Obstacle> truth = grid(12);
  for (int o = 0; o < 12; ++o) truth[o].shape = o < 4 ? -1 : (o - 4) / 3;  // 4 listed, shapes 0, 1, 1, 1, 2, ...
  Perception perception(params, 2, 12, kDt, 5);
  int seen = 0;
  for (int k = 0; k < 5; ++k) {
    perception.sense(k, {Vec3::Zero(), Vec3(1, 1, 1)}, truth);
    for (int a = 0; a < 2; ++a) {
      const Belief& b = perception.belief(a);
      for (std::size_t t = 0; t < b.ids.size(); ++t) EXPECT_EQ(b.obstacles[t].shape, truth[b.ids[t]].shape) << k << " " << t;
      seen += static_cast<int>(b.ids.size());
    }
  }
  EXPECT_GT(seen, 0);
}

TEST(Perception, OutOfRangeObstaclesAreNotSeenAndMemoryKeepsAMissedTrack) {
  PerceptionParams params;
  params.range_m = 5;
  params.detection_probability = 0.5;
  params.track_memory_s = 0.3;  // three states
  std::vector<Obstacle> truth(2);
  truth[0].center = Vec3(3, 0, 0);   // surface 2 m away: in range
  truth[1].center = Vec3(20, 0, 0);  // 19 m: out of range
  Perception perception(params, 1, 2, kDt, 2);
  int last_detection = -1, longest_coast = 0;
  for (int k = 0; k < 400; ++k) {
    perception.sense(k, {Vec3::Zero()}, truth);
    const Belief& b = perception.belief(0);
    for (int id : b.ids) EXPECT_EQ(id, 0);
    if (sensing_draw(2, 0, k, 0).uniform < 0.5) last_detection = k;
    // The track lives exactly while the last detection is at most three states old.
    const bool live = !b.ids.empty();
    EXPECT_EQ(live, last_detection >= 0 && k - last_detection <= 3) << k;
    if (live) longest_coast = std::max(longest_coast, k - last_detection);
  }
  EXPECT_EQ(longest_coast, 3);
}

TEST(Perception, TheTeamMapIsSharedAndTighterThanOneSensor) {
  PerceptionParams params;
  params.position_sd_m = 0.5;
  const std::vector<Obstacle> truth = grid(50);
  const std::vector<Vec3> aux = {Vec3::Zero(), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  Perception alone(params, 3, 50, kDt, 4);
  params.shared = true;
  Perception team(params, 3, 50, kDt, 4);
  for (int k = 0; k < 20; ++k) {
    alone.sense(k, aux, truth);
    team.sense(k, aux, truth);
    for (int a = 0; a < 3; ++a) {
      ASSERT_EQ(team.belief(a).ids.size(), 50u);
      EXPECT_EQ(team.belief(a).obstacles[7].center, team.belief(0).obstacles[7].center);
      // Three equal sensors: a first fix of a third of the variance, and tighter ever after.
      if (k == 0) {
        EXPECT_NEAR(team.belief(a).position_sd_m[7], 0.5 / std::sqrt(3.0), 1e-12);
      }
      EXPECT_LT(team.belief(a).position_sd_m[7], alone.belief(a).position_sd_m[7]);
    }
  }
  EXPECT_NE(alone.belief(0).obstacles[7].center, alone.belief(1).obstacles[7].center);
}

}  // namespace
}  // namespace sightline
