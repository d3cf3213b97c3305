// The rollout model: what the samplers roll out and cost, written once as templates over the
// lane type T: for a model of precision E (its Scalar, double or float), T is E for the scalar
// reference and simd::PackOf<E> (PackD, PackF) for the SIMD kernel. Because both samplers
// instantiate the same source, they perform the same IEEE operations per sample and agree
// bitwise on every sample's cost. A model gets single precision by being a class template over
// E that keeps its tables and constants in E (the in-tree models are).
//
// A model M provides
//   using Scalar = double or float;           the precision of its rollouts
//   using Problem = ...;                      what one iteration plans for (start, goal, world)
//   static constexpr int kControlDim = D;     controls per step, 1 <= D <= kMaxControlDim
//                                             (the samplers' nominal is D-vectors, their noise D
//                                             Philox blocks per four steps: pic/normal.h)
//   static constexpr int kTermCount;          running and terminal cost terms, numbered 0..
//   using Terms = ...;                        their table (pic/cost_terms.h): Terms::kTable
//                                             names each term once, kTermCount rows
//   template <class T> struct State;          the rollout state of one lane type
//   void validate(const Problem&) const;      throws InputError naming the bad field
//   void prepare(const PicConfig&, const Problem&);   per-iteration tables (no lane data)
//   template <class T> State<T> start() const;        the prepared problem's start, splat
//   template <class T> void step(State<T>&, const T u[D]) const;   u already clamped to the box
// (T's element type is always Scalar; constants mixed with T must be Scalar too, so that the
// scalar and packed instantiations round alike.)
//   template <class T, class Add> void running_cost(const State<T>&, const T u[D], int t, Add&&) const;
//   template <class T, class Add> void terminal_cost(const State<T>&, Add&&) const;
// The cost functions call add(term, value) once per term, in a fixed order; the samplers add the
// values to the sample's cost in that order (the diagnostics also keep them per term). Terms
// that select a constant (an obstacle hit) add zero when not selected: costs never start from
// -0, so adding +0 changes nothing.
#pragma once

#include <concepts>

#include "core/simd.h"
#include "pic/config.h"
#include "pic/cost_terms.h"

namespace sightline::pic {

template <class M>
concept RolloutModel = requires(M model, const M& cm, const PicConfig& config, const typename M::Problem& problem,
                                typename M::template State<typename M::Scalar> state,
                                const typename M::Scalar* u) {
  requires std::same_as<typename M::Scalar, double> || std::same_as<typename M::Scalar, float>;
  { M::kControlDim } -> std::convertible_to<int>;
  requires M::kControlDim >= 1 && M::kControlDim <= kMaxControlDim;
  { M::kTermCount } -> std::convertible_to<int>;
  requires M::Terms::kTable.size() == static_cast<std::size_t>(M::kTermCount);
  cm.validate(problem);
  model.prepare(config, problem);
  { cm.template start<typename M::Scalar>() } -> std::same_as<typename M::template State<typename M::Scalar>>;
  cm.step(state, u);
  cm.running_cost(state, u, 0, [](int, typename M::Scalar) {});
  cm.terminal_cost(state, [](int, typename M::Scalar) {});
};

/// A point mass's rollout state (position, velocity), one lane type: what both in-tree models roll.
template <class T>
struct PointMassState {
  T p[3];
  T v[3];
};

/// Every lane of a point-mass state at (p, v).
template <class T>
inline PointMassState<T> splat_state(const simd::Element<T> p[3], const simd::Element<T> v[3]) {
  PointMassState<T> s;
  for (int i = 0; i < 3; ++i) {
    s.p[i] = simd::splat<T>(p[i]);
    s.v[i] = simd::splat<T>(v[i]);
  }
  return s;
}

/// |a - b|^2 over three axes, b given per axis in memory (a table row).
template <class T>
inline T squared_distance(const T a[3], const simd::Element<T> b[3]) {
  const T dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return dx * dx + dy * dy + dz * dz;
}

/// |a|^2 over three axes.
template <class T>
inline T squared_norm(const T a[3]) {
  return a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
}

/// w |p - goal|^2 (a running term at the step's goal, or a terminal one).
template <class T>
inline T goal_cost(simd::Element<T> w, const T p[3], const simd::Element<T> goal[3]) {
  return w * squared_distance(p, goal);
}

/// w |v - goal velocity|^2.
template <class T>
inline T velocity_cost(simd::Element<T> w, const T v[3], const simd::Element<T> goal_velocity[3]) {
  return w * squared_distance(v, goal_velocity);
}

/// w |u|^2.
template <class T>
inline T control_cost(simd::Element<T> w, const T u[3]) {
  return w * squared_norm(u);
}

/// sum_i c[i] e[i] over the D axes, added left to right (((c0 e0 + c1 e1) + c2 e2) + ...): the
/// one order both samplers use for the importance-sampling term.
template <int D, class C, class T>
inline T weighted_axis_sum(const C* c, const T* e) {
  T acc = c[0] * e[0];
  for (int i = 1; i < D; ++i) acc = acc + c[i] * e[i];
  return acc;
}

/// `weight` in the lanes where `hit` is set, zero elsewhere.
template <class T>
inline T weight_where(simd::Mask<T> hit, simd::Element<T> weight) {
  return hit ? simd::splat<T>(weight) : simd::splat<T>(0);
}

}  // namespace sightline::pic
