#include "experiments/paper_values.h"

#include <array>
#include <map>
#include <tuple>

#include "experiments/variant.h"

namespace sightline {
namespace {

using Key = std::tuple<std::string, std::string, std::string, std::string, std::string>;

const std::array<const char*, 5> kScenarios = {"s1_trees", "s2_flying_obstacles", "s3_tall_trees",
                                               "s4_task_switch", "s5_figure_eight"};

std::map<Key, double> build() {
  std::map<Key, double> v;
  // Table II: % of time occluded, Task 3 inactive -> active.
  const double los_off[5] = {40.25, 44.00, 41.50, 44.75, 8.67};
  const double los_on[5] = {30.25, 0.00, 1.50, 12.75, 6.33};
  // Table III: distance error (m), Task 2 inactive -> active; [scenario][aux][max, mean].
  const double dist_off[5][2][2] = {{{1.14, 0.55}, {0.99, 0.40}}, {{0.71, 0.42}, {0.67, 0.43}},
                                    {{0.99, 0.33}, {1.20, 0.44}}, {{2.43, 0.56}, {0.78, 0.40}},
                                    {{0.74, 0.34}, {1.38, 0.41}}};
  const double dist_on[5][2][2] = {{{0.57, 0.16}, {0.79, 0.17}}, {{0.46, 0.16}, {0.78, 0.31}},
                                   {{0.53, 0.23}, {1.18, 0.39}}, {{1.66, 0.53}, {1.03, 0.35}},
                                   {{1.23, 0.34}, {0.40, 0.12}}};
  // Table IV: path length (m) per UAV [main, aux1, aux2] and % occluded, PID -> PIC.
  const double path_pid[5][3] = {{17.71, 25.71, 32.76}, {17.51, 17.76, 23.55},
                                 {22.53, 27.31, 22.58}, {23.07, 48.16, 23.07},
                                 {55.20, 55.74, 55.20}};
  const double path_pic[5][3] = {{16.34, 20.57, 22.06}, {14.74, 16.31, 18.89},
                                 {19.59, 22.44, 24.98}, {22.17, 29.29, 27.32},
                                 {54.67, 62.68, 57.04}};
  const double occl_pid[5] = {27.0, 4.67, 5.25, 34.5, 21.44};
  const double occl_pic[5] = {30.25, 0.0, 1.5, 12.75, 6.33};
  const char* uavs[3] = {"main", "aux1", "aux2"};
  const char* dist_metrics[2] = {"distance_error_max_m", "distance_error_mean_m"};
  for (int s = 0; s < 5; ++s) {
    const std::string sc = kScenarios[s];
    v[{"los", sc, "", "occluded_percent", to_string(Variant::kNoLos)}] = los_off[s];
    v[{"los", sc, "", "occluded_percent", to_string(Variant::kFull)}] = los_on[s];
    v[{"los", sc, "", "occluded_percent", to_string(Variant::kPaperLos)}] = los_on[s];  // the like-for-like reference
    v[{"los", sc, "", "occluded_percent", to_string(Variant::kPredictiveLos)}] = los_on[s];  // Task 3 active, too
    for (int a = 0; a < 2; ++a)
      for (int m = 0; m < 2; ++m) {
        v[{"distance", sc, uavs[a + 1], dist_metrics[m], to_string(Variant::kNoDistance)}] = dist_off[s][a][m];
        v[{"distance", sc, uavs[a + 1], dist_metrics[m], to_string(Variant::kFull)}] = dist_on[s][a][m];
      }
    for (int u = 0; u < 3; ++u) {
      v[{"pic", sc, uavs[u], "path_length_m", to_string(Variant::kPid)}] = path_pid[s][u];
      v[{"pic", sc, uavs[u], "path_length_m", to_string(Variant::kFull)}] = path_pic[s][u];
    }
    v[{"pic", sc, "", "occluded_percent", to_string(Variant::kPid)}] = occl_pid[s];
    v[{"pic", sc, "", "occluded_percent", to_string(Variant::kFull)}] = occl_pic[s];
  }
  return v;
}

}  // namespace

std::optional<double> paper_value(const std::string& table, const std::string& scenario,
                                  const std::string& uav, const std::string& metric,
                                  const std::string& variant) {
  static const std::map<Key, double> values = build();
  const auto it = values.find({table, scenario, uav, metric, variant});
  if (it == values.end()) return std::nullopt;
  return it->second;
}

}  // namespace sightline
