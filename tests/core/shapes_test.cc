// Shapes against independent references: covering and protrusion of the sphere sets by random
// points, distances against dense surface samplings, the cone test against a separating-plane
// search and a witness search, the cubature against Monte Carlo.
#include "core/shapes.h"

#include <gtest/gtest.h>

#include "tests/uniform.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <limits>
#include <numbers>
#include <vector>

#include "core/error.h"
#include "core/geometry.h"
#include "core/metrics.h"

namespace sightline {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kSlack = 1e-9;

using sightline::testing::Uniform;

Shape capsule_shape(const Vec3& a, const Vec3& b, double r) {
  Shape s;
  s.type = ShapeType::kCapsule;
  s.capsule = {a, b, r};
  return s;
}

Shape box_shape(const Vec3& center, const Vec3& half, double yaw_deg) {
  Shape s;
  s.type = ShapeType::kBox;
  s.box = {center, half, yaw_deg};
  return s;
}

Shape tree_shape(const Vec3& base, double trunk_height, double trunk_r, const Vec3& canopy_center,
                 const Vec3& semi) {
  Shape s;
  s.type = ShapeType::kTree;
  s.capsule = {base, base + Vec3(0, 0, trunk_height), trunk_r};
  s.canopy = {canopy_center, semi};
  return s;
}

Eigen::Matrix3d yaw(double deg) { return Eigen::AngleAxisd(deg * kPi / 180.0, Vec3::UnitZ()).toRotationMatrix(); }

// ---- Independent membership and samplers.

double segment_distance(const Vec3& a, const Vec3& b, const Vec3& p) {
  const Vec3 ab = b - a;
  double s = ab.squaredNorm() > 0 ? (p - a).dot(ab) / ab.squaredNorm() : 0.0;
  s = std::max(0.0, std::min(1.0, s));
  return (p - (a + s * ab)).norm();
}

bool in_capsule(const Capsule& c, const Vec3& p) { return segment_distance(c.a, c.b, p) <= c.radius_m; }
bool in_box(const Box& b, const Vec3& p) {
  const Vec3 q = yaw(b.yaw_deg).transpose() * (p - b.center);
  return (q.cwiseAbs() - b.half_extents_m).maxCoeff() <= 0.0;
}
bool in_ellipsoid(const Ellipsoid& e, const Vec3& p) {
  return (p - e.center).cwiseQuotient(e.semi_axes_m).squaredNorm() <= 1.0;
}
bool in_shape(const Shape& s, const Vec3& p) {
  switch (s.type) {
    case ShapeType::kCapsule:
      return in_capsule(s.capsule, p);
    case ShapeType::kBox:
      return in_box(s.box, p);
    case ShapeType::kTree:
      return in_capsule(s.capsule, p) || in_ellipsoid(s.canopy, p);
  }
  return false;
}

Vec3 in_unit_ball(Uniform& u) {
  for (;;) {
    const Vec3 p = u.vec(-1, 1);
    if (p.squaredNorm() <= 1.0) return p;
  }
}

// An orthonormal frame with the given first axis.
std::array<Vec3, 3> frame(const Vec3& axis) {
  const Vec3 e0 = axis.normalized();
  const Vec3 e1 = e0.unitOrthogonal();
  return {e0, e1, e0.cross(e1)};
}

// Points of the capsule: uniform in volume, on its surface (cylinder, caps, rims, poles).
std::vector<Vec3> capsule_points(const Capsule& c, Uniform& u, int n_volume, int n_surface) {
  std::vector<Vec3> out;
  const Vec3 lo = c.a.cwiseMin(c.b) - Vec3::Constant(c.radius_m);
  const Vec3 hi = c.a.cwiseMax(c.b) + Vec3::Constant(c.radius_m);
  while (static_cast<int>(out.size()) < n_volume) {
    const Vec3 p(u.in(lo.x(), hi.x()), u.in(lo.y(), hi.y()), u.in(lo.z(), hi.z()));
    if (in_capsule(c, p)) out.push_back(p);
  }
  const double len = (c.b - c.a).norm();
  const auto f = frame(len > 0 ? Vec3(c.b - c.a) : Vec3::UnitZ());
  for (int i = 0; i < n_surface; ++i) {
    const double phi = u.in(0, 2 * kPi);
    const Vec3 radial = std::cos(phi) * f[1] + std::sin(phi) * f[2];
    out.push_back(c.a + u.next() * (c.b - c.a) + c.radius_m * radial);
    Vec3 d = u.unit();
    if (d.dot(f[0]) > 0) d = -d;
    out.push_back(c.a + c.radius_m * d);
    out.push_back(c.b - c.radius_m * d);
    out.push_back((i % 2 ? c.a : c.b) + c.radius_m * radial);  // rims
  }
  out.push_back(c.a - c.radius_m * f[0]);
  out.push_back(c.b + c.radius_m * f[0]);
  return out;
}

// Points of the box: uniform, on faces, on edges, and the eight corners exactly.
std::vector<Vec3> box_points(const Box& b, Uniform& u, int n_volume, int n_surface) {
  const Eigen::Matrix3d rot = yaw(b.yaw_deg);
  const Vec3& h = b.half_extents_m;
  std::vector<Vec3> local;
  for (int i = 0; i < n_volume; ++i) local.push_back(u.vec(-1, 1).cwiseProduct(h));
  for (int i = 0; i < n_surface; ++i) {
    Vec3 p = u.vec(-1, 1);
    const int axis = i % 3;
    p[axis] = u.next() < 0.5 ? -1 : 1;
    local.push_back(p.cwiseProduct(h));  // face
    Vec3 e = u.vec(-1, 1);
    e[axis] = u.next() < 0.5 ? -1 : 1;
    e[(axis + 1) % 3] = u.next() < 0.5 ? -1 : 1;
    local.push_back(e.cwiseProduct(h));  // edge
  }
  for (int k = 0; k < 8; ++k)
    local.push_back(Vec3(k & 1 ? h.x() : -h.x(), k & 2 ? h.y() : -h.y(), k & 4 ? h.z() : -h.z()));
  std::vector<Vec3> out;
  for (const Vec3& q : local) out.push_back(b.center + rot * q);
  return out;
}

// Points of the ellipsoid: uniform, on the surface, the six poles.
std::vector<Vec3> ellipsoid_points(const Ellipsoid& e, Uniform& u, int n_volume, int n_surface) {
  std::vector<Vec3> out;
  for (int i = 0; i < n_volume; ++i) out.push_back(e.center + in_unit_ball(u).cwiseProduct(e.semi_axes_m));
  for (int i = 0; i < n_surface; ++i) out.push_back(e.center + u.unit().cwiseProduct(e.semi_axes_m));
  for (int i = 0; i < 3; ++i) {
    out.push_back(e.center + e.semi_axes_m[i] * Vec3::Unit(i));
    out.push_back(e.center - e.semi_axes_m[i] * Vec3::Unit(i));
  }
  return out;
}

std::vector<Vec3> shape_points(const Shape& s, Uniform& u, int n_volume, int n_surface) {
  switch (s.type) {
    case ShapeType::kCapsule:
      return capsule_points(s.capsule, u, n_volume, n_surface);
    case ShapeType::kBox:
      return box_points(s.box, u, n_volume, n_surface);
    case ShapeType::kTree: {
      std::vector<Vec3> out = capsule_points(s.capsule, u, n_volume / 4, n_surface / 4);
      const std::vector<Vec3> canopy = ellipsoid_points(s.canopy, u, n_volume, n_surface);
      out.insert(out.end(), canopy.begin(), canopy.end());
      return out;
    }
  }
  return {};
}

struct CoverCase {
  Shape shape;
  double tau;
};

std::vector<CoverCase> cover_cases() {
  std::vector<CoverCase> cases;
  for (const double tau : {0.3, 0.12}) {
    cases.push_back({capsule_shape(Vec3(1, 2, 0), Vec3(1, 2, 6), 0.3), tau});        // vertical
    cases.push_back({capsule_shape(Vec3(-1, 0, 0.5), Vec3(3, 2, 4), 0.45), tau});    // slanted
    cases.push_back({capsule_shape(Vec3(0, 0, 0), Vec3(0.05, 0, 0.1), 0.4), tau});   // short
    cases.push_back({capsule_shape(Vec3(-10, 0, 2), Vec3(12, 3, 2), 0.25), tau});    // long
    cases.push_back({capsule_shape(Vec3(0, 0, 0), Vec3(0, 1, 5), 0.02), tau});       // thin
    for (const double yaw_deg : {0.0, 30.0, 90.0, 137.0})
      cases.push_back({box_shape(Vec3(2, -1, 5), Vec3(3, 2.5, 5), yaw_deg), tau});
    cases.push_back({box_shape(Vec3(0, 0, 3), Vec3(8, 0.2, 3), 30.0), tau});         // wall
    cases.push_back({box_shape(Vec3(0, 0, 1), Vec3(1, 1, 1), 0.0), tau});            // cube
    cases.push_back({box_shape(Vec3(5, 5, 20), Vec3(1.5, 1.2, 20), 137.0), tau});    // tower
    cases.push_back({box_shape(Vec3(0, 0, 0), Vec3(0.05, 0.07, 0.03), 10.0), tau});  // small
    cases.push_back({tree_shape(Vec3(0, 0, 0), 3, 0.2, Vec3(0, 0, 4), Vec3(2, 2, 2.5)), tau});      // prolate
    cases.push_back({tree_shape(Vec3(1, 1, 0), 2, 0.15, Vec3(1, 1, 3), Vec3(2.5, 2.5, 1.5)), tau});  // oblate
    cases.push_back({tree_shape(Vec3(0, 0, 0), 2, 0.3, Vec3(0, 0.5, 3), Vec3(1.2, 3, 2)), tau});     // triaxial
    cases.push_back({tree_shape(Vec3(0, 0, 0), 2, 0.3, Vec3(0, 0, 3), Vec3(1.5, 1.5, 1.5)), tau});   // sphere
    cases.push_back({tree_shape(Vec3(0, 0, 0), 2, 0.3, Vec3(0, 0, 3), Vec3(3, 0.4, 0.5)), tau});     // thin blade
  }
  return cases;
}

TEST(ShapeBasics, AtAndNames) {
  Shape s = tree_shape(Vec3(1, 2, 0), 3, 0.2, Vec3(1, 2, 4), Vec3(1, 1, 2));
  s.box.center = Vec3(5, 5, 5);
  s.velocity = Vec3(1, -2, 0.5);
  const Shape m = s.at(2.0);
  EXPECT_EQ(m.capsule.a, Vec3(3, -2, 1));
  EXPECT_EQ(m.capsule.b, Vec3(3, -2, 4));
  EXPECT_EQ(m.canopy.center, Vec3(3, -2, 5));
  EXPECT_EQ(m.box.center, Vec3(7, 1, 6));
  EXPECT_EQ(m.canopy.semi_axes_m, s.canopy.semi_axes_m);
  EXPECT_STREQ(to_string(ShapeType::kCapsule), "capsule");
  EXPECT_STREQ(to_string(ShapeType::kBox), "box");
  EXPECT_STREQ(to_string(ShapeType::kTree), "tree");
  EXPECT_THROW(covering_spheres(s, 0.0), InputError);
  EXPECT_THROW(covering_sphere_count(s, -1.0), InputError);
}

TEST(ShapeCovering, EveryPointOfTheShapeIsCovered) {
  Uniform u(11, 1);
  for (const CoverCase& c : cover_cases()) {
    const std::vector<Sphere> spheres = covering_spheres(c.shape, c.tau);
    ASSERT_FALSE(spheres.empty());
    const std::vector<Vec3> points = shape_points(c.shape, u, 1500, 600);
    int uncovered = 0;
    double worst = 0.0;
    for (const Vec3& p : points) {
      double best = std::numeric_limits<double>::infinity();
      for (const Sphere& s : spheres) {
        best = std::min(best, (p - s.center).norm() - s.radius);
        if (best <= kSlack) break;
      }
      if (best > kSlack) {
        ++uncovered;
        worst = std::max(worst, best);
      }
    }
    EXPECT_EQ(uncovered, 0) << to_string(c.shape.type) << " tau " << c.tau << " worst gap " << worst;
  }
}

TEST(ShapeCovering, NoSphereReachesMoreThanTauBeyond) {
  Uniform u(12, 1);
  for (const CoverCase& c : cover_cases()) {
    const std::vector<Sphere> spheres = covering_spheres(c.shape, c.tau);
    double worst = -std::numeric_limits<double>::infinity();
    for (const Sphere& s : spheres) {
      EXPECT_GT(s.radius, 0.0);
      for (int k = 0; k < 30; ++k) {
        const Vec3 dir = k < 6 ? Vec3((k % 3 == 0) * (k < 3 ? 1.0 : -1.0), (k % 3 == 1) * (k < 3 ? 1.0 : -1.0),
                                      (k % 3 == 2) * (k < 3 ? 1.0 : -1.0))
                               : u.unit();
        worst = std::max(worst, distance_to_shape(c.shape, s.center + s.radius * dir) - c.tau);
      }
    }
    EXPECT_LE(worst, kSlack) << to_string(c.shape.type) << " tau " << c.tau;
  }
}

TEST(ShapeCovering, CountMatchesAndIsDeterministic) {
  for (const CoverCase& c : cover_cases()) {
    const std::vector<Sphere> a = covering_spheres(c.shape, c.tau);
    const std::vector<Sphere> b = covering_spheres(c.shape, c.tau);
    EXPECT_EQ(covering_sphere_count(c.shape, c.tau), static_cast<long long>(a.size()));
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) {
      EXPECT_TRUE(a[i].center == b[i].center && a[i].radius == b[i].radius) << i;
    }
  }
  // A large box is counted quickly and exactly as built.
  const Shape big = box_shape(Vec3::Zero(), Vec3(40, 30, 25), 12.0);
  EXPECT_EQ(covering_sphere_count(big, 0.5), static_cast<long long>(covering_spheres(big, 0.5).size()));
}

