// A second rollout model (pic/model.h), and the example of adding one: a point mass with
// quadratic air drag, v <- v + (u - c |v| v) dt, p <- p + v dt, flying to a goal inside a room
// (an axis-aligned box it is penalised for leaving, by the squared distance outside) among
// axis-aligned box obstacles. This header is all a model needs: make_fast_sampler(config,
// DragBoxModel(params), threads) (pic/model_fast_sampler.h) and make_reference_sampler(config,
// DragBoxModel(params)) (pic/model_reference_sampler.h) give its samplers; DragBoxModel<float>
// gives the single-precision ones. From PicConfig it uses the samplers' settings (K, H, dt,
// sigma, the acceleration box, temperature, gamma); its own weights are DragBoxParams.
#pragma once

#include <array>
#include <cmath>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/types.h"
#include "pic/config.h"
#include "pic/model.h"

namespace sightline::pic {

/// An axis-aligned box [lo, hi].
struct AxisBox {
  Vec3 lo = Vec3::Zero();
  Vec3 hi = Vec3::Zero();
};

/// What one iteration of the drag model plans for.
struct BoxWorldProblem {
  UavState start;
  Vec3 goal = Vec3::Zero();
  AxisBox room;                  ///< the flight volume
  std::vector<AxisBox> obstacles;
};

/// The drag model's cost terms (pic/cost_terms.h), in the order it adds them.
struct DragBoxTerms {
  enum Term : int { kGoal, kControl, kWall, kObstacle, kTerminal, kStop, kCount };
  static constexpr std::array<CostTermInfo, kCount> kTable = [] {
    std::array<CostTermInfo, kCount> t{};
    t[kGoal] = {"goal", 1.0, "|p - goal|^2 per step"};
    t[kControl] = {"control", 0.01, "|u|^2 per step"};
    t[kWall] = {"wall", 100.0, "per m^2 of squared distance outside the room, per step"};
    t[kObstacle] = {"obstacle", 1000.0, "per step inside an obstacle box"};
    t[kTerminal] = {"terminal", 10.0, "|p_H - goal|^2 once"};
    t[kStop] = {"stop", 1.0, "|v_H|^2 once: arrive at rest"};
    return t;
  }();
  static_assert(every_term_declared(kTable));
};

struct DragBoxParams {
  double drag = 0.2;                     ///< c, 1/m: drag deceleration c |v|^2
  TermWeights<DragBoxTerms> weights;     ///< by DragBoxTerms::Term; the table's defaults
};

/// One step of the drag dynamics with an already clamped u (semi-implicit Euler).
template <class T>
inline void drag_step(T p[3], T v[3], const T u[3], simd::Element<T> drag, simd::Element<T> dt) {
  const T speed = simd::sqrt(squared_norm(v));
  for (int i = 0; i < 3; ++i) v[i] = v[i] + (u[i] - drag * speed * v[i]) * dt;
  for (int i = 0; i < 3; ++i) p[i] = p[i] + v[i] * dt;
}

/// w times the squared distance from p to the box [lo, hi] (zero inside).
template <class T>
inline T wall_cost(simd::Element<T> w, const T p[3], const simd::Element<T> lo[3], const simd::Element<T> hi[3]) {
  using E = simd::Element<T>;
  T outside_sq = simd::splat<T>(0);
  for (int i = 0; i < 3; ++i) {
    T below = lo[i] - p[i];
    below = below > E(0) ? below : simd::splat<T>(0);
    T above = p[i] - hi[i];
    above = above > E(0) ? above : simd::splat<T>(0);
    outside_sq = outside_sq + (below * below + above * above);
  }
  return w * outside_sq;
}

/// w where p lies strictly inside any of the n boxes (lo[3 j ..], hi[3 j ..]).
template <class T>
inline T box_hit_cost(simd::Element<T> w, const T p[3], const simd::Element<T>* lo, const simd::Element<T>* hi,
                      int n) {
  simd::Mask<T> hit{};
  for (int j = 0; j < n; ++j) {
    const simd::Element<T>* a = lo + 3 * j;
    const simd::Element<T>* b = hi + 3 * j;
    hit = hit | ((p[0] > a[0]) & (p[0] < b[0]) & (p[1] > a[1]) & (p[1] < b[1]) & (p[2] > a[2]) & (p[2] < b[2]));
  }
  return weight_where<T>(hit, w);
}

template <class E = double>
class DragBoxModel {
 public:
  using Scalar = E;
  using Problem = BoxWorldProblem;
  static constexpr int kControlDim = 3;
  using Terms = DragBoxTerms;
  using enum DragBoxTerms::Term;
  static constexpr int kTermCount = Terms::kCount;

