#include "experiments/loop/simulation.h"

#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>

#include "core/error.h"
#include "core/philox_normals.h"
#include "core/randomize.h"
#include "experiments/config/controller_config.h"
#include "experiments/loop/diagnostics.h"
#include "experiments/sweep/progress.h"
#include "pic/sampler.h"
#include "pic/sampler_group.h"

namespace sightline {
namespace {

// Seeded operator noise on the main UAV: three standard normals per step from Philox keyed by
// (seed, stream) with the step in the counter, so runs differ by seed and replay exactly.
Vec3 operator_noise(std::uint64_t seed, std::uint64_t step) {
  const auto n = philox_normals(philox_block(seed, 0x6f70657261746f72ull /* "operator" */, {step, 0, 0, 0}));
  return {n[0], n[1], n[2]};
}

// The q-quantile of sorted values, interpolating linearly between order statistics.
double quantile_sorted(const std::vector<double>& sorted, double q) {
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(pos);
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (pos - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

}  // namespace

pic::PicConfig RunConfig::default_pic_config() {
  pic::PicConfig c;
  c.samples = 1024;
  c.dt = 0.1;
  c.lambda = 1.0;
  c.sigma = {1.0, 1.0, 1.0};
  c.max_accel = 3.0;
  c.adaptive_ess_fraction = 0.3;
  return c;
}

std::string RunConfig::where(const std::string& path) const {
  const auto it = key_sources.find(path);
  return it != key_sources.end() ? it->second : concat("configuration: ", path);
}

void check_flyable(const RunConfig& config, const Scenario& scenario) {
  check_starts_clear(scenario, config.uav_radius_m);
  config.perception.check_step(scenario.dt, scenario.name, config.where("/perception/miss_burst_s"));
  for (const auto& [key, c] : {std::pair{"plant/drag_per_m", config.plant.drag_per_m},
                               std::pair{"sampler/drag_per_m", config.uav_model.drag_per_m}}) {
    SIGHTLINE_CHECK(std::isfinite(c) && c >= 0.0, key, ": must be finite and >= 0 (got ", shortest(c), ")");
    for (const MotionBounds* b : {&scenario.main.bounds, &scenario.aux_bounds}) {
      const double reach = c * b->max_speed * scenario.dt;
      SIGHTLINE_CHECK(reach < 1.0, key, ": ", shortest(c), " per m reverses a ", shortest(b->max_speed),
                      " m/s UAV's velocity within one ", shortest(scenario.dt), " s step of ", scenario.name,
                      " (c v_max dt = ", shortest(reach), ", must be < 1)");
    }
  }
}

pic::UavModelParams RunConfig::default_uav_model() {
  pic::UavModelParams m;
  m.obstacle_margin_m = 0.5;
  // Aux UAVs track a moving viewpoint: matching its velocity matters as much as reaching it,
  // and a smooth plan is what keeps their paths short (docs/model.md, "Controller defaults").
  m.weights[pic::UavCostTerms::kGoal] = 1.0;
  m.weights[pic::UavCostTerms::kVelocity] = 5.0;
  m.weights[pic::UavCostTerms::kControl] = 0.1;
  return m;
}

thc::PidGains RunConfig::default_pid_gains() { return thc::PidGains{}; }

namespace {

// The instance a loop flies, and how many draws it took.
struct Instance {
  Scenario scenario;
  std::optional<int> redraws;
};

Instance instantiate(const Scenario& s, std::uint64_t seed) {
  int redraws = 0;
  Instance out{draw_instance(s, seed, &redraws), std::nullopt};
  if (s.family) out.redraws = redraws;
  return out;
}

}  // namespace

struct ClosedLoop::Impl {
  const Instance drawn;
  const Scenario& scenario = drawn.scenario;
  const VariantSpec spec;
  const std::uint64_t seed;
  const RunConfig config;
  int k = 0;
  std::vector<UavState> uavs;                     // [0] main, then aux
  std::vector<std::unique_ptr<pic::Sampler>> pic;  // per UAV (null where Task 4 is PID)
  std::vector<pic::UavModelParams> model;          // what pic[i] plans with
  std::vector<thc::PidReach> pid;                  // per UAV
  std::vector<thc::ThcController> thc;             // per UAV
  std::size_t waypoint = 0;
  Vec3 heading = Vec3::UnitX();
  Trajectory traj;
  std::vector<double> aux_temperature;  // every aux iteration's temperature, in step order
  double aux_ess_sum = 0;
  DiagnosticsCollector* diagnostics = nullptr;
  tbb::task_arena arena;  // the UAVs' plans of one step run in it side by side
  std::optional<Perception> perception;          // none with perfect sensing
  std::vector<std::vector<Belief>> beliefs;      // [aux][k]

  Impl(const Scenario& family, const VariantSpec& v, std::uint64_t sd, int threads, const RunConfig& c)
      : drawn(instantiate(family, sd)), spec(v), seed(sd), config(effective_config(c, v)) {
    const Scenario& s = scenario;
    SIGHTLINE_CHECK(threads >= 1, "threads: must be at least 1 (got ", threads, ")");
    arena.initialize(threads);
    config.pic.validate();
    config.uav_model.validate();
    check_flyable(config, s);
    const int n = 1 + static_cast<int>(s.aux.size());
    uavs.resize(n);
    uavs[0].p = s.main.start;
    for (int i = 1; i < n; ++i) uavs[i].p = s.aux[i - 1].start;

    // The main UAV has no target: Task 1 (obstacles and walls) and Task 4 only, in the
    // configuration's order; the aux UAVs run it without the variant's dropped tasks.
    const thc::TaskStack main_stack = thc::without(config.thc.task_order, {thc::TaskId::kDistance, thc::TaskId::kLos});
    const thc::TaskStack aux_stack = thc::without(config.thc.task_order, spec.aux_tasks_off);
    for (int i = 0; i < n; ++i) {
      thc.emplace_back(config.thc, i == 0 ? main_stack : aux_stack);
      pid.emplace_back(config.pid);
      const MotionBounds& b = bounds(i);
      pic::UavModelParams& m = model.emplace_back(config.uav_model);
      m.max_speed = b.max_speed;  // the plant's (core/dynamics.h)
      if (i == 0) m.weights = config.main_weights;
      pic.emplace_back(nullptr);
      if (spec.reach(i) == ReachLaw::kPic) {
        pic::PicConfig pc = config.pic;
        pc.dt = s.dt;
        pc.max_accel = b.max_accel;
        pic.back() = pic::make_fast_sampler(pc, m, threads);
      }
    }
    aux_temperature.reserve(static_cast<std::size_t>(s.steps) * (n - 1));
    const Vec3 to_wp = s.main.waypoints.front() - s.main.start;
    heading = thc::horizontal_heading(to_wp, Vec3::UnitX());

    traj.dt = s.dt;
    traj.p.assign(n, {});
    traj.v.assign(n, {});
    traj.u.assign(n, {});
    for (auto& row : traj.p) row.reserve(s.steps + 1);
    for (auto& row : traj.v) row.reserve(s.steps + 1);
    for (auto& row : traj.u) row.reserve(s.steps);
    traj.obstacle_centers.assign(s.obstacles.size(), {});
    for (const auto& o : s.obstacles) traj.obstacle_radius.push_back(o.radius);
    traj.shapes = s.shapes;  // recorded once: they move rigidly
    traj.shape_spheres = s.shape_spheres;
    if (!config.perception.perfect()) {
      perception.emplace(config.perception, n - 1, static_cast<int>(s.obstacles.size() + s.shape_spheres.size()), s.dt, seed);
      beliefs.assign(n - 1, {});
      for (auto& row : beliefs) row.reserve(s.steps + 1);
    }
    record();
  }

  const MotionBounds& bounds(int i) const { return i == 0 ? scenario.main.bounds : scenario.aux_bounds; }

  // Every sphere the controllers see (the shapes' covering sets included), now.
  std::vector<Obstacle> obstacles_now() const {
    std::vector<Obstacle> now = scenario.all_spheres();
    for (auto& o : now) o.center = o.center_at(k * scenario.dt);
    return now;
  }

  // Records the state, and what the aux UAVs sense of it (their control at this step uses it).
  void record() {
    for (std::size_t i = 0; i < uavs.size(); ++i) {
      traj.p[i].push_back(uavs[i].p);
      traj.v[i].push_back(uavs[i].v);
    }
    for (std::size_t o = 0; o < scenario.obstacles.size(); ++o)
      traj.obstacle_centers[o].push_back(scenario.obstacles[o].center_at(k * scenario.dt));
    if (!perception) return;
    std::vector<Vec3> aux;
    for (std::size_t i = 1; i < uavs.size(); ++i) aux.push_back(uavs[i].p);
    perception->sense(k, aux, obstacles_now());
    for (std::size_t a = 0; a < beliefs.size(); ++a) beliefs[a].push_back(perception->belief(static_cast<int>(a)));
  }

  // The obstacles UAV i's controller acts on: the truth for the main UAV and with perfect
  // sensing, else the aux UAV's belief.
  const std::vector<Obstacle>& known(int i, const std::vector<Obstacle>& truth) const {
    return i == 0 || !perception ? truth : perception->belief(i - 1).obstacles;
  }

  struct Reach {
    Vec3 u = Vec3::Zero();
    pic::IterationStats stats;
  };

  // Task 4's desired acceleration toward `goal` for UAV i: PIC (warm-started) or PID.
  // Both laws get the same information: the goal and how fast it moves (an aux UAV's viewpoint
  // moves with the main UAV; a waypoint is still). Touches UAV i's own sampler or PID only.
  Reach reach(int i, const Vec3& goal, const Vec3& goal_velocity, const std::vector<Obstacle>& obstacles) {
    if (!pic[i]) return {pid[i].accel(uavs[i], goal, scenario.dt, goal_velocity), {}};
    const pic::PicProblem problem = pic_problem(i, goal, goal_velocity, obstacles);
    const pic::NoiseKey key = noise_key(i);
    if (diagnostics) diagnostics->before_iterate(*pic[i]);
    const pic::IterationStats stats = pic[i]->iterate(problem, key);
    if (diagnostics) diagnostics->after_iterate(*pic[i], model[i], problem, key, stats);
    return {take_first_control(i), stats};
  }

  // What UAV i's sampler plans for this step, and its noise key.
  pic::PicProblem pic_problem(int i, const Vec3& goal, const Vec3& goal_velocity,
                              const std::vector<Obstacle>& obstacles) const {
    pic::PicProblem problem;
    problem.start = uavs[i];
    problem.goal = goal;
    problem.goal_velocity = goal_velocity;
    problem.obstacles = obstacles;
    if (i > 0) {
      problem.has_view_target = true;
      problem.view_target = uavs[0];
    }
    return problem;
  }
  pic::NoiseKey noise_key(int i) const {
    return {seed, static_cast<std::uint32_t>(i), static_cast<std::uint64_t>(k)};
  }
  // The control UAV i applies now; its sampler shifts for the next step.
  Vec3 take_first_control(int i) {
    const Vec3 u = pic[i]->first_control();
    pic[i]->shift();
    return u;
  }

  // Every PIC UAV's iteration of this step in one parallel region of the arena; PID UAVs after.
  // `obstacles` are the true ones; each UAV plans with what it knows of them.
  std::vector<Reach> reach_all(const std::vector<Vec3>& goal, const std::vector<Vec3>& goal_velocity,
                               const std::vector<Obstacle>& obstacles) {
    const int n = static_cast<int>(pic.size());
    std::vector<pic::PicProblem> problems;
    std::vector<pic::NoiseKey> keys;
    std::vector<pic::Sampler*> samplers;
    std::vector<int> planned;
    for (int i = 0; i < n; ++i)
      if (pic[i]) {
        problems.push_back(pic_problem(i, goal[i], goal_velocity[i], known(i, obstacles)));
        keys.push_back(noise_key(i));
        samplers.push_back(pic[i].get());
        planned.push_back(i);
      }
    const std::vector<pic::IterationStats> stats =
        pic::iterate_together<pic::PicProblem>(samplers, problems, keys, arena);
    std::vector<Reach> out(n);
    for (std::size_t j = 0; j < planned.size(); ++j) out[planned[j]] = {take_first_control(planned[j]), stats[j]};
    for (int i = 0; i < n; ++i)
      if (!pic[i]) out[i] = reach(i, goal[i], goal_velocity[i], known(i, obstacles));
    return out;
  }



  thc::ThcInput thc_input(int i, const std::vector<Obstacle>& obstacles) const {
    thc::ThcInput in;
    in.self = uavs[i];
    in.has_target = i > 0;
    if (i > 0) {
      in.target = uavs[0];
      // The aux UAVs keep apart from the main UAV and from each other; the main UAV, flown by its
      // operator, does not yield to them.
      for (std::size_t j = 0; j < uavs.size(); ++j)
        if (static_cast<int>(j) != i) in.other_uavs.push_back(uavs[j]);
    }
    in.obstacles = obstacles;
    in.alpha_m = scenario.viewpoint_distance_m;
    in.safety_margin_m = scenario.safety_margin_m;
    in.los_margin_m = scenario.los_margin_m;
    in.fov_half_angle_rad = scenario.fov_half_angle_rad();
    in.world_min = scenario.world_min;
    in.world_max = scenario.world_max;
    in.uav_radius_m = config.uav_radius_m;
    in.bounds = bounds(i);
    in.dt_s = scenario.dt;
    return in;
  }

  void step() {
    const std::vector<Obstacle> obstacles = obstacles_now();
    const int n = static_cast<int>(uavs.size());
    std::vector<Vec3> accel(n);

    // Main UAV: next waypoint, Task 1 + Task 4, operator noise.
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
    // Goals: the main UAV's waypoint; the aux UAVs' best viewpoints of its current task.
    std::vector<Vec3> goal(n), goal_velocity(n, uavs[0].v);
    goal[0] = wps[waypoint];
    goal_velocity[0] = Vec3::Zero();
    const std::vector<Vec3> views =
        thc::viewpoints_for(scenario.main_task_at(k), n - 1, uavs[0].p, heading,
                            scenario.viewpoint_distance_m, config.viewpoints);
    // A viewpoint near or beyond the world's walls (the main UAV near a wall) is not flown to:
    // the goal is the nearest point outside the walls' Task 1 zone.
    const double wall_zone_m = config.uav_radius_m + config.thc.collision_buffer_m;
    const Vec3 lo = scenario.world_min + Vec3::Constant(wall_zone_m);
    const Vec3 hi = scenario.world_max - Vec3::Constant(wall_zone_m);
    for (int i = 1; i < n; ++i) goal[i] = views[i - 1].cwiseMax(lo).cwiseMin(hi);

    // Task 4 for every UAV, then THC (the main UAV adds its operator's noise). Each UAV plans
    // from this step's states alone, so all samplers' blocks share one parallel region (a
    // sampler's result does not depend on its threads); the diagnostics hooks want them one at
    // a time, each followed by its THC step.
    const bool together = spec.samples() && diagnostics == nullptr && arena.max_concurrency() > 1;
    std::vector<Reach> u4 = together ? reach_all(goal, goal_velocity, obstacles) : std::vector<Reach>(n);
    for (int i = 0; i < n; ++i) {
      if (!together) u4[i] = reach(i, goal[i], goal_velocity[i], known(i, obstacles));
      const thc::ThcOutput out = thc[i].step(thc_input(i, known(i, obstacles)), u4[i].u, scenario.dt);
      accel[i] = out.accel;
      traj.u[i].push_back(out.accel);  // the command, before the operator's noise
      if (i == 0) accel[0] += scenario.main.operator_noise_mps2 * operator_noise(seed, k);
      if (diagnostics) diagnostics->record(k, i, goal[i], out);
    }
    if (spec.reach_aux == ReachLaw::kPic)
      for (int i = 1; i < n; ++i) {
        aux_temperature.push_back(u4[i].stats.lambda);
        aux_ess_sum += u4[i].stats.effective_sample_size;
      }

    for (int i = 0; i < n; ++i) uavs[i] = step_double_integrator(uavs[i], accel[i], scenario.dt, bounds(i), config.plant.drag_per_m);
    ++k;
    record();
  }

  SamplerSummary summary() const {
    SamplerSummary out;
    out.iterations = static_cast<int>(aux_temperature.size());
    out.adaptive_temperature = config.pic.adaptive_ess_fraction > 0.0;
    if (aux_temperature.empty()) return out;
    std::vector<double> sorted = aux_temperature;
    std::sort(sorted.begin(), sorted.end());
    double sum = 0;
    for (double t : aux_temperature) sum += t;
    out.temperature_mean = sum / out.iterations;
    out.temperature_p05 = quantile_sorted(sorted, 0.05);
    out.temperature_p95 = quantile_sorted(sorted, 0.95);
    out.ess_mean = aux_ess_sum / out.iterations;
    return out;
  }
};

ClosedLoop::ClosedLoop(const Scenario& scenario, const VariantSpec& variant, std::uint64_t seed, int threads,
                       const RunConfig& config)
    : impl_(std::make_unique<Impl>(scenario, variant, seed, threads, config)) {}
ClosedLoop::~ClosedLoop() = default;
void ClosedLoop::step() { impl_->step(); }
int ClosedLoop::current_step() const { return impl_->k; }
const Trajectory& ClosedLoop::trajectory() const { return impl_->traj; }
SamplerSummary ClosedLoop::sampler_summary() const { return impl_->summary(); }
const RunConfig& ClosedLoop::config() const { return impl_->config; }
const Scenario& ClosedLoop::instance() const { return impl_->scenario; }
std::optional<int> ClosedLoop::instance_redraws() const { return impl_->drawn.redraws; }
const std::vector<std::vector<Belief>>& ClosedLoop::beliefs() const { return impl_->beliefs; }
void ClosedLoop::set_diagnostics(DiagnosticsCollector* sink) { impl_->diagnostics = sink; }

RunResult run_so_far(const ClosedLoop& loop, const Scenario& scenario, bool shape_volumes) {
  RunResult result;
  result.config = loop.config();
  result.instance_redraws = loop.instance_redraws();
  result.trajectory = loop.trajectory();
  const RunConfig& flown = result.config;
  result.metrics = compute_metrics(result.trajectory, scenario.fov_half_angle_rad(), scenario.viewpoint_distance_m,
                                   flown.uav_radius_m, shape_volumes);
  result.metrics.steps_outside_world =
      steps_outside_box(result.trajectory, scenario.world_min, scenario.world_max, flown.uav_radius_m);
  result.sampler = loop.sampler_summary();
  result.beliefs = loop.beliefs();
  add_perception_metrics(result.metrics, result.trajectory, result.beliefs, flown.perception.range_m,
                         scenario.fov_half_angle_rad());
  return result;
}

RunResult simulate(const Scenario& scenario, const VariantSpec& variant, std::uint64_t seed, int threads,
                   const RunConfig& config, DiagnosticsCollector* diagnostics, Progress* progress,
                   bool shape_volumes) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  ClosedLoop loop(scenario, variant, seed, threads, config);
  loop.set_diagnostics(diagnostics);
  double sum_ms = 0, max_ms = 0;
  for (int k = 0; k < scenario.steps; ++k) {
    const auto t0 = Clock::now();
    loop.step();
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    sum_ms += ms;
    max_ms = std::max(max_ms, ms);
    if (progress != nullptr) progress->done_one();
  }
  RunResult result = run_so_far(loop, scenario, shape_volumes);
  result.timings.control_step_ms_mean = scenario.steps > 0 ? sum_ms / scenario.steps : 0.0;
  result.timings.control_step_ms_max = max_ms;
  result.timings.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  return result;
}

}  // namespace sightline
