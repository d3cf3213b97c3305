// The shared noise generator: Philox against Random123, scalar path against SIMD path (bitwise),
// the normals against Box-Muller of Random123's words in double with the C library, the math
// kernels against the C library, and the moments of the normals.
#include "pic/normal.h"

#include <Random123/philox.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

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

// The normals of four steps, one sample at a time or kFloatLanes at once.
void draw(const noise::Stream& stream, std::uint32_t k, std::uint32_t q, float (&z)[noise::kNormalsPerDrawOf<3>]) {
  noise::normals_step_quad<float, 3>(stream, k, q, z);
}

TEST(Normals, ScalarAndPackedPathsAgreeBitwise) {
  const noise::Stream stream = noise::make_stream({42, 3, 17});
  for (std::uint32_t q = 0; q < 16; ++q) {
    for (std::uint32_t k0 = 0; k0 < 4096; k0 += simd::kFloatLanes) {
      simd::PackU32 k;
      for (int l = 0; l < simd::kFloatLanes; ++l) k[l] = k0 + static_cast<std::uint32_t>(l);
      simd::PackF zp[noise::kNormalsPerDrawOf<3>];
      noise::normals_step_quad<simd::PackF, 3>(stream, k, q, zp);
      for (int l = 0; l < simd::kFloatLanes; ++l) {
        float z[noise::kNormalsPerDrawOf<3>];
        draw(stream, k0 + static_cast<std::uint32_t>(l), q, z);
        for (int i = 0; i < noise::kNormalsPerDrawOf<3>; ++i) {
          ASSERT_EQ(std::bit_cast<std::uint32_t>(z[i]), std::bit_cast<std::uint32_t>(zp[i][l]))
              << "k=" << k0 + l << " q=" << q << " i=" << i;
        }
      }
    }
  }
}

// A draw of D axes (four steps, 4 D normals) is the D one-block draws D q .. D q + D - 1 end to
// end, for the scalar and the packed paths alike: D blocks per draw generalise the UAV's three
// (whose normals the other tests pin to Random123 and Box-Muller).
template <int D>
void expect_draw_is_its_blocks(const noise::Stream& stream) {
  for (std::uint32_t q = 0; q < 5; ++q) {
    for (std::uint32_t k0 = 0; k0 < 64; k0 += simd::kFloatLanes) {
      simd::PackU32 k;
      for (int l = 0; l < simd::kFloatLanes; ++l) k[l] = k0 + static_cast<std::uint32_t>(l);
      simd::PackF zp[noise::kNormalsPerDrawOf<D>];
      noise::normals_step_quad<simd::PackF, D>(stream, k, q, zp);
      for (int l = 0; l < simd::kFloatLanes; ++l) {
        float z[noise::kNormalsPerDrawOf<D>];
        noise::normals_step_quad<float, D>(stream, k[l], q, z);
        for (int b = 0; b < D; ++b) {
          float block[noise::kNormalsPerDrawOf<1>];
          noise::normals_step_quad<float, 1>(stream, k[l], D * q + static_cast<std::uint32_t>(b), block);
          for (int i = 0; i < 4; ++i) {
            ASSERT_EQ(std::bit_cast<std::uint32_t>(z[4 * b + i]), std::bit_cast<std::uint32_t>(block[i]))
                << "D=" << D << " k=" << k[l] << " q=" << q << " block " << b;
            ASSERT_EQ(std::bit_cast<std::uint32_t>(zp[4 * b + i][l]), std::bit_cast<std::uint32_t>(block[i]))
                << "packed, D=" << D << " k=" << k[l] << " q=" << q << " block " << b;
          }
        }
      }
    }
  }
}

TEST(Normals, ADrawOfDAxesIsDBlocks) {
  const noise::Stream stream = noise::make_stream({5, 2, 8});
  expect_draw_is_its_blocks<1>(stream);
  expect_draw_is_its_blocks<2>(stream);
  expect_draw_is_its_blocks<3>(stream);
  expect_draw_is_its_blocks<5>(stream);
  expect_draw_is_its_blocks<8>(stream);
}

