// Randomized scenario families: the optional `randomize` block of a scenario file (docs/experiments.md,
// "Random scenario families"). A family is a scenario plus distributions; each seed draws one
// instance from a counter-based generator keyed by the seed alone, so every variant, thread
// count and shard of that seed flies the same instance (common random numbers).
//
// Block layout (every key optional):
//   parameters {NAME: number, ...}   values referred to as "$NAME" anywhere else in the block,
//                                    and set from outside as `scenario[NAME=value]`;
//   obstacles {center, velocity: SPREAD3, radius: SPREAD1}   jitter of the listed obstacles;
//   main {start, waypoints: SPREAD3, operator_noise_mps2: [lo, hi]};
//   aux {start: SPREAD3};
//   generate {count | density_per_m3, region {min, max}, radius_m [lo, hi], height_m [lo, hi],
//             trees, canopy_m [lo, hi]}   obstacles added to the listed ones: spheres with their
//                                    centre's altitude in height_m, or trees (trees: true), columns of
//                                    spheres stacked from region.min's altitude to a height in height_m;
//                                    with canopy_m, trees are shapes (core/shapes.h): a trunk of radius
//                                    radius_m up to the centre of an ellipsoid canopy of horizontal
//                                    semi-axis in canopy_m and vertical kCanopyAspect times that, the
//                                    tree's top at its height;
//   street {x_m [lo, hi], y_m, width_m, height_m, length_m, depth_m, gap_m [lo, hi]}   a street
//                                    canyon of box buildings (shapes) along x, centred on y = y_m:
//                                    on each side a row from x_m.lo, each building of frontage length_m,
//                                    depth depth_m and height height_m, then a gap in gap_m, while the
//                                    building ends before x_m.hi; the facades are width_m apart;
//   max_redraws                      instances redrawn before the run fails (default 100).
// SPREAD3 is {"uniform": W} (uniform in [-W, W]) or {"normal": S, "clip_sd": C} (normal with
// std S, truncated at C std, default 2); W and S are a number or 3 numbers, >= 0. SPREAD1 takes
// one number.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/types.h"

namespace sightline {

struct Scenario;  // core/scenario.h

/// A symmetric jitter added to a value, per axis.
struct Spread {
  enum class Kind { kNone, kUniform, kNormal };
  Kind kind = Kind::kNone;
  Vec3 width = Vec3::Zero();  ///< half-width (uniform) or standard deviation (normal)
  double clip_sd = 2.0;       ///< normal only: truncation, in standard deviations

  bool active() const { return kind != Kind::kNone; }
  /// The largest offset a draw can give on axis i.
  double max_offset(int i) const { return kind == Kind::kUniform ? width[i] : width[i] * clip_sd; }
};

struct Range {
  double lo = 0, hi = 0;
};

/// Obstacles drawn afresh for every instance.
struct ObstacleGenerator {
  int count = 0;  ///< "count", or "density_per_m3" times the region's volume, rounded
  Vec3 region_min = Vec3::Zero(), region_max = Vec3::Zero();
  Range radius_m;
  Range height_m;  ///< spheres: the centre's altitude; trees: the tree's height above region_min.z
  bool trees = false;
  bool tree_shapes = false;  ///< trees as shapes ("canopy_m" given)
  Range canopy_m;            ///< a tree shape's canopy: horizontal semi-axis
};

/// A tree shape's canopy: vertical semi-axis over horizontal.
inline constexpr double kCanopyAspect = 1.25;

/// Box buildings drawn afresh for every instance, in two rows along x.
struct StreetGenerator {
  Range x_m;          ///< where the rows run
  double y_m = 0;     ///< the street's centre line
  Range width_m;      ///< between the facades
  Range height_m, length_m, depth_m, gap_m;
};

struct ScenarioFamily {
  std::vector<std::pair<std::string, double>> parameters;  ///< declared, with the values in effect
  Spread obstacle_center, obstacle_velocity, obstacle_radius;
  Spread main_start, waypoints, aux_start;
  bool operator_noise_random = false;
  Range operator_noise_mps2;
  bool generates = false;
  ObstacleGenerator generate;
  bool street = false;
  StreetGenerator streets;
  int max_redraws = 100;
  nlohmann::json block;  ///< the block with parameters substituted: hashed and written by `sample`
};

/// Largest accepted max_redraws.
inline constexpr int kMaxRedraws = 10'000;
/// Above this fraction of the region's volume filled by generated spheres, a density cannot fit.
inline constexpr double kMaxFillFraction = 0.3;

/// Reads the `randomize` block of `s` (already parsed otherwise), with `overrides` replacing
/// declared parameters. Throws InputError "<source>: <json path>: <problem> (got <value>)".
ScenarioFamily parse_family(const nlohmann::json& block, const Scenario& s,
                            const std::vector<std::pair<std::string, double>>& overrides);

/// The instance of `family` (a scenario with a family) for `seed`, and how many draws were
/// rejected before it: starts inside an obstacle or shape or its safety margin, starts outside the world
/// or coinciding, waypoints outside the world, or the main route (start through the waypoints)
/// within an obstacle's or a shape's safety margin (static ones; moving ones may cross it). Past
/// max_redraws it throws InputError naming the scenario and the seed. A scenario without a
/// family is returned as it is, with 0 redraws.
Scenario draw_instance(const Scenario& family, std::uint64_t seed, int* redraws = nullptr);

/// Why `s` is not a valid instance ("" when it is): the check draw_instance applies.
std::string instance_problem(const Scenario& s);

}  // namespace sightline
