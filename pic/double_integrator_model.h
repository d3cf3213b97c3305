// The UAV planning model of the paper as a rollout model (pic/model.h): the plant's double
// integrator with its speed clamp (core/dynamics.h) among spherical obstacles, moving at constant
// velocity, with an optional occlusion term towards a view target; with kDrag, the same costs
// over the airframe with quadratic drag (`double_integrator_drag`, core/dynamics.h). Weights,
// margins and limits come from UavModelParams. E is the precision of the rollouts: the tables are
// computed in double and rounded to E once per iteration.
#pragma once

#include <algorithm>
#include <array>
#include <vector>

#include "core/dynamics.h"
#include "core/error.h"
#include "pic/config.h"
#include "pic/model.h"

namespace sightline::pic {

/// w where p lies strictly inside any of the n spheres (centers[3 j ..], squared radii r2[j]).
template <class T>
inline T obstacle_cost(simd::Element<T> w, const T p[3], const simd::Element<T>* centers,
                       const simd::Element<T>* r2, int n) {
  simd::Mask<T> inside{};
  for (int j = 0; j < n; ++j) inside = inside | (squared_distance(p, centers + 3 * j) < r2[j]);
  return weight_where<T>(inside, w);
}

/// w where the segment from p to the target passes strictly inside any of the n spheres: the
/// point of the segment nearest each center, p + f (target - p) with f clamped to [0, 1].
template <class T>
inline T occlusion_cost(simd::Element<T> w, const T p[3], const simd::Element<T> target[3],
                        const simd::Element<T>* centers, const simd::Element<T>* r2, int n) {
  using E = simd::Element<T>;
  const T sx = target[0] - p[0], sy = target[1] - p[1], sz = target[2] - p[2];
  const T ss = sx * sx + sy * sy + sz * sz;
  simd::Mask<T> blocked{};
  for (int j = 0; j < n; ++j) {
    const E* c = centers + 3 * j;
    const T wx = c[0] - p[0], wy = c[1] - p[1], wz = c[2] - p[2];
    T f = ss > E(0) ? (wx * sx + wy * sy + wz * sz) / ss : simd::splat<T>(0);
    f = f < E(0) ? simd::splat<T>(0) : f;
    f = f > E(1) ? simd::splat<T>(1) : f;
    const T dx = wx - f * sx, dy = wy - f * sy, dz = wz - f * sz;
    blocked = blocked | (dx * dx + dy * dy + dz * dz < r2[j]);
  }
  return weight_where<T>(blocked, w);
}

/// The cost weights in the rollouts' precision, indexed by UavCostTerms::Term.
template <class E>
struct WeightsOf {
  std::array<E, UavCostTerms::kCount> by_term{};
  explicit WeightsOf(const CostWeights& w = {}) {
    for (int t = 0; t < UavCostTerms::kCount; ++t) by_term[t] = simd::narrow<E>(w[t]);
  }
  E operator[](int term) const { return by_term[term]; }
};

template <class E = double, bool kDrag = false>
class DoubleIntegratorModel {
 public:
  using Scalar = E;
  using Problem = PicProblem;
  static constexpr int kControlDim = 3;
  // The terms and their table: pic/cost_terms.h.
  using Terms = UavCostTerms;
  using enum UavCostTerms::Term;
  static constexpr int kTermCount = Terms::kCount;

  template <class T>
  using State = PointMassState<T>;

  /// Throws InputError naming the parameter when one is out of range, or when the parameters
  /// name the other model.
  explicit DoubleIntegratorModel(const UavModelParams& params = {}) : params_(params) {
    params_.validate();
    SIGHTLINE_CHECK(params_.model == (kDrag ? UavModel::kDoubleIntegratorDrag : UavModel::kDoubleIntegrator),
                    "uav model: model: ", to_string(params_.model), " given to the ",
                    kDrag ? "drag" : "drag-free", " model");
    w_ = WeightsOf<E>(params_.weights);
    max_speed_ = simd::narrow<E>(params_.max_speed);
    drag_ = simd::narrow<E>(params_.drag_per_m);
  }

  const UavModelParams& params() const { return params_; }

  void validate(const Problem& problem) const { validate_problem(problem); }