TEST(Normals, DependOnlyOnSampleAndStep) {
  const noise::Stream stream = noise::make_stream({9, 0, 0});
  float a[noise::kNormalsPerDrawOf<3>], b[noise::kNormalsPerDrawOf<3>], c[noise::kNormalsPerDrawOf<3>],
      d[noise::kNormalsPerDrawOf<3>];
  draw(stream, 10, 3, a);
  draw(stream, 10, 3, b);
  draw(stream, 11, 3, c);
  draw(stream, 10, 4, d);
  for (int i = 0; i < noise::kNormalsPerDrawOf<3>; ++i) {
    EXPECT_EQ(a[i], b[i]);
    EXPECT_NE(a[i], c[i]);
    EXPECT_NE(a[i], d[i]);
  }
}

// Every one of the draw's twelve Philox words (blocks 3q, 3q + 1, 3q + 2, from Random123 itself)
// makes one normal, through Box-Muller computed here in double with the C library: the float
// normals agree to float rounding, relative to max(1, |z|). The largest differences are near
// z = 0, where u is near 1 and the word's rounding to 24 bits decides log u.
TEST(Normals, AreBoxMullerOfTheDrawsPhiloxWords) {
  const NoiseKey key{7, 1, 99};
  const noise::Stream stream = noise::make_stream(key);
  r123::Philox4x32 philox;
  const r123::Philox4x32::key_type philox_key = {{stream.key0, stream.key1}};
  double max_rel = 0, max_abs_z = 0;
  for (std::uint32_t k = 0; k < 20000; ++k) {
    for (std::uint32_t q = 0; q < 3; ++q) {
      float z[noise::kNormalsPerDrawOf<3>];
      draw(stream, k, q, z);
      for (std::uint32_t b = 0; b < 3; ++b) {
        const auto w = philox({{k, 3 * q + b, stream.ctr2, stream.ctr3}}, philox_key);
        for (int j = 0; j < 2; ++j) {
          const double u = (w.v[2 * j] + 0.5) / 4294967296.0;
          const double r = std::sqrt(-2.0 * std::log(u));
          const double angle = 6.283185307179586476925286766559 * (w.v[2 * j + 1] / 4294967296.0);
          const double expected[2] = {r * std::cos(angle), r * std::sin(angle)};
          for (int e = 0; e < 2; ++e) {
            const float got = z[4 * b + 2 * j + e];
            ASSERT_TRUE(std::isfinite(got));
            max_rel = std::max(max_rel, std::abs(got - expected[e]) / std::max(1.0, std::abs(expected[e])));
            max_abs_z = std::max(max_abs_z, std::abs(expected[e]));
          }
        }
      }
    }
  }
  std::printf("normals against Box-Muller in double: largest difference %.3g (relative to max(1, |z|)), |z| up to %.2f\n",
              max_rel, max_abs_z);
  EXPECT_LT(max_rel, 2e-5);
  EXPECT_GT(max_abs_z, 4.0);  // the comparison reaches the tails
}

