// A rollout model of one's own, the worked example of docs/extending.md ("Adding a rollout
// model"): a double integrator toward a fixed goal with a goal and a control cost. Compiled and
// checked (fast sampler == reference sampler, bitwise, for 1, 2 and 8 threads) by
// tests/pic/example_model_test.cc.
#pragma once

#include <array>

#include "pic/model.h"  // squared_distance, goal_cost, control_cost, weight_where, RolloutModel

struct MyProblem { sightline::UavState start; sightline::Vec3 goal; };

// The cost terms, declared once (pic/cost_terms.h): numbered in the order they are added.
struct MyTerms {
  enum Term : int { kGoal, kControl, kCount };
  static constexpr std::array<sightline::pic::CostTermInfo, kCount> kTable = [] {
    std::array<sightline::pic::CostTermInfo, kCount> t{};
    t[kGoal] = {"goal", 1.0, "|p - goal|^2 per step"};
    t[kControl] = {"control", 0.01, "|u|^2 per step"};
    return t;
  }();
  static_assert(sightline::pic::every_term_declared(kTable));
};

template <class E = double>  // the precision of the rollouts: double or float
class MyModel {
 public:
  using Scalar = E;
  using Problem = MyProblem;
  static constexpr int kControlDim = 3;             // three acceleration axes per step
  using Terms = MyTerms;
  using enum MyTerms::Term;
  static constexpr int kTermCount = Terms::kCount;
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
    add(kGoal, sightline::pic::goal_cost(weight(kGoal), s.p, goal_));
    add(kControl, sightline::pic::control_cost(weight(kControl), u));
  }
  template <class T, class Add> void terminal_cost(const State<T>&, Add&&) const {}

 private:
  static E weight(int term) { return static_cast<E>(Terms::kTable[term].default_weight); }  // the table's
  E dt_ = E(0.1), p0_[3] = {}, v0_[3] = {}, goal_[3] = {};
};
