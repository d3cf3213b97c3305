// The UAV model, written once for the plant and for the sampler's rollouts (paper eq. (1)):
//   u <- clamp(u) per axis,  v <- v + u dt,  v <- v * min(1, v_max / |v|),  p <- p + v dt;
// and the same airframe with quadratic drag (c per m, `plant/drag_per_m`):
//   v <- v + (u - c |v| v) dt, then the same speed bound and position update.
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

/// The speed bound, tested on |v|^2 against max_speed^2 (an infinite max_speed never clamps) and
/// applied as one scale of all three axes; then p <- p + v dt.
template <class T>
inline void bound_speed_and_move(T p[3], T v[3], simd::Element<T> dt, simd::Element<T> max_speed) {
  const T speed_sq = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
  const auto over = speed_sq > max_speed * max_speed;
  if (simd::any(over)) {  // rare: the division and square root are paid only when a lane is over
    const T scale = over ? max_speed / simd::sqrt(speed_sq) : simd::splat<T>(1);
    for (int i = 0; i < 3; ++i) v[i] = v[i] * scale;
  }
  for (int i = 0; i < 3; ++i) p[i] = p[i] + v[i] * dt;
}

/// One step with an already clamped acceleration u.
template <class T>
inline void step_model(T p[3], T v[3], const T u[3], simd::Element<T> dt, simd::Element<T> max_speed) {
  for (int i = 0; i < 3; ++i) v[i] = v[i] + u[i] * dt;
  bound_speed_and_move(p, v, dt, max_speed);
}

/// One step with quadratic drag `drag` (1/m) and an already clamped acceleration u: the drag
/// -c |v| v of the step's starting velocity, explicit Euler (the drag alone never reverses v
/// while c |v| dt < 1; the closed loop refuses c v_max dt >= 1).
template <class T>
inline void step_model_drag(T p[3], T v[3], const T u[3], simd::Element<T> dt, simd::Element<T> max_speed,
                            simd::Element<T> drag) {
  const T speed = simd::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  const T drag_speed = drag * speed;
  for (int i = 0; i < 3; ++i) v[i] = v[i] + (u[i] - drag_speed * v[i]) * dt;
  bound_speed_and_move(p, v, dt, max_speed);
}

}  // namespace sightline
