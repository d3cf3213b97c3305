// Exact geometry of the camera's field of view (docs/model.md, "Camera and occlusion"; paper Section IV-B).
//
// The FoV of an aux UAV is the finite solid cone with apex at the aux UAV, axis toward the main
// UAV, half-angle theta/2, cut by the plane through the main UAV perpendicular to the axis.
#pragma once

#include <vector>

#include "core/types.h"

namespace sightline {

struct FovCone {
  Vec3 apex = Vec3::Zero();            ///< the aux UAV's position
  Vec3 axis = Vec3::UnitX();           ///< unit vector from apex toward the main UAV
  double length_m = 1.0;               ///< distance apex -> main UAV (height of the cone)
  double half_angle_rad = 0.26;        ///< theta / 2
};

/// The cone looking from `aux` at `main`. Requires aux != main.
FovCone make_fov_cone(const Vec3& aux, const Vec3& main, double half_angle_rad);

/// The paper's construction for one spherical obstacle (Fig. 2, Theorem 1):
/// p1 = point of the LoS segment closest to the obstacle center c;
/// p2 = point of the cone's surface on the ray from p1 toward c (the cone radius at p1);
/// p3 = point of the sphere's surface on that ray nearest to p1.
/// los_clearance_m = signed ||p3 - p2||: positive when p2 lies outside the sphere (cases 1-2),
/// negative when p2 lies inside it (case 3). When c lies on the axis the direction is undefined
/// and an arbitrary perpendicular is used.
///
/// Precisely: with h = ||c - p1|| and rho = t1 tan(half_angle) the cone radius at p1's axial
/// coordinate t1, p2 = p1 + rho * direction, p3 = c - radius * direction and
/// los_clearance_m = h - radius - rho (= the paper's ||q3 - q1|| - ||q2 - q1||, whose magnitude
/// is ||p3 - p2||). It is also negative when the sphere's section lies wholly inside the cone
/// (rho >= h + radius, p2 beyond the sphere): the paper's case 3 condition.
/// When the projection of c falls beyond an end of the LoS, p1 is that end and `direction` runs
/// from it straight to c (no longer perpendicular to the LoS); at the apex this makes the
/// clearance the apex's distance to the sphere. The clearance is continuous in c.
/// What holds for the finite cone (tested): clearance > radius (1/cos(half_angle) - 1) implies
/// no intersection; clearance <= 0 with p1 inside the segment or at the apex implies an
/// intersection. A positive clearance alone (case 1) does NOT imply that the cone misses the
/// sphere, since the cone widens past p1: use cone_intersects_sphere for occlusion.
struct LosPoints {
  Vec3 p1, p2, p3;
  Vec3 direction;          ///< unit vector from p1 toward c, perpendicular to the LoS
  double los_clearance_m;  ///< signed ||p3 - p2||
};
LosPoints los_points(const FovCone& cone, const Vec3& center, double radius);

/// True when the solid cone and the solid sphere share a point (exact).
bool cone_intersects_sphere(const FovCone& cone, const Vec3& center, double radius);

/// Signed distance between the solid cone and the solid sphere: distance from the center to the
/// cone minus the radius when the center is outside the cone, minus (depth of the center inside
/// the cone plus the radius) when it is inside. Negative exactly when they intersect with overlap.
double cone_sphere_clearance(const FovCone& cone, const Vec3& center, double radius);

/// Distance from a point to the solid cone (0 inside).
double distance_to_cone(const FovCone& cone, const Vec3& point);

/// True when the point lies in the solid cone (boundary included).
bool cone_contains(const FovCone& cone, const Vec3& point);

/// True when the aux UAV's view of the main UAV meets one of `obstacles` (centers as given), as
/// the metrics judge occlusion: the exact cone-sphere test, and for a zero-length cone (aux on
/// the main UAV) whether that point lies in an obstacle.
bool view_occluded(const Vec3& aux, const Vec3& main, double half_angle_rad, const std::vector<Obstacle>& obstacles);

/// Volume of (cone /\ sphere) in m^3, by slicing along the axis: each slice is the lens of the
/// cone's section disk and the sphere's section disk, integrated with Gauss-Legendre on the axial
/// interval where both exist (split where the integrand is not smooth).
/// Pieces where one section disk contains the other are integrated in closed form; lens pieces
/// by adaptive Gauss-Kronrod after a substitution that removes the tangency singularities.
/// Absolute accuracy about 1e-11 times the smaller of the two bodies' volumes.
double intersection_volume(const FovCone& cone, const Vec3& center, double radius);

/// Area of the intersection of two disks with radii r1, r2 whose centers are d apart.
double lens_area(double r1, double r2, double d);

}  // namespace sightline
