// The shared noise generator: Philox against Random123, scalar path against SIMD path (bitwise),
// the math kernels against the C library, and the moments of the normals.
#include "pic/normal.h"

#include <Random123/philox.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

namespace sightline::pic {
namespace {

TEST(Philox, MatchesRandom123Philox4x32_10) {
  r123::Philox4x32 reference;
  for (std::uint32_t i = 0; i < 1000; ++i) {
    const r123::Philox4x32::ctr_type ctr = {{i * 2654435761u, i, 0xDEADBEEFu ^ i, 7u}};
    const r123::Philox4x32::key_type key = {{0x12345678u + i, 0x9ABCDEF0u - 3 * i}};
    const auto expected = reference(ctr, key);
    std::uint64_t c[4] = {ctr.v[0], ctr.v[1], ctr.v[2], ctr.v[3]};
    noise::philox4x32_10<std::uint64_t>(c, key.v[0], key.v[1]);
    for (int w = 0; w < 4; ++w) EXPECT_EQ(c[w], expected.v[w]) << "i=" << i << " word " << w;

    // The same words on the packed path, in every lane.
    simd::PackU pc[4];
    for (int w = 0; w < 4; ++w) {
      for (int lane = 0; lane < simd::kLanes; ++lane) pc[w][lane] = ctr.v[w];
    }
    pc[0][3] = ctr.v[0] + 1;  // one lane differs: lanes must not mix
    noise::philox4x32_10<simd::PackU>(pc, key.v[0], key.v[1]);
    for (int w = 0; w < 4; ++w) EXPECT_EQ(pc[w][0], expected.v[w]);
    EXPECT_NE(pc[1][3], pc[1][0]);
  }
}

TEST(NoiseStream, KeyDependsOnSeedUavAndStep) {
  const noise::Stream a = noise::make_stream({1, 0, 5});
  const noise::Stream b = noise::make_stream({2, 0, 5});
  const noise::Stream c = noise::make_stream({1, 1, 5});
  const noise::Stream d = noise::make_stream({1, 0, 6});
  EXPECT_TRUE(a.key0 != b.key0 || a.key1 != b.key1);
  EXPECT_TRUE(a.key0 != c.key0 || a.key1 != c.key1);
  EXPECT_EQ(a.key0, d.key0);
  EXPECT_NE(a.ctr2, d.ctr2);
  const noise::Stream big = noise::make_stream({1, 0, (std::uint64_t{3} << 32) | 5});
  EXPECT_EQ(big.ctr2, a.ctr2);
  EXPECT_EQ(big.ctr3, 3u);
}

TEST(Normals, ScalarAndPackedPathsAgreeBitwise) {
  const noise::Stream stream = noise::make_stream({42, 3, 17});
  for (std::uint32_t t = 0; t < 64; ++t) {
    for (std::uint32_t k0 = 0; k0 < 4096; k0 += simd::kLanes) {
      simd::PackD zp[6];
      noise::normals_step_pair_pack(stream, k0, t, zp);
      for (int lane = 0; lane < simd::kLanes; ++lane) {
        double z[6];
        noise::normals_step_pair(stream, k0 + lane, t, z);
        for (int i = 0; i < 6; ++i) {
          ASSERT_EQ(z[i], zp[i][lane]) << "k=" << k0 + lane << " t=" << t << " axis " << i;
        }
      }
    }
  }
}

TEST(Normals, DependOnlyOnSampleAndStep) {
  const noise::Stream stream = noise::make_stream({9, 0, 0});
  double a[6], b[6], c[6], d[6];
  noise::normals_step_pair(stream, 10, 3, a);
  noise::normals_step_pair(stream, 10, 3, b);
  noise::normals_step_pair(stream, 11, 3, c);
  noise::normals_step_pair(stream, 10, 4, d);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(a[i], b[i]);
    EXPECT_NE(a[i], c[i]);
    EXPECT_NE(a[i], d[i]);
  }
}

TEST(Normals, HaveZeroMeanUnitVarianceAndNoCorrelation) {
  // Axes 0/1 share a Box-Muller pair, axis 2 comes from another; odd steps mix pairs again.
  const noise::Stream stream = noise::make_stream({7, 1, 99});
  const int n = 400000;
  double sum[3] = {0, 0, 0}, sum_sq[3] = {0, 0, 0}, sum4[3] = {0, 0, 0};
  double cross01 = 0, cross02 = 0, max_abs = 0;
  for (int k = 0; k < n / 8; ++k) {
    for (std::uint32_t t = 0; t < 8; ++t) {
      double pair[6];
      noise::normals_step_pair(stream, static_cast<std::uint32_t>(k), t / 2, pair);
      const double* z = pair + 3 * (t % 2);
      for (int i = 0; i < 3; ++i) {
        sum[i] += z[i];
        sum_sq[i] += z[i] * z[i];
        sum4[i] += z[i] * z[i] * z[i] * z[i];
        max_abs = std::max(max_abs, std::abs(z[i]));
      }
      cross01 += z[0] * z[1];
      cross02 += z[0] * z[2];
    }
  }
  // Standard errors: mean 1/sqrt(n) = 0.0016, variance sqrt(2/n) = 0.0022, 4th moment ~0.015.
  for (int i = 0; i < 3; ++i) {
    const double mean = sum[i] / n;
    const double var = sum_sq[i] / n - mean * mean;
    EXPECT_NEAR(mean, 0.0, 0.008) << "axis " << i;
    EXPECT_NEAR(var, 1.0, 0.011) << "axis " << i;
    EXPECT_NEAR(sum4[i] / n, 3.0, 0.08) << "axis " << i;
  }
  EXPECT_NEAR(cross01 / n, 0.0, 0.008);
  EXPECT_NEAR(cross02 / n, 0.0, 0.008);
  EXPECT_GT(max_abs, 4.0);
  EXPECT_LT(max_abs, 6.8);  // u >= 2^-33 bounds the radius
}

TEST(MathKernels, LogMatchesLibmWithinAnUlp) {
  for (int i = 1; i <= 200000; ++i) {
    const double x = i / 200001.0;
    EXPECT_NEAR(noise::log_positive<double>(x), std::log(x), 2.3e-16 * std::abs(std::log(x)))
        << x;
  }
  EXPECT_NEAR(noise::log_positive<double>(0x1p-33), std::log(0x1p-33), 1e-14);
  EXPECT_EQ(noise::log_positive<double>(1.0), 0.0);
}

TEST(MathKernels, ExpMatchesLibmWithinTwoUlps) {
  for (int i = 0; i <= 200000; ++i) {
    const double x = -i * (708.0 / 200000.0);
    const double expected = std::exp(x);
    EXPECT_NEAR(noise::exp_nonpositive<double>(x), expected, 4.5e-16 * expected) << x;
  }
  EXPECT_EQ(noise::exp_nonpositive<double>(0.0), 1.0);
  EXPECT_EQ(noise::exp_nonpositive<double>(-0.0), 1.0);
  EXPECT_EQ(noise::exp_nonpositive<double>(-710.0), 0.0);
  EXPECT_EQ(noise::exp_nonpositive<double>(-INFINITY), 0.0);
}

TEST(MathKernels, CosSinMatchLibm) {
  for (std::uint64_t w = 0; w < (std::uint64_t{1} << 32); w += 65537) {
    double c, s;
    noise::cos_sin_turn32<double>(w, c, s);
    const double angle = 6.283185307179586476925286766559 * (static_cast<double>(w) / 4294967296.0);
    EXPECT_NEAR(c, std::cos(angle), 2e-15) << w;  // the test's own angle rounds by 1 ulp of 2 pi
    EXPECT_NEAR(s, std::sin(angle), 2e-15) << w;
  }
}

TEST(MathKernels, PackedExpEqualsScalar) {
  simd::PackD x;
  for (int i = 0; i < 1000; ++i) {
    for (int lane = 0; lane < simd::kLanes; ++lane) x[lane] = -0.37 * (i * simd::kLanes + lane);
    const simd::PackD e = noise::exp_nonpositive<simd::PackD>(x);
    for (int lane = 0; lane < simd::kLanes; ++lane) {
      ASSERT_EQ(e[lane], noise::exp_nonpositive<double>(x[lane]));
    }
  }
}

}  // namespace
}  // namespace sightline::pic