TEST(ShapeCovering, ExampleCounts) {
  const Shape capsule = capsule_shape(Vec3::Zero(), Vec3(0, 0, 6), 0.3);
  const Shape box = box_shape(Vec3::Zero(), Vec3(3, 2.5, 5), 0.0);
  const Shape wall = box_shape(Vec3::Zero(), Vec3(8, 0.2, 3), 0.0);
  const Shape prolate = tree_shape(Vec3::Zero(), 0.001, 0.001, Vec3(0, 0, 5), Vec3(2, 2, 2.5));
  const Shape oblate = tree_shape(Vec3::Zero(), 0.001, 0.001, Vec3(0, 0, 5), Vec3(2.5, 2.5, 1.5));
  // s = 2 sqrt(2 * 0.3 * 0.3 + 0.09) = 1.039...: ceil(6 / s) + 1 = 7.
  EXPECT_EQ(covering_sphere_count(capsule, 0.3), 7);
  // docs/model.md's table of counts ("Shapes as sphere sets"), pinned; the trunk stubs take one
  // sphere each. The sets themselves are checked for covering and protrusion above.
  EXPECT_EQ(covering_sphere_count(box, 0.3), 307);
  EXPECT_EQ(covering_sphere_count(box, 0.5), 128);
  EXPECT_EQ(covering_sphere_count(wall, 0.3), 234);
  EXPECT_EQ(covering_sphere_count(prolate, 0.3) - 1, 8);
  EXPECT_EQ(covering_sphere_count(oblate, 0.3) - 1, 222);
  for (const Shape* s : {&capsule, &box, &wall, &prolate, &oblate})
    EXPECT_EQ(covering_spheres(*s, 0.3).size(), static_cast<std::size_t>(covering_sphere_count(*s, 0.3)));
  // A finer tolerance never needs fewer spheres here.
  EXPECT_GE(covering_sphere_count(box, 0.3), covering_sphere_count(box, 0.5));
}

