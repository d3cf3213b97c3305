// A rollout model of one's own, the worked example of docs/extending.md ("Adding a rollout
// model"): a double integrator toward a fixed goal with a goal and a control cost. Compiled and
// checked (fast sampler == reference sampler, bitwise, for 1, 2 and 8 threads) by
// tests/pic/example_model_test.cc.
#pragma once

#include "pic/model.h"  // squared_distance, goal_cost, control_cost, weight_where, RolloutModel

struct MyProblem { sightline::UavState start; sightline::Vec3 goal; };

template <class E = double>  // the precision of the rollouts: double or float
class MyModel {
 public:
  using Scalar = E;
  using Problem = MyProblem;
  static constexpr int kControlDim = 3;             // three acceleration axes per step
  enum Term { kGoal, kControl, kTermCount };        // cost terms, in the order they are added
  template <class T> struct State { T p[3], v[3]; };

  void validate(const Problem&) const {}            // throw InputError naming a bad field
  void prepare(const sightline::pic::PicConfig& c, const Problem& p) {  // once per iteration
    dt_ = static_cast<E>(c.dt);
    for (int i = 0; i < 3; ++i) {
      p0_[i] = static_cast<E>(p.start.p[i]);
      v0_[i] = static_cast<E>(p.start.v[i]);
      goal_[i] = static_cast<E>(p.goal[i]);
    }
  }
  template <class T> State<T> start() const {
    State<T> s;
    for (int i = 0; i < 3; ++i) { s.p[i] = sightline::simd::splat<T>(p0_[i]); s.v[i] = sightline::simd::splat<T>(v0_[i]); }
    return s;
  }
  template <class T> void step(State<T>& s, const T u[3]) const {
    for (int i = 0; i < 3; ++i) { s.v[i] = s.v[i] + u[i] * dt_; s.p[i] = s.p[i] + s.v[i] * dt_; }
  }
  template <class T, class Add> void running_cost(const State<T>& s, const T u[3], int /*t*/, Add&& add) const {
    add(kGoal, sightline::pic::goal_cost(E(1), s.p, goal_));
    add(kControl, sightline::pic::control_cost(E(0.01), u));
  }
  template <class T, class Add> void terminal_cost(const State<T>&, Add&&) const {}

 private:
  E dt_ = E(0.1), p0_[3] = {}, v0_[3] = {}, goal_[3] = {};
};
