// The sampling strategies (PicConfig::strategy; docs/model.md, "Sampling strategies"): how a
// sample's standard normals become its controls over the horizon. Both samplers call these
// templates, the reference over one sample (float, or the rollout scalar E) and the fast kernel
// over a pack of samples, so each strategy is written once and the two agree bitwise.
//
// - white: z_t is the drawn normal of step t.
// - kernel: normals are drawn at M support points T_j = j (H - 1) / (M - 1) (in steps) and
//   interpolated, z_t = sum_j W_tj z_j with W = K(t, T) K(T, T)^-1 and the RBF kernel
//   k(a, b) = exp(-(a - b)^2 / (2 s^2)), s = kernel_width_steps (pytorch_mppi's KMPPI).
// - colored: y_0 = z_0, y_t = alpha y_{t-1} + beta z_t with alpha = exp(-2 pi f_c dt) and
//   beta = sqrt(1 - alpha^2): a first-order low-pass of cutoff f_c whose output keeps unit
//   variance at every step (an AR(1), correlation alpha^|t - s|).
// - smooth: z_t is white, but it perturbs the control's rate r (pytorch_mppi's SMPPI): the
//   sampled action is a_t + dt_r (r_t + sigma z_t), clamped to the box; the noise the update and
//   the importance term use is the rate's, e_t = (u_t - a_t) / dt_r - r_t; each sample adds
//   w sum_t |u_{t+1} - u_t|^2 to its cost; the update moves r, and a by dt_r r.
// The shaping runs in float, on the float normals, whatever the rollouts' precision.
#pragma once

#include <type_traits>
#include <vector>

#include "core/simd.h"
#include "pic/config.h"
#include "core/dynamics.h"

// Packs are passed by value between inline functions only, so the AVX-512 argument ABI note does
// not apply.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"

