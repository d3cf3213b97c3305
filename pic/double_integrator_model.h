// The UAV planning model of the paper as a rollout model (pic/model.h): the plant's double
// integrator with its speed clamp (core/dynamics.h) among spherical obstacles, moving at constant
// velocity, with an optional occlusion term towards a view target; with kDrag, the same costs
// over the airframe with quadratic drag (`double_integrator_drag`, core/dynamics.h). Weights,
// margins and limits come from UavModelParams. E is the precision of the rollouts: the tables are
// computed in double and rounded to E once per iteration.
//
// Obstacle culling: prepare() keeps, per step, only the spheres some sample could hit, so the
// rollouts' cost follows the spheres within reach, not the scene's count. With |u_i| <= a per
// axis (the samplers clamp to the box), |u| <= sqrt(3) a; the speed clamp only shrinks |v| and
// leaves it <= max_speed; with drag, |v (1 - c |v| dt)| <= |v| max(1, c |v| dt - 1). So after s
// steps |v_s| <= b_s = min(max_speed, b_{s-1} max(1, c b_{s-1} dt - 1) + sqrt(3) a dt), b_0 =
// |v_0|, and running_cost at step t (after t + 1 steps) sees |p - p_0| <= R_t = dt sum_{s<=t+1} b_s.
// The segment from such a p to the target T_t lies within R_t of the segment [p_0, T_t]. A sphere
// farther than R_t + radius (+ a rounding pad) misses every sample, and as the terms are ORs of
// per-sphere masks, dropping it leaves every cost bit-identical. The kept spheres are grouped by
// cell, and running_cost tests a group's members only when some lane is inside the group's
// bounding sphere (or its view segment passes it), again without changing a bit. Both assume the
// rollouts' states: a state not reachable from the start under the box needs culling off.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <utility>
#include <limits>
#include <vector>

#include "core/dynamics.h"
#include "core/error.h"
#include "pic/config.h"
#include "pic/model.h"

