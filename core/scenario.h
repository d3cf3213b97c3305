// The scenario model and its loader (`sightline.scenario/1`, DESIGN.md section 4).
// Every default lives in this header, next to the field it belongs to.
#pragma once

#include <string>
#include <vector>

#include "core/types.h"

namespace sightline {

enum class MainTask { kReachability, kManipulability };

struct TaskSwitch {
  int step = 0;
  MainTask task = MainTask::kReachability;
};

struct MainUavSpec {
  Vec3 start = Vec3::Zero();
  std::vector<Vec3> waypoints;                 ///< visited in order; at least one
  std::vector<TaskSwitch> task_schedule{{}};   ///< sorted by step, first at step 0
  MotionBounds bounds{1.0, 0.6};               ///< "max_accel_mps2", "max_speed_mps"
  double operator_noise_mps2 = 0.05;           ///< std of seeded noise on the main UAV's accel
  double waypoint_tolerance_m = 0.5;           ///< switch to the next waypoint inside this radius
};

struct AuxUavSpec {
  Vec3 start = Vec3::Zero();
};

struct Scenario {
  std::string name;
  std::string description;
  std::string source;           ///< file it was loaded from (for error messages)
  double dt = 0.1;              ///< s, the paper's Ts
  int steps = 400;              ///< control steps; trajectories hold steps + 1 states
  Vec3 world_min = Vec3::Zero();
  Vec3 world_max = Vec3::Constant(22.0);
  double fov_deg = 30.0;        ///< full aperture theta
  double viewpoint_distance_m = 5.0;   ///< alpha
  double safety_margin_m = 0.5;        ///< Task 1 activation sphere: radius + margin
  double los_margin_m = 0.3;           ///< gamma of Theorem 1
  MotionBounds aux_bounds{3.0, 3.0};   ///< "limits": {"max_accel_mps2", "max_speed_mps"}
  MainUavSpec main;
  std::vector<AuxUavSpec> aux;         ///< at least one
  std::vector<Obstacle> obstacles;

  double fov_half_angle_rad() const;
  /// The main UAV's task at step k (from task_schedule).
  MainTask main_task_at(int step) const;
};

/// Largest accepted `steps` (guards against absurd sizes).
inline constexpr int kMaxSteps = 1'000'000;

/// Parses and validates a scenario document. `source` names it in error messages.
/// Throws InputError ("<source>: <json path>: <problem> (got <value>)") on any bad input.
Scenario parse_scenario(const std::string& text, const std::string& source);

/// Loads a built-in scenario by name (see builtin_scenario_names) or a file by path.
Scenario load_scenario(const std::string& name_or_path);

/// Names of the built-in scenarios, in the paper's order.
std::vector<std::string> builtin_scenario_names();

/// The folder holding the built-in scenario files.
std::string builtin_scenario_dir();

const char* to_string(MainTask task);

}  // namespace sightline
