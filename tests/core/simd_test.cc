// The pack helpers whose vector forms must give the scalar formula's bits: the fixed-order lane
// sum the samplers' reductions rest on, and the exact float -> double load.
#include "core/simd.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <random>

namespace sightline {
namespace {

TEST(Simd, ReduceAddIsThePairwiseHalvesSumBitwise) {
  std::mt19937_64 rng(11);
  // Magnitudes spread over 2^-30 .. 2^30 with both signs, so the order of the additions shows.
  std::uniform_real_distribution<double> exponent(-30.0, 30.0), sign(-1.0, 1.0);
  for (int trial = 0; trial < 20000; ++trial) {
    simd::PackD x;
    double a[simd::kLanes];
    for (int i = 0; i < simd::kLanes; ++i) a[i] = x[i] = std::copysign(std::exp2(exponent(rng)), sign(rng));
    const double expected = ((a[0] + a[4]) + (a[2] + a[6])) + ((a[1] + a[5]) + (a[3] + a[7]));
    ASSERT_EQ(std::bit_cast<std::uint64_t>(simd::reduce_add(x)), std::bit_cast<std::uint64_t>(expected)) << trial;
  }
}

TEST(Simd, LoadAsDoubleWidensEveryFloatExactlyFromAnyAlignment) {
  float buffer[simd::kLanes + 1];
  for (int i = 0; i <= simd::kLanes; ++i) buffer[i] = std::nextafter(1.0f, 2.0f) * static_cast<float>(i - 4) / 3.0f;
  for (int offset = 0; offset <= 1; ++offset) {
    const simd::PackD x = simd::load_as_double(buffer + offset);
    for (int i = 0; i < simd::kLanes; ++i) ASSERT_EQ(x[i], static_cast<double>(buffer[offset + i])) << i;
  }
}

}  // namespace
}  // namespace sightline
