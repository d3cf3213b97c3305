#include "thc/viewpoints.h"

#include <cmath>

#include <Eigen/Geometry>

#include "core/error.h"

namespace sightline::thc {

std::vector<View> views_for(MainTask task, int num_aux) {
  SIGHTLINE_CHECK(num_aux >= 0, "views_for: num_aux: must be >= 0 (got ", num_aux, ")");
  static constexpr View kReach[kViewsPerRound] = {View::kFront, View::kTop, View::kRight, View::kLeft, View::kBack};
  static constexpr View kManip[kViewsPerRound] = {View::kRight, View::kTop, View::kFront, View::kLeft, View::kBack};
  const View* order = task == MainTask::kReachability ? kReach : kManip;
  std::vector<View> views(static_cast<size_t>(num_aux));
  for (int i = 0; i < num_aux; ++i) views[i] = order[i % kViewsPerRound];
  return views;
}

Vec3 horizontal_heading(const Vec3& direction, const Vec3& fallback) {
  constexpr double kTiny = 1e-6;
  for (const Vec3* d : {&direction, &fallback}) {
    const Vec3 xy(d->x(), d->y(), 0.0);
    const double n = xy.norm();
    if (std::isfinite(n) && n > kTiny) return xy / n;
  }
  return Vec3::UnitX();
}

Vec3 viewpoint(View view, const Vec3& main_p, const Vec3& heading, double alpha_m, const ViewpointParams& params,
               int round) {
  SIGHTLINE_CHECK(round >= 0, "viewpoint: round: must be >= 0 (got ", round, ")");
  constexpr double kHalfPi = std::numbers::pi / 2.0;
  Vec3 h = heading;
  if (round > 0) {
    const double yaw = round * std::numbers::pi / 4.0;
    h = Vec3(std::cos(yaw) * heading.x() - std::sin(yaw) * heading.y(),
             std::sin(yaw) * heading.x() + std::cos(yaw) * heading.y(), 0.0);
  }
  const Vec3 z = Vec3::UnitZ();
  const Vec3 r = h.cross(z);
  Vec3 horizontal = h;
  double elevation = 0.0;
  switch (view) {
    case View::kFront: horizontal = h; elevation = params.front_elevation_rad; break;
    case View::kBack: horizontal = -h; elevation = params.front_elevation_rad; break;
    case View::kRight: horizontal = r; elevation = params.right_elevation_rad; break;
    case View::kLeft: horizontal = -r; elevation = params.right_elevation_rad; break;
    case View::kTop: horizontal = -h; elevation = params.top_elevation_rad; break;
  }
  if (round > 0) elevation += (kHalfPi - elevation) * round / (round + 2.0);
  return main_p + alpha_m * (std::cos(elevation) * horizontal + std::sin(elevation) * z);
}

std::vector<Vec3> viewpoints_for(MainTask task, int num_aux, const Vec3& main_p, const Vec3& heading,
                                 double alpha_m, const ViewpointParams& params) {
  const std::vector<View> views = views_for(task, num_aux);
  std::vector<Vec3> points;
  points.reserve(views.size());
  for (int i = 0; i < num_aux; ++i) points.push_back(viewpoint(views[i], main_p, heading, alpha_m, params, view_round(i)));
  return points;
}

const char* to_string(View view) {
  switch (view) {
    case View::kFront: return "front";
    case View::kRight: return "right";
    case View::kTop: return "top";
    case View::kLeft: return "left";
    case View::kBack: return "back";
  }
  return "?";
}

}  // namespace sightline::thc
