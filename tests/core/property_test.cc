// Property test: random valid scenarios (Philox, fixed key) through the parser and a few steps of
// the closed loop with a small PIC configuration. Every generated document must be accepted,
// every run must finish, and every state and metric must be finite and within its bounds.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/scenario.h"
#include "experiments/loop/simulation.h"
#include "experiments/loop/variant.h"
#include "tests/uniform.h"

namespace sightline {
namespace {

using nlohmann::json;

constexpr int kScenarios = 1000;
constexpr int kSteps = 10;

// Uniform draws keyed by (fixed key, scenario index); the counter is the draw.
class Draw : public testing::Uniform {
 public:
  explicit Draw(std::uint32_t scenario) : Uniform(0x51617431u, scenario) {}
  int integer(int lo, int hi) { return std::min(hi, lo + static_cast<int>(next() * (hi - lo + 1))); }
  Vec3 in_box(const Vec3& lo, const Vec3& hi) { return {in(lo.x(), hi.x()), in(lo.y(), hi.y()), in(lo.z(), hi.z())}; }
};

json vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

// A world of random size and place; UAV starts inside it, pairwise at least 1 m apart; waypoints
// inside it; obstacles (some moving) whose surfaces stay at least 1 m from every start.
json random_scenario(int index) {
  Draw d(static_cast<std::uint32_t>(index));
  const Vec3 world_min = d.in_box(Vec3::Constant(-20), Vec3::Constant(20));
  const Vec3 world_max = world_min + d.in_box(Vec3::Constant(6), Vec3::Constant(40));
  const Vec3 lo = world_min + Vec3::Constant(0.5), hi = world_max - Vec3::Constant(0.5);

  const int num_aux = d.integer(1, 4);
  std::vector<Vec3> starts;
  while (static_cast<int>(starts.size()) < 1 + num_aux) {
    const Vec3 p = d.in_box(lo, hi);
    if (std::all_of(starts.begin(), starts.end(), [&](const Vec3& q) { return (p - q).norm() >= 1.0; }))
      starts.push_back(p);
  }
  json doc;
  doc["schema"] = kScenarioSchema;
  doc["name"] = "random_" + std::to_string(index);
  doc["dt"] = d.in(0.02, 0.2);
  doc["steps"] = kSteps;
  doc["world"] = {{"min", vec(world_min)}, {"max", vec(world_max)}};
  doc["camera"] = {{"fov_deg", d.in(5, 150)}};
  doc["viewpoint_distance_m"] = d.in(0.5, 10);
  doc["safety_margin_m"] = d.in(0.05, 2);
  doc["los_margin_m"] = d.in(0.05, 1);
  doc["limits"] = {{"max_accel_mps2", d.in(0.2, 6)}, {"max_speed_mps", d.in(0.2, 6)}};

  json main;
  main["start"] = vec(starts[0]);
  main["waypoints"] = json::array();
  for (int w = d.integer(1, 5); w > 0; --w) main["waypoints"].push_back(vec(d.in_box(world_min, world_max)));
  json schedule = json::array({{{"step", 0}, {"task", d.next() < 0.5 ? "reachability" : "manipulability"}}});
  if (d.next() < 0.5)
    schedule.push_back({{"step", d.integer(1, kSteps)}, {"task", d.next() < 0.5 ? "reachability" : "manipulability"}});
  main["task_schedule"] = schedule;
  main["max_accel_mps2"] = d.in(0.2, 4);
  main["max_speed_mps"] = d.in(0.2, 4);
  main["operator_noise_mps2"] = d.next() < 0.2 ? 0.0 : d.in(0, 0.5);
  main["waypoint_tolerance_m"] = d.in(0.1, 2);
  doc["main"] = main;

  doc["aux"] = json::array();
  for (int i = 1; i <= num_aux; ++i) doc["aux"].push_back({{"start", vec(starts[i])}});

  doc["obstacles"] = json::array();
  const int num_obstacles = d.integer(0, 6);
  for (int tries = 0; static_cast<int>(doc["obstacles"].size()) < num_obstacles && tries < 100; ++tries) {
    const Vec3 c = d.in_box(world_min, world_max);
    const double r = d.in(0.2, 4);
    if (!std::all_of(starts.begin(), starts.end(), [&](const Vec3& p) { return (p - c).norm() >= r + 1.0; }))
      continue;
    json o = {{"center", vec(c)}, {"radius", r}};
    if (d.next() < 0.4) o["velocity"] = vec(d.in_box(Vec3::Constant(-1.5), Vec3::Constant(1.5)));
    doc["obstacles"].push_back(o);
  }
  return doc;
}

RunConfig small_config() {
  RunConfig c;
  c.pic.samples = 32;
  c.pic.horizon = 8;
  return c;
}


void expect_sane_run(const Scenario& s, const VariantSpec& variant, const RunResult& run, const std::string& what) {
  const Trajectory& tr = run.trajectory;
  const int uavs = 1 + static_cast<int>(s.aux.size());
  ASSERT_EQ(static_cast<int>(tr.p.size()), uavs) << what;
  for (int i = 0; i < uavs; ++i) {
    ASSERT_EQ(static_cast<int>(tr.p[i].size()), s.steps + 1) << what;
    ASSERT_EQ(static_cast<int>(tr.v[i].size()), s.steps + 1) << what;
    const double max_speed = i == 0 ? s.main.bounds.max_speed : s.aux_bounds.max_speed;
    for (int k = 0; k <= s.steps; ++k) {
      ASSERT_TRUE(tr.p[i][k].allFinite() && tr.v[i][k].allFinite()) << what << " uav " << i << " step " << k;
      // The speed bound holds, and position follows the new velocity (eq. (1): v first, then p).
      EXPECT_LE(tr.v[i][k].norm(), max_speed * (1 + 1e-12)) << what << " uav " << i << " step " << k;
      if (k > 0) {
        const Vec3 predicted = tr.p[i][k - 1] + tr.v[i][k] * s.dt;
        EXPECT_LE((tr.p[i][k] - predicted).norm(), 1e-9 * (1 + predicted.norm())) << what << " uav " << i;
      }
    }
  }
  const RunMetrics& m = run.metrics;
  EXPECT_TRUE(m.occluded_percent >= 0 && m.occluded_percent <= 100) << what << ": " << m.occluded_percent;
  EXPECT_TRUE(m.collisions >= 0 && m.collisions <= s.steps + 1) << what << ": " << m.collisions;
  ASSERT_EQ(static_cast<int>(m.path_length_m.size()), uavs) << what;
  ASSERT_EQ(static_cast<int>(m.min_clearance_m.size()), uavs) << what;
  ASSERT_EQ(static_cast<int>(m.aux.size()), uavs - 1) << what;
  for (int i = 0; i < uavs; ++i) {
    EXPECT_TRUE(std::isfinite(m.path_length_m[i]) && m.path_length_m[i] >= 0) << what << ": " << m.path_length_m[i];
    // Every UAV has another UAV to clear, so the clearance is finite.
    EXPECT_TRUE(std::isfinite(m.min_clearance_m[i])) << what << " uav " << i << ": " << m.min_clearance_m[i];
  }
  for (const AuxMetrics& a : m.aux) {
    EXPECT_TRUE(a.occluded_percent >= 0 && a.occluded_percent <= 100) << what;
    EXPECT_TRUE(std::isfinite(a.distance_error_max_m) && a.distance_error_max_m >= 0) << what;
    EXPECT_TRUE(std::isfinite(a.distance_error_mean_m) && a.distance_error_mean_m >= 0 &&
                a.distance_error_mean_m <= a.distance_error_max_m * (1 + 1e-12) + 1e-15)
        << what << ": mean " << a.distance_error_mean_m << ", max " << a.distance_error_max_m;
    ASSERT_EQ(static_cast<int>(a.intersection_volume_m3.size()), s.steps + 1) << what;
    for (double v : a.intersection_volume_m3) EXPECT_TRUE(std::isfinite(v) && v >= 0) << what << ": " << v;
  }
  const SamplerSummary& sampler = run.sampler;
  if (variant.reach_aux == ReachLaw::kPic) {
    // One iteration per aux UAV and step; each ESS lies in [1, K]; temperatures are positive.
    EXPECT_EQ(sampler.iterations, s.steps * (uavs - 1)) << what;
    EXPECT_GE(sampler.ess_mean, 1.0 - 1e-9) << what;
    EXPECT_LE(sampler.ess_mean, 32.0 + 1e-9) << what;
    EXPECT_GT(sampler.temperature_p05, 0.0) << what;
    EXPECT_LE(sampler.temperature_p05, sampler.temperature_p95) << what;
    EXPECT_TRUE(std::isfinite(sampler.temperature_mean)) << what;
  } else {
    EXPECT_EQ(sampler.iterations, 0) << what;
  }
}

TEST(Property, RandomValidScenariosRunWithFiniteMetrics) {
  const RunConfig config = small_config();
  const std::vector<VariantSpec> variants = builtin_variants();
  int obstacles = 0, moving = 0, switches = 0;
  for (int i = 0; i < kScenarios; ++i) {
    const json doc = random_scenario(i);
    const std::string what = "scenario " + std::to_string(i);
    Scenario s;
    try {
      s = parse_scenario(doc.dump(), what);
    } catch (const InputError& e) {
      FAIL() << "the generator made a scenario the loader rejects: " << e.what() << "\n" << doc.dump();
    }
    obstacles += static_cast<int>(s.obstacles.size());
    for (const auto& o : s.obstacles) moving += o.velocity.squaredNorm() > 0;
    switches += s.main.task_schedule.size() > 1;
    const VariantSpec& variant = variants[i % variants.size()];
    RunResult run;
    ASSERT_NO_THROW(run = simulate(s, variant, static_cast<std::uint64_t>(i + 1), 1, config)) << what << "\n" << doc.dump();
    expect_sane_run(s, variant, run, what + " (" + variant.name + ")");
    if (::testing::Test::HasFailure()) FAIL() << doc.dump();
    // Reproducible: the same key gives the same trajectory, bit for bit.
    if (i % 50 == 0) {
      const RunResult again = simulate(s, variant, static_cast<std::uint64_t>(i + 1), 1, config);
      for (std::size_t u = 0; u < run.trajectory.p.size(); ++u)
        ASSERT_EQ(run.trajectory.p[u], again.trajectory.p[u]) << what << " uav " << u;
    }
  }
  // The generator covers what it should: obstacles, moving ones, task switches.
  EXPECT_GT(obstacles, kScenarios);
  EXPECT_GT(moving, kScenarios / 4);
  EXPECT_GT(switches, kScenarios / 4);
}

}  // namespace
}  // namespace sightline
