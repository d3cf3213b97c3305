// Metrics of a closed-loop run from its recorded trajectory (docs/model.md, "Metrics"), computed
// with exact geometry, never by sampling.
#pragma once

#include <string>
#include <vector>

#include "core/shapes.h"
#include "core/types.h"

namespace sightline {

/// What a run recorded: states for k = 0..steps of every UAV (index 0 is the main UAV, then the
/// aux UAVs in order) and every obstacle center per step.
struct Trajectory {
  double dt = 0.1;
  std::vector<std::vector<Vec3>> p;                 ///< [uav][k]
  std::vector<std::vector<Vec3>> v;                 ///< [uav][k]
  std::vector<std::vector<Vec3>> obstacle_centers;  ///< [obstacle][k]
  std::vector<double> obstacle_radius;              ///< [obstacle]
  /// [uav][k] the acceleration the UAV's controller commanded at control step k (steps entries;
  /// the main UAV's before its operator's noise). Optional: empty, the smoothness metrics are 0.
  std::vector<std::vector<Vec3>> u;
  /// Obstacles of other shapes at t = 0, moving rigidly at their velocity (core/shapes.h), and
  /// their covering spheres at t = 0 (Obstacle::shape names the shape). Optional.
  std::vector<Shape> shapes;
  std::vector<Obstacle> shape_spheres;

  int num_states() const { return p.empty() ? 0 : static_cast<int>(p.front().size()); }
  int num_aux() const { return p.empty() ? 0 : static_cast<int>(p.size()) - 1; }
};

struct AuxMetrics {
  std::vector<bool> occluded;                   ///< [k] this UAV's FoV cone meets an obstacle
  std::vector<double> intersection_volume_m3;   ///< [k] sum over obstacles of vol(cone /\ obstacle)
  /// With shapes: [k] the bound on the error of the shapes' part of intersection_volume_m3 (the
  /// spheres' part is exact), and the states at which the cone meeting a shape's covering spheres
  /// and the cone meeting the shape itself disagree (for any shape). Empty without shapes.
  std::vector<double> intersection_volume_error_m3;
  std::vector<int> sphere_set_disagreements;
  double occluded_percent = 0;
  double distance_error_max_m = 0;              ///< max_k | ||p_aux - p_main|| - alpha |
  double distance_error_mean_m = 0;
  /// Sensed obstacles (core/perception.h): % of states (of steps + 1) at which the UAV believed
  /// its view clear while it was occluded, and pairs of state and in-range obstacle absent from
  /// its belief. Both 0 with perfect sensing.
  double believed_clear_occluded_percent = 0;
  int missed_obstacle_steps = 0;
};

struct RunMetrics {
  std::vector<bool> occluded;            ///< [k] some aux UAV is occluded
  double occluded_percent = 0;           ///< of the steps+1 states
  std::vector<double> path_length_m;     ///< [uav] sum ||p(k+1) - p(k)||
  std::vector<double> min_clearance_m;   ///< [uav] min over k of the clearance to every body and UAV (below)
  /// [uav] smoothness of the commanded acceleration u_k: the mean over k of ||(u_k+1 - u_k)/dt||^2
  /// (squared jerk, m^2/s^6) and of ||u_k+1 - u_k|| (m/s^2); 0 with fewer than two commands.
  std::vector<double> jerk_squared_mean_m2_per_s6;
  std::vector<double> control_change_mean_mps2;
  std::vector<AuxMetrics> aux;           ///< [aux]
  int collisions = 0;                    ///< steps with a negative clearance for any UAV
  int steps_outside_world = 0;           ///< states with some UAV outside the world box (see below)
};

/// States k at which some UAV's position lies outside [lo + r, hi - r] on some axis: the world
/// box shrunk by the UAV radius r (walls and floor).
int steps_outside_box(const Trajectory& traj, const Vec3& lo, const Vec3& hi, double uav_radius_m);

/// Computes every metric. A UAV is a ball of radius `uav_radius_m` (0: points), and every body
/// is judged by one rule: the clearance to an obstacle is the distance from the UAV's center to
/// the body's surface minus uav_radius_m, ||p - c|| - r - uav_radius_m for a sphere and the
/// signed distance minus uav_radius_m for a shape (its true geometry); UAV-UAV clearance is
/// ||p_i - p_j|| - 2 uav_radius_m. min_clearance_m is +infinity for a UAV with nothing to clear
/// (no obstacles, no other UAV). Occlusion uses the
/// exact cone-sphere test and the exact cone-shape test (cone_intersects_shape; never the covering
/// spheres); a zero-length cone (aux on the main UAV) is occluded iff that point lies in an
/// obstacle or a shape.
/// Throws InputError on inconsistent input: state counts that differ between UAVs, velocities
/// or obstacles, obstacle radii that do not match the centers, non-finite positions, a
/// non-positive radius, a half-angle outside (0, pi/2), a negative distance or UAV radius.
/// `shape_volumes` false leaves the shapes out of intersection_volume_m3 (and its error bound
/// empty): their cubature is the costliest metric, and a sweep records no per-step series.
RunMetrics compute_metrics(const Trajectory& traj, double fov_half_angle_rad,
                           double viewpoint_distance_m, double uav_radius_m = 0.0, bool shape_volumes = true);

/// The error the shapes' intersection volumes are refined to: this fraction of the smaller of the
/// cone's and the shape's volumes (core/shapes.h intersection_volume).
inline constexpr double kShapeVolumeRelTol = 0.03;

}  // namespace sightline