  // Tables per step t (time (t + 1) dt): the moving goal, the predicted obstacle centers, the
  // predicted view target; they grow only, so steady-state iterations do not allocate.
  void prepare(const PicConfig& config, const Problem& problem) {
    const int h = config.horizon;
    dt_ = simd::narrow<E>(config.dt);
    occlusion_ = problem.has_view_target && params_.weights[kOcclusion] > 0.0;
    horizon_ = h;
    obstacles_ = static_cast<int>(problem.obstacles.size());
    for (int i = 0; i < 3; ++i) {
      start_p_[i] = simd::narrow<E>(problem.start.p[i]);
      start_v_[i] = simd::narrow<E>(problem.start.v[i]);
      goal_velocity_[i] = simd::narrow<E>(problem.goal_velocity[i]);
    }
    grow(goal_, 3 * h);
    grow(target_, 3 * h);
    grow(centers_, 3 * h * obstacles_);
    grow(radius_sq_, obstacles_);
    for (int j = 0; j < obstacles_; ++j) {
      const double r = problem.obstacles[j].radius + params_.obstacle_margin_m;
      radius_sq_[j] = simd::narrow<E>(r * r);
    }
    for (int t = 0; t < h; ++t) {
      const double time_s = static_cast<double>(t + 1) * config.dt;
      for (int i = 0; i < 3; ++i) {
        goal_[3 * t + i] = simd::narrow<E>(problem.goal[i] + problem.goal_velocity[i] * time_s);
        if (occlusion_) {
          target_[3 * t + i] = simd::narrow<E>(problem.view_target.p[i] + problem.view_target.v[i] * time_s);
        }
        for (int j = 0; j < obstacles_; ++j) {
          const Obstacle& o = problem.obstacles[j];
          centers_[(t * obstacles_ + j) * 3 + i] = simd::narrow<E>(o.center[i] + o.velocity[i] * time_s);
        }
      }
    }
  }

  template <class T>
  State<T> start() const {
    return splat_state<T>(start_p_, start_v_);
  }

  template <class T>
  void step(State<T>& s, const T u[3]) const {
    if constexpr (kDrag) {
      step_model_drag(s.p, s.v, u, dt_, max_speed_, drag_);
    } else {
      step_model(s.p, s.v, u, dt_, max_speed_);
    }
  }

  template <class T, class Add>
  void running_cost(const State<T>& s, const T u[3], int t, Add&& add) const {
    const E* centers = centers_.data() + 3 * t * obstacles_;
    add(kGoal, goal_cost(w_[kGoal], s.p, goal_.data() + 3 * t));
    add(kVelocity, velocity_cost(w_[kVelocity], s.v, goal_velocity_));
    add(kControl, control_cost(w_[kControl], u));
    add(kObstacle, obstacle_cost(w_[kObstacle], s.p, centers, radius_sq_.data(), obstacles_));
    if (occlusion_) {
      add(kOcclusion, occlusion_cost(w_[kOcclusion], s.p, target_.data() + 3 * t, centers, radius_sq_.data(),
                                     obstacles_));
    }
  }

  template <class T, class Add>
  void terminal_cost(const State<T>& s, Add&& add) const {
    add(kTerminal, goal_cost(w_[kTerminal], s.p, goal_.data() + 3 * (horizon_ - 1)));
  }

 private:
  static void grow(std::vector<E>& table, int size) {
    if (table.size() < static_cast<std::size_t>(size)) table.resize(size);
  }

  UavModelParams params_;
  E dt_ = E(0.1);
  E max_speed_ = 0;
  E drag_ = 0;
  WeightsOf<E> w_;
  bool occlusion_ = false;
  int horizon_ = 1;
  int obstacles_ = 0;
  E start_p_[3] = {}, start_v_[3] = {}, goal_velocity_[3] = {};
  std::vector<E> goal_;       // [t][axis]
  std::vector<E> target_;     // [t][axis], predicted view target
  std::vector<E> centers_;    // [t][obstacle][axis], predicted
  std::vector<E> radius_sq_;  // inflated by the margin
};

/// f(model) with the UAV model `params` names in `precision`: the one place a configuration
/// picks its instantiation (the samplers, the diagnostics' re-rollouts).
template <class F>
decltype(auto) with_uav_model(Precision precision, const UavModelParams& params, F&& f) {
  const bool drag = params.model == UavModel::kDoubleIntegratorDrag;
  if (precision == Precision::kFloat) {
    if (drag) return f(DoubleIntegratorModel<float, true>(params));
    return f(DoubleIntegratorModel<float>(params));
  }
  if (drag) return f(DoubleIntegratorModel<double, true>(params));
  return f(DoubleIntegratorModel<double>(params));
}

static_assert(RolloutModel<DoubleIntegratorModel<double>>);
static_assert(RolloutModel<DoubleIntegratorModel<float>>);
static_assert(RolloutModel<DoubleIntegratorModel<double, true>>);

}  // namespace sightline::pic
