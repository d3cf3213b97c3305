#include "experiments/simulation.h"

#include <Random123/philox.h>

#include <chrono>
#include <cmath>
#include <memory>

#include "core/error.h"
#include "experiments/diagnostics.h"
#include "pic/sampler.h"

namespace sightline {
namespace {

constexpr double kWorldMargin_m = 0.5;

// Seeded operator noise on the main UAV: three standard normals per step from Philox keyed by
// (seed, stream) with the step in the counter, so runs differ by seed and replay exactly.
Vec3 operator_noise(std::uint64_t seed, std::uint64_t step) {
  using Philox = r123::Philox4x64;
  const Philox::key_type key = {{seed, 0x6f70657261746f72ull /* "operator" */}};
  const Philox::ctr_type ctr = {{step, 0, 0, 0}};
  const Philox::ctr_type r = Philox()(ctr, key);
  auto uniform = [](std::uint64_t x) {  // (0, 1], never 0 so log is finite
    return (static_cast<double>(x >> 11) + 1.0) * 0x1.0p-53;
  };
  const double r0 = std::sqrt(-2.0 * std::log(uniform(r[0])));
  const double r1 = std::sqrt(-2.0 * std::log(uniform(r[2])));
  const double two_pi = 6.283185307179586;
  return {r0 * std::cos(two_pi * uniform(r[1])), r0 * std::sin(two_pi * uniform(r[1])),
          r1 * std::cos(two_pi * uniform(r[3]))};
}

}  // namespace

pic::PicConfig ControllerConfig::default_pic_config() {
  pic::PicConfig c;
  c.samples = 1024;
  c.horizon = 30;
  c.dt = 0.1;
  c.lambda = 1.0;
  c.sigma = Vec3::Constant(1.0);
  c.max_accel = 3.0;
  c.obstacle_margin_m = 0.5;
  // Aux UAVs track a moving viewpoint: matching its velocity matters as much as reaching it,
  // and a smooth plan is what keeps their paths short (README, "Controller defaults").
  c.weights.goal = 1.0;
  c.weights.velocity = 5.0;
  c.weights.control = 0.1;
  c.adaptive_ess_fraction = 0.3;
  return c;
}

thc::PidGains ControllerConfig::default_pid_gains() { return thc::PidGains{}; }

struct ClosedLoop::Impl {
  const Scenario scenario;
  const Variant variant;
  const std::uint64_t seed;
  const ControllerConfig config;
  int k = 0;
  std::vector<UavState> uavs;                     // [0] main, then aux
  std::vector<std::unique_ptr<pic::Sampler>> pic;  // per UAV (empty for pid)
  std::vector<thc::PidReach> pid;                  // per UAV
  std::vector<thc::ThcController> thc;             // per UAV
  std::size_t waypoint = 0;
  Vec3 heading = Vec3::UnitX();
  Trajectory traj;
  double ess_sum = 0, lambda_sum = 0;
  long ess_count = 0;
  DiagnosticsCollector* diagnostics = nullptr;

  Impl(const Scenario& s, Variant v, std::uint64_t sd, int threads, const ControllerConfig& c)
      : scenario(s), variant(v), seed(sd), config(c) {
    SIGHTLINE_CHECK(threads >= 1, "--threads: must be at least 1 (got ", threads, ")");
    config.pic.validate();
    const int n = 1 + static_cast<int>(s.aux.size());
    uavs.resize(n);
    uavs[0].p = s.main.start;
    for (int i = 1; i < n; ++i) uavs[i].p = s.aux[i - 1].start;

    thc::ThcTasks aux_tasks;
    aux_tasks.los = variant != Variant::kNoLos;
    aux_tasks.distance = variant != Variant::kNoDistance;
    thc::ThcTasks main_tasks;  // the main UAV has no target: collision avoidance + reach only
    main_tasks.los = false;
    main_tasks.distance = false;
    for (int i = 0; i < n; ++i) {
      thc.emplace_back(config.thc, i == 0 ? main_tasks : aux_tasks);
      pid.emplace_back(config.pid);
      if (variant != Variant::kPid) {
        pic::PicConfig pc = config.pic;
        pc.dt = s.dt;
        pc.max_accel = (i == 0 ? s.main.bounds : s.aux_bounds).max_accel;
        if (i == 0) pc.weights = config.main_weights;
        pic.push_back(pic::make_fast_sampler(pc, threads));
      }
    }
    const Vec3 to_wp = s.main.waypoints.front() - s.main.start;
    heading = thc::horizontal_heading(to_wp, Vec3::UnitX());

    traj.dt = s.dt;
    traj.p.assign(n, {});
    traj.v.assign(n, {});
    for (auto& row : traj.p) row.reserve(s.steps + 1);
    for (auto& row : traj.v) row.reserve(s.steps + 1);
    traj.obstacle_centers.assign(s.obstacles.size(), {});
    for (const auto& o : s.obstacles) traj.obstacle_radius.push_back(o.radius);
    record();
  }