// ---- Distances.

// Dense samplings of each part's surface, with their spacing.
struct SurfaceSampling {
  std::vector<Vec3> points;
  double spacing;
};

SurfaceSampling sample_capsule_surface(const Capsule& c, int n) {
  SurfaceSampling s{{}, 0.0};
  const double len = (c.b - c.a).norm();
  const auto f = frame(c.b - c.a);
  const int n_axial = std::max(2, static_cast<int>(n * len / (2 * kPi * c.radius_m)));
  for (int i = 0; i <= n_axial; ++i) {
    for (int j = 0; j < n; ++j) {
      const double phi = 2 * kPi * j / n;
      s.points.push_back(c.a + (c.b - c.a) * i / n_axial + c.radius_m * (std::cos(phi) * f[1] + std::sin(phi) * f[2]));
    }
  }
  for (int i = 0; i <= n / 4; ++i) {
    const double theta = 0.5 * kPi * i / (n / 4);
    for (int j = 0; j < n; ++j) {
      const double phi = 2 * kPi * j / n;
      const Vec3 side = std::sin(theta) * (std::cos(phi) * f[1] + std::sin(phi) * f[2]);
      s.points.push_back(c.a + c.radius_m * (side - std::cos(theta) * f[0]));
      s.points.push_back(c.b + c.radius_m * (side + std::cos(theta) * f[0]));
    }
  }
  s.spacing = std::max(2 * kPi * c.radius_m / n, len / n_axial);
  return s;
}

