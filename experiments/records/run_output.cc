#include "experiments/records/run_output.h"

#include "experiments/records/metric_table.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>

#include "core/error.h"
#include "experiments/config/controller_config.h"
#include "experiments/records/metric_table.h"
#include "experiments/records/run_identity.h"

#ifndef SIGHTLINE_GIT_REVISION
#define SIGHTLINE_GIT_REVISION "unknown"
#endif

namespace sightline {
namespace {

nlohmann::json vec(const Vec3& x) { return nlohmann::json::array({x.x(), x.y(), x.z()}); }

nlohmann::json vecs(const std::vector<Vec3>& xs) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& x : xs) out.push_back(vec(x));
  return out;
}

// What every run file starts with: its schema and the run it belongs to.
nlohmann::json run_header(const char* schema, const Scenario& scenario, const VariantSpec& variant,
                          std::uint64_t seed) {
  return {{"schema", schema}, {"scenario", scenario.name}, {"variant", variant.name},
          {"seed", seed}};
}

}  // namespace


std::string git_revision() { return SIGHTLINE_GIT_REVISION; }

nlohmann::json sampler_summary_json(const SamplerSummary& s) {
  nlohmann::json j = {{"iterations", s.iterations}, {"adaptive_temperature", s.adaptive_temperature}};
  if (s.iterations == 0) return j;
  j["temperature"] = {{"mean", s.temperature_mean}, {"p05", s.temperature_p05}, {"p95", s.temperature_p95}};
  // An adapted temperature holds the ESS at its target: its mean would say nothing.
  if (!s.adaptive_temperature) j["ess_mean"] = s.ess_mean;
  return j;
}

nlohmann::json trajectory_json(const Scenario& scenario, const VariantSpec& variant, std::uint64_t seed,
                               const RunResult& run) {
  const Trajectory& tr = run.trajectory;
  nlohmann::json j = run_header("sightline.trajectory/1", scenario, variant, seed);
  j["dt"] = tr.dt;
  j["fov_half_angle_rad"] = scenario.fov_half_angle_rad();
  j["viewpoint_distance_m"] = scenario.viewpoint_distance_m;
  nlohmann::json t = nlohmann::json::array();
  for (int k = 0; k < tr.num_states(); ++k) t.push_back(k * tr.dt);
  j["t"] = std::move(t);
  nlohmann::json uavs = nlohmann::json::array();
  for (std::size_t i = 0; i < tr.p.size(); ++i) {
    nlohmann::json u;
    u["name"] = uav_name(static_cast<int>(i));
    u["role"] = i == 0 ? "main" : "aux";
    u["p"] = vecs(tr.p[i]);
    u["v"] = vecs(tr.v[i]);
    if (i > 0) {
      const AuxMetrics& a = run.metrics.aux[i - 1];
      u["occluded"] = a.occluded;
      u["intersection_volume_m3"] = a.intersection_volume_m3;
      if (!tr.shapes.empty()) {
        u["intersection_volume_error_m3"] = a.intersection_volume_error_m3;
        u["sphere_set_disagreement_states"] = a.sphere_set_disagreements;
      }
      // What it believed, state by state, when its sensing was not perfect.
      if (!run.beliefs.empty()) {
        nlohmann::json states = nlohmann::json::array();
        for (const Belief& b : run.beliefs[i - 1]) {
          nlohmann::json seen = nlohmann::json::array();
          for (std::size_t t = 0; t < b.ids.size(); ++t) {
            const Vec3& c = b.obstacles[t].center;
            seen.push_back({{"id", b.ids[t]}, {"c", {c.x(), c.y(), c.z()}}, {"radius", b.obstacles[t].radius}});
          }
          states.push_back(std::move(seen));
        }
        u["believed_obstacles"] = std::move(states);
      }
    }
    uavs.push_back(std::move(u));
  }
  j["uavs"] = std::move(uavs);
  nlohmann::json obstacles = nlohmann::json::array();
  for (std::size_t o = 0; o < tr.obstacle_radius.size(); ++o)
    obstacles.push_back({{"radius", tr.obstacle_radius[o]}, {"c", vecs(tr.obstacle_centers[o])}});
  j["obstacles"] = std::move(obstacles);
  // Shapes as shapes, once (they move rigidly), with their covering spheres for the replay's toggle.
  if (!tr.shapes.empty()) {
    nlohmann::json shapes = nlohmann::json::array(), spheres = nlohmann::json::array();
    for (const Shape& shape : tr.shapes) {
      shapes.push_back(shape_json(shape));
      spheres.push_back(nlohmann::json::array());
    }
    for (const Obstacle& o : tr.shape_spheres)
      spheres[o.shape].push_back({o.center.x(), o.center.y(), o.center.z(), o.radius});
    j["shapes"] = std::move(shapes);
    j["sphere_tolerance_m"] = scenario.sphere_tolerance_m;
    j["shape_spheres"] = std::move(spheres);
  }
  return j;
}

nlohmann::json metrics_json(const Scenario& scenario, const VariantSpec& variant, std::uint64_t seed,
                            const RunResult& run) {
  const RunMetrics& m = run.metrics;
  nlohmann::json j = run_header("sightline.metrics/1", scenario, variant, seed);
  j["git_revision"] = git_revision();
  j["config_hash"] = config_hash(run.config);
  j["scenario_hash"] = scenario_hash(scenario);
  j["config"] = controller_config_json(run.config);
  j["steps"] = scenario.steps;
  const auto put = [](nlohmann::json& to, const MetricRow& row, double x) {
    if (row.integer) to[row.name] = static_cast<long long>(x);
    else to[row.name] = x;
  };
  for (const MetricRow& row : metric_table())
    if (row.scope == MetricScope::kRun) put(j, row, row.of(m, 0));
  j["random_family"] = scenario.family != nullptr;
  if (run.instance_redraws) j["instance_redraws"] = *run.instance_redraws;
  nlohmann::json uavs = nlohmann::json::array();
  for (std::size_t i = 0; i < m.path_length_m.size(); ++i) {
    nlohmann::json u;
    u["name"] = uav_name(static_cast<int>(i));
    u["role"] = i == 0 ? "main" : "aux";
    for (const MetricRow& row : metric_table())
      if (row.scope == MetricScope::kEveryUav || (row.scope == MetricScope::kAuxUav && i > 0)) put(u, row, row.of(m, i));
    if (i > 0 && !run.trajectory.shapes.empty()) u["sphere_set_disagreement_states"] = m.aux[i - 1].sphere_set_disagreements;
    uavs.push_back(std::move(u));
  }
  j["uavs"] = std::move(uavs);
  j["sampler"] = sampler_summary_json(run.sampler);
  j["control_step_ms"] = {{"mean", run.timings.control_step_ms_mean},
                          {"max", run.timings.control_step_ms_max}};
  j["wall_s"] = run.timings.wall_s;
  return j;
}

void prepare_output_dir(const std::filesystem::path& dir, const std::string& flag) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(concat(flag, ": cannot create output directory (got '", dir.string(),
                                  "': ", ec.message(), ")"));
  if (::access(dir.c_str(), W_OK) != 0)
    throw InputError(concat(flag, ": output directory is not writable (got '", dir.string(),
                            "': ", std::strerror(errno), ")"));
}


}  // namespace sightline
