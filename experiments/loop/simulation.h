// The closed loop (docs/model.md, "Closed loop"): every step, the main UAV follows its waypoints
// (Task 1 against obstacles and walls, Task 4 toward the waypoint, seeded operator noise; it does
// not yield to the aux UAVs), every aux UAV runs THC toward its best viewpoint, obstacles move,
// and the state is recorded for the exact metrics. What runs is the variant's VariantSpec.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/metrics.h"
#include "core/perception.h"
#include "core/scenario.h"
#include "experiments/loop/variant.h"
#include "pic/config.h"
#include "thc/controller.h"
#include "thc/pid.h"
#include "thc/viewpoints.h"

namespace sightline {

class DiagnosticsCollector;  // experiments/loop/diagnostics.h
class Progress;              // experiments/sweep/progress.h

/// The simulated airframe, every UAV's (the main one included): what an experiment varies
/// beside the controller.
struct PlantParams {
  double drag_per_m = 0.0;  ///< quadratic drag c: v' = u - c |v| v (core/dynamics.h); 0 is the paper's
};

/// A run's configuration, everything but the scenario: the controllers (samplers, THC, PID,
/// viewpoints), the plant's airframe and what the aux UAVs sense (a `sightline.controller/1`
/// document, experiments/config/controller_config.h). Defaults are the configuration every table
/// is produced with; the same for every scenario.
struct RunConfig {
  pic::PicConfig pic = default_pic_config();  ///< every UAV's sampler
  /// The model every UAV's sampler plans with (weights: the aux UAVs'; max_speed is the plant's,
  /// set per UAV from the scenario).
  pic::UavModelParams uav_model = default_uav_model();
  /// The main UAV's cost weights: it follows still waypoints at the operator's pace, so its
  /// speed is not penalized beyond the benchmark's 0.1 |v|^2.
  pic::CostWeights main_weights{};
  PlantParams plant;
  thc::ThcParams thc;
  thc::PidGains pid = default_pid_gains();
  thc::ViewpointParams viewpoints;
  /// What the aux UAVs' controllers know of the obstacles (the main UAV's knows them exactly).
  PerceptionParams perception;
  double uav_radius_m = 0.25;  ///< UAVs collide when closer than twice this; walls are this far out
  /// Where each key read from a file or flag was set, by its path ("/perception/miss_burst_s" ->
  /// "study.json: /variants/2/config/perception/miss_burst_s"): for messages only, never written.
  std::map<std::string, std::string> key_sources;

  /// `path` with where it was set, for a message: key_sources' entry, else "configuration: PATH".
  std::string where(const std::string& path) const;

  static pic::PicConfig default_pic_config();
  static pic::UavModelParams default_uav_model();
  static thc::PidGains default_pid_gains();
};

/// Per control step timings and sampler diagnostics (not part of the trajectory: they vary).
struct RunTimings {
  double control_step_ms_mean = 0;
  double control_step_ms_max = 0;
  double wall_s = 0;
};

/// What the aux UAVs' samplers did, over every step and aux UAV (empty for the pid variant).
/// With the adaptive temperature the ESS is what the adaptation holds, so the temperature's
/// distribution is what tells; with a fixed one the ESS does.
struct SamplerSummary {
  int iterations = 0;
  bool adaptive_temperature = false;
  double temperature_mean = 0;
  double temperature_p05 = 0;  ///< 5th percentile (linear interpolation between order statistics)
  double temperature_p95 = 0;
  double ess_mean = 0;         ///< mean effective sample size
};

struct RunResult {
  RunConfig config;  ///< what the run used: the configuration after the variant's override
  /// A random family's run: the draws rejected before its instance (core/randomize.h).
  std::optional<int> instance_redraws;
  Trajectory trajectory;
  RunMetrics metrics;
  RunTimings timings;
  SamplerSummary sampler;
  /// Each aux UAV's belief at every state ([aux][k]); empty with perfect sensing (belief = truth).
  std::vector<std::vector<Belief>> beliefs;
};

/// Throws InputError naming the key when `config` cannot fly `scenario`: a start closer than
/// uav_radius_m to a body (check_starts_clear; a random family's instances are checked as they
/// are drawn), a miss burst the scenario's step cannot realise (PerceptionParams::check_step;
/// the message names the file and JSON path that set it), or a drag (the plant's,
/// `plant/drag_per_m`, or the samplers', `sampler/drag_per_m`) that is negative, not finite, or
/// so large that c v_max dt >= 1 for a UAV's speed limit v_max (explicit Euler would reverse
/// the velocity within a step). The sweep and the run check it before writing anything.
void check_flyable(const RunConfig& config, const Scenario& scenario);

/// Runs one closed-loop simulation. Bitwise reproducible: a pure function of
/// (scenario, variant, seed, config); `threads` changes only the speed. A random family flies
/// its instance for `seed` (draw_instance), the same for every variant.
/// `diagnostics`, when given, receives every step's sampler and THC state (off by default);
/// `progress`, when given, counts the control steps. `shape_volumes` false skips the shapes'
/// per-step intersection volumes (compute_metrics), which only a written trajectory holds.
RunResult simulate(const Scenario& scenario, const VariantSpec& variant, std::uint64_t seed, int threads,
                   const RunConfig& config = {}, DiagnosticsCollector* diagnostics = nullptr,
                   Progress* progress = nullptr, bool shape_volumes = true);

class ClosedLoop;

/// The run `loop` has flown so far: the configuration it runs, its trajectory, its metrics
/// (against the true obstacles, judged by that configuration), sampler summary, beliefs and
/// instance redraws. Timings are the caller's to fill.
RunResult run_so_far(const ClosedLoop& loop, const Scenario& scenario, bool shape_volumes = true);

/// One simulated control step for all UAVs, exposed for the benchmark: a loop object that can
/// be stepped.
class ClosedLoop {
 public:
  ClosedLoop(const Scenario& scenario, const VariantSpec& variant, std::uint64_t seed, int threads,
             const RunConfig& config);
  ~ClosedLoop();
  ClosedLoop(const ClosedLoop&) = delete;
  ClosedLoop& operator=(const ClosedLoop&) = delete;

  /// Advances every UAV and obstacle by one step; records the new state.
  void step();
  int current_step() const;
  const Trajectory& trajectory() const;
  SamplerSummary sampler_summary() const;
  /// The configuration this loop runs: the given one after the variant's override.
  const RunConfig& config() const;
  /// The scenario flown: a random family's instance for the seed, else the scenario given.
  const Scenario& instance() const;
  /// Draws rejected before the instance (empty for a fixed scenario).
  std::optional<int> instance_redraws() const;
  /// Each aux UAV's belief at every state so far ([aux][k]); empty with perfect sensing.
  const std::vector<std::vector<Belief>>& beliefs() const;
  /// Sends every later step's diagnostics to `sink` (nullptr: off, the default).
  void set_diagnostics(DiagnosticsCollector* sink);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sightline