TEST(Normals, HaveZeroMeanUnitVarianceAndNoCorrelation) {
  // Axes 0/1 share a Box-Muller pair, axis 2 comes from another; later steps of a draw mix pairs
  // and blocks again.
  const noise::Stream stream = noise::make_stream({7, 1, 99});
  const int n = 400000;
  double sum[3] = {0, 0, 0}, sum_sq[3] = {0, 0, 0}, sum4[3] = {0, 0, 0};
  double cross01 = 0, cross02 = 0, max_abs = 0;
  for (int k = 0; k < n / 8; ++k) {
    for (std::uint32_t t = 0; t < 8; ++t) {
      float draw_z[noise::kNormalsPerDrawOf<3>];
      draw(stream, static_cast<std::uint32_t>(k), t / noise::kStepsPerDraw, draw_z);
      const float* z = draw_z + 3 * (t % noise::kStepsPerDraw);
      for (int i = 0; i < 3; ++i) {
        const double x = z[i];
        sum[i] += x;
        sum_sq[i] += x * x;
        sum4[i] += x * x * x * x;
        max_abs = std::max(max_abs, std::abs(x));
      }
      cross01 += double{z[0]} * z[1];
      cross02 += double{z[0]} * z[2];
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

TEST(MathKernels, LogMatchesLibmWithinOnePointTwoFloatUlpsOnTheBoxMullerDomain) {
  // Every 61st float of [2^-33, 1], the range of the Box-Muller uniform, and a grid of (0, 1).
  const auto expect_close = [](float x) {
    const double expected = std::log(static_cast<double>(x));
    // The float spacing at |expected| (the smaller one where a power of two sits in between).
    const float magnitude = static_cast<float>(std::abs(expected));
    const double ulp = std::min(std::nextafter(magnitude, INFINITY) - magnitude, magnitude - std::nextafter(magnitude, 0.0f));
    ASSERT_NEAR(noise::log_positive<float>(x), expected, 1.2 * ulp) << std::hexfloat << x;
  };
  for (std::uint32_t bits = std::bit_cast<std::uint32_t>(0x1p-33f); bits <= std::bit_cast<std::uint32_t>(1.0f);
       bits += 61) {
    expect_close(std::bit_cast<float>(bits));
  }
  for (int i = 1; i <= 200000; ++i) expect_close(static_cast<float>(i) / 200001.0f);
  EXPECT_EQ(noise::log_positive<float>(1.0f), 0.0f);
}

TEST(MathKernels, ScaledLogIsTheLogOfTheScaledArgumentBitwise) {
  // The Box-Muller radius takes log(v 2^-32) as log_positive<float, -32>(v), v in [0.5, 2^32].
  const auto expect_equal = [](std::uint64_t w) {
    const float v = static_cast<float>(w) + 0.5f;
    ASSERT_EQ(std::bit_cast<std::uint32_t>(noise::log_positive<float, -32>(v)),
              std::bit_cast<std::uint32_t>(noise::log_positive<float>(v * 0x1p-32f)))
        << v;
  };
  for (std::uint64_t w = 0; w < (std::uint64_t{1} << 32); w += 104729) expect_equal(w);
  expect_equal(0xFFFFFFFFu);  // v = 2^32, where the log is 0 through n = 32
}

// The packed log and angle kernels against the scalar ones on words where the reductions switch
// (quarter turns, the 1/8-turn offset, the ends of the range) and on a stride through all words.
TEST(MathKernels, PackedLogAndCosSinEqualTheScalarOnesBitwise) {
  std::vector<std::uint32_t> words = {0u,          1u,          2u,          63u,         64u,
                                      0x1FFFFFFFu, 0x20000000u, 0x20000001u, 0x3FFFFFFFu, 0x40000000u,
                                      0x7FFFFFFFu, 0x80000000u, 0xBFFFFFFFu, 0xDFFFFFFFu, 0xE0000000u,
                                      0xFFFFFF7Fu, 0xFFFFFF80u, 0xFFFFFFBFu, 0xFFFFFFC0u, 0xFFFFFFFFu};
  for (std::uint64_t w = 12345; w < (std::uint64_t{1} << 32); w += 999983) words.push_back(static_cast<std::uint32_t>(w));
  while (words.size() % simd::kFloatLanes != 0) words.push_back(words.size());
  for (std::size_t i = 0; i < words.size(); i += simd::kFloatLanes) {
    simd::PackU32 w;
    simd::PackF v;
    for (int l = 0; l < simd::kFloatLanes; ++l) {
      w[l] = words[i + l];
      v[l] = static_cast<float>(words[i + l]) + 0.5f;  // the radius' argument u 2^32
    }
    simd::PackF cp, sp;
    noise::cos_sin_turn32<simd::PackF>(w, cp, sp);
    const simd::PackF lp = noise::log_positive<simd::PackF, -32>(v);
    for (int l = 0; l < simd::kFloatLanes; ++l) {
      float c, s;
      noise::cos_sin_turn32<float>(w[l], c, s);
      ASSERT_EQ(std::bit_cast<std::uint32_t>(cp[l]), std::bit_cast<std::uint32_t>(c)) << w[l];
      ASSERT_EQ(std::bit_cast<std::uint32_t>(sp[l]), std::bit_cast<std::uint32_t>(s)) << w[l];
      ASSERT_EQ(std::bit_cast<std::uint32_t>(lp[l]), std::bit_cast<std::uint32_t>(noise::log_positive<float, -32>(v[l])))
          << w[l];
    }
  }
}

TEST(MathKernels, CosSinMatchLibm) {
  for (std::uint64_t w = 0; w < (std::uint64_t{1} << 32); w += 65537) {
    float c, s;
    noise::cos_sin_turn32<float>(static_cast<std::uint32_t>(w), c, s);
    // The kernel reads the word's top 26 bits: the angle of the word cut to 2^-26 turn.
    const std::uint64_t w26 = (w >> 6) << 6;
    const double angle = 6.283185307179586476925286766559 * (static_cast<double>(w26) / 4294967296.0);
    EXPECT_NEAR(c, std::cos(angle), 1.2e-7) << w;  // 2 float ulps near 1
    EXPECT_NEAR(s, std::sin(angle), 1.2e-7) << w;
  }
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
