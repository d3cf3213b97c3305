#include "core/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/geometry.h"

namespace sightline {
namespace {

bool all_finite(const std::vector<Vec3>& points) {
  return std::all_of(points.begin(), points.end(), [](const Vec3& p) { return p.allFinite(); });
}

void check_trajectory(const Trajectory& traj, double fov_half_angle_rad,
                      double viewpoint_distance_m, double uav_radius_m) {
  SIGHTLINE_CHECK(!traj.p.empty(), "trajectory: p: needs at least the main UAV (got 0 UAVs)");
  const size_t n = traj.p.front().size();
  SIGHTLINE_CHECK(n > 0, "trajectory: p[0]: needs at least one state (got 0)");
  for (size_t u = 0; u < traj.p.size(); ++u) {
    SIGHTLINE_CHECK(traj.p[u].size() == n, "trajectory: p[", u,
                    "]: number of states differs from p[0] (", n, ") (got ", traj.p[u].size(), ")");
    SIGHTLINE_CHECK(all_finite(traj.p[u]), "trajectory: p[", u,
                    "]: positions must be finite (got a NaN or inf)");
  }
  // Velocities are optional for the metrics; when present they must match the positions.
  if (!traj.v.empty()) {
    SIGHTLINE_CHECK(traj.v.size() == traj.p.size(),
                    "trajectory: v: number of UAVs differs from p (", traj.p.size(), ") (got ",
                    traj.v.size(), ")");
    for (size_t u = 0; u < traj.v.size(); ++u) {
      SIGHTLINE_CHECK(traj.v[u].size() == n, "trajectory: v[", u,
                      "]: number of states differs from p[0] (", n, ") (got ", traj.v[u].size(),
                      ")");
    }
  }
  if (!traj.u.empty()) {
    SIGHTLINE_CHECK(traj.u.size() == traj.p.size(), "trajectory: u: number of UAVs differs from p (", traj.p.size(),
                    ") (got ", traj.u.size(), ")");
    for (size_t i = 0; i < traj.u.size(); ++i)
      SIGHTLINE_CHECK(traj.u[i].size() + 1 == n, "trajectory: u[", i, "]: needs one command per step (", n - 1,
                      ") (got ", traj.u[i].size(), ")");
  }
  SIGHTLINE_CHECK(
      traj.obstacle_centers.size() == traj.obstacle_radius.size(),
      "trajectory: obstacle_centers: number of obstacles differs from obstacle_radius (",
      traj.obstacle_radius.size(), ") (got ", traj.obstacle_centers.size(), ")");
  for (size_t o = 0; o < traj.obstacle_centers.size(); ++o) {
    SIGHTLINE_CHECK(traj.obstacle_centers[o].size() == n, "trajectory: obstacle_centers[", o,
                    "]: number of states differs from p[0] (", n, ") (got ",
                    traj.obstacle_centers[o].size(), ")");
    SIGHTLINE_CHECK(all_finite(traj.obstacle_centers[o]), "trajectory: obstacle_centers[", o,
                    "]: centers must be finite (got a NaN or inf)");
    const double r = traj.obstacle_radius[o];
    SIGHTLINE_CHECK(std::isfinite(r) && r > 0.0, "trajectory: obstacle_radius[", o,
                    "]: must be positive (got ", r, ")");
  }
  for (size_t o = 0; o < traj.shape_spheres.size(); ++o)
    SIGHTLINE_CHECK(traj.shape_spheres[o].shape >= 0 && traj.shape_spheres[o].shape < static_cast<int>(traj.shapes.size()),
                    "trajectory: shape_spheres[", o, "]: names no shape (got ", traj.shape_spheres[o].shape, ")");
  SIGHTLINE_CHECK(fov_half_angle_rad > 0.0 && fov_half_angle_rad < std::acos(-1.0) / 2,
                  "metrics: fov_half_angle_rad: must be in (0, pi/2) (got ", fov_half_angle_rad,
                  ")");
  SIGHTLINE_CHECK(std::isfinite(viewpoint_distance_m) && viewpoint_distance_m >= 0.0,
                  "metrics: viewpoint_distance_m: must be finite and >= 0 (got ",
                  viewpoint_distance_m, ")");
  SIGHTLINE_CHECK(std::isfinite(uav_radius_m) && uav_radius_m >= 0.0,
                  "metrics: uav_radius_m: must be finite and >= 0 (got ", uav_radius_m, ")");
}

double percent(const std::vector<bool>& flags) {
  if (flags.empty()) return 0.0;
  const auto count = std::count(flags.begin(), flags.end(), true);
  return 100.0 * static_cast<double>(count) / static_cast<double>(flags.size());
}

// The shapes in the cone of state k: occlusion and volume against the true shapes, and whether
// each shape's covering spheres would have judged its occlusion the same.
void add_shapes_in_view(const Trajectory& traj, int k, const FovCone& cone, bool volumes, AuxMetrics& m) {
  if (traj.shapes.empty()) return;
  const double t = k * traj.dt;
  std::vector<char> sphere_set_meets(traj.shapes.size(), 0);
  for (const Obstacle& o : traj.shape_spheres)
    if (!sphere_set_meets[o.shape] && cone_intersects_sphere(cone, o.center_at(t), o.radius)) sphere_set_meets[o.shape] = 1;
  bool disagree = false;
  for (std::size_t j = 0; j < traj.shapes.size(); ++j) {
    const Shape shape = traj.shapes[j].at(t);
    const bool meets = cone_intersects_shape(cone, shape);
    disagree |= meets != static_cast<bool>(sphere_set_meets[j]);
    if (!meets) continue;
    m.occluded[k] = true;
    if (!volumes) continue;
    const BoundedVolume v = intersection_volume(cone, shape, kShapeVolumeRelTol);
    m.intersection_volume_m3[k] += v.volume_m3;
    m.intersection_volume_error_m3[k] += v.error_bound_m3;
  }
  if (disagree) m.sphere_set_disagreements.push_back(k);
}

}  // namespace

RunMetrics compute_metrics(const Trajectory& traj, double fov_half_angle_rad,
                           double viewpoint_distance_m, double uav_radius_m, bool shape_volumes) {
  check_trajectory(traj, fov_half_angle_rad, viewpoint_distance_m, uav_radius_m);
  const int n_states = traj.num_states();
  const int n_uavs = static_cast<int>(traj.p.size());
  const int n_obstacles = static_cast<int>(traj.obstacle_radius.size());
  const std::vector<Vec3>& main = traj.p.front();

  RunMetrics out;
  out.occluded.assign(n_states, false);
  out.aux.resize(traj.num_aux());
  for (int a = 0; a < traj.num_aux(); ++a) {
    const std::vector<Vec3>& pos = traj.p[a + 1];
    AuxMetrics& m = out.aux[a];
    m.occluded.assign(n_states, false);
    m.intersection_volume_m3.assign(n_states, 0.0);
    if (!traj.shapes.empty() && shape_volumes) m.intersection_volume_error_m3.assign(n_states, 0.0);
    double error_sum = 0.0;
    for (int k = 0; k < n_states; ++k) {
      const double dist = (main[k] - pos[k]).norm();
      const double error = std::abs(dist - viewpoint_distance_m);
      m.distance_error_max_m = std::max(m.distance_error_max_m, error);
      error_sum += error;
      if (dist == 0.0) {
        // Degenerate cone (aux on the main UAV): the view is hidden only if that point is
        // inside an obstacle; it has no volume.
        for (int o = 0; o < n_obstacles; ++o) {
          if ((traj.obstacle_centers[o][k] - pos[k]).norm() <= traj.obstacle_radius[o])
            m.occluded[k] = true;
        }
        for (const Shape& shape : traj.shapes)
          if (signed_distance_to_shape(shape.at(k * traj.dt), pos[k]) <= 0) m.occluded[k] = true;
        if (m.occluded[k]) out.occluded[k] = true;
        continue;
      }
      const FovCone cone = make_fov_cone(pos[k], main[k], fov_half_angle_rad);
      for (int o = 0; o < n_obstacles; ++o) {
        const Vec3& c = traj.obstacle_centers[o][k];
        const double r = traj.obstacle_radius[o];
        if (!cone_intersects_sphere(cone, c, r)) continue;
        m.occluded[k] = true;
        m.intersection_volume_m3[k] += intersection_volume(cone, c, r);
      }
      add_shapes_in_view(traj, k, cone, shape_volumes, m);
      if (m.occluded[k]) out.occluded[k] = true;
    }
    m.distance_error_mean_m = error_sum / n_states;
    m.occluded_percent = percent(m.occluded);
  }
  out.occluded_percent = percent(out.occluded);

  out.path_length_m.assign(n_uavs, 0.0);
  for (int u = 0; u < n_uavs; ++u) {
    for (int k = 0; k + 1 < n_states; ++k)
      out.path_length_m[u] += (traj.p[u][k + 1] - traj.p[u][k]).norm();
  }

  out.jerk_squared_mean_m2_per_s6.assign(n_uavs, 0.0);
  out.control_change_mean_mps2.assign(n_uavs, 0.0);
  for (int u = 0; u < static_cast<int>(traj.u.size()); ++u) {
    const std::vector<Vec3>& cmd = traj.u[u];
    if (cmd.size() < 2) continue;
    double jerk = 0, change = 0;
    for (size_t k = 0; k + 1 < cmd.size(); ++k) {
      const Vec3 d = cmd[k + 1] - cmd[k];
      jerk += (d / traj.dt).squaredNorm();
      change += d.norm();
    }
    out.jerk_squared_mean_m2_per_s6[u] = jerk / static_cast<double>(cmd.size() - 1);
    out.control_change_mean_mps2[u] = change / static_cast<double>(cmd.size() - 1);
  }

  // Clearances: UAV to a body's surface minus the UAV's radius, and UAV to UAV minus both radii.
  out.min_clearance_m.assign(n_uavs, std::numeric_limits<double>::infinity());
  for (int k = 0; k < n_states; ++k) {
    bool collision = false;
    for (int u = 0; u < n_uavs; ++u) {
      const Vec3& p = traj.p[u][k];
      double clearance = std::numeric_limits<double>::infinity();
      // One rule for every body: its surface against the UAV's radius.
      for (int o = 0; o < n_obstacles; ++o) {
        clearance = std::min(clearance, (p - traj.obstacle_centers[o][k]).norm() - traj.obstacle_radius[o] - uav_radius_m);
      }
      for (const Shape& shape : traj.shapes)
        clearance = std::min(clearance, signed_distance_to_shape(shape.at(k * traj.dt), p) - uav_radius_m);
      for (int w = 0; w < n_uavs; ++w) {
        if (w != u) clearance = std::min(clearance, (p - traj.p[w][k]).norm() - 2.0 * uav_radius_m);
      }
      out.min_clearance_m[u] = std::min(out.min_clearance_m[u], clearance);
      if (clearance < 0.0) collision = true;
    }
    if (collision) ++out.collisions;
  }
  return out;
}

int steps_outside_box(const Trajectory& traj, const Vec3& lo, const Vec3& hi, double uav_radius_m) {
  int outside = 0;
  for (int k = 0; k < traj.num_states(); ++k) {
    bool out = false;
    for (const auto& p : traj.p)
      for (int i = 0; i < 3; ++i) out |= p[k][i] < lo[i] + uav_radius_m || p[k][i] > hi[i] - uav_radius_m;
    outside += out;
  }
  return outside;
}

}  // namespace sightline
