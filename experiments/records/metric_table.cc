#include "experiments/records/metric_table.h"

#include <sstream>

namespace sightline {
namespace {

using S = MetricScope;

const MetricRow kRows[] = {
    {"occluded_percent", S::kRun, "%", false, "states (of steps + 1) at which some aux UAV is occluded (Table II)", false,
     [](const RunMetrics& m, std::size_t) { return m.occluded_percent; }},
    {"collisions", S::kRun, "", true, "states at which some UAV's clearance is negative, once per state", false,
     [](const RunMetrics& m, std::size_t) { return static_cast<double>(m.collisions); }},
    {"steps_outside_world", S::kRun, "", true, "states at which some UAV is outside the world box shrunk by its radius", false,
     [](const RunMetrics& m, std::size_t) { return static_cast<double>(m.steps_outside_world); }},
    {"path_length_m", S::kEveryUav, "m", false, "sum of ||p(k+1) - p(k)|| (Table IV)", false,
     [](const RunMetrics& m, std::size_t u) { return m.path_length_m[u]; }},
    {"min_clearance_m", S::kEveryUav, "m", false, "least clearance to every body and UAV over the run", false,
     [](const RunMetrics& m, std::size_t u) { return m.min_clearance_m[u]; }},
    {"jerk_squared_mean_m2_per_s6", S::kEveryUav, "m²/s⁶", false, "mean over k of ||(u_k+1 - u_k) / dt||² of the commanded acceleration", false,
     [](const RunMetrics& m, std::size_t u) { return m.jerk_squared_mean_m2_per_s6[u]; }},
    {"control_change_mean_mps2", S::kEveryUav, "m/s²", false, "mean over k of ||u_k+1 - u_k||", false,
     [](const RunMetrics& m, std::size_t u) { return m.control_change_mean_mps2[u]; }},
    {"occluded_percent", S::kAuxUav, "%", false, "states (of steps + 1) at which this UAV's view is occluded", false,
     [](const RunMetrics& m, std::size_t u) { return m.aux[u - 1].occluded_percent; }},
    {"distance_error_max_m", S::kAuxUav, "m", false, "max over k of | ||p_aux - p_main|| - alpha | (Table III)", false,
     [](const RunMetrics& m, std::size_t u) { return m.aux[u - 1].distance_error_max_m; }},
    {"distance_error_mean_m", S::kAuxUav, "m", false, "mean over k of the same (Table III)", false,
     [](const RunMetrics& m, std::size_t u) { return m.aux[u - 1].distance_error_mean_m; }},
    {"believed_clear_occluded_percent", S::kAuxUav, "%", false,
     "states at which the UAV believed its view clear while it was occluded (sensed obstacles)", true,
     [](const RunMetrics& m, std::size_t u) { return m.aux[u - 1].believed_clear_occluded_percent; }},
    {"missed_obstacle_steps", S::kAuxUav, "", true, "(state, in-range obstacle) pairs absent from the UAV's belief", true,
     [](const RunMetrics& m, std::size_t u) { return static_cast<double>(m.aux[u - 1].missed_obstacle_steps); }},
    {"sphere_set_disagreement_steps", S::kAuxUav, "", true,
     "states at which the covering spheres and the true shapes disagree on this UAV's occlusion (their list: "
     "sphere_set_disagreement_states)", true,
     [](const RunMetrics& m, std::size_t u) { return static_cast<double>(m.aux[u - 1].sphere_set_disagreements.size()); }},
};

const char* scope_name(MetricScope s) {
  switch (s) {
    case S::kRun: return "run";
    case S::kEveryUav: return "every UAV";
    case S::kAuxUav: return "aux UAVs";
  }
  return "";
}

}  // namespace

std::span<const MetricRow> metric_table() { return kRows; }

const MetricRow* find_metric(const std::string& name, bool per_uav) {
  for (const MetricRow& row : kRows)
    if (name == row.name && (row.scope != S::kRun) == per_uav) return &row;
  return nullptr;
}

std::string metric_table_markdown() {
  const auto cell = [](const std::string& text) {
    std::string out;
    for (char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
    return out;
  };
  std::ostringstream md;
  md << "| metric | scope | unit | type | meaning |\n|---|---|---|---|---|\n";
  for (const MetricRow& row : kRows)
    md << "| `" << row.name << "` | " << scope_name(row.scope) << " | " << (*row.unit ? row.unit : "—") << " | "
       << (row.integer ? "integer" : "real") << " | " << cell(row.meaning) << " |\n";
  return md.str();
}

}  // namespace sightline
