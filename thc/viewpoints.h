// Best viewpoints of the auxiliary UAVs around the main UAV (paper Section IV-A, after Dufek et
// al. 2021): reachability -> front and top views, manipulability -> right and top views, with
// "front" and "right" relative to the main UAV's horizontal heading.
#pragma once

#include <numbers>
#include <vector>

#include "core/scenario.h"
#include "core/types.h"

namespace sightline::thc {

/// Elevation of each view above the main UAV's horizontal plane. The paper gives no angles;
/// these defaults keep the horizontal views slightly above the main UAV (ground clutter stays
/// out of the picture) and the top view high but not at the zenith (where the heading would not
/// matter and the camera would look straight down through the rotor wash).
struct ViewpointParams {
  double front_elevation_rad = 20.0 * std::numbers::pi / 180.0;  ///< front and back views
  double right_elevation_rad = 20.0 * std::numbers::pi / 180.0;  ///< right and left views
  double top_elevation_rad = 70.0 * std::numbers::pi / 180.0;    ///< top view (behind, looking over)
};

enum class View { kFront, kRight, kTop, kLeft, kBack };

/// Number of distinct views in one round.
inline constexpr int kViewsPerRound = 5;

/// The view of each aux UAV, in aux order: reachability front, top, right, left, back;
/// manipulability right, top, front, left, back. Beyond five aux UAVs the sequence repeats;
/// aux i belongs to round i / 5 (see view_round and viewpoint), which makes every point distinct.
/// Requires num_aux >= 0.
std::vector<View> views_for(MainTask task, int num_aux);

/// Round of aux UAV number aux_index (0-based): aux_index / kViewsPerRound.
inline int view_round(int aux_index) { return aux_index / kViewsPerRound; }

/// Unit horizontal vector along direction's xy part; the fallback's xy part when |direction_xy|
/// is below 1e-6 (a hovering main UAV), and +x when both are.
Vec3 horizontal_heading(const Vec3& direction, const Vec3& fallback);

/// The viewpoint of `view` at distance alpha_m from main_p. heading is horizontal and unit
/// (use horizontal_heading); up is +z; right r = heading x z.
///   front = main + alpha (cos e_f h + sin e_f z),  back = the -h version,
///   right = main + alpha (cos e_r r + sin e_r z),  left = the -r version,
///   top   = main + alpha (-cos e_t h + sin e_t z).
/// Round k >= 1 (more than five aux UAVs) rotates the heading by k * 45 deg about z and raises
/// each elevation e to e + (90 deg - e) k / (k + 2): repeated views stay distinct and still at
/// distance alpha, climbing toward (never reaching) the zenith.
Vec3 viewpoint(View view, const Vec3& main_p, const Vec3& heading, double alpha_m, const ViewpointParams& params,
               int round = 0);

/// All viewpoints for num_aux aux UAVs: viewpoint(views_for(task, n)[i], ..., view_round(i)).
std::vector<Vec3> viewpoints_for(MainTask task, int num_aux, const Vec3& main_p, const Vec3& heading,
                                 double alpha_m, const ViewpointParams& params);

const char* to_string(View view);

}  // namespace sightline::thc
