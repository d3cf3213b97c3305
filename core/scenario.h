// The scenario model and its loader (`sightline.scenario/1`, docs/usage.md, "Files").
// Every default lives in this header, next to the field it belongs to. JSON names are given in
// quotes where they differ from the C++ names. Keys not listed here are rejected.
//
// Document layout (required keys marked *):
//   schema* "sightline.scenario/1", name* (1-64 of [A-Za-z0-9_.-]), description, extends (a paper
//   scenario's name: its document, merge-patched by this one, RFC 7386), dt, steps,
//   world {min, max}, camera {fov_deg}, viewpoint_distance_m, safety_margin_m, los_margin_m,
//   limits {max_accel_mps2, max_speed_mps} (aux UAVs),
//   main* {start*, waypoints*, task_schedule [{step*, task*}], max_accel_mps2, max_speed_mps,
//          operator_noise_mps2, waypoint_tolerance_m},
//   aux* [{start*}, ...], obstacles [{center*, radius*, velocity}, ...],
//   shapes [{type* "capsule", a*, b*, radius_m*, velocity} | {type* "box", center*, half_extents_m*,
//           yaw_deg, velocity} | {type* "tree", trunk* {a*, b*, radius_m*}, canopy* {center*,
//           semi_axes_m*}, velocity}, ...] (core/shapes.h), sphere_tolerance_m,
//   randomize {...} (a random family: core/randomize.h).
// Validation: every number finite and within +-kMaxScenarioMagnitude (an obstacle's or shape's
// position too, at every time of the run); dt, steps, radius, limits, distances and margins > 0
// (operator_noise_mps2 >= 0); vectors of exactly 3 numbers; fov_deg in (0, 180); world min < max
// per axis; task_schedule starts at step 0, strictly increasing, every step <= steps; starts and
// waypoints inside the world (bounds inclusive); no start strictly inside an obstacle or a shape
// at t = 0 (closer than the UAV radius: check_starts_clear, with the run's configuration); a capsule's a != b; UAV starts pairwise distinct; sizes within the caps below.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "core/shapes.h"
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

struct ScenarioFamily;  // core/randomize.h

/// Values for a family's declared parameters, in the order given.
using ScenarioParams = std::vector<std::pair<std::string, double>>;

struct Scenario {
  std::string name;             ///< with a family's parameters set: "forest[density=0.004]"
  std::string description;
  std::string source;           ///< the file it was loaded from, as given (messages cut it)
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
  std::vector<Shape> shapes;           ///< obstacles of other shapes, at t = 0
  double sphere_tolerance_m = 0.3;     ///< how far a shape's covering spheres may reach beyond it
  /// Every shape's covering spheres in the shapes' order (Obstacle::shape names the shape), made
  /// when the scenario is read or an instance drawn (cover_shapes).
  std::vector<Obstacle> shape_spheres;
  /// Set for a random family: a run draws its instance from it by seed (draw_instance).
  std::shared_ptr<const ScenarioFamily> family;

  /// theta / 2 in radians.
  double fov_half_angle_rad() const;
  /// The main UAV's task at step k (from task_schedule).
  MainTask main_task_at(int step) const;
  /// The spheres the controllers see: the listed obstacles, then shape_spheres.
  std::vector<Obstacle> all_spheres() const;
};

/// Largest magnitude of any number in a scenario file, and of any coordinate an obstacle or a
/// shape reaches over the run (m): moving obstacles may leave the world box, but not go this far,
/// so every value derived from them (rotations, covering spheres, positions) stays finite.
inline constexpr double kMaxScenarioMagnitude = 1e6;
/// Largest accepted `steps` (guards against absurd sizes).
inline constexpr int kMaxSteps = 1'000'000;
/// Caps on list sizes, so a bad file cannot ask for absurd memory or time.
inline constexpr int kMaxAuxUavs = 64;
inline constexpr int kMaxObstacles = 1024;
inline constexpr int kMaxWaypoints = 10'000;
inline constexpr int kMaxShapes = 1024;
/// Cap on a scene's spheres: the listed obstacles and every shape's covering set.
inline constexpr long long kMaxSceneSpheres = 4096;
/// Cap on a shape's extent (the diameter of a ball holding it) in sphere tolerances: a guard
/// against absurd sizes, whose covering sets would be far past the sphere cap.
inline constexpr double kMaxShapeExtentTolerances = 2000;
/// Cap on (steps + 1) * (1 + aux UAVs + obstacles): the states a recorded run holds.
inline constexpr long long kMaxRecordedStates = 50'000'000;
/// Largest scenario file read (bytes) and deepest JSON nesting accepted.
inline constexpr long long kMaxScenarioFileBytes = 16LL << 20;
inline constexpr int kMaxJsonDepth = 32;
/// The only schema this loader reads.
inline constexpr const char* kScenarioSchema = "sightline.scenario/1";

