#include "core/perception.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/geometry.h"
#include "core/philox_normals.h"

namespace sightline {
namespace {

constexpr std::uint64_t kSensingDomain = 0x7065726365697665ull;  // "perceive"

// The miss chain's transition probabilities per step: leaving a miss, entering one.
struct MissChain {
  double leave = 0, enter = 0;
};
MissChain miss_chain(const PerceptionParams& p, double dt_s) {
  const double q = p.detection_probability;
  MissChain c;
  c.leave = p.miss_burst_s > 0 ? dt_s / p.miss_burst_s : 0;
  c.enter = q > 0 ? c.leave * (1 - q) / q : 0;
  return c;
}

// The distance from a UAV at `p` to the obstacle's surface (negative inside).
double surface_distance(const Vec3& p, const Vec3& center, double radius) { return (p - center).norm() - radius; }

}  // namespace

bool PerceptionParams::perfect() const {
  return std::isinf(range_m) && detection_probability == 1.0 && position_sd_m == 0.0 &&
         position_sd_per_m == 0.0 && radius_sd_m == 0.0;
}

void PerceptionParams::check_step(double dt_s, const std::string& scenario, const std::string& key) const {
  if (miss_burst_s == 0.0 || detection_probability == 0.0 || detection_probability == 1.0) return;
  // miss_chain's two transition probabilities, dt / burst and (dt / burst) (1 - p) / p, must be
  // probabilities.
  const double p = detection_probability;
  const double least = dt_s * std::max(1.0, (1.0 - p) / p);
  SIGHTLINE_CHECK(miss_burst_s >= least, key, ": must be 0 or at least ", sightline::shortest(least),
                  " s with detection_probability ", sightline::shortest(p), " and the ", sightline::shortest(dt_s),
                  " s step of ", scenario, " (got ", sightline::shortest(miss_burst_s), ")");
}

SensingDraw sensing_draw(std::uint64_t seed, int aux, int step, int obstacle) {
  const std::array<std::uint64_t, 4> ctr = {static_cast<std::uint64_t>(step), static_cast<std::uint64_t>(aux),
                                            static_cast<std::uint64_t>(obstacle), 0};
  const std::array<double, 4> n = philox_normals(philox_block(seed, kSensingDomain, ctr));
  const std::array<std::uint64_t, 4> second = philox_block(seed, kSensingDomain, {ctr[0], ctr[1], ctr[2], 1});
  SensingDraw d;
  d.position = {n[0], n[1], n[2]};
  d.radius = n[3];
  d.uniform = 1.0 - philox_uniform(second[0]);  // [0, 1)
  return d;
}

Perception::Perception(const PerceptionParams& params, int num_aux, int num_obstacles, double dt_s,
                       std::uint64_t seed)
    : p_(params),
      num_obstacles_(num_obstacles),
      dt_(dt_s),
      seed_(seed),
      // Whole steps, so that 0.3 s at 0.1 s is three steps, not two and a rounding error.
      memory_steps_(static_cast<int>(std::min(std::floor(params.track_memory_s / dt_s + 1e-9), 1e9))),
      missing_(num_aux, std::vector<char>(num_obstacles, 0)),
      tracks_(params.shared ? 1 : num_aux, std::vector<Track>(num_obstacles)),
      beliefs_(params.shared ? 1 : num_aux) {}

const Belief& Perception::belief(int aux) const { return beliefs_[p_.shared ? 0 : aux]; }

void Perception::update(std::vector<Track>& tracks, int o, const Measurement& m, int step) {
  Track& t = tracks[o];
  if (t.live) {
    // Constant velocity with white acceleration of variance q, held over each step.
    const double dt = dt_, q = p_.accel_sd_mps2 * p_.accel_sd_mps2;
    t.x += t.v * dt;
    t.ppp += 2 * dt * t.ppv + dt * dt * t.pvv + q * dt * dt * dt * dt / 4;
    t.ppv += dt * t.pvv + q * dt * dt * dt / 2;
    t.pvv += q * dt * dt;
  }
  if (!m.detected) {
    if (t.live && step - t.last_seen > memory_steps_) t.live = false;
    return;
  }
  if (!t.live) {
    t = Track{};
    t.live = true;
    t.x = m.z;
    t.ppp = m.variance;
    t.pvv = kNewTrackSpeedSd * kNewTrackSpeedSd;
  } else {
    const double s = t.ppp + m.variance;
    if (s == 0) t.x = m.z;  // no noise and no process noise: the detection is the centre
    if (s > 0) {
      const double kp = t.ppp / s, kv = t.ppv / s;
      const Vec3 innovation = m.z - t.x;
      t.x += kp * innovation;
      t.v += kv * innovation;
      t.pvv -= kv * t.ppv;
      t.ppv *= 1 - kp;
      t.ppp *= 1 - kp;
    }
  }
  t.radius_sum += m.radius_sum;
  t.radius_count += m.radius_count;
  t.last_seen = step;
}

Belief Perception::belief_of(const std::vector<Track>& tracks, const std::vector<Obstacle>& truth) const {
  Belief b;
  for (int o = 0; o < num_obstacles_; ++o) {
    const Track& t = tracks[o];
    if (!t.live) continue;
    const double position_sd = std::sqrt(std::max(t.ppp, 0.0));
    const double radius_sd = p_.radius_sd_m / std::sqrt(static_cast<double>(t.radius_count));
    Obstacle ob;
    ob.center = t.x;
    ob.velocity = t.v;
    ob.shape = truth[o].shape;
    ob.radius = std::max(t.radius_sum / t.radius_count, kMinBelievedRadius) +
                p_.inflation_sd * (position_sd + radius_sd);
    b.obstacles.push_back(ob);
    b.ids.push_back(o);
    b.position_sd_m.push_back(position_sd);
    b.radius_sd_m.push_back(radius_sd);
  }
  return b;
}

void Perception::sense(int step, const std::vector<Vec3>& aux_positions, const std::vector<Obstacle>& truth) {
  const int num_aux = static_cast<int>(aux_positions.size());
  const double p = p_.detection_probability;
  const MissChain chain = miss_chain(p_, dt_);  // check_step keeps both in [0, 1]
  std::vector<Measurement> team(p_.shared ? num_obstacles_ : 0);
  for (int a = 0; a < num_aux; ++a) {
    for (int o = 0; o < num_obstacles_; ++o) {
      const SensingDraw draw = sensing_draw(seed_, a, step, o);
      char& miss = missing_[a][o];
      // Independent misses; a chain's stationary law at the first state; certain ones.
      if (p_.miss_burst_s == 0 || step == 0 || p == 0 || p == 1) miss = draw.uniform >= p;
      else miss = miss ? draw.uniform >= chain.leave : draw.uniform < chain.enter;
      const Obstacle& ob = truth[o];
      const double distance = surface_distance(aux_positions[a], ob.center, ob.radius);
      Measurement m;
      m.detected = distance <= p_.range_m && !miss;
      if (m.detected) {
        const double sd = p_.position_sd_m + p_.position_sd_per_m * std::max(distance, 0.0);
        m.z = ob.center + sd * draw.position;
        m.variance = sd * sd;
        m.radius_sum = ob.radius + p_.radius_sd_m * draw.radius;
        m.radius_count = 1;
      }
      if (!p_.shared) {
        update(tracks_[a], o, m, step);
      } else if (m.detected) {
        // The team map fuses the step's detections by inverse-variance weighting; an exact one
        // (variance 0) is the truth and wins.
        Measurement& f = team[o];
        if (!f.detected || (m.variance == 0 && f.variance != 0)) {
          f.z = m.z;
          f.variance = m.variance;
        } else if (f.variance != 0) {
          const double w = 1 / f.variance + 1 / m.variance;
          f.z = (f.z / f.variance + m.z / m.variance) / w;
          f.variance = 1 / w;
        }
        f.detected = true;
        f.radius_sum += m.radius_sum;
        f.radius_count += 1;
      }
    }
  }
  if (p_.shared)
    for (int o = 0; o < num_obstacles_; ++o) update(tracks_[0], o, team[o], step);
  for (std::size_t t = 0; t < tracks_.size(); ++t) beliefs_[t] = belief_of(tracks_[t], truth);
}

void add_perception_metrics(RunMetrics& metrics, const Trajectory& traj, const std::vector<std::vector<Belief>>& beliefs,
                            double range_m, double fov_half_angle_rad) {
  for (std::size_t a = 0; a < beliefs.size(); ++a) {
    AuxMetrics& m = metrics.aux[a];
    int believed_clear_occluded = 0;
    m.missed_obstacle_steps = 0;
    for (int k = 0; k < traj.num_states(); ++k) {
      const Belief& b = beliefs[a][k];
      const Vec3& p = traj.p[a + 1][k];
      if (m.occluded[k] && !view_occluded(p, traj.p[0][k], fov_half_angle_rad, b.obstacles)) ++believed_clear_occluded;
      const std::size_t listed = traj.obstacle_radius.size();
      for (std::size_t o = 0; o < listed + traj.shape_spheres.size(); ++o) {
        // The sensed spheres are the listed ones, then the shapes' covering spheres (ids in that order).
        const bool in_range = o < listed ? surface_distance(p, traj.obstacle_centers[o][k], traj.obstacle_radius[o]) <= range_m
                                         : surface_distance(p, traj.shape_spheres[o - listed].center_at(k * traj.dt),
                                                            traj.shape_spheres[o - listed].radius) <= range_m;
        if (in_range && !std::binary_search(b.ids.begin(), b.ids.end(), static_cast<int>(o))) ++m.missed_obstacle_steps;
      }
    }
    m.believed_clear_occluded_percent = 100.0 * believed_clear_occluded / traj.num_states();
  }
}

}  // namespace sightline
