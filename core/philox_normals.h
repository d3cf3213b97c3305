// Counter-based normals in double precision for the simulation's own noise (the main UAV's
// operator, the aux UAVs' sensors): Philox4x64 (Random123) keyed by (seed, domain), one block per
// counter, turned into four standard normals by Box-Muller. A pure function of its arguments, so
// a draw never depends on what was drawn before it or on the thread that draws it.
#pragma once

#include <Random123/philox.h>

#include <array>
#include <cmath>
#include <cstdint>

namespace sightline {

/// A 64-bit word as a uniform in (0, 1], never 0, so that its log is finite.
inline double philox_uniform(std::uint64_t x) { return (static_cast<double>(x >> 11) + 1.0) * 0x1.0p-53; }

/// The Philox4x64 block of counter `ctr` under key (seed, domain).
inline std::array<std::uint64_t, 4> philox_block(std::uint64_t seed, std::uint64_t domain,
                                                 const std::array<std::uint64_t, 4>& ctr) {
  using Philox = r123::Philox4x64;
  const Philox::key_type key = {{seed, domain}};
  const Philox::ctr_type c = {{ctr[0], ctr[1], ctr[2], ctr[3]}};
  const Philox::ctr_type r = Philox()(c, key);
  return {r[0], r[1], r[2], r[3]};
}

/// Four standard normals from one block: Box-Muller on words (0, 1) and (2, 3).
inline std::array<double, 4> philox_normals(const std::array<std::uint64_t, 4>& r) {
  const double r0 = std::sqrt(-2.0 * std::log(philox_uniform(r[0])));
  const double r1 = std::sqrt(-2.0 * std::log(philox_uniform(r[2])));
  const double two_pi = 6.283185307179586;
  return {r0 * std::cos(two_pi * philox_uniform(r[1])), r0 * std::sin(two_pi * philox_uniform(r[1])),
          r1 * std::cos(two_pi * philox_uniform(r[3])), r1 * std::sin(two_pi * philox_uniform(r[3]))};
}

}  // namespace sightline
