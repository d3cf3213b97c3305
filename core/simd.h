// SIMD packs for the rollouts (sampler and plant share their arithmetic): GCC vector extensions
// over kLanes doubles or kFloatLanes floats (one AVX-512 register each), with the few operations
// that need intrinsics (sqrt, fma, 32x32->64 multiply) written per instruction set.
//
// The packs and plain double/float/uint64_t/uint32_t share one spelling for +, -, *, /, comparisons, shifts and
// `cond ? a : b`, so the math in pic/normal.h and core/dynamics.h is written once as a template and gives the same
// IEEE operations, hence bitwise the same results, lane by lane and in scalar code.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>
#include <utility>

#if defined(__AVX512F__) || defined(__AVX2__)
#include <immintrin.h>
#endif

// Packs are passed by value between inline functions of this library only, so the note about
// the AVX-512 argument ABI does not apply.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"

namespace sightline::simd {

/// Samples per pack. 8 doubles fill one AVX-512 register (two AVX2 registers); the kernel works
/// on two packs at a time for instruction-level parallelism.
inline constexpr int kLanes = 8;
static_assert(kLanes == 8, "sqrt, mul32 and reduce_add are written for 8 lanes");

using PackD = double __attribute__((vector_size(8 * kLanes)));
using PackU = std::uint64_t __attribute__((vector_size(8 * kLanes)));
using PackI = std::int64_t __attribute__((vector_size(8 * kLanes)));

/// Float lanes: twice as many per register.
inline constexpr int kFloatLanes = 2 * kLanes;
using PackF = float __attribute__((vector_size(4 * kFloatLanes)));
using PackU32 = std::uint32_t __attribute__((vector_size(4 * kFloatLanes)));
using PackI32 = std::int32_t __attribute__((vector_size(4 * kFloatLanes)));

/// The unsigned integer type of the same shape as D (uint64_t for double, PackU for PackD,
/// uint32_t for float, PackU32 for PackF).
template <class D>
struct BitsOf;
template <>
struct BitsOf<double> {
  using type = std::uint64_t;
};
template <>
struct BitsOf<PackD> {
  using type = PackU;
};
template <>
struct BitsOf<float> {
  using type = std::uint32_t;
};
template <>
struct BitsOf<PackF> {
  using type = PackU32;
};
template <class D>
using Bits = typename BitsOf<D>::type;
/// The signed integers of the width of D's lanes, for float and PackF (void for the others).
template <class D>
using SignedBits = std::conditional_t<std::is_same_v<D, float>, std::int32_t,
                                      std::conditional_t<std::is_same_v<D, PackF>, PackI32, void>>;

/// The element type of a pack (the type itself for a scalar).
template <class T>
struct ElementOf {
  using type = T;
};
template <class T>
  requires requires(T x) { x[0]; }
struct ElementOf<T> {
  using type = std::remove_cvref_t<decltype(std::declval<T>()[0])>;
};
template <class T>
using Element = typename ElementOf<T>::type;

/// Lanes of T: 1 for a scalar.
template <class T>
inline constexpr int lanes_of = static_cast<int>(sizeof(T) / sizeof(Element<T>));

/// The pack of E (PackD for double, PackF for float).
template <class E>
using PackOf = std::conditional_t<std::is_same_v<E, float>, PackF, PackD>;

/// The result type of comparing two T: bool for scalars, a signed integer pack for packs. Masks
/// combine with | and &, and `mask ? a : b` selects lane by lane in both.
template <class T>
using Mask = decltype(std::declval<T>() < std::declval<T>());

/// x in precision E (double or float), rounded to nearest; a double beyond float's range becomes
/// +-infinity, as IEEE would round it (a plain cast of it would be undefined behaviour).
template <class E>
inline E narrow(double x) {
  if constexpr (std::is_same_v<E, float>) {
    if (x > static_cast<double>(std::numeric_limits<float>::max())) return std::numeric_limits<float>::infinity();
    if (x < -static_cast<double>(std::numeric_limits<float>::max())) return -std::numeric_limits<float>::infinity();
  }
  return static_cast<E>(x);
}

template <class T, std::size_t... I>
inline T splat_lanes(Element<T> s, std::index_sequence<I...>) {
  return T{((void)I, s)...};
}

/// All lanes equal to s (the scalar itself for scalar T). A brace list of equal lanes, which GCC
/// compiles to one broadcast; a loop storing the lanes one by one could become a masked insert
/// per lane where the result feeds a lane-wise select.
template <class T, class S>
inline T splat(S s) {
  if constexpr (std::is_arithmetic_v<T>) {
    return static_cast<T>(s);
  } else {
    return splat_lanes<T>(static_cast<Element<T>>(s), std::make_index_sequence<lanes_of<T>>{});
  }
}

template <class To, class From>
inline To bitcast(From x) {
  static_assert(sizeof(To) == sizeof(From));
  return std::bit_cast<To>(x);
}

/// Correctly rounded square root (IEEE), so scalar and packed results agree.
inline double sqrt(double x) { return std::sqrt(x); }
inline PackD sqrt(PackD x) {
#if defined(__AVX512F__)
  // The masked forms with an all-ones mask avoid GCC 12's false -Wuninitialized on the
  // unmasked intrinsics; they compile to the same instruction.
  return _mm512_mask_sqrt_pd(x, 0xFF, x);
#elif defined(__AVX2__)
  __m256d lo, hi;
  std::memcpy(&lo, &x, 32);
  std::memcpy(&hi, reinterpret_cast<const char*>(&x) + 32, 32);
  lo = _mm256_sqrt_pd(lo);
  hi = _mm256_sqrt_pd(hi);
  PackD r;
  std::memcpy(&r, &lo, 32);
  std::memcpy(reinterpret_cast<char*>(&r) + 32, &hi, 32);
  return r;
#else
  for (int i = 0; i < kLanes; ++i) x[i] = std::sqrt(x[i]);
  return x;
#endif
}

inline float sqrt(float x) { return std::sqrt(x); }
inline PackF sqrt(PackF x) {
#if defined(__AVX512F__)
  return _mm512_mask_sqrt_ps(x, 0xFFFF, x);
#else
  for (int i = 0; i < kFloatLanes; ++i) x[i] = std::sqrt(x[i]);
  return x;
#endif
}

/// a * b + c with a single rounding (IEEE fused multiply-add), the same in scalar and packed code.
inline double fma(double a, double b, double c) { return std::fma(a, b, c); }
inline PackD fma(PackD a, PackD b, PackD c) {
#if defined(__AVX512F__)
  return _mm512_fmadd_pd(a, b, c);
#elif defined(__AVX2__) && defined(__FMA__)
  __m256d alo, ahi, blo, bhi, clo, chi;
  std::memcpy(&alo, &a, 32);
  std::memcpy(&ahi, reinterpret_cast<const char*>(&a) + 32, 32);
  std::memcpy(&blo, &b, 32);
  std::memcpy(&bhi, reinterpret_cast<const char*>(&b) + 32, 32);
  std::memcpy(&clo, &c, 32);
  std::memcpy(&chi, reinterpret_cast<const char*>(&c) + 32, 32);
  clo = _mm256_fmadd_pd(alo, blo, clo);
  chi = _mm256_fmadd_pd(ahi, bhi, chi);
  PackD r;
  std::memcpy(&r, &clo, 32);
  std::memcpy(reinterpret_cast<char*>(&r) + 32, &chi, 32);
  return r;
#else
  for (int i = 0; i < kLanes; ++i) c[i] = std::fma(a[i], b[i], c[i]);
  return c;
#endif
}
inline float fma(float a, float b, float c) { return std::fma(a, b, c); }
inline PackF fma(PackF a, PackF b, PackF c) {
#if defined(__AVX512F__)
  return _mm512_fmadd_ps(a, b, c);
#else
  for (int i = 0; i < kFloatLanes; ++i) c[i] = std::fma(a[i], b[i], c[i]);
  return c;
#endif
}
/// Overloads with broadcast scalars.
inline PackD fma(PackD a, double b, double c) { return fma(a, splat<PackD>(b), splat<PackD>(c)); }
inline PackD fma(PackD a, PackD b, double c) { return fma(a, b, splat<PackD>(c)); }
inline PackD fma(PackD a, double b, PackD c) { return fma(a, splat<PackD>(b), c); }
inline PackF fma(PackF a, float b, float c) { return fma(a, splat<PackF>(b), splat<PackF>(c)); }
inline PackF fma(PackF a, PackF b, float c) { return fma(a, b, splat<PackF>(c)); }
inline PackF fma(PackF a, float b, PackF c) { return fma(a, splat<PackF>(b), c); }

/// (a mod 2^32) * m as a 64-bit product, lane by lane (the Philox multiply).
inline std::uint64_t mul32(std::uint64_t a, std::uint32_t m) {
  return (a & 0xFFFFFFFFu) * std::uint64_t{m};
}
inline PackU mul32(PackU a, std::uint32_t m) {
#if defined(__AVX512F__)
  const __m512i va = reinterpret_cast<__m512i>(a);
  return reinterpret_cast<PackU>(
      _mm512_mask_mul_epu32(va, 0xFF, va, _mm512_set1_epi64(static_cast<long long>(m))));
#elif defined(__AVX2__)
  __m256i lo, hi;
  std::memcpy(&lo, &a, 32);
  std::memcpy(&hi, reinterpret_cast<const char*>(&a) + 32, 32);
  const __m256i mm = _mm256_set1_epi64x(static_cast<long long>(m));
  lo = _mm256_mul_epu32(lo, mm);
  hi = _mm256_mul_epu32(hi, mm);
  PackU r;
  std::memcpy(&r, &lo, 32);
  std::memcpy(reinterpret_cast<char*>(&r) + 32, &hi, 32);
  return r;
#else
  return (a & 0xFFFFFFFFu) * std::uint64_t{m};
#endif
}

/// Loads/stores of packs at element pointers that need not be aligned. They access the memory
/// as vectors of the element type (not as bytes, as memcpy would), so the compiler knows that a
/// store of floats cannot change a pointer or an int and keeps those in registers.
using UnalignedPackD = double __attribute__((vector_size(8 * kLanes), aligned(alignof(double))));
using UnalignedPackF = float __attribute__((vector_size(4 * kFloatLanes), aligned(alignof(float))));
using UnalignedFloat8 = float __attribute__((vector_size(4 * kLanes), aligned(alignof(float))));
using UnalignedDouble16 = double __attribute__((vector_size(8 * kFloatLanes), aligned(alignof(double))));

inline PackD load(const double* p) { return *reinterpret_cast<const UnalignedPackD*>(p); }
inline void store(double* p, PackD x) { *reinterpret_cast<UnalignedPackD*>(p) = x; }
inline PackF load(const float* p) { return *reinterpret_cast<const UnalignedPackF*>(p); }
inline void store(float* p, PackF x) { *reinterpret_cast<UnalignedPackF*>(p) = x; }

/// kLanes elements at p as doubles (exact: float widens without rounding).
inline PackD load_as_double(const double* p) { return load(p); }
inline PackD load_as_double(const float* p) {
#if defined(__AVX512F__)
  // One vcvtps2pd of the whole load; GCC 12 splits the generic conversion into 128-bit halves.
  // (The masked form, as for sqrt, avoids GCC 12's false -Wuninitialized.)
  return reinterpret_cast<PackD>(_mm512_maskz_cvtps_pd(0xFF, _mm256_loadu_ps(p)));
#else
  return __builtin_convertvector(*reinterpret_cast<const UnalignedFloat8*>(p), PackD);
#endif
}
/// Stores the lanes of x as doubles (exact).
inline void store_as_double(double* p, PackD x) { store(p, x); }
inline void store_as_double(double* p, PackF x) {
  *reinterpret_cast<UnalignedDouble16*>(p) = __builtin_convertvector(x, UnalignedDouble16);
}

/// An unsigned 32-bit integer as float, lane by lane (exact below 2^24, IEEE rounding above).
inline float to_float(std::uint32_t x) { return static_cast<float>(x); }
inline PackF to_float(PackU32 x) { return __builtin_convertvector(x, PackF); }
/// A signed 32-bit integer as float, lane by lane (exact below 2^24 in magnitude).
inline float to_float(std::int32_t x) { return static_cast<float>(x); }
inline PackF to_float(PackI32 x) { return __builtin_convertvector(x, PackF); }

/// The low 32 bits of the lanes of lo, then of hi: 16 words from two 8-lane packs.
inline PackU32 narrow_concat(PackU lo, PackU hi) {
  // The even 32-bit words of the two packs (little-endian: the low halves), in one permute.
  static_assert(std::endian::native == std::endian::little, "the low half of a 64-bit lane is its even word");
  const PackU32 a = bitcast<PackU32>(lo);
  const PackU32 b = bitcast<PackU32>(hi);
  return __builtin_shufflevector(a, b, 0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
}
/// Lanes [8 half, 8 half + 8) of x widened to 64 bits.
inline PackU widen_half(PackU32 x, int half) {
  using U32x8 = std::uint32_t __attribute__((vector_size(4 * kLanes)));
  const U32x8 part = half == 0 ? __builtin_shufflevector(x, x, 0, 1, 2, 3, 4, 5, 6, 7)
                               : __builtin_shufflevector(x, x, 8, 9, 10, 11, 12, 13, 14, 15);
  return __builtin_convertvector(part, PackU);
}

/// Sum of the lanes in a fixed order (pairwise halves), the same on every run and thread.
inline double reduce_add(PackD x) {
  // (s0 + s2) + (s1 + s3) with s_i = x_i + x_{i+4}, as halves of vectors rather than lane by lane.
  using Double4 = double __attribute__((vector_size(32)));
  using Double2 = double __attribute__((vector_size(16)));
  const Double4 s = __builtin_shufflevector(x, x, 0, 1, 2, 3) + __builtin_shufflevector(x, x, 4, 5, 6, 7);
  const Double2 t = __builtin_shufflevector(s, s, 0, 1) + __builtin_shufflevector(s, s, 2, 3);
  return t[0] + t[1];
}

/// True when any lane of a comparison result is set (the scalar itself for bool).
inline bool any(bool x) { return x; }
inline bool any(PackI x) {
#if defined(__AVX512F__)
  const __m512i v = reinterpret_cast<__m512i>(x);
  return _mm512_test_epi64_mask(v, v) != 0;
#else
  std::int64_t r = 0;
  for (int i = 0; i < kLanes; ++i) r |= x[i];
  return r != 0;
#endif
}
inline bool any(PackI32 x) {
#if defined(__AVX512F__)
  const __m512i v = reinterpret_cast<__m512i>(x);
  return _mm512_test_epi32_mask(v, v) != 0;
#else
  std::int32_t r = 0;
  for (int i = 0; i < kFloatLanes; ++i) r |= x[i];
  return r != 0;
#endif
}

/// Minimum of the lanes.
inline double reduce_min(PackD x) {
  double m = x[0];
  for (int i = 1; i < kLanes; ++i) m = x[i] < m ? x[i] : m;
  return m;
}

}  // namespace sightline::simd

#pragma GCC diagnostic pop
