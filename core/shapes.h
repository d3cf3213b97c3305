// Obstacles of other shapes than spheres, and the sphere sets that stand for them in the
// controllers (docs/model.md, "Shapes as sphere sets").
//
// A scenario's `shapes` are capsules (trunks, poles), boxes (buildings, walls; yawed about z) and
// trees (a capsule trunk and an axis-aligned ellipsoid canopy). The controllers see each shape
// as a covering set of spheres made once, at load time; the metrics judge collisions, occlusion
// and the view's intersection volume against the true shapes.
//
// A covering set S of shape K at tolerance tau satisfies, by construction:
//   covering:   every point of K lies in some sphere of S (edges and corners included);
//   protrusion: every point of every sphere of S lies within tau of K.
// Both follow from one fact: a ball of radius depth(x) about a point x of K lies in K, so a
// sphere about x of radius R reaches at most R - depth(x) outside K.
#pragma once

#include <vector>

#include "core/geometry.h"
#include "core/types.h"

namespace sightline {

enum class ShapeType { kCapsule, kBox, kTree };

/// The points within radius_m of the segment a-b.
struct Capsule {
  Vec3 a = Vec3::Zero();
  Vec3 b = Vec3::UnitZ();
  double radius_m = 0.5;
};

/// A box of half extents (x, y, z) about its center, turned by yaw_deg about +z.
struct Box {
  Vec3 center = Vec3::Zero();
  Vec3 half_extents_m = Vec3::Ones();
  double yaw_deg = 0.0;
};

/// The axis-aligned ellipsoid sum_i ((p_i - center_i) / semi_axes_m_i)^2 <= 1.
struct Ellipsoid {
  Vec3 center = Vec3::Zero();
  Vec3 semi_axes_m = Vec3::Ones();
};

/// One obstacle shape at t = 0, moving rigidly at constant velocity as spheres do.
struct Shape {
  ShapeType type = ShapeType::kCapsule;
  Capsule capsule;     ///< kCapsule; a kTree's trunk
  Box box;             ///< kBox
  Ellipsoid canopy;    ///< a kTree's canopy
  Vec3 velocity = Vec3::Zero();  ///< m/s

  /// The shape translated by velocity * t_s.
  Shape at(double t_s) const;
};

/// "capsule", "box" or "tree" (the JSON names).
const char* to_string(ShapeType type);

/// Euclidean distance from p to the solid shape; 0 inside.
double distance_to_shape(const Shape& shape, const Vec3& p);

/// Signed distance: distance_to_shape outside, minus the depth below the surface inside (for a
/// tree, the larger of its parts' depths). Exact for capsules and boxes; for an ellipsoid the
/// nearest surface point is found by bisection to within 1e-12 of the semi-axes.
double signed_distance_to_shape(const Shape& shape, const Vec3& p);

/// True when the solid FoV cone and the solid shape share a point: GJK on the cone and each convex
/// part of the shape, with closed-form support functions.
bool cone_intersects_shape(const FovCone& cone, const Shape& shape);

/// The volume of (cone /\ shape) with a bound on its error: |true - volume_m3| <= error_bound_m3.
struct BoundedVolume {
  double volume_m3 = 0;
  double error_bound_m3 = 0;
};
/// By adaptive octree cubature over the shape's bounding box: a cell that the signed distances of
/// the cone and the shape place wholly inside both counts whole, one wholly outside either counts
/// nothing, and a cell still undecided at the finest level counts half, so the error is at most
/// half the undecided cells' volume. Refines until that bound is at most rel_tol times the smaller
/// of the two bodies' volumes, or to kMaxVolumeDepth levels.
BoundedVolume intersection_volume(const FovCone& cone, const Shape& shape, double rel_tol = 1e-3);
inline constexpr int kMaxVolumeDepth = 9;

/// One sphere of a covering set.
struct Sphere {
  Vec3 center = Vec3::Zero();
  double radius = 1.0;
};

/// The covering set of `shape` at tolerance tau (> 0), deterministic. Constructions
/// (docs/model.md, "Shapes as sphere sets"):
///   capsule: n = ceil(L / s) + 1 spheres of radius r + tau evenly on the axis, L = |b - a|,
///            s = 2 sqrt(2 r tau + tau^2);
///   box:     its 27 regions (8 corners, 12 edges, 6 faces, the core) for a layer thickness T,
///            each cut into a grid of cells whose circumscribed spheres reach at most tau beyond
///            the box; T is the candidate giving the fewest spheres;
///   tree:    its trunk's capsule set, then its canopy's: spheres about a grid on the canopy's
///            medial region (in the plane of its two longest axes), of radius depth + tau, the
///            grid's points within tau / 2 of every point of that region.
std::vector<Sphere> covering_spheres(const Shape& shape, double tolerance_m);

/// The number of spheres covering_spheres gives, without making them (to refuse a shape whose
/// set exceeds the scene's cap before building it).
long long covering_sphere_count(const Shape& shape, double tolerance_m);

}  // namespace sightline
