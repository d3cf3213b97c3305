// Reproducible uniform draws for tests: Philox keyed by (seed, stream), counter = draw index.
#pragma once

#include <Random123/philox.h>

#include <cmath>
#include <cstdint>
#include <numbers>

#include "core/types.h"

namespace sightline::testing {

class Uniform {
 public:
  Uniform(std::uint32_t seed, std::uint32_t stream) : key_{{seed, stream}} {}
  /// In [0, 1), 53 random bits.
  double next() {
    const r123::Philox4x32::ctr_type ctr{{count_++, 0u, 0u, 0u}};
    const r123::Philox4x32::ctr_type out = rng_(ctr, key_);
    const std::uint64_t bits = (static_cast<std::uint64_t>(out[0]) << 32) | out[1];
    return static_cast<double>(bits >> 11) * 0x1.0p-53;
  }
  double in(double lo, double hi) { return lo + (hi - lo) * next(); }
  double operator()(double lo, double hi) { return in(lo, hi); }
  /// Each coordinate uniform in [lo, hi), drawn x, y, z in that order.
  Vec3 vec(double lo, double hi) {
    const double x = in(lo, hi), y = in(lo, hi);
    return Vec3(x, y, in(lo, hi));
  }
  /// Uniform on the unit sphere: z uniform, azimuth uniform.
  Vec3 unit() {
    const double z = in(-1.0, 1.0), phi = in(0.0, 2.0 * std::numbers::pi);
    const double s = std::sqrt(1.0 - z * z);
    return {s * std::cos(phi), s * std::sin(phi), z};
  }

 private:
  r123::Philox4x32 rng_;
  r123::Philox4x32::key_type key_;
  std::uint32_t count_ = 0;
};

}  // namespace sightline::testing
