// Obstacles sensed rather than known (docs/model.md, "Sensed obstacles"): what each aux UAV
// believes about the obstacles, step by step, from a sensor with a range, misses and noise,
// tracked by a constant-velocity Kalman filter per obstacle. The main UAV is not modelled here:
// its operator sees.
//
// The sensor, per aux UAV a, state k and obstacle o (true center c, radius r):
//  - in range when the surface distance d = ||p_a - c|| - r is at most range_m;
//  - detected, when in range, unless the miss process of (a, o) is in its miss state: with
//    miss_burst_s = 0 each step misses independently with probability 1 - detection_probability;
//    otherwise a two-state Markov chain with mean miss length miss_burst_s and the same long-run
//    detection probability (it runs whether or not o is in range, from its stationary law at k = 0);
//  - a detection reports c + sigma n (n standard normal per axis, sigma = position_sd_m +
//    position_sd_per_m * max(d, 0)) and r + radius_sd_m n_r.
// Every draw is a pure function of (seed, a, k, o) (Philox, its own domain), made for every
// triple, so the noise does not depend on the trajectory, the variant or the thread count.
// A detection joins its obstacle's track by the obstacle's identity (no association errors).
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "core/metrics.h"
#include "core/types.h"

namespace sightline {

/// The `perception` section of `sightline.controller/1` (experiments/config/controller_config.cc
/// names, ranges and describes each key). The defaults are perfect sensing.
struct PerceptionParams {
  double range_m = std::numeric_limits<double>::infinity();  ///< infinity: unlimited (JSON null)
  double detection_probability = 1.0;
  double miss_burst_s = 0.0;        ///< mean miss length; 0: independent misses
  double position_sd_m = 0.0;       ///< sigma = position_sd_m + position_sd_per_m * distance
  double position_sd_per_m = 0.0;
  double radius_sd_m = 0.0;
  double track_memory_s = 0.0;      ///< a track not re-detected coasts this long, then is dropped
  double inflation_sd = 0.0;        ///< believed radius + this many posterior sds
  double accel_sd_mps2 = 0.1;       ///< the filter's process noise: white acceleration per step
  bool shared = false;              ///< the aux UAVs pool their detections into one team map

  /// Unlimited range, detection probability 1 and no noise: belief is truth, velocities
  /// included, and the loop bypasses perception entirely.
  bool perfect() const;
  /// Throws InputError "<key>: must be 0 or at least ..." when the miss chain cannot have the
  /// mean burst and the detection probability at this step (a transition probability above 1);
  /// `key` names where miss_burst_s was set (a file and its JSON path), `scenario` the scenario.
  void check_step(double dt_s, const std::string& scenario, const std::string& key = "/perception/miss_burst_s") const;
};

/// A new track's velocity: 0, with this sd per axis (m/s).
inline constexpr double kNewTrackSpeedSd = 1.0;
/// A believed radius is at least this (m): a noisy radius estimate can go below 0.
inline constexpr double kMinBelievedRadius = 0.05;

/// What one aux UAV believes at one state: one obstacle per live track.
struct Belief {
  /// Center now, estimated velocity, radius with inflation; a shape's covering sphere keeps its
  /// shape's index (Obstacle::shape), so Task 1 still gives one row per shape.
  std::vector<Obstacle> obstacles;
  std::vector<int> ids;                ///< the true obstacle each one tracks
  std::vector<double> position_sd_m;   ///< posterior sd of each center, per axis
  std::vector<double> radius_sd_m;     ///< posterior sd of each radius estimate
};

/// The sensing noise of one (seed, aux UAV, state, obstacle): three standard normals for the
/// center, one for the radius, one uniform in [0, 1) for the miss process.
struct SensingDraw {
  Vec3 position;
  double radius = 0;
  double uniform = 0;
};
SensingDraw sensing_draw(std::uint64_t seed, int aux, int step, int obstacle);

/// The aux UAVs' beliefs over a run; sense() once per state, in order.
class Perception {
 public:
  Perception(const PerceptionParams& params, int num_aux, int num_obstacles, double dt_s, std::uint64_t seed);

  /// The aux UAVs at `aux_positions` sense `truth` (centers at state `step`, which is one
  /// after the previous call's).
  void sense(int step, const std::vector<Vec3>& aux_positions, const std::vector<Obstacle>& truth);
  /// Aux UAV a's belief (0-based), after the last sense(); the team map when shared.
  const Belief& belief(int aux) const;

 private:
  struct Track {
    bool live = false;
    Vec3 x = Vec3::Zero(), v = Vec3::Zero();
    double ppp = 0, ppv = 0, pvv = 0;  // per-axis covariance (the same on every axis)
    double radius_sum = 0;
    int radius_count = 0;
    int last_seen = 0;
  };
  struct Measurement {
    bool detected = false;
    Vec3 z = Vec3::Zero();
    double variance = 0;  // per axis
    double radius_sum = 0;
    int radius_count = 0;
  };
  void update(std::vector<Track>& tracks, int o, const Measurement& m, int step);
  Belief belief_of(const std::vector<Track>& tracks, const std::vector<Obstacle>& truth) const;

  PerceptionParams p_;
  int num_obstacles_;
  double dt_;
  std::uint64_t seed_;
  int memory_steps_;
  std::vector<std::vector<char>> missing_;   // [aux][obstacle] the miss chain's state
  std::vector<std::vector<Track>> tracks_;   // [aux][obstacle], or one team's when shared
  std::vector<Belief> beliefs_;              // [aux], or one when shared
};

/// Fills each aux UAV's believed_clear_occluded_percent and missed_obstacle_steps from its
/// beliefs at every state ([aux][k], as the loop recorded them) against the true trajectory;
/// with no beliefs (perfect sensing) both stay 0, as belief is truth.
void add_perception_metrics(RunMetrics& metrics, const Trajectory& traj, const std::vector<std::vector<Belief>>& beliefs,
                            double range_m, double fov_half_angle_rad);

}  // namespace sightline
