// The sampler's noise: Philox4x32-10 (Random123) keyed by (seed, UAV, control step), turned into
// standard normals by Box-Muller in single precision with our own log (a polynomial, no division)
// and sin and cos (fdlibm's float kernels), all with fused multiply-adds and within 2 ulp of float,
// for either precision of the rollouts: the double rollouts widen the same float normals, so both
// precisions draw the same noise.
//
// Every function is a template over the lane type: `float`/`uint32_t` for one sample, or
// simd::PackF/PackU32 for kFloatLanes samples. Both spell the same IEEE operations in the same
// order, so the scalar reference sampler and the SIMD kernel draw bitwise identical noise
// (tested). The noise of sample k at time step t is a pure function of (key, k, t): thread count,
// block size and lane width never change it. Steps come in fours, so that for D control axes D
// Philox blocks (4 D words) give exactly the 2 D Box-Muller pairs of four steps' 4 D normals
// (for the UAV's D = 3: three blocks, twelve normals).
#pragma once

#include <algorithm>
#include <cstdint>
#include <type_traits>

#include "pic/config.h"
#include "core/simd.h"

// Packs are passed by value between inline functions of this library only, so the note about
// the AVX-512 argument ABI does not apply.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"

namespace sightline::pic::noise {

/// Philox key and the counter words that do not vary within one control step.
/// Counter = (sample index, time step, control_step low 32 bits, control_step high 32 bits), so
/// distinct control steps never share a counter; key = 64-bit hash of (seed, uav).
struct Stream {
  std::uint32_t key0 = 0, key1 = 0;
  std::uint32_t ctr2 = 0, ctr3 = 0;
};

/// SplitMix64 finalizer: a bijection on 64 bits with good avalanche.
inline std::uint64_t mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

inline Stream make_stream(const NoiseKey& key) {
  const std::uint64_t k = mix64(mix64(key.seed) + key.uav);
  Stream s;
  s.key0 = static_cast<std::uint32_t>(k);
  s.key1 = static_cast<std::uint32_t>(k >> 32);
  s.ctr2 = static_cast<std::uint32_t>(key.control_step);
  s.ctr3 = static_cast<std::uint32_t>(key.control_step >> 32);
  return s;
}

/// Philox4x32 with 10 rounds (Random123's philox4x32, bitwise) of N independent blocks, round by
/// round, so that the blocks' dependency chains (a multiply, a shift and an xor per round)
/// overlap. Each lane of c[n] holds one 32-bit word in the low half of a 64-bit integer; on
/// return the words are in the low halves and the upper halves hold garbage.
template <int N, class U>
[[gnu::always_inline]] inline void philox4x32_10_low(U (&c)[N][4], std::uint32_t key0, std::uint32_t key1) {
  constexpr std::uint32_t kM0 = 0xD2511F53u, kM1 = 0xCD9E8D57u;
  constexpr std::uint32_t kW0 = 0x9E3779B9u, kW1 = 0xBB67AE85u;
#pragma GCC unroll 10
  for (int round = 0; round < 10; ++round) {
#pragma GCC unroll 8
    for (int n = 0; n < N; ++n) {
      // Upper halves of the lanes may hold garbage between rounds: mul32 only reads the low 32
      // bits, and the callers take the low halves of the outputs.
      const U p0 = simd::mul32(c[n][0], kM0);
      const U p1 = simd::mul32(c[n][2], kM1);
      const U n0 = (p1 >> 32) ^ c[n][1] ^ key0;
      const U n2 = (p0 >> 32) ^ c[n][3] ^ key1;
      c[n][0] = n0;
      c[n][1] = p1;
      c[n][2] = n2;
      c[n][3] = p0;
    }
    key0 += kW0;
    key1 += kW1;
  }
}

/// One Philox4x32-10 block, its outputs reduced to 32 bits.
template <class U>
[[gnu::always_inline]] inline void philox4x32_10(U c[4], std::uint32_t key0, std::uint32_t key1) {
  U blocks[1][4] = {{c[0], c[1], c[2], c[3]}};
  philox4x32_10_low<1>(blocks, key0, key1);
  for (int i = 0; i < 4; ++i) c[i] = blocks[0][i] & 0xFFFFFFFFu;
}

/// exp(x) for x <= 0; 0 below -708 (where the result would be subnormal). Degree-13 Taylor
/// polynomial after reduction by multiples of ln 2, < 2 ulp.
template <class D>
[[gnu::always_inline]] inline D exp_nonpositive(D x) {
  using U = simd::Bits<D>;
  constexpr double kInvLn2 = 1.44269504088896338700e+00;
  constexpr double kLn2Hi = 6.93147180369123816490e-01, kLn2Lo = 1.90821492927058770002e-10;
  constexpr double kShifter = 0x1.8p52;  // adding it rounds to an integer held in the low bits
  const D shifted = x * kInvLn2 + kShifter;
  const U kbits = simd::bitcast<U>(shifted);
  const D k = shifted - kShifter;
  const D r = (x - k * kLn2Hi) - k * kLn2Lo;  // |r| <= ln2 / 2
  D p = simd::splat<D>(1.0 / 6227020800.0);  // 1/13!
  constexpr double kInvFact[13] = {1.0 / 479001600.0, 1.0 / 39916800.0, 1.0 / 3628800.0,
                                   1.0 / 362880.0,    1.0 / 40320.0,    1.0 / 5040.0,
                                   1.0 / 720.0,       1.0 / 120.0,      1.0 / 24.0,
                                   1.0 / 6.0,         0.5,              1.0,
                                   1.0};
  for (double c : kInvFact) p = simd::fma(p, r, c);
  // 2^k from the low 12 bits of kbits (k in [-1022, 0] wherever the result is used).
  const D scale = simd::bitcast<D>((kbits + 1023u) << 52);
  const D result = p * scale;
  return (x < -708.0) ? simd::splat<D>(0.0) : result;
}

/// cos and sin of theta = q*pi/2 + x from c = cos x, s = sin x and the quadrant q (low two bits).
template <class D>
[[gnu::always_inline]] inline void quadrant_cos_sin(simd::Bits<D> q, D c, D s, D& cos_out, D& sin_out) {
  using U = simd::Bits<D>;
  const auto odd = (q & 1u) != 0u;
  const D sin_base = odd ? c : s;
  const D cos_base = odd ? s : c;
  // Negation flips the sign bit: sin is negative in quadrants 2 and 3, cos in 1 and 2.
  constexpr std::uint32_t kSign = 0x80000000u;
  sin_out = simd::bitcast<D>(simd::bitcast<U>(sin_base) ^ ((q << 30) & kSign));
  cos_out = simd::bitcast<D>(simd::bitcast<U>(cos_base) ^ (((q + 1u) << 30) & kSign));
}

/// Natural log of x * 2^kScale for positive normal float x, without a division: x = 2^n (1 + r)
/// with 1 + r in [2/3, 4/3), log x = n ln2 + r + r^2 P(r), P of degree 7 fitted for the least
/// largest relative error of log1p on that interval (scripts/fit_log_polynomial.py prints the
/// coefficients). Within 1.2 ulp of float on [2^-33, 1] (tested). kScale only shifts n, so the
/// result is bitwise log_positive(x * 2^kScale) wherever that product is a normal float.
template <class F, int kScale = 0>
[[gnu::always_inline]] inline F log_positive(F x) {
  using U = simd::Bits<F>;
  constexpr std::uint32_t kTwoThirds = 0x3F2AAAABu;  // the bits of 2/3 rounded to float
  constexpr float kP[8] = {-0x1.ffffd6p-2f, 0x1.5554fcp-2f,  -0x1.00145p-2f,  0x1.99d3a8p-3f,
                           -0x1.503884p-3f, 0x1.1ea94cp-3f, -0x1.3b0e5cp-3f, 0x1.1f243cp-3f};
  constexpr float kLn2 = 0x1.62e43p-1f;
  const U shifted = simd::bitcast<U>(x) - kTwoThirds;
  const F n = simd::to_float(simd::bitcast<simd::SignedBits<F>>(shifted) >> 23) + static_cast<float>(kScale);
  const F r = simd::bitcast<F>((shifted & 0x007FFFFFu) + kTwoThirds) - 1.0f;  // exact
  const F r2 = r * r;
  // P by pairs in r, then Horner in r^2: four independent fused multiply-adds first.
  const F p01 = simd::fma(r, kP[1], kP[0]), p23 = simd::fma(r, kP[3], kP[2]);
  const F p45 = simd::fma(r, kP[5], kP[4]), p67 = simd::fma(r, kP[7], kP[6]);
  const F p = simd::fma(r2, simd::fma(r2, simd::fma(r2, p67, p45), p23), p01);
  return simd::fma(r2, p, simd::fma(n, kLn2, r));
}

/// cos and sin of the angle 2*pi*w/2^32 in float, from the word's top 26 bits (fdlibm's float
/// kernels on [-pi/4, pi/4] after an exact quadrant reduction in integer arithmetic).
template <class F>
[[gnu::always_inline]] inline void cos_sin_turn32(simd::Bits<F> w, F& cos_out, F& sin_out) {
  using U = simd::Bits<F>;
  constexpr float kS1 = -1.6666667163e-01f, kS2 = 8.3333337680e-03f, kS3 = -1.9841270114e-04f,
                  kS4 = 2.7557314297e-06f;
  constexpr float kC1 = 4.1666667908e-02f, kC2 = -1.3888889225e-03f, kC3 = 2.4801587642e-05f,
                  kC4 = -2.7557314297e-07f;
  constexpr float kTwoPiOver2p26 = static_cast<float>(6.283185307179586476925286766559 / 67108864.0);
  const U q = (w + 0x20000000u) >> 30;  // the nearest quarter turn (+ 1/8 turn, mod 2^32)
  // The offset from that quarter turn, in units of 2^-32 turns: w mod 2^30 as a signed 30-bit
  // number; its top 24 bits give [-2^23, 2^23), exact in float.
  const F r = simd::to_float(simd::bitcast<simd::SignedBits<F>>(w << 2) >> 8);
  const F x = r * kTwoPiOver2p26;                                // [-pi/4, pi/4)
  const F z = x * x;
  const F v = z * x;
  const F s = simd::fma(v, simd::fma(z, simd::fma(z, simd::fma(z, kS4, kS3), kS2), kS1), x);
  const F rc = z * simd::fma(z, simd::fma(z, simd::fma(z, kC4, kC3), kC2), kC1);
  const F hz = 0.5f * z;
  const F one_minus_hz = 1.0f - hz;
  const F c = one_minus_hz + simd::fma(z, rc, (1.0f - one_minus_hz) - hz);
  quadrant_cos_sin<F>(q, c, s, cos_out, sin_out);
}

/// The Box-Muller radius sqrt(-2 log u) for u = (w + 1/2) / 2^32, with w rounded to float (24
/// significant bits, so u keeps its relative precision down to 2^-33): u is never 0, so normals
/// are bounded by about 6.8. Near u = 1 the spacing of float is 2^-24, so radii below about 3.5e-4
/// (probability 6e-8) take a few discrete values, 0 among them.
template <class F>
[[gnu::always_inline]] inline F box_muller_radius(simd::Bits<F> w) {
  const F u_2p32 = simd::to_float(w) + 0.5f;  // u * 2^32
  return simd::sqrt(-2.0f * log_positive<F, -32>(u_2p32));
}

/// The Philox words of counters (k, c1 + b, ctr2, ctr3), b = 0 .. B - 1, in the 32-bit lanes of
/// F, one set of blocks per sample: the 32x32 -> 64-bit multiplies need 64-bit lanes, so a pack
/// of kFloatLanes runs two 8-lane blocks per counter, and all 2 B of them run interleaved.
template <int B, class F>
[[gnu::always_inline]] inline void philox_words(const Stream& stream, simd::Bits<F> k, std::uint32_t c1,
                                                simd::Bits<F> out[B][4]) {
  if constexpr (std::is_same_v<F, float>) {
    std::uint64_t c[B][4];
    for (int b = 0; b < B; ++b) {
      c[b][0] = k;
      c[b][1] = c1 + static_cast<std::uint32_t>(b);
      c[b][2] = stream.ctr2;
      c[b][3] = stream.ctr3;
    }
    philox4x32_10_low<B>(c, stream.key0, stream.key1);
    for (int b = 0; b < B; ++b) {
      for (int i = 0; i < 4; ++i) out[b][i] = static_cast<std::uint32_t>(c[b][i]);  // the low halves
    }
  } else {
    using simd::PackU;
    PackU c[2 * B][4];  // [2 b + half]
    const PackU k_half[2] = {simd::widen_half(k, 0), simd::widen_half(k, 1)};
#pragma GCC unroll 8
    for (int b = 0; b < 2 * B; ++b) {
      c[b][0] = k_half[b % 2];
      c[b][1] = simd::splat<PackU>(c1 + static_cast<std::uint32_t>(b / 2));
      c[b][2] = simd::splat<PackU>(stream.ctr2);
      c[b][3] = simd::splat<PackU>(stream.ctr3);
    }
    philox4x32_10_low<2 * B>(c, stream.key0, stream.key1);
#pragma GCC unroll 8
    for (int b = 0; b < B; ++b) {
      for (int i = 0; i < 4; ++i) out[b][i] = simd::narrow_concat(c[2 * b][i], c[2 * b + 1][i]);  // the low halves
    }
  }
}

/// Time steps per noise draw, and the normals of one draw of D axes per step.
inline constexpr int kStepsPerDraw = 4;
template <int D>
inline constexpr int kNormalsPerDrawOf = D * kStepsPerDraw;
/// The 4 D standard normals of sample k at time steps 4q .. 4q + 3: D Philox4x32-10 blocks with
/// counters (k, D q + b, ctr2, ctr3), b = 0 .. D - 1. The words (x0, x1, x2, x3) of block b make
/// the Box-Muller pairs 2b (radius word x0, angle word x1) and 2b + 1 (x2, x3); pair j gives
/// z[2j] = r cos and z[2j + 1] = r sin, and z[D s + axis] belongs to step 4q + s. F is float (one
/// sample) or simd::PackF (kFloatLanes samples).
template <class F, int D>
[[gnu::always_inline]] inline void normals_step_quad(const Stream& stream, simd::Bits<F> k, std::uint32_t q,
                                                     F (&z)[kNormalsPerDrawOf<D>]) {
  static_assert(std::is_same_v<simd::Element<F>, float>, "the normals are drawn in single precision");
  static_assert(D >= 1 && D <= kMaxControlDim, "the samplers draw 1 to kMaxControlDim axes per step");
  simd::Bits<F> words[D][4];
  philox_words<D, F>(stream, k, static_cast<std::uint32_t>(D) * q, words);
  // Pair p uses words[p / 2][2 (p % 2)] and [.. + 1] and gives z[2 p], z[2 p + 1].
  const auto pair = [&](int p) {
    const simd::Bits<F>* w = words[p / 2] + 2 * (p % 2);
    const F r = box_muller_radius<F>(w[0]);
    F c, s;
    cos_sin_turn32<F>(w[1], c, s);
    z[2 * p] = r * c;
    z[2 * p + 1] = r * s;
  };
  // Unrolled, the pairs' temporaries would be live beside the words: the packs run faster
  // rolled (fewer spills), the scalar reference unrolled.
  if constexpr (std::is_same_v<F, float>) {
#pragma GCC unroll 16
    for (int p = 0; p < 2 * D; ++p) pair(p);
  } else {
    for (int p = 0; p < 2 * D; ++p) pair(p);
  }
}

/// The normals of the kFloatLanes samples k at steps 0 .. h - 1 of D axes, as the fast kernel
/// draws a group's noise: rows[(D t + axis) * kFloatLanes + lane], in E (float, or double widened
/// exactly).
template <class E, int D>
[[gnu::always_inline]] inline void normals_group_rows(const Stream& stream, simd::PackU32 k, int h, E* rows) {
  constexpr int kRow = simd::kFloatLanes;
  for (int q = 0; kStepsPerDraw * q < h; ++q) {
    simd::PackF z[kNormalsPerDrawOf<D>];
    normals_step_quad<simd::PackF, D>(stream, k, static_cast<std::uint32_t>(q), z);
    const int steps = std::min(kStepsPerDraw, h - kStepsPerDraw * q);
    for (int n = 0; n < D * steps; ++n) {
      E* row = rows + static_cast<std::size_t>(kNormalsPerDrawOf<D> * q + n) * kRow;
      if constexpr (std::is_same_v<E, float>) {
        simd::store(row, z[n]);
      } else {
        simd::store_as_double(row, z[n]);
      }
    }
  }
}

}  // namespace sightline::pic::noise

#pragma GCC diagnostic pop
