// Priority kept under saturation (the "saturation in the null space" idea of the task-priority
// literature, here in its simplest form: whole levels are scaled, lowest first).
//
// One step of the plant can realise an acceleration a only inside
//   F = { a : |a_i| <= max_accel per axis,  a . v/|v| <= max(0, max_speed - |v|) / dt },
// the box and the speed bound folded in as a bound on the acceleration along the velocity (a UAV
// at full speed may turn, not speed up; the plant's speed clamp takes the second-order rest of a
// turn). a = 0 is always in F. F is convex, so for a feasible prefix p and a direction d the
// scales s with p + s d in F form an interval [0, s_max], found in closed form.
#pragma once

#include <array>
#include <span>

#include "core/types.h"

namespace sightline::thc {

/// Largest s in [0, 1] with p + s d in F (p must be in F).
double feasible_scale(const Vec3& prefix, const Vec3& direction, const Vec3& velocity, double dt_s,
                      const MotionBounds& bounds);

/// Keeps the levels (highest first) in order while their sum stays in F; the first level that
/// does not fit is scaled by its feasible_scale (direction kept) and every lower level dropped.
/// Scales `levels` in place and writes each level's factor to `scale` (as many as levels).
void saturate_levels(std::span<Vec3* const> levels, const Vec3& velocity, double dt_s, const MotionBounds& bounds,
                     std::span<double> scale);

/// The same for levels held in an array, highest first.
template <std::size_t N>
std::array<double, N> saturate_levels(std::array<Vec3, N>& levels, const Vec3& velocity, double dt_s,
                                      const MotionBounds& bounds) {
  std::array<Vec3*, N> order;
  for (std::size_t l = 0; l < N; ++l) order[l] = &levels[l];
  std::array<double, N> scale;
  saturate_levels(order, velocity, dt_s, bounds, scale);
  return scale;
}

}  // namespace sightline::thc
