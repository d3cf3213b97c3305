// Exact FoV geometry against closed forms, brute force and Monte Carlo (docs/model.md, "Metrics").
#include "core/geometry.h"

#include <gtest/gtest.h>

#include "tests/uniform.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <limits>
#include <numbers>
#include <vector>

#include "core/error.h"

namespace sightline {
namespace {

constexpr double kPi = std::numbers::pi;

using sightline::testing::Uniform;

struct Case {
  FovCone cone;
  Vec3 center;
  double radius;
};

// A random cone in general position and a sphere placed around it, often cutting its surface.
Case random_case(Uniform& u) {
  const Vec3 apex(u.in(-2, 2), u.in(-2, 2), u.in(-2, 2));
  const Vec3 axis = u.unit();
  const double length = u.in(1.0, 10.0);
  const double half_angle = u.in(5.0, 60.0) * kPi / 180.0;
  Case c{make_fov_cone(apex, apex + length * axis, half_angle), Vec3::Zero(), u.in(0.2, 3.2)};
  const double t = u.in(-0.2, 1.2) * length;
  const Vec3 perp = axis.cross(u.unit()).normalized();
  const double offset = u.next() * (std::max(t, 0.0) * std::tan(half_angle) + 1.5 * c.radius);
  c.center = apex + t * axis + offset * perp;
  return c;
}

double sphere_volume(double r) { return 4.0 / 3.0 * kPi * r * r * r; }
double cone_volume(const FovCone& cone) {
  const double k = std::tan(cone.half_angle_rad);
  return kPi / 3.0 * k * k * std::pow(cone.length_m, 3);
}

// ---- Independent reference for the volume: the same slicing (Cavalieri), but the pieces are
// found by a dense scan plus bisection on the slice's form, and each piece is integrated by a
// composite 5-point Gauss rule on many panels after a smoothstep substitution that flattens its
// endpoint singularities. The many small panels also resolve near-tangency features inside a
// piece, which a single high-order rule would miss.
int slice_form(double t, double tc, double d, double r, double k) {
  const double s = std::sqrt(std::max(0.0, r * r - (t - tc) * (t - tc)));
  const double rho = k * t;
  if (rho + s <= d) return 0;
  if (s >= rho + d) return 1;
  if (rho >= s + d) return 2;
  return 3;
}

double reference_volume(const FovCone& cone, const Vec3& center, double r) {
  const Vec3 rel = center - cone.apex;
  const double tc = rel.dot(cone.axis);
  const double d = (rel - tc * cone.axis).norm();
  const double k = std::tan(cone.half_angle_rad);
  const double a = std::max(0.0, tc - r), b = std::min(cone.length_m, tc + r);
  if (a >= b) return 0.0;
  const auto f = [&](double t) {
    const double s = std::sqrt(std::max(0.0, r * r - (t - tc) * (t - tc)));
    return lens_area(k * t, s, d);
  };
  constexpr int kScan = 20000;
  std::vector<double> cuts{a};
  double t_prev = a + 0.5 * (b - a) / kScan;
  int form_prev = slice_form(t_prev, tc, d, r, k);
  for (int i = 1; i < kScan; ++i) {
    const double t = a + (b - a) * (i + 0.5) / kScan;
    const int form = slice_form(t, tc, d, r, k);
    if (form != form_prev) {
      double lo = t_prev, hi = t;
      for (int it = 0; it < 200 && lo < hi; ++it) {
        const double m = 0.5 * (lo + hi);
        if (m <= lo || m >= hi) break;
        (slice_form(m, tc, d, r, k) == form_prev ? lo : hi) = m;
      }
      cuts.push_back(0.5 * (lo + hi));
      form_prev = form;
    }
    t_prev = t;
  }
  cuts.push_back(b);
  static constexpr double kX[5] = {-0.9061798459386640, -0.5384693101056831, 0.0,
                                   0.5384693101056831, 0.9061798459386640};
  static constexpr double kW[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                                   0.4786286704993665, 0.2369268850561891};
  constexpr int kPanels = 10000;
  double total = 0.0;
  for (size_t i = 0; i + 1 < cuts.size(); ++i) {
    const double lo = cuts[i], span = cuts[i + 1] - lo;
    double sum = 0.0;
    for (int p = 0; p < kPanels; ++p) {
      for (int j = 0; j < 5; ++j) {
        const double x = (p + 0.5 + 0.5 * kX[j]) / kPanels;
        sum += kW[j] * 6.0 * x * (1.0 - x) * f(lo + span * x * x * (3.0 - 2.0 * x));
      }
    }
    total += sum * 0.5 / kPanels * span;
  }
  return total;
}

// Minimum distance from p to a dense sampling of the cone's surface (slant surface and cap).
double brute_distance_to_surface(const FovCone& cone, const Vec3& p, int n) {
  const Vec3 e1 = cone.axis.unitOrthogonal();
  const Vec3 e2 = cone.axis.cross(e1);
  const double k = std::tan(cone.half_angle_rad);
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= n; ++i) {
    const double t = cone.length_m * i / n;
    for (int j = 0; j < 4 * n; ++j) {
      const double phi = 2.0 * kPi * j / (4 * n);
      const Vec3 radial = std::cos(phi) * e1 + std::sin(phi) * e2;
      best = std::min(best, (cone.apex + t * cone.axis + t * k * radial - p).norm());  // slant
      const double rho = cone.length_m * k * i / n;
      best =
          std::min(best, (cone.apex + cone.length_m * cone.axis + rho * radial - p).norm());  // cap
    }
  }
  return best;
}

TEST(FovCone, MakeFovConeAndRejectsBadInput) {
  const FovCone cone = make_fov_cone(Vec3(1, 2, 3), Vec3(1, 2, 7), 0.3);
  EXPECT_NEAR((cone.axis - Vec3(0, 0, 1)).norm(), 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(cone.length_m, 4.0);
  EXPECT_EQ(cone.apex, Vec3(1, 2, 3));
  EXPECT_THROW(make_fov_cone(Vec3(1, 1, 1), Vec3(1, 1, 1), 0.3), InputError);
  EXPECT_THROW(make_fov_cone(Vec3(0, 0, 0), Vec3(1, 0, 0), 0.0), InputError);
  EXPECT_THROW(make_fov_cone(Vec3(0, 0, 0), Vec3(1, 0, 0), kPi / 2), InputError);
}

TEST(LensArea, ClosedForms) {
  EXPECT_EQ(lens_area(1.0, 2.0, 3.5), 0.0);
  EXPECT_EQ(lens_area(1.0, 2.0, 3.0), 0.0);                // external tangency
  EXPECT_DOUBLE_EQ(lens_area(1.0, 2.0, 0.5), kPi);         // small disk inside
  EXPECT_DOUBLE_EQ(lens_area(3.0, 1.5, 1.5), kPi * 2.25);  // internal tangency
  EXPECT_EQ(lens_area(0.0, 2.0, 0.1), 0.0);
  // Two unit disks one radius apart: 2 pi / 3 - sqrt(3) / 2.
  EXPECT_NEAR(lens_area(1.0, 1.0, 1.0), 2.0 * kPi / 3.0 - std::sqrt(3.0) / 2.0, 1e-15);
  // Symmetric in the radii.
  EXPECT_NEAR(lens_area(0.7, 1.3, 1.1), lens_area(1.3, 0.7, 1.1), 1e-15);
}

TEST(LensArea, MatchesNumericIntegral) {
  // Area by Cavalieri along the line of centers: the overlap of two chords centered on it.
  Uniform u(11, 0);
  for (int i = 0; i < 40; ++i) {
    const double r1 = u.in(0.1, 3.0), r2 = u.in(0.1, 3.0);
    const double d = u.in(std::abs(r1 - r2), r1 + r2);
    const double lo = std::max(-r1, d - r2), hi = std::min(r1, d + r2);
    constexpr int kN = 400000;
    double sum = 0.0;
    for (int j = 0; j < kN; ++j) {
      const double x = lo + (hi - lo) * (j + 0.5) / kN;
      sum += 2.0 * std::min(std::sqrt(std::max(0.0, r1 * r1 - x * x)),
                            std::sqrt(std::max(0.0, r2 * r2 - (x - d) * (x - d))));
    }
    const double numeric = sum * (hi - lo) / kN;
    EXPECT_NEAR(lens_area(r1, r2, d), numeric, 1e-7 * kPi * std::min(r1, r2) * std::min(r1, r2))
        << "r1 " << r1 << " r2 " << r2 << " d " << d;
  }
}

TEST(DistanceToCone, KnownPoints) {
  const double a = 0.4, k = std::tan(a);
  const FovCone cone = make_fov_cone(Vec3(0, 0, 0), Vec3(5, 0, 0), a);
  EXPECT_EQ(distance_to_cone(cone, Vec3(2, 0.5, 0)), 0.0);          // inside
  EXPECT_NEAR(distance_to_cone(cone, Vec3(-3, 0, 0)), 3.0, 1e-15);  // behind the apex
  EXPECT_NEAR(distance_to_cone(cone, Vec3(7, 1, 0)), 2.0, 1e-15);   // beyond the cap
  EXPECT_NEAR(distance_to_cone(cone, Vec3(7, 0, 5 * k + 1)), std::sqrt(5.0),
              1e-14);  // beyond the rim
  EXPECT_NEAR(distance_to_cone(cone, Vec3(2, 0, 2 * k + 1)), std::cos(a),
              1e-14);  // beside the slant
  EXPECT_TRUE(cone_contains(cone, Vec3(2, 0.5, 0)));
  EXPECT_FALSE(cone_contains(cone, Vec3(5.01, 0, 0)));
  EXPECT_FALSE(cone_contains(cone, Vec3(-0.01, 0, 0)));
}

TEST(DistanceToCone, MatchesBruteForce) {
  Uniform u(12, 0);
  for (int i = 0; i < 30; ++i) {
    const Case c = random_case(u);
    const Vec3 p = c.center + c.radius * u.unit();
    const double exact = distance_to_cone(c.cone, p);
    const double surface = brute_distance_to_surface(c.cone, p, 200);
    // Sampling resolution: neighbouring samples are at most this far apart.
    const double spacing =
        c.cone.length_m / std::cos(c.cone.half_angle_rad) * (1.0 / 200 + kPi / 400);
    if (cone_contains(c.cone, p)) {
      EXPECT_EQ(exact, 0.0);
      // Depth below the surface = (-clearance) of a zero-radius sphere.
      const double depth = -cone_sphere_clearance(c.cone, p, 0.0);
      EXPECT_LE(depth, surface + 1e-12);
      EXPECT_GE(depth, surface - spacing);
    } else {
      EXPECT_GT(exact, 0.0);
      EXPECT_LE(exact, surface + 1e-12) << "case " << i;
      EXPECT_GE(exact, surface - spacing) << "case " << i;
      EXPECT_NEAR(cone_sphere_clearance(c.cone, p, 0.25), exact - 0.25, 1e-15);
    }
  }
}

TEST(ConeSphere, IntersectionConsistentWithClearanceAndVolume) {
  Uniform u(13, 0);
  int hits = 0, misses = 0;
  for (int i = 0; i < 2000; ++i) {
    const Case c = random_case(u);
    const bool hit = cone_intersects_sphere(c.cone, c.center, c.radius);
    const double clearance = cone_sphere_clearance(c.cone, c.center, c.radius);
    const double volume = intersection_volume(c.cone, c.center, c.radius);
    EXPECT_EQ(hit, clearance <= 0.0) << "case " << i;
    if (hit) {
      ++hits;
      EXPECT_GT(volume, 0.0) << "case " << i;
    } else {
      ++misses;
      EXPECT_EQ(volume, 0.0) << "case " << i;
    }
  }
  EXPECT_GT(hits, 200);  // the generator exercises both outcomes
  EXPECT_GT(misses, 200);
}

TEST(IntersectionVolume, ClosedForms) {
  double max_rel = 0.0;
  const auto check = [&](const FovCone& cone, const Vec3& c, double r, double expected) {
    const double v = intersection_volume(cone, c, r);
    const double rel = expected == 0.0 ? std::abs(v) : std::abs(v - expected) / expected;
    max_rel = std::max(max_rel, rel);
    EXPECT_LE(rel, 1e-6) << "got " << v << " expected " << expected;
  };
  const Vec3 apex(1, -2, 0.5);
  const Vec3 axis = Vec3(1, 2, -2).normalized();
  const Vec3 perp = axis.unitOrthogonal();
  for (const double a : {0.1, 0.26, 0.5, 0.9, 1.3}) {
    const double k = std::tan(a);
    const double length = 6.0;
    const FovCone cone = make_fov_cone(apex, apex + length * axis, a);
    // Sphere wholly inside, off the axis: depth of the center >= r.
    const double tc = 4.0, r = 0.45 * std::min(tc * std::sin(a), length - tc);
    check(cone, apex + tc * axis + 0.5 * (tc * k - r / std::cos(a)) * perp, r, sphere_volume(r));
    // Cone wholly inside the sphere.
    check(cone, apex + 3.0 * axis + 0.2 * perp, 1.2 * std::hypot(3.0, length * k) + 0.2,
          cone_volume(cone));
    // Spherical sector: center at the apex, r < L.
    check(cone, apex, 2.5, 2.0 / 3.0 * kPi * std::pow(2.5, 3) * (1.0 - std::cos(a)));
    // Half ball: center at the main UAV, r <= L sin(a) so the half with t <= L is inside.
    const double rh = 0.9 * length * std::sin(a);
    if (rh < length) check(cone, apex + length * axis, rh, 0.5 * sphere_volume(rh));
    // Spherical cap: a ball inside the infinite cone that crosses the cap plane by h.
    const double rc = 0.3 * length * std::sin(a), h = 0.7 * rc;
    check(cone, apex + (length + rc - h) * axis, rc, kPi * h * h * (3.0 * rc - h) / 3.0);
    // Disjoint: beside the slant surface, behind the apex, beyond the cap.
    check(cone, apex + 3.0 * axis + (3.0 * k + 1.0 / std::cos(a)) * perp, 0.99, 0.0);
    check(cone, apex - 2.0 * axis, 1.9, 0.0);
    check(cone, apex + (length + 1.0) * axis, 0.999, 0.0);
  }
  std::cout << "[ closed forms ] max relative error " << max_rel << "\n";
}

TEST(IntersectionVolume, MatchesIndependentQuadrature) {
  Uniform u(14, 0);
  double max_rel = 0.0;
  int n = 0;
  while (n < 100) {
    const Case c = random_case(u);
    const double v = intersection_volume(c.cone, c.center, c.radius);
    if (v <= 0.0) continue;
    ++n;
    const double ref = reference_volume(c.cone, c.center, c.radius);
    const double scale = std::min(sphere_volume(c.radius), cone_volume(c.cone));
    const double rel = std::abs(v - ref) / ref;
    if (ref > 1e-6 * scale) max_rel = std::max(max_rel, rel);
    EXPECT_LE(std::abs(v - ref), 1e-9 * ref + 1e-11 * scale) << "case " << n;
  }
  std::cout << "[ quadrature ] max relative error " << max_rel << " over " << n << " cases\n";
}

TEST(IntersectionVolume, NearTangentConfigurations) {
  // The sphere almost tangent to the slant surface from outside or from inside the wedge, and
  // barely grazing: the places where the lens integrand is least smooth.
  Uniform u(15, 0);
  double max_rel = 0.0;
  for (int i = 0; i < 150; ++i) {
    const double length = u.in(1.0, 10.0), a = u.in(5.0, 60.0) * kPi / 180.0, k = std::tan(a);
    const FovCone cone = make_fov_cone(Vec3::Zero(), Vec3(length, 0, 0), a);
    const double r = u.in(0.5, 3.5), tp = u.in(0.0, length);
    // Upper line y = k t touched from outside the wedge, lower line y = -k t from inside it.
    const bool inside = i % 3 != 0;
    const Vec3 touch(tp, (inside ? -k : k) * tp, 0);
    const Vec3 normal = Vec3(inside ? k : -k, 1, 0) / std::hypot(1.0, k);
    const double closeness = std::pow(10.0, u.in(-8.0, -1.0));  // of r, log-uniform
    const Vec3 c = touch + normal * r * (1.0 + closeness * u.in(-1.0, 1.0));
    const double v = intersection_volume(cone, c, r);
    const double ref = reference_volume(cone, c, r);
    const double scale = std::min(sphere_volume(r), cone_volume(cone));
    if (ref > 1e-6 * scale) max_rel = std::max(max_rel, std::abs(v - ref) / ref);
    EXPECT_LE(std::abs(v - ref), 1e-10 * ref + 1e-12 * scale) << "case " << i;
  }
  std::cout << "[ near tangent ] max relative error " << max_rel << "\n";
}

TEST(IntersectionVolume, MatchesMonteCarlo) {
  constexpr int kCases = 50;
  constexpr int kPoints = 1000000;
  Uniform u(16, 0);
  double max_z = 0.0;
  int n = 0;
  while (n < kCases) {
    const Case c = random_case(u);
    const double exact = intersection_volume(c.cone, c.center, c.radius);
    // Sample the sphere's bounding box; keep cases where the overlap is a visible fraction.
    const double box = std::pow(2.0 * c.radius, 3);
    if (exact < 0.02 * box) continue;
    Uniform points(17, static_cast<uint32_t>(n));
    int64_t inside = 0;
    for (int i = 0; i < kPoints; ++i) {
      const Vec3 p =
          c.center + c.radius * Vec3(points.in(-1, 1), points.in(-1, 1), points.in(-1, 1));
      if ((p - c.center).squaredNorm() <= c.radius * c.radius && cone_contains(c.cone, p)) ++inside;
    }
    const double frac = static_cast<double>(inside) / kPoints;
    const double estimate = box * frac;
    const double std_error = box * std::sqrt(frac * (1.0 - frac) / kPoints);
    const double z = (exact - estimate) / std_error;
    max_z = std::max(max_z, std::abs(z));
    EXPECT_LE(std::abs(z), 4.0) << "case " << n << " exact " << exact << " mc " << estimate;
    ++n;
  }
  std::cout << "[ monte carlo ] max |z| " << max_z << " over " << n << " cases of " << kPoints
            << " points\n";
}

TEST(LosPoints, PaperConstruction) {
  Uniform u(18, 0);
  for (int i = 0; i < 500; ++i) {
    const Case c = random_case(u);
    const FovCone& cone = c.cone;
    const LosPoints lp = los_points(cone, c.center, c.radius);
    const double k = std::tan(cone.half_angle_rad);
    // p1 is the closest point of the LoS segment to the center.
    double best = std::numeric_limits<double>::infinity();
    for (int j = 0; j <= 2000; ++j) {
      best = std::min(best, (cone.apex + cone.length_m * j / 2000.0 * cone.axis - c.center).norm());
    }
    const double h = (c.center - lp.p1).norm();
    EXPECT_LE(h, best + 1e-12);
    EXPECT_GE(h, best - cone.length_m / 2000.0);
    // p3 on the sphere, |clearance| = ||p3 - p2||, direction a unit vector toward the center.
    EXPECT_NEAR((lp.p3 - c.center).norm(), c.radius, 1e-12);
    EXPECT_NEAR(std::abs(lp.los_clearance_m), (lp.p3 - lp.p2).norm(), 1e-12);
    EXPECT_NEAR(lp.direction.norm(), 1.0, 1e-12);
    EXPECT_NEAR((lp.p1 + h * lp.direction - c.center).norm(), 0.0, 1e-12);
    const double t_center = (c.center - cone.apex).dot(cone.axis);
    const bool interior = t_center > 0.0 && t_center < cone.length_m;
    if (interior) {
      // p2 on the lateral surface: in the plane of p1, at the cone's radius from the axis.
      EXPECT_NEAR(lp.direction.dot(cone.axis), 0.0, 1e-9);
      const double t2 = (lp.p2 - cone.apex).dot(cone.axis);
      EXPECT_NEAR(((lp.p2 - cone.apex) - t2 * cone.axis).norm(), t2 * k, 1e-12);
    }
    // Sign: positive => p2 outside the sphere; p2 inside the sphere => negative.
    const bool p2_inside = (lp.p2 - c.center).norm() < c.radius;
    if (lp.los_clearance_m > 0.0) {
      EXPECT_FALSE(p2_inside);
    }
    if (p2_inside) {
      EXPECT_LT(lp.los_clearance_m, 0.0);
    }
    // What holds for the finite cone: a margin of r (sec(a) - 1) guarantees no intersection, and a
    // non-positive clearance inside the segment or at the apex guarantees one.
    const double margin = c.radius * (1.0 / std::cos(cone.half_angle_rad) - 1.0);
    if (lp.los_clearance_m > margin) {
      EXPECT_FALSE(cone_intersects_sphere(cone, c.center, c.radius)) << i;
    }
    if (lp.los_clearance_m <= 0.0 && t_center <= cone.length_m) {
      EXPECT_TRUE(cone_intersects_sphere(cone, c.center, c.radius)) << i;
    }
  }
}

TEST(LosPoints, PositiveClearanceDoesNotImplyFreeView) {
  // The paper's case 1 (||q2 - q1|| < ||q3 - q1||) reasons in the plane through p1 only. The
  // cone widens beyond p1, so a sphere just outside the cone's radius at p1 still meets it.
  const double a = 0.5;
  const FovCone cone = make_fov_cone(Vec3::Zero(), Vec3(10, 0, 0), a);
  const double r = 1.0, t = 4.0;
  const Vec3 c(t, t * std::tan(a) + r + 0.05, 0);
  const LosPoints lp = los_points(cone, c, r);
  EXPECT_NEAR(lp.los_clearance_m, 0.05, 1e-12);
  EXPECT_TRUE(cone_intersects_sphere(cone, c, r));
  EXPECT_GT(intersection_volume(cone, c, r), 0.0);
}

TEST(LosPoints, EndsAndAxis) {
  const FovCone cone = make_fov_cone(Vec3::Zero(), Vec3(0, 0, 5), 0.3);
  // Center on the axis: any perpendicular direction, clearance = -(r + cone radius).
  LosPoints lp = los_points(cone, Vec3(0, 0, 2), 0.5);
  EXPECT_NEAR(lp.direction.dot(cone.axis), 0.0, 1e-15);
  EXPECT_NEAR(lp.los_clearance_m, -0.5 - 2 * std::tan(0.3), 1e-15);
  // Behind the apex: p1 = apex = p2, clearance = the apex's distance to the sphere.
  lp = los_points(cone, Vec3(3, 0, -4), 1.0);
  EXPECT_EQ(lp.p1, Vec3::Zero());
  EXPECT_EQ(lp.p2, Vec3::Zero());
  EXPECT_NEAR(lp.los_clearance_m, 4.0, 1e-15);
  // Beyond the main UAV: p1 = main, ray straight to the center; continuous at the end.
  lp = los_points(cone, Vec3(3, 0, 5 + 1e-9), 1.0);
  EXPECT_NEAR(lp.los_clearance_m, 3.0 - 1.0 - 5 * std::tan(0.3), 1e-8);
  EXPECT_EQ(lp.p1, Vec3(0, 0, 5));
}

}  // namespace
}  // namespace sightline