/// Parses and validates a scenario document. `source` names it in error messages; `params`
/// set a family's declared parameters (an InputError for a scenario without them).
/// Throws InputError ("<source>: <json path>: <problem> (got <value>)") on any bad input.
Scenario parse_scenario(const std::string& text, const std::string& source, const ScenarioParams& params = {});

/// Loads a built-in scenario by name (see builtin_scenario_names) or a file by path, either
/// optionally followed by a family's parameters: "forest[density=0.004,...]".
/// A missing or unreadable file throws InputError "<path>: cannot read file"; when the argument
/// is not a file either, the message lists the built-in names.
Scenario load_scenario(const std::string& name_or_path);

/// Splits "NAME[k=v,...]" into NAME and its parameters (none without brackets). A malformed
/// list, a non-numeric or non-finite value or a repeated key is an InputError naming `flag`.
std::pair<std::string, ScenarioParams> split_scenario_params(const std::string& arg, const std::string& flag);

/// "NAME[k=v,...]" (NAME alone without parameters): the name a run with these parameters has.
std::string scenario_with_params(const std::string& name, const ScenarioParams& params);

/// The scenario as a sightline.scenario/1 document (a family's `randomize` block included);
/// parse_scenario reads it back to the same scenario, every number bitwise (core/scenario_json.cc).
nlohmann::json scenario_json(const Scenario& s);

/// A shape as its sightline.scenario/1 object (velocity included).
nlohmann::json shape_json(const Shape& shape);

/// The first obstacle or shape some coordinate of which lies beyond +-kMaxScenarioMagnitude at
/// t = 0 or at the run's end (its JSON path and the problem), or nothing.
std::optional<std::pair<std::string, std::string>> beyond_reach(const Scenario& s);

/// Refuses a start whose UAV, a ball of radius uav_radius_m, would reach into an obstacle or a
/// shape at t = 0 (a surface closer than the radius: the metrics' collision rule), with an
/// InputError "<source>: /aux/<i>/start: within uav_radius_m ... of <body> ...". A random family
/// is not checked here: each instance is, once drawn. The UAV radius is the run configuration's,
/// so this runs wherever a configuration meets a scenario (run, sweep, tune, validate --config).
void check_starts_clear(const Scenario& s, double uav_radius_m);

/// covering_sphere_count after the extent guard (kMaxShapeExtentTolerances): an InputError
/// "<where>: <extent> m across, ..." for a shape too large for its tolerance.
long long checked_sphere_count(const Shape& shape, double tolerance_m, const std::string& where);

/// Makes s.shape_spheres from s.shapes at s.sphere_tolerance_m. Throws InputError naming
/// `source`'s /shapes/<k> when the scene's spheres would exceed kMaxSceneSpheres.
void cover_shapes(Scenario& s, const std::string& source);

/// Names of the built-in scenarios, every file of builtin_scenario_dir(): the paper's five,
/// then the others (the random families) by name.
std::vector<std::string> builtin_scenario_names();
/// The paper's five fixed scenarios, in its order: the default sweep.
std::vector<std::string> paper_scenario_names();

/// The folder holding the built-in scenario files: $SIGHTLINE_SCENARIO_DIR when set and
/// non-empty, else the nearest share/sightline/scenarios above the executable or shared object
/// holding this code (an installed prefix, or the build tree), else the configured install
/// prefix's (core/data_dir.cc).
std::string builtin_scenario_dir();

/// "reachability" or "manipulability" (the JSON names).
const char* to_string(MainTask task);

}  // namespace sightline