  std::vector<Obstacle> obstacles_now() const {
    std::vector<Obstacle> now = scenario.obstacles;
    for (auto& o : now) o.center = o.center_at(k * scenario.dt);
    return now;
  }

  void record() {
    for (std::size_t i = 0; i < uavs.size(); ++i) {
      traj.p[i].push_back(uavs[i].p);
      traj.v[i].push_back(uavs[i].v);
    }
    for (std::size_t o = 0; o < scenario.obstacles.size(); ++o)
      traj.obstacle_centers[o].push_back(scenario.obstacles[o].center_at(k * scenario.dt));
  }

  // Task 4's desired acceleration toward `goal` for UAV i: PIC (warm-started) or PID.
  // Both laws get the same information: the goal and how fast it moves (an aux UAV's viewpoint
  // moves with the main UAV; a waypoint is still).
  Vec3 reach(int i, const Vec3& goal, const Vec3& goal_velocity, const std::vector<Obstacle>& obstacles) {
    if (variant == Variant::kPid) return pid[i].accel(uavs[i], goal, scenario.dt, goal_velocity);
    pic::PicProblem problem;
    problem.start = uavs[i];
    problem.goal = goal;
    problem.goal_velocity = goal_velocity;
    problem.obstacles = obstacles;
    if (i > 0) {
      problem.has_view_target = true;
      problem.view_target = uavs[0];
    }
    const pic::NoiseKey key{seed, static_cast<std::uint32_t>(i), static_cast<std::uint64_t>(k)};
    if (diagnostics) diagnostics->before_iterate(*pic[i]);
    const pic::IterationStats stats = pic[i]->iterate(problem, key);
    if (diagnostics) diagnostics->after_iterate(*pic[i], problem, key, stats);
    if (i > 0) {
      ess_sum += stats.effective_sample_size;
      lambda_sum += stats.lambda;
      ++ess_count;
    }
    const Vec3 u = pic[i]->first_control();
    pic[i]->shift();
    return u;
  }

  thc::ThcInput thc_input(int i, const std::vector<Obstacle>& obstacles) const {
    thc::ThcInput in;
    in.self = uavs[i];
    in.has_target = i > 0;
    if (i > 0) in.target = uavs[0];
    for (std::size_t j = 0; j < uavs.size(); ++j)
      if (static_cast<int>(j) != i) in.other_uavs.push_back(uavs[j]);
    in.obstacles = obstacles;
    in.alpha_m = scenario.viewpoint_distance_m;
    in.safety_margin_m = scenario.safety_margin_m;
    in.los_margin_m = scenario.los_margin_m;
    in.fov_half_angle_rad = scenario.fov_half_angle_rad();
    return in;
  }

