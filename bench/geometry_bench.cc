// Cost of the exact FoV geometry per (aux UAV, obstacle, step): the metrics call these for every
// recorded state.
#include <Random123/philox.h>
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "core/geometry.h"

namespace sightline {
namespace {

struct Case {
  FovCone cone;
  Vec3 center;
  double radius;
};

double uniform(uint32_t index, uint32_t lane) {
  const r123::Philox4x32 rng;
  const r123::Philox4x32::ctr_type out = rng({{index, lane, 0u, 0u}}, {{2024u, 1u}});
  return static_cast<double>(out[0]) * 0x1.0p-32;
}

// 256 fixed random cone-sphere pairs; `intersecting` keeps only pairs that overlap (the slow
// path of the volume), otherwise a mix like the paper's scenes, most of them disjoint.
std::vector<Case> make_cases(bool intersecting) {
  std::vector<Case> cases;
  for (uint32_t i = 0; cases.size() < 256; ++i) {
    const double length = 2.0 + 8.0 * uniform(i, 0);
    const double half_angle = (5.0 + 40.0 * uniform(i, 1)) * std::numbers::pi / 180.0;
    const double z = 2.0 * uniform(i, 2) - 1.0, phi = 2.0 * std::numbers::pi * uniform(i, 3);
    const Vec3 axis(std::sqrt(1.0 - z * z) * std::cos(phi), std::sqrt(1.0 - z * z) * std::sin(phi),
                    z);
    const FovCone cone = make_fov_cone(Vec3::Zero(), length * axis, half_angle);
    const double t = (1.4 * uniform(i, 4) - 0.2) * length;
    const double radius = 0.3 + 2.0 * uniform(i, 5);
    const double offset =
        intersecting ? uniform(i, 6) * (t * std::tan(half_angle) + radius) : 10.0 * uniform(i, 6);
    const Case c{cone, t * axis + offset * axis.unitOrthogonal(), radius};
    if (intersecting && !cone_intersects_sphere(c.cone, c.center, c.radius)) continue;
    cases.push_back(c);
  }
  return cases;
}

void BM_IntersectionVolume(benchmark::State& state) {
  const std::vector<Case> cases = make_cases(state.range(0) != 0);
  size_t i = 0;
  for (auto _ : state) {
    const Case& c = cases[i++ % cases.size()];
    benchmark::DoNotOptimize(intersection_volume(c.cone, c.center, c.radius));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_IntersectionVolume)->ArgName("intersecting")->Arg(0)->Arg(1);

void BM_ConeSphereClearance(benchmark::State& state) {
  const std::vector<Case> cases = make_cases(false);
  size_t i = 0;
  for (auto _ : state) {
    const Case& c = cases[i++ % cases.size()];
    benchmark::DoNotOptimize(cone_sphere_clearance(c.cone, c.center, c.radius));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ConeSphereClearance);

void BM_LosPoints(benchmark::State& state) {
  const std::vector<Case> cases = make_cases(false);
  size_t i = 0;
  for (auto _ : state) {
    const Case& c = cases[i++ % cases.size()];
    benchmark::DoNotOptimize(los_points(c.cone, c.center, c.radius));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_LosPoints);

}  // namespace
}  // namespace sightline