SurfaceSampling sample_box_surface(const Box& b, int n) {
  SurfaceSampling s{{}, 0.0};
  const Eigen::Matrix3d rot = yaw(b.yaw_deg);
  const Vec3& h = b.half_extents_m;
  for (int axis = 0; axis < 3; ++axis) {
    const int i1 = (axis + 1) % 3, i2 = (axis + 2) % 3;
    for (const double side : {-1.0, 1.0}) {
      for (int j = 0; j <= n; ++j) {
        for (int k = 0; k <= n; ++k) {
          Vec3 q;
          q[axis] = side * h[axis];
          q[i1] = h[i1] * (2.0 * j / n - 1.0);
          q[i2] = h[i2] * (2.0 * k / n - 1.0);
          s.points.push_back(b.center + rot * q);
        }
      }
    }
  }
  s.spacing = 2.0 * h.maxCoeff() / n;
  return s;
}

double nearest(const SurfaceSampling& s, const Vec3& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const Vec3& q : s.points) best = std::min(best, (q - p).squaredNorm());
  return std::sqrt(best);
}

TEST(ShapeDistance, CapsuleAndBoxAgainstSurfaceSampling) {
  Uniform u(21, 1);
  const std::vector<Shape> shapes = {
      capsule_shape(Vec3(1, 2, 0), Vec3(1, 2, 6), 0.3), capsule_shape(Vec3(-1, 0, 0.5), Vec3(3, 2, 4), 0.8),
      box_shape(Vec3(2, -1, 5), Vec3(3, 2.5, 5), 30.0), box_shape(Vec3(0, 0, 3), Vec3(8, 0.2, 3), 137.0),
      box_shape(Vec3(0, 0, 0), Vec3(1, 1, 1), 90.0)};
  for (const Shape& shape : shapes) {
    const SurfaceSampling surf = shape.type == ShapeType::kCapsule ? sample_capsule_surface(shape.capsule, 120)
                                                                   : sample_box_surface(shape.box, 100);
    const Vec3 c = shape.type == ShapeType::kCapsule ? Vec3(0.5 * (shape.capsule.a + shape.capsule.b)) : shape.box.center;
    const double size = shape.type == ShapeType::kCapsule ? (shape.capsule.b - shape.capsule.a).norm()
                                                          : shape.box.half_extents_m.maxCoeff();
    for (int i = 0; i < 150; ++i) {
      const Vec3 p = c + u.vec(-1.5, 1.5) * size;
      const double sd = signed_distance_to_shape(shape, p);
      const double ref = nearest(surf, p);
      EXPECT_LE(std::abs(sd), ref + kSlack) << p.transpose();
      EXPECT_LE(ref, std::abs(sd) + surf.spacing) << p.transpose();
      EXPECT_EQ(sd <= 0.0, in_shape(shape, p)) << p.transpose();
      EXPECT_EQ(distance_to_shape(shape, p), std::max(0.0, sd));
    }
  }
}