namespace sightline::pic {

/// Where p lies strictly inside any of the n spheres (centers[3 j ..], squared radii r2[j]).
template <class T>
inline simd::Mask<T> inside_any(const T p[3], const simd::Element<T>* centers, const simd::Element<T>* r2, int n) {
  simd::Mask<T> inside{};
  for (int j = 0; j < n; ++j) inside = inside | (squared_distance(p, centers + 3 * j) < r2[j]);
  return inside;
}

/// Where the segment from p to p + s (ss = |s|^2) passes strictly inside any of the n spheres:
/// the point of the segment nearest each center, p + f s with f clamped to [0, 1].
template <class T>
inline simd::Mask<T> segment_blocked_any(const T p[3], const T s[3], T ss, const simd::Element<T>* centers,
                                         const simd::Element<T>* r2, int n) {
  using E = simd::Element<T>;
  simd::Mask<T> blocked{};
  for (int j = 0; j < n; ++j) {
    const E* c = centers + 3 * j;
    const T wx = c[0] - p[0], wy = c[1] - p[1], wz = c[2] - p[2];
    T f = ss > E(0) ? (wx * s[0] + wy * s[1] + wz * s[2]) / ss : simd::splat<T>(0);
    f = f < E(0) ? simd::splat<T>(0) : f;
    f = f > E(1) ? simd::splat<T>(1) : f;
    const T dx = wx - f * s[0], dy = wy - f * s[1], dz = wz - f * s[2];
    blocked = blocked | (dx * dx + dy * dy + dz * dz < r2[j]);
  }
  return blocked;
}

/// The segment from p to the target, t - p, and its squared length.
template <class T>
inline T segment_to(const T p[3], const simd::Element<T> target[3], T s[3]) {
  for (int i = 0; i < 3; ++i) s[i] = target[i] - p[i];
  return s[0] * s[0] + s[1] * s[1] + s[2] * s[2];
}

/// w where p lies strictly inside any of the n spheres.
template <class T>
inline T obstacle_cost(simd::Element<T> w, const T p[3], const simd::Element<T>* centers,
                       const simd::Element<T>* r2, int n) {
  return weight_where<T>(inside_any(p, centers, r2, n), w);
}

/// w where the segment from p to the target passes strictly inside any of the n spheres.
template <class T>
inline T occlusion_cost(simd::Element<T> w, const T p[3], const simd::Element<T> target[3],
                        const simd::Element<T>* centers, const simd::Element<T>* r2, int n) {
  T s[3];
  const T ss = segment_to(p, target, s);
  return weight_where<T>(segment_blocked_any(p, s, ss, centers, r2, n), w);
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

  /// Culling on (the default) or off (every step tests every sphere; the costs are the same).
  void set_obstacle_culling(bool on) { culling_ = on; }
  bool obstacle_culling() const { return culling_; }
  /// After prepare(): the spheres step t's obstacle and occlusion terms test.
  int obstacle_spheres(int t) const { return obstacle_.count(t); }
  int occlusion_spheres(int t) const { return occlusion_ ? occluder_.count(t) : 0; }

  void validate(const Problem& problem) const { validate_problem(problem); }

  // Tables per step t (time (t + 1) dt): the moving goal, the predicted view target, the kept
  // spheres at their predicted centers; they grow only, so steady-state iterations do not allocate.
  void prepare(const PicConfig& config, const Problem& problem) {
    const int h = config.horizon;
    dt_ = simd::narrow<E>(config.dt);
    occlusion_ = problem.has_view_target && params_.weights[kOcclusion] > 0.0;
    horizon_ = h;
    const int n = static_cast<int>(problem.obstacles.size());
    for (int i = 0; i < 3; ++i) {
      start_p_[i] = simd::narrow<E>(problem.start.p[i]);
      start_v_[i] = simd::narrow<E>(problem.start.v[i]);
      goal_velocity_[i] = simd::narrow<E>(problem.goal_velocity[i]);
    }
    grow(goal_, 3 * h);
    grow(target_, 3 * h);
    obstacle_.reserve(h);
    if (occlusion_) occluder_.reserve(h);
    group(problem, config.dt);
    grow(scratch_, 8 * n);
    obstacle_.unbounded = occluder_.unbounded = !culling_;
    const Vec3& p0 = problem.start.p;
    const double p0_l1 = p0.lpNorm<1>();
    const double dv = std::sqrt(3.0) * config.max_accel * config.dt;
    const double c_dt = kDrag ? params_.drag_per_m * config.dt : 0.0;
    // Rounding of the rollouts in E (steps, centers, distances): relative to the coordinates'
    // scale and growing with the steps taken; plus an absolute 1 mm.
    constexpr double kEps = std::numeric_limits<E>::epsilon();
    double speed = problem.start.v.norm(), reach = 0;
    for (int t = 0; t < h; ++t) {
      const double time_s = static_cast<double>(t + 1) * config.dt;
      if (c_dt > 0) speed *= std::max(1.0, c_dt * speed - 1.0);
      speed = std::min(params_.max_speed, speed + dv);
      reach += speed * config.dt;
      const bool cull = culling_ && std::isfinite(reach);
      const double rel = 1e-4 + 16.0 * (t + 2) * kEps;
      double target[3];
      for (int i = 0; i < 3; ++i) {
        goal_[3 * t + i] = simd::narrow<E>(problem.goal[i] + problem.goal_velocity[i] * time_s);
        target[i] = problem.view_target.p[i] + problem.view_target.v[i] * time_s;
        if (occlusion_) target_[3 * t + i] = simd::narrow<E>(target[i]);
      }
      // The segment [p0, T_t], for the occlusion term's distances.
      const double sx = target[0] - p0[0], sy = target[1] - p0[1], sz = target[2] - p0[2];
      const double ss = sx * sx + sy * sy + sz * sz;
      const double target_l1 = std::abs(target[0]) + std::abs(target[1]) + std::abs(target[2]);
      const double p_scale = p0_l1 + reach;  // |p|_1 of any sample
      obstacle_.begin_step(t);
      if (occlusion_) occluder_.begin_step(t);
      for (std::size_t g = 0; g + 1 < group_begin_.size(); ++g) {
        int obstacles = 0, occluders = 0;  // kept, in scratch_ from 0 and from n
        for (int m = group_begin_[g]; m < group_begin_[g + 1]; ++m) {
          const Obstacle& o = problem.obstacles[order_[m].second];
          const double r = o.radius + params_.obstacle_margin_m;
          double c[3];
          for (int i = 0; i < 3; ++i) c[i] = o.center[i] + o.velocity[i] * time_s;
          const double wx = c[0] - p0[0], wy = c[1] - p0[1], wz = c[2] - p0[2];
          const double c_l1 = std::abs(c[0]) + std::abs(c[1]) + std::abs(c[2]);
          const double near = reach + r + rel * (p_scale + c_l1 + r) + 1e-3;  // L1 >= L2: conservative
          if (!cull || wx * wx + wy * wy + wz * wz <= near * near) {
            obstacle_.add(c, r);
            keep_scratch(obstacles++, c, r);
          }
          if (!occlusion_) continue;
          bool keep = !cull;
          if (cull) {
            double f = ss > 0 ? (wx * sx + wy * sy + wz * sz) / ss : 0.0;
            f = std::clamp(f, 0.0, 1.0);
            const double dx = wx - f * sx, dy = wy - f * sy, dz = wz - f * sz;
            const double near_segment = near + rel * target_l1;
            keep = dx * dx + dy * dy + dz * dz <= near_segment * near_segment;
          }
          if (keep) {
            occluder_.add(c, r);
            keep_scratch(n + occluders++, c, r);
          }
        }
        obstacle_.end_group(bound(0, obstacles), rel, p_scale);
        if (occlusion_) occluder_.end_group(bound(n, occluders), rel, p_scale + target_l1);
      }
    }
    obstacle_.end(h);
    if (occlusion_) occluder_.end(h);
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
    add(kGoal, goal_cost(w_[kGoal], s.p, goal_.data() + 3 * t));
    add(kVelocity, velocity_cost(w_[kVelocity], s.v, goal_velocity_));
    add(kControl, control_cost(w_[kControl], u));
    if (!culling_) {  // every sphere, one loop: the reference the culled costs equal
      const int b = obstacle_.first(t);
      add(kObstacle, obstacle_cost(w_[kObstacle], s.p, obstacle_.centers.data() + 3 * b, obstacle_.r2.data() + b,
                                   obstacle_.count(t)));
      if (occlusion_) {
        const int c = occluder_.first(t);
        add(kOcclusion, occlusion_cost(w_[kOcclusion], s.p, target_.data() + 3 * t, occluder_.centers.data() + 3 * c,
                                       occluder_.r2.data() + c, occluder_.count(t)));
      }
      return;
    }
    // A group's members are tested only when some lane is within its bounding sphere: the
    // members' masks are empty in the other lanes, so the ORs are those over all kept spheres.
    simd::Mask<T> inside{};
    for (int g = obstacle_.step_begin[t]; g < obstacle_.step_begin[t + 1]; ++g) {
      const int b = obstacle_.group_begin[g], members = obstacle_.group_begin[g + 1] - b;
      if (members >= kGroupTest &&
          !simd::any(squared_distance(s.p, obstacle_.group_centers.data() + 3 * g) < obstacle_.group_r2[g])) {
        continue;
      }
      inside = inside | inside_any(s.p, obstacle_.centers.data() + 3 * b, obstacle_.r2.data() + b, members);
    }
    add(kObstacle, weight_where<T>(inside, w_[kObstacle]));
    if (occlusion_) {
      T seg[3];
      const T ss = segment_to(s.p, target_.data() + 3 * t, seg);
      simd::Mask<T> blocked{};
      for (int g = occluder_.step_begin[t]; g < occluder_.step_begin[t + 1]; ++g) {
        const int b = occluder_.group_begin[g], members = occluder_.group_begin[g + 1] - b;
        if (members >= kGroupTest && !simd::any(segment_blocked_any(s.p, seg, ss, occluder_.group_centers.data() + 3 * g,
                                                                    occluder_.group_r2.data() + g, 1))) {
          continue;
        }
        blocked = blocked | segment_blocked_any(s.p, seg, ss, occluder_.centers.data() + 3 * b,
                                                occluder_.r2.data() + b, members);
      }
      add(kOcclusion, weight_where<T>(blocked, w_[kOcclusion]));
    }
  }

  template <class T, class Add>
  void terminal_cost(const State<T>& s, Add&& add) const {
    add(kTerminal, goal_cost(w_[kTerminal], s.p, goal_.data() + 3 * (horizon_ - 1)));
  }

 private:
  template <class V>
  static void grow(std::vector<V>& table, int size) {
    if (table.size() < static_cast<std::size_t>(size)) table.resize(size);
  }

  // A group's bounding sphere: center, radius over its kept members (scratch_ from `first`, as
  // x, y, z, r).
  struct Bound {
    double c[3] = {};
    double r = 0;
    int members = 0;
  };
  Bound bound(int first, int members) const {
    Bound out;
    out.members = members;
    if (members == 0) return out;
    double lo[3], hi[3];
    for (int i = 0; i < 3; ++i) lo[i] = hi[i] = scratch_[4 * first + i];
    for (int m = 1; m < members; ++m) {
      const double* c = scratch_.data() + 4 * (first + m);
      for (int i = 0; i < 3; ++i) {
        lo[i] = std::min(lo[i], c[i]);
        hi[i] = std::max(hi[i], c[i]);
      }
    }
    for (int i = 0; i < 3; ++i) out.c[i] = 0.5 * (lo[i] + hi[i]);
    for (int m = 0; m < members; ++m) {
      const double* c = scratch_.data() + 4 * (first + m);
      const double dx = c[0] - out.c[0], dy = c[1] - out.c[1], dz = c[2] - out.c[2];
      out.r = std::max(out.r, std::sqrt(dx * dx + dy * dy + dz * dz) + c[3]);
    }
    return out;
  }
  void keep_scratch(int slot, const double c[3], double r) {
    for (int i = 0; i < 3; ++i) scratch_[4 * slot + i] = c[i];
    scratch_[4 * slot + 3] = r;
  }

  // The spheres in groups: unculled, one group of all spheres with an unbounded radius; else by
  // their cell of a kGroupCell grid at the first step (any grouping is exact; near ones share).
  static constexpr double kGroupCell = 4.0;
  static constexpr int kGroupTest = 3;  // smaller groups: their members' tests cost no more
  void group(const Problem& problem, double dt) {
    const int n = static_cast<int>(problem.obstacles.size());
    grow(order_, n);
    for (int j = 0; j < n; ++j) {
      const Obstacle& o = problem.obstacles[j];
      std::int64_t key = 0;
      for (int i = 0; i < 3; ++i) {
        const double cell = std::floor((o.center[i] + o.velocity[i] * dt) / kGroupCell);
        key = (key << 21) + static_cast<std::int64_t>(std::clamp(cell, -1e6, 1e6) + 1e6);
      }
      order_[j] = {culling_ ? key : 0, j};
    }
    std::sort(order_.begin(), order_.begin() + n);
    group_begin_.clear();  // capacity kept
    for (int m = 0; m < n; ++m) {
      if (m == 0 || order_[m].first != order_[m - 1].first) group_begin_.push_back(m);
    }
    group_begin_.push_back(n);
    if (n == 0) group_begin_.clear();
  }

  // The spheres each step tests, in groups, the steps one after another: step t's groups are
  // [step_begin[t], step_begin[t + 1]), group g's members [group_begin[g], group_begin[g + 1]).
  // Every vector grows only (doubling): the tables settle at the largest scene.
  struct SphereTable {
    std::vector<E> centers;        // [member][axis], predicted at the step's time
    std::vector<E> r2;             // inflated by the margin, squared
    std::vector<E> group_centers;  // [group][axis]
    std::vector<E> group_r2;       // the bounding radius, padded for rounding, squared
    std::vector<int> group_begin;  // [group], one more at the end
    std::vector<int> step_begin;   // [t], h + 1 entries
    int kept = 0, groups = 0;
    bool unbounded = false;
    void reserve(int h) {
      grow(step_begin, h + 1);
      kept = groups = 0;
    }
    void begin_step(int t) { step_begin[t] = groups; }
    void add(const double c[3], double r) {
      if (static_cast<std::size_t>(kept) == r2.size()) {
        r2.resize(std::max<std::size_t>(64, 2 * r2.size()));
        centers.resize(3 * r2.size());
      }
      for (int i = 0; i < 3; ++i) centers[3 * kept + i] = simd::narrow<E>(c[i]);
      r2[kept] = simd::narrow<E>(r * r);
      ++kept;
    }
    // Closes the group of the last b.members added; p_scale bounds |p|_1 of the rollouts.
    void end_group(const Bound& b, double rel, double p_scale) {
      if (b.members == 0) return;
      if (static_cast<std::size_t>(groups + 1) >= group_begin.size()) {
        group_begin.resize(std::max<std::size_t>(64, 2 * group_begin.size()));
        group_r2.resize(group_begin.size());
        group_centers.resize(3 * group_begin.size());
      }
      const double c_l1 = std::abs(b.c[0]) + std::abs(b.c[1]) + std::abs(b.c[2]);
      const double r = b.r + rel * (p_scale + c_l1 + b.r) + 1e-3;
      for (int i = 0; i < 3; ++i) group_centers[3 * groups + i] = simd::narrow<E>(b.c[i]);
      group_r2[groups] = unbounded ? std::numeric_limits<E>::infinity() : simd::narrow<E>(r * r);
      group_begin[groups] = kept - b.members;
      ++groups;
      group_begin[groups] = kept;
    }
    void end(int h) { step_begin[h] = groups; }
    // Step t's first member and member count.
    int first(int t) const { return step_begin[t] == step_begin[t + 1] ? 0 : group_begin[step_begin[t]]; }
    int count(int t) const {
      const int g = step_begin[t], last = step_begin[t + 1];
      return g == last ? 0 : group_begin[last] - group_begin[g];
    }
  };
  UavModelParams params_;
  E dt_ = E(0.1);
  E max_speed_ = 0;
  E drag_ = 0;
  WeightsOf<E> w_;
  bool occlusion_ = false;
  bool culling_ = true;
  int horizon_ = 1;
  E start_p_[3] = {}, start_v_[3] = {}, goal_velocity_[3] = {};
  std::vector<E> goal_;       // [t][axis]
  std::vector<E> target_;     // [t][axis], predicted view target
  SphereTable obstacle_;      // the obstacle term's spheres
  SphereTable occluder_;      // the occlusion term's
  std::vector<std::pair<std::int64_t, int>> order_;  // (group key, sphere), sorted
  std::vector<int> group_begin_;                     // the groups' runs in order_, one more at the end
  std::vector<double> scratch_;                      // a group's kept members, x y z r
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
