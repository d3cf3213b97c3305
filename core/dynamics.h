// The UAV model, written once for the plant and for the sampler's rollouts (paper eq. (1)):
//   u <- clamp(u) per axis,  v <- v + u dt,  v <- v * min(1, v_max / |v|),  p <- p + v dt.
// T is double (the plant, the scalar reference sampler) or simd::PackD (the fast sampler's lanes):
// both spell the same IEEE operations in the same order, so a rollout of the nominal plan and
// the plant's flight agree bitwise. The single-precision rollouts use T = float or simd::PackF,
// with the constants in float.
#pragma once

#include "core/simd.h"

namespace sightline {

/// u clamped to [-max_accel, max_accel].
template <class T>
inline T clamp_axis(T u, simd::Element<T> max_accel) {
  u = u < -max_accel ? simd::splat<T>(-max_accel) : u;
  return u > max_accel ? simd::splat<T>(max_accel) : u;
}

/// One step with an already clamped acceleration u. The speed bound is tested on |v|^2 against
/// max_speed^2 (an infinite max_speed never clamps) and applied as one scale of all three axes.
template <class T>
inline void step_model(T p[3], T v[3], const T u[3], simd::Element<T> dt, simd::Element<T> max_speed) {
  for (int i = 0; i < 3; ++i) v[i] = v[i] + u[i] * dt;
  const T speed_sq = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
  const auto over = speed_sq > max_speed * max_speed;
  if (simd::any(over)) {  // rare: the division and square root are paid only when a lane is over
    const T scale = over ? max_speed / simd::sqrt(speed_sq) : simd::splat<T>(1);
    for (int i = 0; i < 3; ++i) v[i] = v[i] * scale;
  }
  for (int i = 0; i < 3; ++i) p[i] = p[i] + v[i] * dt;
}

}  // namespace sightline