  template <class T>
  using State = PointMassState<T>;

  /// Throws InputError naming the parameter when one is negative or not finite.
  explicit DragBoxModel(const DragBoxParams& params = {}) : drag_(simd::narrow<E>(params.drag)) {
    const auto check = [](const char* name, double value) {
      SIGHTLINE_CHECK(std::isfinite(value) && value >= 0.0, "drag box model: ", name,
                      ": must be finite and >= 0 (got ", value, ")");
    };
    check("drag", params.drag);
    for (int t = 0; t < kTermCount; ++t) {
      check(Terms::kTable[t].name, params.weights[t]);
      w_[t] = simd::narrow<E>(params.weights[t]);
    }
  }

  /// Throws InputError naming the field when a coordinate is not finite or a box is empty.
  void validate(const Problem& problem) const {
    check_finite(problem.start.p, "start.p");
    check_finite(problem.start.v, "start.v");
    check_finite(problem.goal, "goal");
    check_box(problem.room, "room");
    for (std::size_t j = 0; j < problem.obstacles.size(); ++j) {
      check_box(problem.obstacles[j], concat("obstacles[", j, "]").c_str());
    }
  }

  void prepare(const PicConfig& config, const Problem& problem) {
    dt_ = simd::narrow<E>(config.dt);
    obstacles_ = static_cast<int>(problem.obstacles.size());
    lo_.resize(3 * obstacles_);
    hi_.resize(3 * obstacles_);
    for (int i = 0; i < 3; ++i) {
      start_p_[i] = simd::narrow<E>(problem.start.p[i]);
      start_v_[i] = simd::narrow<E>(problem.start.v[i]);
      goal_[i] = simd::narrow<E>(problem.goal[i]);
      room_lo_[i] = simd::narrow<E>(problem.room.lo[i]);
      room_hi_[i] = simd::narrow<E>(problem.room.hi[i]);
      for (int j = 0; j < obstacles_; ++j) {
        lo_[3 * j + i] = simd::narrow<E>(problem.obstacles[j].lo[i]);
        hi_[3 * j + i] = simd::narrow<E>(problem.obstacles[j].hi[i]);
      }
    }
  }

  template <class T>
  State<T> start() const {
    return splat_state<T>(start_p_, start_v_);
  }

  template <class T>
  void step(State<T>& s, const T u[3]) const {
    drag_step(s.p, s.v, u, drag_, dt_);
  }

  template <class T, class Add>
  void running_cost(const State<T>& s, const T u[3], int /*t*/, Add&& add) const {
    add(kGoal, goal_cost(w_[kGoal], s.p, goal_));
    add(kControl, control_cost(w_[kControl], u));
    add(kWall, wall_cost(w_[kWall], s.p, room_lo_, room_hi_));
    add(kObstacle, box_hit_cost(w_[kObstacle], s.p, lo_.data(), hi_.data(), obstacles_));
  }

  template <class T, class Add>
  void terminal_cost(const State<T>& s, Add&& add) const {
    add(kTerminal, goal_cost(w_[kTerminal], s.p, goal_));
    add(kStop, w_[kStop] * squared_norm(s.v));
  }

 private:
  static void check_finite(const Vec3& x, const char* field) {
    SIGHTLINE_CHECK(x.allFinite(), "box world problem: ", field, ": must be finite (got ", x.transpose(), ")");
  }
  static void check_box(const AxisBox& box, const char* field) {
    check_finite(box.lo, field);
    check_finite(box.hi, field);
    SIGHTLINE_CHECK((box.lo.array() < box.hi.array()).all(), "box world problem: ", field,
                    ": lo must be below hi on every axis (got lo ", box.lo.transpose(), ", hi ",
                    box.hi.transpose(), ")");
  }

  E drag_;
  std::array<E, kTermCount> w_{};  // DragBoxParams::weights in E
  E dt_ = E(0.1);
  int obstacles_ = 0;
  E start_p_[3] = {}, start_v_[3] = {}, goal_[3] = {}, room_lo_[3] = {}, room_hi_[3] = {};
  std::vector<E> lo_, hi_;  // [obstacle][axis]
};

static_assert(RolloutModel<DragBoxModel<double>>);
static_assert(RolloutModel<DragBoxModel<float>>);

}  // namespace sightline::pic