  void step() {
    const std::vector<Obstacle> obstacles = obstacles_now();
    const int n = static_cast<int>(uavs.size());
    std::vector<Vec3> accel(n);

    // Main UAV: next waypoint, Task 4 + collision avoidance, operator noise.
    const auto& wps = scenario.main.waypoints;
    while (waypoint + 1 < wps.size() &&
           (wps[waypoint] - uavs[0].p).norm() < scenario.main.waypoint_tolerance_m)
      ++waypoint;
    // Within the waypoint tolerance (hovering at the last waypoint, or climbing straight up) the
    // direction to the waypoint is operator noise and would spin the viewpoints around the main
    // UAV: the heading is held instead.
    const Vec3 to_wp = wps[waypoint] - uavs[0].p;
    if (Vec3(to_wp.x(), to_wp.y(), 0.0).norm() > scenario.main.waypoint_tolerance_m)
      heading = thc::horizontal_heading(to_wp, heading);
    {
      const Vec3 u4 = reach(0, wps[waypoint], Vec3::Zero(), obstacles);
      const thc::ThcOutput out = thc[0].step(thc_input(0, obstacles), u4, scenario.dt);
      accel[0] = out.accel + scenario.main.operator_noise_mps2 * operator_noise(seed, k);
      if (diagnostics) diagnostics->record(k, 0, wps[waypoint], out);
    }

    // Aux UAVs: best viewpoints of the main UAV's current task, then THC.
    const std::vector<Vec3> goals =
        thc::viewpoints_for(scenario.main_task_at(k), n - 1, uavs[0].p, heading,
                            scenario.viewpoint_distance_m, config.viewpoints);
    for (int i = 1; i < n; ++i) {
      // A viewpoint beyond the world's walls (the main UAV near a wall) is not flown to: the
      // goal is the nearest point inside, kWorldMargin_m from the walls.
      const Vec3 lo = scenario.world_min + Vec3::Constant(kWorldMargin_m);
      const Vec3 hi = scenario.world_max - Vec3::Constant(kWorldMargin_m);
      const Vec3 goal = goals[i - 1].cwiseMax(lo).cwiseMin(hi);
      const Vec3 u4 = reach(i, goal, uavs[0].v, obstacles);
      const thc::ThcOutput out = thc[i].step(thc_input(i, obstacles), u4, scenario.dt);
      accel[i] = out.accel;
      if (diagnostics) diagnostics->record(k, i, goal, out);
    }

    for (int i = 0; i < n; ++i) {
      const MotionBounds& b = i == 0 ? scenario.main.bounds : scenario.aux_bounds;
      uavs[i] = step_double_integrator(uavs[i], accel[i], scenario.dt, b);
    }
    ++k;
    record();
  }
};

ClosedLoop::ClosedLoop(const Scenario& scenario, Variant variant, std::uint64_t seed, int threads,
                       const ControllerConfig& config)
    : impl_(std::make_unique<Impl>(scenario, variant, seed, threads, config)) {}
ClosedLoop::~ClosedLoop() = default;
void ClosedLoop::step() { impl_->step(); }
int ClosedLoop::current_step() const { return impl_->k; }
const Trajectory& ClosedLoop::trajectory() const { return impl_->traj; }
double ClosedLoop::mean_effective_sample_size() const {
  return impl_->ess_count ? impl_->ess_sum / impl_->ess_count : 0.0;
}
double ClosedLoop::mean_lambda() const {
  return impl_->ess_count ? impl_->lambda_sum / impl_->ess_count : 0.0;
}
void ClosedLoop::set_diagnostics(DiagnosticsCollector* sink) { impl_->diagnostics = sink; }

RunResult simulate(const Scenario& scenario, Variant variant, std::uint64_t seed, int threads,
                   const ControllerConfig& config, DiagnosticsCollector* diagnostics) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  ClosedLoop loop(scenario, variant, seed, threads, config);
  loop.set_diagnostics(diagnostics);
  RunResult result;
  double sum_ms = 0;
  for (int k = 0; k < scenario.steps; ++k) {
    const auto t0 = Clock::now();
    loop.step();
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    sum_ms += ms;
    result.timings.control_step_ms_max = std::max(result.timings.control_step_ms_max, ms);
  }
  result.timings.control_step_ms_mean = scenario.steps > 0 ? sum_ms / scenario.steps : 0.0;
  result.trajectory = loop.trajectory();
  result.metrics = compute_metrics(result.trajectory, scenario.fov_half_angle_rad(),
                                   scenario.viewpoint_distance_m, config.uav_radius_m);
  result.mean_effective_sample_size = loop.mean_effective_sample_size();
  result.mean_lambda = loop.mean_lambda();
  result.timings.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  return result;
}

}  // namespace sightline
