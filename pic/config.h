// Configuration and problem of the path integral (MPPI) sampler, DESIGN.md section 1.
#pragma once

#include <cstdint>
#include <vector>

#include "core/types.h"

namespace sightline::pic {

/// Weights of the running and terminal costs.
struct CostWeights {
  double goal = 1.0;          ///< |p - goal|^2 per step
  double velocity = 0.1;      ///< |v|^2 per step
  double control = 0.01;      ///< |u|^2 per step
  double terminal = 0.0;      ///< |p_H - goal|^2 once
  double obstacle = 1000.0;   ///< per step inside an inflated obstacle
  double occlusion = 0.0;     ///< per step the segment rollout -> target passes an obstacle (Task 4 of THC)
};

struct PicConfig {
  int samples = 1024;                       ///< K
  int horizon = 40;                         ///< H steps
  double dt = 0.1;                          ///< s
  double lambda = 1.0;                      ///< temperature
  Vec3 sigma = Vec3::Constant(1.0);         ///< noise std per axis, m/s^2
  double max_accel = 3.0;                   ///< |u| per axis, m/s^2
  double obstacle_margin_m = 0.5;           ///< inflation of every obstacle
  CostWeights weights;
  double adaptive_ess_fraction = 0.0;       ///< > 0: adapt lambda to hold ESS near this fraction of K
  double smoothing = 0.0;                   ///< in [0,1): exponential smoothing of the nominal update
  /// Throws InputError naming the field when a value is out of range or not finite.
  void validate() const;
};

/// One planning problem: where the UAV is, where it should go, what to avoid.
struct PicProblem {
  UavState start;
  Vec3 goal = Vec3::Zero();
  std::vector<Obstacle> obstacles;          ///< centers at the current time; moving ones predicted along velocity
  bool has_view_target = false;             ///< occlusion term active
  UavState view_target;                     ///< main UAV, predicted at constant velocity
};

/// Per-iteration diagnostics.
struct IterationStats {
  double min_cost = 0;
  double mean_cost = 0;
  double effective_sample_size = 0;         ///< 1 / sum w^2, in [1, K]
  double weight_entropy = 0;                ///< -sum w log w, nats
  double lambda = 0;                        ///< temperature used (after adaptation)
};

/// Random stream identity: results are a pure function of (key, nominal, problem, config).
struct NoiseKey {
  std::uint64_t seed = 0;
  std::uint32_t uav = 0;
  std::uint64_t control_step = 0;
};

}  // namespace sightline::pic