namespace sightline::pic {

/// What a configuration's strategy needs, computed once (in double, the tables rounded to float).
struct StrategyTables {
  SamplingStrategy kind = SamplingStrategy::kWhite;
  int draws = 0;                     ///< steps of normals drawn per sample: M for kernel, else H
  std::vector<float> interpolation;  ///< kernel: W[t * M + j]
  /// kernel, per step t < ceil(H / 2): A_tj = (W_tj + W_t,M-1-j) / 2 and B_tj = (W_tj - W_t,M-1-j) / 2
  /// for j < M / 2, then W_tc of the middle point c when M is odd (mirrored_stride() floats a step).
  std::vector<float> mirrored;
  int mirrored_stride() const { return draws / 2 * 2 + draws % 2; }
  float alpha = 0, beta = 0;         ///< colored
  double rate_dt = 1.0;              ///< smooth
  double smoothness_weight = 0.0;    ///< smooth
  bool smooth() const { return kind == SamplingStrategy::kSmooth; }
  /// Whether the drawn normals are reshaped (kernel, colored) rather than used as drawn.
  bool shapes() const { return kind == SamplingStrategy::kKernel || kind == SamplingStrategy::kColored; }
};

/// The tables of config.strategy for config.horizon steps. Throws InputError naming
/// kernel_width_steps when the support points' kernel matrix is numerically singular at that
/// width (its reciprocal condition number below 1e-10).
StrategyTables make_strategy_tables(const PicConfig& config);

/// Shapes one sample's (F = float) or kFloatLanes samples' (F = simd::PackF) drawn normals into the
/// H steps' normals the controls use. Row r = D j + axis of the drawn normals holds lanes_of<F>
/// floats at drawn + r * lanes_of<F>; put(r, value) receives each row r = D t + axis of the
/// shaped ones once: colored in increasing r, after every read of drawn row r (so `put` may
/// overwrite it: colored shapes in place), kernel in any order. Only for strategies that shape().
template <class F, int D, class Put>
[[gnu::always_inline]] inline void shape_normals(const StrategyTables& s, int horizon, const float* drawn, Put&& put) {
  static_assert(std::is_same_v<simd::Element<F>, float>, "the noise is shaped in single precision");
  constexpr int L = simd::lanes_of<F>;
  const auto row = [&](int r) -> F {
    if constexpr (std::is_same_v<F, float>) {
      return drawn[r];
    } else {
      return simd::load(drawn + static_cast<std::size_t>(r) * L);
    }
  };
  if (s.kind == SamplingStrategy::kKernel) {
    // The support points and the steps are symmetric about the horizon's middle, so row H-1-t of
    // W is row t reversed: with p_j = z_j + z_{M-1-j} and q_j = z_j - z_{M-1-j} (j < M/2), and
    // the middle point's z_c when M is odd, S_t = sum_j A_tj p_j (+ W_tc z_c) and
    // T_t = sum_j B_tj q_j give z_t = S_t + T_t and z_{H-1-t} = S_t - T_t (StrategyTables::
    // mirrored): half the multiply-adds of W z. kSteps pairs of steps at a time, so that
    // 2 kSteps D sums are in flight and each p, q formed serves all of them.
    const int m = s.draws, half = m / 2, stride = s.mirrored_stride();
    const bool middle = m % 2 == 1;
    const auto steps = [&]<int kSteps>(int t0) {
      const float* w = s.mirrored.data() + static_cast<std::size_t>(t0) * stride;
      F sum[kSteps][D], diff[kSteps][D];
      for (int i = 0; i < D; ++i) {
        const F lo = row(i), hi = row(D * (m - 1) + i);
        const F p = lo + hi, q = lo - hi;
        for (int n = 0; n < kSteps; ++n) {
          sum[n][i] = p * w[n * stride];
          diff[n][i] = q * w[n * stride + half];
        }
      }
      for (int j = 1; j < half; ++j) {
        for (int i = 0; i < D; ++i) {
          const F lo = row(D * j + i), hi = row(D * (m - 1 - j) + i);
          const F p = lo + hi, q = lo - hi;
          for (int n = 0; n < kSteps; ++n) {
            sum[n][i] = simd::fma(p, w[n * stride + j], sum[n][i]);
            diff[n][i] = simd::fma(q, w[n * stride + half + j], diff[n][i]);
          }
        }
      }
      if (middle) {
        for (int i = 0; i < D; ++i) {
          const F z = row(D * half + i);
          for (int n = 0; n < kSteps; ++n) sum[n][i] = simd::fma(z, w[n * stride + 2 * half], sum[n][i]);
        }
      }
      for (int n = 0; n < kSteps; ++n) {
        const int t = t0 + n, mirror = horizon - 1 - t;
        for (int i = 0; i < D; ++i) {
          put(D * t + i, sum[n][i] + diff[n][i]);
          if (mirror != t) put(D * mirror + i, sum[n][i] - diff[n][i]);
        }
      }
    };
    constexpr int kSteps = 2;
    const int pairs = (horizon + 1) / 2;  // step t < pairs is paired with H - 1 - t (itself in the middle)
    int t = 0;
    for (; t + kSteps <= pairs; t += kSteps) steps.template operator()<kSteps>(t);
    for (; t < pairs; ++t) steps.template operator()<1>(t);
  } else {
    F y[D];
    for (int i = 0; i < D; ++i) {
      y[i] = row(i);
      put(i, y[i]);
    }
    for (int t = 1; t < horizon; ++t) {
      for (int i = 0; i < D; ++i) {
        y[i] = simd::fma(y[i], s.alpha, row(D * t + i) * s.beta);
        put(D * t + i, y[i]);
      }
    }
  }
}

/// One axis of step t's sampled control: the unclamped value `raw` (for the reference's clamp
/// count), the clamped control u and the noise e the update and the importance term use, from the
/// shaped normal z, the nominal and (smooth only) the nominal rate. T is E or a pack of E.
template <class T, class E>
struct AxisSample {
  T raw, u, e;
};
template <bool kSmooth, class T, class E>
[[gnu::always_inline]] inline AxisSample<T, E> sample_axis(T z, E nominal, E rate, E sigma, E rate_dt, E inv_rate_dt,
                                                           E bound) {
  AxisSample<T, E> out;
  if constexpr (kSmooth) {
    out.raw = nominal + rate_dt * (rate + sigma * z);
    out.u = clamp_axis(out.raw, bound);
    out.e = (out.u - nominal) * inv_rate_dt - rate;
  } else {
    out.raw = nominal + sigma * z;
    out.u = clamp_axis(out.raw, bound);
    out.e = out.u - nominal;
  }
  return out;
}

/// |u - previous|^2 over the D axes, in axis order (the smoothness cost's term of one step).
template <int D, class T>
[[gnu::always_inline]] inline T squared_change(const T* u, const T* previous) {
  T d = u[0] - previous[0];
  T acc = d * d;
  for (int i = 1; i < D; ++i) {
    d = u[i] - previous[i];
    acc = acc + d * d;
  }
  return acc;
}

}  // namespace sightline::pic

#pragma GCC diagnostic pop