// The distance from p to the ellipsoid's surface by its parametrisations about two polar axes
// (so neither pole is a singular point of both): a grid, then pattern search down to tiny steps.
// Every candidate is a surface point, so this is an upper bound that the search makes tight.
double ellipsoid_reference(const Ellipsoid& e, const Vec3& p) {
  double best = std::numeric_limits<double>::infinity();
  for (int polar = 0; polar < 2; ++polar) {
    const auto point = [&](double theta, double phi) {
      Vec3 unit(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
      if (polar == 1) unit = Vec3(unit.z(), unit.x(), unit.y());
      return (e.center + unit.cwiseProduct(e.semi_axes_m) - p).norm();
    };
    constexpr int kTheta = 90, kPhi = 180;
    std::vector<std::array<double, 3>> starts;
    for (int i = 0; i <= kTheta; ++i) {
      for (int j = 0; j < kPhi; ++j) {
        const double theta = kPi * i / kTheta, phi = 2 * kPi * j / kPhi;
        starts.push_back({point(theta, phi), theta, phi});
      }
    }
    std::partial_sort(starts.begin(), starts.begin() + 4, starts.end());
    for (int s = 0; s < 4; ++s) {
      double f = starts[s][0], theta = starts[s][1], phi = starts[s][2];
      double step = kPi / kTheta;
      while (step > 1e-14) {
        bool moved = false;
        for (int di = -1; di <= 1; ++di) {
          for (int dj = -1; dj <= 1; ++dj) {
            if (di == 0 && dj == 0) continue;
            const double t2 = theta + di * step, p2 = phi + dj * step;
            const double f2 = point(t2, p2);
            if (f2 < f) {
              f = f2;
              theta = t2;
              phi = p2;
              moved = true;
            }
          }
        }
        if (!moved) step *= 0.5;
      }
      best = std::min(best, f);
    }
  }
  return best;
}

TEST(ShapeDistance, EllipsoidAgainstParametricSurface) {
  Uniform u(22, 1);
  const std::vector<Vec3> semis = {Vec3(2, 2, 2.5), Vec3(2.5, 2.5, 1.5), Vec3(1.2, 3, 2), Vec3(1.5, 1.5, 1.5),
                                   Vec3(3, 0.4, 0.5)};
  for (const Vec3& semi : semis) {
    const Shape shape = tree_shape(Vec3(100, 0, 0), 1, 0.1, Vec3(1, -2, 3), semi);  // trunk far away
    const Ellipsoid& e = shape.canopy;
    std::vector<Vec3> points = {e.center};
    for (int i = 0; i < 3; ++i) {
      points.push_back(e.center + 0.3 * semi[i] * Vec3::Unit(i));  // on an axis, inside
      points.push_back(e.center - 1.7 * semi[i] * Vec3::Unit(i));  // on an axis, outside
    }
    for (int i = 0; i < 24; ++i) {
      Vec3 q = u.vec(-1.6, 1.6).cwiseProduct(semi);
      if (i % 4 == 0) q[i % 3] = 0.0;                          // a principal plane
      if (i % 4 == 1) q = u.unit().cwiseProduct(semi) * u.in(0.999, 1.001);  // near the surface
      points.push_back(e.center + q);
    }
    points.push_back(e.center + Vec3(40, -30, 25));  // far
    const double scale = semi.maxCoeff();
    for (const Vec3& p : points) {
      const double sd = signed_distance_to_shape(shape, p);  // the canopy is the nearer part
      const double ref = ellipsoid_reference(e, p);
      EXPECT_LE(std::abs(sd), ref + 1e-12 * scale) << semi.transpose() << " | " << (p - e.center).transpose();
      EXPECT_LE(ref, std::abs(sd) + 1e-9 * scale) << semi.transpose() << " | " << (p - e.center).transpose();
      EXPECT_EQ(sd <= 0.0, in_ellipsoid(e, p) || in_capsule(shape.capsule, p));
    }
    // The centre lies min semi-axis deep.
    EXPECT_NEAR(signed_distance_to_shape(shape, e.center), -semi.minCoeff(), 1e-12 * scale);
  }
}

TEST(ShapeDistance, TreeIsTheMinimumOfItsPartsAndAllAreLipschitz) {
  Uniform u(23, 1);
  const std::vector<Shape> shapes = {
      tree_shape(Vec3(0, 0, 0), 3, 0.2, Vec3(0, 0, 4), Vec3(2, 2, 2.5)),
      tree_shape(Vec3(0, 0, 0), 2, 0.3, Vec3(0, 0.5, 3), Vec3(1.2, 3, 2)),
      capsule_shape(Vec3(-1, 0, 0.5), Vec3(3, 2, 4), 0.45), box_shape(Vec3(2, -1, 5), Vec3(3, 2.5, 5), 137.0)};
  for (const Shape& s : shapes) {
    if (s.type == ShapeType::kTree) {
      Shape trunk = s;
      trunk.type = ShapeType::kCapsule;
      Shape canopy_only = s;
      canopy_only.capsule = {Vec3(1e4, 0, 0), Vec3(1e4, 0, 1), 0.1};
      for (int i = 0; i < 300; ++i) {
        const Vec3 p = u.vec(-5, 8);
        EXPECT_EQ(signed_distance_to_shape(s, p),
                  std::min(signed_distance_to_shape(trunk, p), signed_distance_to_shape(canopy_only, p)));
      }
    }
    for (int i = 0; i < 2000; ++i) {
      const Vec3 p = u.vec(-6, 10);
      const Vec3 q = p + u.unit() * u.in(0.0, 0.5);
      const double step = (p - q).norm();
      EXPECT_LE(std::abs(signed_distance_to_shape(s, p) - signed_distance_to_shape(s, q)), step * (1 + 1e-9) + 1e-12);
      EXPECT_LE(std::abs(distance_to_shape(s, p) - distance_to_shape(s, q)), step * (1 + 1e-9) + 1e-12);
    }
  }
}

// ---- The cone test.

double cone_sd(const FovCone& cone, const Vec3& p) {
  const Vec3 rel = p - cone.apex;
  const double t = rel.dot(cone.axis);
  const double d = (rel - t * cone.axis).norm();
  if (t >= 0 && t <= cone.length_m && d <= t * std::tan(cone.half_angle_rad))
    return -std::max(0.0, std::min(t * std::sin(cone.half_angle_rad) - d * std::cos(cone.half_angle_rad),
                                   cone.length_m - t));
  return distance_to_cone(cone, p);
}

// Support functions max_{x in X} n . x.
double cone_support(const FovCone& c, const Vec3& n) {
  const Vec3 base = c.apex + c.length_m * c.axis;
  const double r = c.length_m * std::tan(c.half_angle_rad);
  return std::max(n.dot(c.apex), n.dot(base) + r * (n - n.dot(c.axis) * c.axis).norm());
}
double part_support(const Shape& s, int part, const Vec3& n) {
  if (s.type == ShapeType::kBox) {
    const Eigen::Matrix3d rot = yaw(s.box.yaw_deg);
    double v = n.dot(s.box.center);
    for (int i = 0; i < 3; ++i) v += std::abs(n.dot(rot.col(i))) * s.box.half_extents_m[i];
    return v;
  }
  if (part == 0) return std::max(n.dot(s.capsule.a), n.dot(s.capsule.b)) + s.capsule.radius_m * n.norm();
  return n.dot(s.canopy.center) + s.canopy.semi_axes_m.cwiseProduct(n).norm();
}
// A convex function negative exactly inside the part (for the ellipsoid a scaled gauge).
double part_sd(const Shape& s, int part, const Vec3& p) {
  if (s.type == ShapeType::kBox) {
    const Vec3 q = yaw(s.box.yaw_deg).transpose() * (p - s.box.center);
    const Vec3 d = q.cwiseAbs() - s.box.half_extents_m;
    return d.cwiseMax(0.0).norm() + std::min(d.maxCoeff(), 0.0);
  }
  if (part == 0) return segment_distance(s.capsule.a, s.capsule.b, p) - s.capsule.radius_m;
  return ((p - s.canopy.center).cwiseQuotient(s.canopy.semi_axes_m).norm() - 1.0) * s.canopy.semi_axes_m.minCoeff();
}

Vec3 in_cone(const FovCone& c, Uniform& u) {
  // Uniform in volume: t ~ L u^(1/3), a uniform point of the section disk.
  const double t = c.length_m * std::cbrt(u.next());
  const auto f = frame(c.axis);
  const double rho = t * std::tan(c.half_angle_rad) * std::sqrt(u.next());
  const double phi = u.in(0, 2 * kPi);
  return c.apex + t * c.axis + rho * (std::cos(phi) * f[1] + std::sin(phi) * f[2]);
}

// Lower bound on the distance between the cone and one part: the best separating plane of a
// direction search (positive means disjoint).
double separation(const FovCone& cone, const Shape& s, int part, Uniform& u, const Vec3& hint) {
  const auto gap = [&](const Vec3& n) { return -cone_support(cone, n) - part_support(s, part, -n); };
  Vec3 best_n = hint.normalized();
  double best = gap(best_n);
  for (int i = 0; i < 1500; ++i) {
    const Vec3 n = u.unit();
    const double g = gap(n);
    if (g > best) {
      best = g;
      best_n = n;
    }
  }
  for (double step = 0.3; step > 1e-9;) {
    bool moved = false;
    for (int k = 0; k < 24; ++k) {
      const Vec3 n = (best_n + step * u.unit()).normalized();
      const double g = gap(n);
      if (g > best) {
        best = g;
        best_n = n;
        moved = true;
      }
    }
    if (!moved) step *= 0.5;
  }
  return best;
}

// Upper bound on min_x max(sd_cone(x), sd_part(x)) (negative means they share an interior point):
// random points of both bodies, then a random-direction search from the best.
double overlap(const FovCone& cone, const Shape& s, int part, Uniform& u, const std::vector<Vec3>& part_points) {
  const auto f = [&](const Vec3& x) { return std::max(cone_sd(cone, x), part_sd(s, part, x)); };
  Vec3 best_x = cone.apex;
  double best = f(best_x);
  const auto consider = [&](const Vec3& x) {
    const double v = f(x);
    if (v < best) {
      best = v;
      best_x = x;
    }
  };
  for (int i = 0; i < 1500; ++i) consider(in_cone(cone, u));
  for (const Vec3& x : part_points) consider(x);
  for (double step = 0.5 * cone.length_m; step > 1e-9;) {
    bool moved = false;
    for (int k = 0; k < 24; ++k) {
      const Vec3 x = best_x + step * u.unit();
      const double v = f(x);
      if (v < best) {
        best = v;
        best_x = x;
        moved = true;
      }
    }
    if (!moved) step *= 0.5;
  }
  return best;
}

Shape random_shape(Uniform& u, int kind) {
  const Vec3 c = u.vec(-1, 1);
  if (kind == 0) {
    const Vec3 a = c + u.unit() * u.in(0.0, 3.0);
    return capsule_shape(a, a + u.unit() * u.in(0.1, 5.0), u.in(0.05, 1.0));
  }
  if (kind == 1) return box_shape(c, Vec3(u.in(0.1, 3), u.in(0.1, 3), u.in(0.1, 3)), u.in(0, 360));
  // Canopy only (the trunk is far away): the cone test of the ellipsoid.
  Shape t = tree_shape(Vec3(0, 0, -1e4), 1, 0.1, c, Vec3(u.in(0.2, 3), u.in(0.2, 3), u.in(0.2, 3)));
  return t;
}

TEST(ShapeCone, AgainstSeparatingPlanesAndWitnesses) {
  Uniform u(31, 1);
  int decided = 0, cases = 0, hits = 0;
  for (int i = 0; i < 240; ++i) {
    const int kind = i % 3;
    const Shape s = random_shape(u, kind);
    const int part = kind == 2 ? 1 : 0;
    // A cone aimed near the shape from a few metres away.
    const Vec3 target = u.vec(-3, 3);
    const Vec3 apex = target + u.unit() * u.in(2.0, 12.0);
    const double length = (target - apex).norm() * u.in(0.3, 1.5);
    const FovCone cone = make_fov_cone(apex, apex + length * (target - apex).normalized(), u.in(3.0, 40.0) * kPi / 180.0);
    const bool got = cone_intersects_shape(cone, s);
    Uniform pu(31, 100 + i);
    const std::vector<Vec3> pts =
        kind == 0 ? capsule_points(s.capsule, pu, 300, 0) : kind == 1 ? box_points(s.box, pu, 300, 0)
                                                                       : ellipsoid_points(s.canopy, pu, 300, 0);
    const Vec3 part_center = kind == 0 ? Vec3(0.5 * (s.capsule.a + s.capsule.b)) : kind == 1 ? s.box.center : s.canopy.center;
    const double in = overlap(cone, s, part, u, pts);
    const double sep = separation(cone, s, part, u, part_center - cone.apex);
    ++cases;
    hits += got;
    if (in < -1e-3) {
      ++decided;
      EXPECT_TRUE(got) << "case " << i << " overlap " << in;
    } else if (sep > 1e-3) {
      ++decided;
      EXPECT_FALSE(got) << "case " << i << " separation " << sep;
    }
  }
  EXPECT_GE(decided, cases * 9 / 10);
  EXPECT_GT(hits, cases / 5);
  EXPECT_LT(hits, cases * 4 / 5);
}

TEST(ShapeCone, SphericalPartsAgainstTheExactSphereTest) {
  Uniform u(32, 1);
  int compared = 0;
  for (int i = 0; i < 600; ++i) {
    const Vec3 c = u.vec(-2, 2);
    const double r = u.in(0.2, 2.0);
    const Vec3 apex = u.vec(-8, 8);
    const Vec3 axis = (u.vec(-2, 2) - apex).normalized();
    const FovCone cone = make_fov_cone(apex, apex + u.in(1.0, 12.0) * axis, u.in(3.0, 45.0) * kPi / 180.0);
    if (std::abs(cone_sphere_clearance(cone, c, r)) < 1e-6) continue;
    ++compared;
    const bool exact = cone_intersects_sphere(cone, c, r);
    const Shape ball = capsule_shape(c, c, r);  // a zero-length capsule
    const Shape canopy = tree_shape(Vec3(0, 0, -1e4), 1, 0.1, c, Vec3::Constant(r));
    EXPECT_EQ(cone_intersects_shape(cone, ball), exact) << i;
    EXPECT_EQ(cone_intersects_shape(cone, canopy), exact) << i;
  }
  EXPECT_GT(compared, 550);
}

TEST(ShapeCone, HandCases) {
  const double half = 20.0 * kPi / 180.0;
  const FovCone cone = make_fov_cone(Vec3::Zero(), Vec3(10, 0, 0), half);
  // A box far away, one containing the apex, a wall the cone passes through.
  EXPECT_FALSE(cone_intersects_shape(cone, box_shape(Vec3(0, 30, 0), Vec3(1, 1, 1), 0)));
  EXPECT_FALSE(cone_intersects_shape(cone, box_shape(Vec3(12, 0, 0), Vec3(1.5, 1, 1), 0)));  // beyond the base
  EXPECT_TRUE(cone_intersects_shape(cone, box_shape(Vec3(10.5, 0, 0), Vec3(1, 1, 1), 45)));  // around the base
  EXPECT_TRUE(cone_intersects_shape(cone, box_shape(Vec3(0.2, -0.1, 0.3), Vec3(1, 1, 1), 30)));
  EXPECT_TRUE(cone_intersects_shape(cone, box_shape(Vec3::Zero(), Vec3(50, 50, 50), 0)));  // swallows the cone
  EXPECT_TRUE(cone_intersects_shape(cone, box_shape(Vec3(5, 0, 0), Vec3(0.2, 8, 3), 20)));  // wall across the view
  // A box whose face lies just beyond the base's plane.
  EXPECT_FALSE(cone_intersects_shape(cone, box_shape(Vec3(11 + 1e-6, 0, 0), Vec3(1, 1, 1), 0)));
  EXPECT_TRUE(cone_intersects_shape(cone, box_shape(Vec3(11 - 1e-6, 0, 0), Vec3(1, 1, 1), 0)));
  // A capsule parallel to a generator, r +- 1e-6 off the slant surface.
  const Vec3 gen(std::cos(half), 0, std::sin(half));
  const Vec3 normal(-std::sin(half), 0, std::cos(half));
  for (const double r : {0.05, 0.5}) {
    for (const double off : {1e-6, -1e-6}) {
      const Vec3 shift = (r + off) * normal;
      const Shape cap = capsule_shape(2.0 * gen + shift, 8.0 * gen + shift, r);
      EXPECT_EQ(cone_intersects_shape(cone, cap), off < 0) << r << " " << off;
    }
  }
  // A canopy touching the cap from beyond.
  EXPECT_FALSE(cone_intersects_shape(cone, tree_shape(Vec3(0, 0, -1e4), 1, 0.1, Vec3(12 + 1e-6, 0, 0), Vec3(2, 1, 1))));
  EXPECT_TRUE(cone_intersects_shape(cone, tree_shape(Vec3(0, 0, -1e4), 1, 0.1, Vec3(12 - 1e-6, 0, 0), Vec3(2, 1, 1))));
  // A tree whose trunk alone reaches into the view.
  EXPECT_TRUE(cone_intersects_shape(cone, tree_shape(Vec3(5, 0, -10), 10, 0.2, Vec3(5, 0, -12), Vec3(1, 1, 1))));
}

// The test's tolerance is relative to the cone's and the shape's sizes, not to their distance from
// the origin: a shape however far away is clear, and a scene far from the origin is decided as
// the same scene at it.
TEST(ShapeCone, FarFromTheOriginAsAtIt) {
  const double half = 20.0 * kPi / 180.0;
  const FovCone cone = make_fov_cone(Vec3::Zero(), Vec3(10, 0, 0), half);
  for (const double x : {1e6, 1e12, 1e160, 1e300}) {
    EXPECT_FALSE(cone_intersects_shape(cone, box_shape(Vec3(x, 0, 0), Vec3(1, 1, 1), 30))) << x;
    EXPECT_FALSE(cone_intersects_shape(cone, capsule_shape(Vec3(x, 0, 0), Vec3(x, 0, 5), 0.5))) << x;
    EXPECT_FALSE(cone_intersects_shape(cone, tree_shape(Vec3(0, -x, 0), 1, 0.1, Vec3(0, x, 0), Vec3(2, 1, 1)))) << x;
  }
  for (const double off : {0.0, 1e3, 1e5}) {
    const Vec3 o(off, -off, off);
    const FovCone moved = make_fov_cone(o, o + Vec3(10, 0, 0), half);
    EXPECT_TRUE(cone_intersects_shape(moved, box_shape(o + Vec3(11 - 1e-6, 0, 0), Vec3(1, 1, 1), 0))) << off;
    EXPECT_FALSE(cone_intersects_shape(moved, box_shape(o + Vec3(11 + 1e-3, 0, 0), Vec3(1, 1, 1), 0))) << off;
    EXPECT_TRUE(cone_intersects_shape(moved, box_shape(o + Vec3(5, 0, 0), Vec3(0.2, 8, 3), 20))) << off;
  }
}

// The metrics' sphere-set disagreements against the references above, at every state: a wall's
// covering set at tau 0.5 and a thin cone sweeping up past the wall's top face (z = 4), so that
// below it both meet the cone, within the set's protrusion only the spheres do, and above it
// neither. A state is expected to disagree where the exact sphere test of the set and the
// reference for the wall (a witness point inside both, or a separating plane) differ.
TEST(ShapeCone, SphereSetDisagreementsAgainstTheReferences) {
  const Shape wall = box_shape(Vec3::Zero(), Vec3(4, 0.2, 4), 0);
  Trajectory traj;
  traj.dt = 0.1;
  traj.shapes = {wall};
  for (const Sphere& sp : covering_spheres(wall, 0.5)) traj.shape_spheres.push_back({sp.center, sp.radius, Vec3::Zero(), 0});
  traj.p.assign(2, {});
  const int n = 61;
  for (int k = 0; k < n; ++k) {
    const double z = 3.7 + 0.02 * k;  // 3.7 .. 4.9
    traj.p[0].push_back(Vec3(-1 + 0.01 * k, -3, z));
    traj.p[1].push_back(Vec3(-1, 3, z));
  }
  const double half = 0.01;
  const RunMetrics m = compute_metrics(traj, half, 6.0, 0.0);
  const std::vector<int>& reported = m.aux[0].sphere_set_disagreements;
  Uniform u(33, 1);
  int decided = 0, agree = 0, disagree = 0;
  for (int k = 0; k < n; ++k) {
    const FovCone cone = make_fov_cone(traj.p[1][k], traj.p[0][k], half);
    bool spheres = false;
    for (const Obstacle& o : traj.shape_spheres) spheres |= cone_sphere_clearance(cone, o.center, o.radius) < 0;
    Uniform pu(33, 100 + k);
    const double in = overlap(cone, wall, 0, u, box_points(wall.box, pu, 300, 300));
    const double sep = separation(cone, wall, 0, u, wall.box.center - cone.apex);
    const bool counted = std::find(reported.begin(), reported.end(), k) != reported.end();
    if (in >= -1e-4 && sep <= 1e-4) continue;  // the references cannot decide this state
    ++decided;
    const bool shape = in < -1e-4;
    EXPECT_EQ(counted, spheres != shape) << "state " << k << " z " << traj.p[1][k].z();
    EXPECT_EQ(m.aux[0].occluded[k], shape) << "state " << k;
    (spheres != shape ? disagree : agree) += 1;
  }
  EXPECT_GE(decided, n - 4);
  EXPECT_GE(disagree, 5);
  EXPECT_GE(agree, 10);
}

// ---- The intersection volume.

double cone_volume(const FovCone& c) {
  const double r = c.length_m * std::tan(c.half_angle_rad);
  return kPi * r * r * c.length_m / 3.0;
}

// Monte Carlo in the box [lo, hi] with a stated stream: estimate and standard deviation.
std::pair<double, double> monte_carlo(const FovCone& cone, const Shape& s, const Vec3& lo, const Vec3& hi, int n,
                                      std::uint32_t stream) {
  Uniform u(41, stream);
  long long in = 0;
  for (int i = 0; i < n; ++i) {
    const Vec3 p(u.in(lo.x(), hi.x()), u.in(lo.y(), hi.y()), u.in(lo.z(), hi.z()));
    in += cone_contains(cone, p) && in_shape(s, p);
  }
  const double box = (hi - lo).prod();
  const double frac = static_cast<double>(in) / n;
  return {box * frac, box * std::sqrt(frac * (1 - frac) / n)};
}

TEST(ShapeVolume, WithinTheBoundOfMonteCarlo) {
  struct VolumeCase {
    FovCone cone;
    Shape shape;
    Vec3 lo, hi;  // a box holding the shape
  };
  const double deg = kPi / 180.0;
  std::vector<VolumeCase> cases = {
      {make_fov_cone(Vec3(-6, 0.3, 3), Vec3(4, 0, 3), 15 * deg), capsule_shape(Vec3(1, 0, 0), Vec3(1, 0.5, 6), 0.6),
       Vec3(0.4, -0.6, -0.6), Vec3(1.6, 1.1, 6.6)},
      {make_fov_cone(Vec3(-8, -2, 5), Vec3(6, 1, 4), 20 * deg), box_shape(Vec3(2, -1, 5), Vec3(3, 2.5, 5), 30.0),
       Vec3(-2, -5, 0), Vec3(6, 3, 10)},
      {make_fov_cone(Vec3(-5, 3, 2), Vec3(5, -3, 3), 25 * deg), box_shape(Vec3(0, 0, 3), Vec3(8, 0.2, 3), 30.0),
       Vec3(-8, -5, 0), Vec3(8, 5, 6)},
      {make_fov_cone(Vec3(-7, 1, 3.5), Vec3(3, 0, 4), 18 * deg),
       tree_shape(Vec3(0, 0, 0), 3, 0.3, Vec3(0, 0, 4), Vec3(2, 1.5, 2.5)), Vec3(-2, -1.5, -0.3), Vec3(2, 1.5, 6.5)},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const VolumeCase& c = cases[i];
    const BoundedVolume v = intersection_volume(c.cone, c.shape, 3e-2);
    const auto [mc, sigma] = monte_carlo(c.cone, c.shape, c.lo, c.hi, 200000, static_cast<std::uint32_t>(i));
    EXPECT_GT(mc, 0.0) << i;
    EXPECT_LE(std::abs(mc - v.volume_m3), v.error_bound_m3 + 4 * sigma) << i << ": " << v.volume_m3 << " +- "
                                                                      << v.error_bound_m3 << " vs " << mc;
    EXPECT_LE(v.error_bound_m3, 0.1 * v.volume_m3) << i;
  }
}

TEST(ShapeVolume, ConeInsideABoxAndDisjoint) {
  const FovCone cone = make_fov_cone(Vec3(1, 0.5, 2), Vec3(2.5, 1.2, 2.8), 0.3);
  const Shape big = box_shape(Vec3(1, 1, 2), Vec3(4, 3, 5), 17.0);
  for (const double tol : {0.1, 3e-2}) {
    const BoundedVolume v = intersection_volume(cone, big, tol);
    EXPECT_LE(std::abs(v.volume_m3 - cone_volume(cone)), v.error_bound_m3) << tol;
    EXPECT_LE(v.error_bound_m3, tol * cone_volume(cone)) << tol;  // met before the finest level
  }
  const BoundedVolume none = intersection_volume(cone, box_shape(Vec3(20, 0, 0), Vec3(1, 1, 1), 0.0));
  EXPECT_EQ(none.volume_m3, 0.0);
  EXPECT_EQ(none.error_bound_m3, 0.0);
  // A small box wholly inside the cone counts whole.
  const FovCone wide = make_fov_cone(Vec3::Zero(), Vec3(10, 0, 0), 0.5);
  const BoundedVolume inner = intersection_volume(wide, box_shape(Vec3(6, 0, 0), Vec3(0.5, 0.4, 0.3), 0.0), 0.05);
  EXPECT_LE(std::abs(inner.volume_m3 - 8 * 0.5 * 0.4 * 0.3), inner.error_bound_m3 + 1e-12);
  EXPECT_LE(inner.error_bound_m3, 0.05 * 8 * 0.5 * 0.4 * 0.3);
}

}  // namespace
}  // namespace sightline
