#include "core/shapes.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/error.h"

namespace sightline {
namespace {

constexpr double kPi = std::numbers::pi;
// GJK's absolute tolerance relative to the problem's size (the cone's and the part's), and its iteration cap (the smooth
// ellipsoid and the cone's rim converge linearly, typically in a few tens of steps).
constexpr double kGjkRelTol = 1e-9;
constexpr int kGjkMaxIterations = 256;
// A cap on the root finder's steps: safeguarded Newton takes a handful, and even pure bisection
// reaches adjacent doubles within it.
constexpr int kRootMaxIterations = 2200;
// 2 / (sqrt(3) - 1): the thickest layer whose single-cell corner still protrudes at most tau.
constexpr double kCornerLayer = 2.7320508075688772;

Eigen::Matrix3d yaw_rotation(double yaw_deg) {
  return Eigen::AngleAxisd(yaw_deg * kPi / 180.0, Vec3::UnitZ()).toRotationMatrix();
}

// ---- Signed distances of the convex parts.

Vec3 closest_on_segment(const Vec3& a, const Vec3& b, const Vec3& p) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return a + s * ab;
}

double capsule_signed_distance(const Capsule& c, const Vec3& p) {
  return (p - closest_on_segment(c.a, c.b, p)).norm() - c.radius_m;
}

double box_signed_distance(const Box& box, const Vec3& p) {
  const Vec3 q = yaw_rotation(box.yaw_deg).transpose() * (p - box.center);
  const Vec3 d = q.cwiseAbs() - box.half_extents_m;
  return d.cwiseMax(0.0).norm() + std::min(d.maxCoeff(), 0.0);
}

// Root of F(s) = sum_i (r_i z_i / (s + r_i))^2 - 1 (r descending to r_{n-1} = 1, all z_i > 0).
// F is convex and decreasing for s > -1, so the root is unique; it is bracketed below by
// max_i r_i (z_i - 1) (each term alone reaches 1 there) and above by |r z| - 1, or by 0 for an
// interior point. Newton's steps from the lower end approach it monotonically; a step that
// leaves the bracket (by rounding) is replaced by bisection. Stops when no step changes s.
double ellipsoid_root(int n, const double* r, const double* z, double g) {
  double lo = -1.0;
  for (int i = 0; i < n; ++i) lo = std::max(lo, r[i] * (z[i] - 1.0));
  double hi = 0.0;
  if (g >= 0.0) {
    double sum = 0.0;
    for (int i = 0; i < n; ++i) sum += (r[i] * z[i]) * (r[i] * z[i]);
    hi = std::sqrt(sum) - 1.0;
  }
  if (!(lo < hi)) return std::min(lo, hi);
  double s = lo;
  for (int iter = 0; iter < kRootMaxIterations; ++iter) {
    double f = -1.0, df = 0.0;
    for (int i = 0; i < n; ++i) {
      const double inv = 1.0 / (s + r[i]);
      const double ratio = r[i] * z[i] * inv;
      f += ratio * ratio;
      df -= 2.0 * ratio * ratio * inv;
    }
    if (f > 0.0) {
      lo = s;
    } else if (f < 0.0) {
      hi = s;
    } else {
      return s;
    }
    double next = df < 0.0 ? s - f / df : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (next == s || next == lo || next == hi) return s;
    s = next;
  }
  return s;
}

// Squared distance from y (all components > 0) to the ellipsoid with semi-axes e (descending),
// nearest point in x: the Lagrange parameter's root, scaled by the smallest semi-axis.
template <int N>
double sqr_distance_positive(int n, const double* e, const double* y, double* x) {
  std::array<double, N> z{}, r{};
  double sum_z2 = 0.0;
  for (int i = 0; i < n; ++i) {
    z[i] = y[i] / e[i];
    sum_z2 += z[i] * z[i];
  }
  if (sum_z2 == 1.0) {
    for (int i = 0; i < n; ++i) x[i] = y[i];
    return 0.0;
  }
  for (int i = 0; i < n; ++i) r[i] = (e[i] / e[n - 1]) * (e[i] / e[n - 1]);
  const double s = ellipsoid_root(n, r.data(), z.data(), sum_z2 - 1.0);
  double d2 = 0.0;
  for (int i = 0; i < n; ++i) {
    x[i] = r[i] * y[i] / (s + r[i]);
    d2 += (x[i] - y[i]) * (x[i] - y[i]);
  }
  return d2;
}

// Eberly's distance from y (components >= 0) to the hyperellipsoid with semi-axes e
// (descending, > 0). Zero components drop out of the root; when the smallest axis's component
// is zero, an interior point inside the sub-ellipse of the others is nearest to a point off the
// plane (the medial case), in closed form.
template <int N>
double sqr_distance_sorted(const std::array<double, N>& e, const std::array<double, N>& y) {
  std::array<double, N> e_pos{}, y_pos{}, x_pos{};
  int n_pos = 0;
  for (int i = 0; i < N; ++i) {
    if (y[i] > 0.0) {
      e_pos[n_pos] = e[i];
      y_pos[n_pos] = y[i];
      ++n_pos;
    }
  }
  if (y[N - 1] > 0.0) return sqr_distance_positive<N>(n_pos, e_pos.data(), y_pos.data(), x_pos.data());
  const double e_last2 = e[N - 1] * e[N - 1];
  bool in_sub_box = true;
  std::array<double, N> xde{};
  for (int i = 0; i < n_pos; ++i) {
    const double numer = e_pos[i] * y_pos[i];
    const double denom = e_pos[i] * e_pos[i] - e_last2;
    if (numer >= denom) {
      in_sub_box = false;
      break;
    }
    xde[i] = numer / denom;
  }
  if (in_sub_box) {
    double discr = 1.0;
    for (int i = 0; i < n_pos; ++i) discr -= xde[i] * xde[i];
    if (discr > 0.0) {
      double d2 = 0.0;
      for (int i = 0; i < n_pos; ++i) {
        const double diff = e_pos[i] * xde[i] - y_pos[i];
        d2 += diff * diff;
      }
      return d2 + e_last2 * discr;
    }
  }
  if (n_pos == 0) return 0.0;  // unreachable for e > 0: the centre is in the sub-box
  return sqr_distance_positive<N>(n_pos, e_pos.data(), y_pos.data(), x_pos.data());
}

// Signed distance from rel (relative to the centre) to the axis-aligned hyperellipsoid.
template <int N>
double ellipsoid_signed_distance_nd(const std::array<double, N>& semi, const std::array<double, N>& rel) {
  std::array<int, N> order{};
  for (int i = 0; i < N; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](int i, int j) { return semi[i] > semi[j]; });
  std::array<double, N> e{}, y{};
  double level = 0.0;
  for (int k = 0; k < N; ++k) {
    e[k] = semi[order[k]];
    y[k] = std::abs(rel[order[k]]);
    level += (y[k] / e[k]) * (y[k] / e[k]);
  }
  const double d = std::sqrt(sqr_distance_sorted<N>(e, y));
  return level <= 1.0 ? -d : d;
}

double ellipsoid_signed_distance(const Ellipsoid& el, const Vec3& p) {
  const Vec3 rel = p - el.center;
  return ellipsoid_signed_distance_nd<3>({el.semi_axes_m.x(), el.semi_axes_m.y(), el.semi_axes_m.z()},
                                         {rel.x(), rel.y(), rel.z()});
}

// ---- GJK on the cone and one convex part.

struct Simplex {
  std::array<Vec3, 4> p = {Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  int n = 0;
};

Vec3 closest_on_segment_to_origin(Simplex& s, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double t = -a.dot(ab);
  const double den = ab.squaredNorm();
  if (t <= 0.0 || den <= 0.0) {
    s.p[0] = a;
    s.n = 1;
    return a;
  }
  if (t >= den) {
    s.p[0] = b;
    s.n = 1;
    return b;
  }
  s.p[0] = a;
  s.p[1] = b;
  s.n = 2;
  return a + (t / den) * ab;
}

// The closest point of triangle abc to the origin by its Voronoi regions; s keeps the feature's
// vertices.
Vec3 closest_on_triangle_to_origin(Simplex& s, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a;
  const double d1 = -ab.dot(a), d2 = -ac.dot(a);
  if (d1 <= 0.0 && d2 <= 0.0) {
    s.p[0] = a;
    s.n = 1;
    return a;
  }
  const double d3 = -ab.dot(b), d4 = -ac.dot(b);
  if (d3 >= 0.0 && d4 <= d3) {
    s.p[0] = b;
    s.n = 1;
    return b;
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return closest_on_segment_to_origin(s, a, b);
  const double d5 = -ab.dot(c), d6 = -ac.dot(c);
  if (d6 >= 0.0 && d5 <= d6) {
    s.p[0] = c;
    s.n = 1;
    return c;
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return closest_on_segment_to_origin(s, a, c);
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0) return closest_on_segment_to_origin(s, b, c);
  const double sum = va + vb + vc;
  if (!(sum > 0.0)) {
    // Degenerate (collinear) triangle: the best of its edges.
    Simplex best_s, trial;
    Vec3 best = closest_on_segment_to_origin(best_s, a, b);
    for (const auto& [u, v] : {std::pair{a, c}, std::pair{b, c}}) {
      const Vec3 q = closest_on_segment_to_origin(trial, u, v);
      if (q.squaredNorm() < best.squaredNorm()) {
        best = q;
        best_s = trial;
      }
    }
    s = best_s;
    return best;
  }
  s.p[0] = a;
  s.p[1] = b;
  s.p[2] = c;
  s.n = 3;
  return a + ab * (vb / sum) + ac * (vc / sum);
}

// The closest point of the simplex's hull to the origin; drops the vertices it does not need.
// A tetrahedron that encloses the origin is kept whole (distance 0).
Vec3 closest_to_origin(Simplex& s) {
  const std::array<Vec3, 4> v = s.p;  // a copy: the helpers overwrite s.p
  switch (s.n) {
    case 1:
      return v[0];
    case 2:
      return closest_on_segment_to_origin(s, v[0], v[1]);
    case 3:
      return closest_on_triangle_to_origin(s, v[0], v[1], v[2]);
    default:
      break;
  }
  constexpr int kFaces[4][4] = {{0, 1, 2, 3}, {0, 2, 3, 1}, {0, 3, 1, 2}, {1, 3, 2, 0}};
  const double scale = std::max({(v[1] - v[0]).squaredNorm(), (v[2] - v[0]).squaredNorm(),
                                 (v[3] - v[0]).squaredNorm()});
  const double volume = std::abs((v[1] - v[0]).cross(v[2] - v[0]).dot(v[3] - v[0]));
  const bool flat = !(volume > 1e-14 * scale * std::sqrt(scale));
  bool any_outside = false;
  double best_d2 = std::numeric_limits<double>::infinity();
  Vec3 best = v[0];
  Simplex best_s;
  for (const auto& f : kFaces) {
    const Vec3 n = (v[f[1]] - v[f[0]]).cross(v[f[2]] - v[f[0]]);
    const double side_origin = -n.dot(v[f[0]]);
    const double side_opposite = n.dot(v[f[3]] - v[f[0]]);
    if (!flat && side_origin * side_opposite >= 0.0) continue;  // origin on the inner side
    any_outside = true;
    Simplex trial;
    const Vec3 q = closest_on_triangle_to_origin(trial, v[f[0]], v[f[1]], v[f[2]]);
    if (q.squaredNorm() < best_d2) {
      best_d2 = q.squaredNorm();
      best = q;
      best_s = trial;
    }
  }
  if (!any_outside) return Vec3::Zero();
  s = best_s;
  return best;
}

// True when the distance between convex sets A and B is at most margin (within tol), by GJK on
// A - B. support_a(d) and support_b(d) are the sets' farthest points in direction d; start is
// a point of A - B.
template <typename SupportA, typename SupportB>
bool gjk_within(const SupportA& support_a, const SupportB& support_b, Vec3 v, double margin,
                double tol) {
  // The start is a point of A - B too, so the hull of the simplex never leaves A - B and |v|
  // decreases monotonically.
  Simplex s;
  s.p[0] = v;
  s.n = 1;
  for (int iter = 0; iter < kGjkMaxIterations; ++iter) {
    const double vn = v.norm();
    if (vn <= margin + tol) return true;  // v is a point of A - B
    const Vec3 w = support_a(-v) - support_b(v);
    const double vw = v.dot(w);
    if (vw > (margin + tol) * vn) return false;  // the plane normal to v separates them
    if (vn * vn - vw <= tol * vn) return false;   // converged: the distance exceeds margin
    s.p[s.n++] = w;
    const Vec3 next = closest_to_origin(s);
    if (s.n == 4) return true;  // the origin lies in the tetrahedron
    if (!(next.squaredNorm() < v.squaredNorm())) return vn <= margin + tol;  // no progress
    v = next;
  }
  return v.norm() <= margin + tol;
}

// The cone's support, in coordinates relative to its apex.
struct ConeSupport {
  Vec3 axis;
  double length, base_radius;
  Vec3 operator()(const Vec3& d) const {
    const Vec3 base = length * axis;
    const Vec3 radial = d - d.dot(axis) * axis;
    const double rn = radial.norm();
    const Vec3 rim = rn > 1e-15 * d.norm() ? Vec3(base + (base_radius / rn) * radial) : base;
    return d.dot(rim) > 0.0 ? rim : Vec3::Zero();
  }
};

bool cone_meets_part_with(const FovCone& cone, const Vec3& part_center, double part_size,
                          const auto& part_support, double margin) {
  const double base_radius = cone.length_m * std::tan(cone.half_angle_rad);
  const ConeSupport cs{cone.axis, cone.length_m, base_radius};
  const Vec3 start = 0.5 * cone.length_m * cone.axis - part_center;
  // Bounding balls about the axis's midpoint and the part's center (part_size bounds the part's
  // reach from it) that do not meet decide at once, however far off the part is; past this
  // test every point GJK meets is within a few sizes of the cone, so its tolerance is relative
  // to the sizes alone, never to the distance from the origin.
  const double cone_reach = std::hypot(0.5 * cone.length_m, base_radius);
  if (start.norm() > (cone_reach + part_size + margin) * (1 + 1e-9)) return false;
  const double scale = std::max(cone.length_m, part_size);
  return gjk_within(cs, part_support, start, margin, kGjkRelTol * scale);
}

// Parts relative to the cone's apex (the GJK frame).
bool cone_meets_capsule(const FovCone& cone, const Capsule& c) {
  const Vec3 a = c.a - cone.apex, b = c.b - cone.apex;
  const auto support = [&](const Vec3& d) { return d.dot(b - a) > 0.0 ? b : a; };
  return cone_meets_part_with(cone, 0.5 * (a + b), (b - a).norm() + c.radius_m, support, c.radius_m);
}

bool cone_meets_box(const FovCone& cone, const Box& box) {
  const Eigen::Matrix3d rot = yaw_rotation(box.yaw_deg);
  const Vec3 center = box.center - cone.apex;
  const Vec3& h = box.half_extents_m;
  const auto support = [&](const Vec3& d) {
    const Vec3 dl = rot.transpose() * d;
    const Vec3 corner(dl.x() >= 0 ? h.x() : -h.x(), dl.y() >= 0 ? h.y() : -h.y(), dl.z() >= 0 ? h.z() : -h.z());
    return Vec3(center + rot * corner);
  };
  return cone_meets_part_with(cone, center, h.norm(), support, 0.0);
}

bool cone_meets_ellipsoid(const FovCone& cone, const Ellipsoid& el) {
  const Vec3 center = el.center - cone.apex;
  const Vec3& e = el.semi_axes_m;
  const auto support = [&](const Vec3& d) {
    const Vec3 ed = e.cwiseProduct(d);
    const double n = ed.norm();
    return n > 0.0 ? Vec3(center + e.cwiseProduct(ed) / n) : center;
  };
  return cone_meets_part_with(cone, center, e.maxCoeff(), support, 0.0);
}

// ---- Bounding boxes and volumes.

struct Aabb {
  Vec3 lo, hi;
};

Aabb capsule_aabb(const Capsule& c) {
  const Vec3 r = Vec3::Constant(c.radius_m);
  return {c.a.cwiseMin(c.b) - r, c.a.cwiseMax(c.b) + r};
}

Aabb shape_aabb(const Shape& shape) {
  switch (shape.type) {
    case ShapeType::kCapsule:
      return capsule_aabb(shape.capsule);
    case ShapeType::kBox: {
      const Vec3 ext = yaw_rotation(shape.box.yaw_deg).cwiseAbs() * shape.box.half_extents_m;
      return {shape.box.center - ext, shape.box.center + ext};
    }
    case ShapeType::kTree: {
      const Aabb trunk = capsule_aabb(shape.capsule);
      const Vec3& c = shape.canopy.center;
      const Vec3& e = shape.canopy.semi_axes_m;
      return {trunk.lo.cwiseMin(c - e), trunk.hi.cwiseMax(c + e)};
    }
  }
  SIGHTLINE_ASSERT(false, "unknown shape type ", static_cast<int>(shape.type));
}

Aabb cone_aabb(const FovCone& cone) {
  const Vec3 base = cone.apex + cone.length_m * cone.axis;
  const double r = cone.length_m * std::tan(cone.half_angle_rad);
  // The base disk's extent along axis i is r sqrt(1 - u_i^2).
  const Vec3 ext = (Vec3::Ones() - cone.axis.cwiseProduct(cone.axis)).cwiseMax(0.0).cwiseSqrt() * r;
  return {cone.apex.cwiseMin(base - ext), cone.apex.cwiseMax(base + ext)};
}

double capsule_volume(const Capsule& c) {
  const double r = c.radius_m;
  return kPi * r * r * (c.b - c.a).norm() + 4.0 / 3.0 * kPi * r * r * r;
}

double shape_volume_scale(const Shape& shape) {
  switch (shape.type) {
    case ShapeType::kCapsule:
      return capsule_volume(shape.capsule);
    case ShapeType::kBox:
      return 8.0 * shape.box.half_extents_m.prod();
    case ShapeType::kTree:  // at least the union's volume: a scale, not the volume
      return capsule_volume(shape.capsule) + 4.0 / 3.0 * kPi * shape.canopy.semi_axes_m.prod();
  }
  SIGHTLINE_ASSERT(false, "unknown shape type ", static_cast<int>(shape.type));
}

// ---- Box covering: the 3 x 3 x 3 regions of a layer thickness, each a grid of cells.

// One interval of an axis: its width, and the gap of its outermost cell below the face, less
// the cell's half width (0 for a layer or the whole axis, the layer thickness for the core).
struct AxisPiece {
  double lo, hi;
  double gap0;
};

// Pieces of the axis of half extent h for layer thickness t, low to high.
int axis_pieces(double h, double t, std::array<AxisPiece, 3>& out) {
  if (t >= h) {
    out[0] = {-h, h, 0.0};
    return 1;
  }
  out[0] = {-h, -h + t, 0.0};
  out[1] = {-h + t, h - t, t};
  out[2] = {h - t, h, 0.0};
  return 3;
}

// A grid of cells with half widths q is valid when its worst circumscribed sphere, at the
// outermost cell's centre of depth min_i (gap0_i + q_i), reaches at most tau beyond the box.
bool grid_valid(const Vec3& q, const Vec3& gap0, double tau) {
  return q.norm() - (gap0 + q).minCoeff() <= tau;
}

// The valid grid of fewest cells for a region of widths w: n_x and n_y by search; for given
// q_x, q_y the valid q_z form the interval [q0, q1] (the protrusion falls with q_z while the
// worst gap is another axis's, and rises faster than it falls otherwise), so the fewest n_z is
// the first whose q_z <= q1, if any is >= q0.
std::array<int, 3> best_grid(const Vec3& w, const Vec3& gap0, double tau) {
  // Cells of half diagonal <= tau are always valid, so this many per axis suffice.
  std::array<long long, 3> cap{};
  for (int i = 0; i < 3; ++i) cap[i] = static_cast<long long>(std::ceil(w[i] * std::sqrt(3.0) / (2.0 * tau))) + 1;
  long long best = std::numeric_limits<long long>::max();
  std::array<int, 3> best_n = {static_cast<int>(cap[0]), static_cast<int>(cap[1]), static_cast<int>(cap[2])};
  const auto half = [&](int i, long long n) { return w[i] / (2.0 * static_cast<double>(n)); };
  if (grid_valid(Vec3(half(0, cap[0]), half(1, cap[1]), half(2, cap[2])), gap0, tau))
    best = cap[0] * cap[1] * cap[2];
  for (long long nx = 1; nx <= cap[0] && nx < best; ++nx) {
    const double qx = half(0, nx);
    for (long long ny = 1; ny <= cap[1] && nx * ny < best; ++ny) {
      const double qy = half(1, ny);
      const double a = qx * qx + qy * qy;
      const double m = std::min(gap0.x() + qx, gap0.y() + qy);
      const double q1_sq = (tau + m) * (tau + m) - a;
      if (q1_sq <= 0.0) continue;
      const double q1 = std::sqrt(q1_sq);
      const double first = std::max(1.0, std::ceil(w.z() / (2.0 * q1)));
      if (first > static_cast<double>(cap[2]) + 1.0) continue;
      for (long long nz = static_cast<long long>(first); nz <= static_cast<long long>(first) + 1; ++nz) {
        if (nx * ny * nz >= best) break;
        if (grid_valid(Vec3(qx, qy, half(2, nz)), gap0, tau)) {
          best = nx * ny * nz;
          best_n = {static_cast<int>(nx), static_cast<int>(ny), static_cast<int>(nz)};
          break;
        }
      }
    }
  }
  SIGHTLINE_ASSERT(grid_valid(Vec3(half(0, best_n[0]), half(1, best_n[1]), half(2, best_n[2])), gap0, tau),
                   "no valid grid for a box region of widths ", w.transpose());
  return best_n;
}

// The layer thickness and, per region (x piece, y piece, z piece), its grid.
struct BoxPlan {
  std::array<std::array<AxisPiece, 3>, 3> pieces;
  std::array<int, 3> n_pieces;
  // grid[i][j][k]: the region of pieces i, j, k; mirror-image regions share their grid.
  std::array<std::array<std::array<std::array<int, 3>, 3>, 3>, 3> grid;
  long long count = 0;
};

BoxPlan plan_for_layer(const Vec3& h, double t, double tau) {
  BoxPlan plan;
  for (int axis = 0; axis < 3; ++axis) plan.n_pieces[axis] = axis_pieces(h[axis], t, plan.pieces[axis]);
  // The grid depends on each piece's kind only (layer, core or whole axis): solve each kind once.
  std::array<std::array<std::array<std::array<int, 3>, 2>, 2>, 2> solved{};
  std::array<std::array<std::array<bool, 2>, 2>, 2> done{};
  const auto kind = [&](int axis, int piece) { return plan.n_pieces[axis] == 3 && piece == 1 ? 1 : 0; };
  for (int i = 0; i < plan.n_pieces[0]; ++i) {
    for (int j = 0; j < plan.n_pieces[1]; ++j) {
      for (int k = 0; k < plan.n_pieces[2]; ++k) {
        const int ki = kind(0, i), kj = kind(1, j), kk = kind(2, k);
        if (!done[ki][kj][kk]) {
          const AxisPiece& px = plan.pieces[0][i];
          const AxisPiece& py = plan.pieces[1][j];
          const AxisPiece& pz = plan.pieces[2][k];
          solved[ki][kj][kk] = best_grid(Vec3(px.hi - px.lo, py.hi - py.lo, pz.hi - pz.lo),
                                         Vec3(px.gap0, py.gap0, pz.gap0), tau);
          done[ki][kj][kk] = true;
        }
        const auto& n = solved[ki][kj][kk];
        plan.grid[i][j][k] = n;
        plan.count += static_cast<long long>(n[0]) * n[1] * n[2];
      }
    }
  }
  return plan;
}

// The candidate layer of fewest spheres; the first such in the list, so it is deterministic.
BoxPlan plan_box(const Vec3& h, double tau) {
  std::array<double, 19> candidates{};
  for (int k = 1; k <= 16; ++k) candidates[k - 1] = tau * kCornerLayer * k / 4.0;
  // A layer as thick as a half extent makes that axis one piece (a thin wall's best).
  for (int i = 0; i < 3; ++i) candidates[16 + i] = h[i];
  BoxPlan best;
  best.count = std::numeric_limits<long long>::max();
  for (const double t : candidates) {
    const BoxPlan plan = plan_for_layer(h, std::min(t, h.maxCoeff()), tau);
    if (plan.count < best.count) best = plan;
  }
  return best;
}

void box_spheres(const Box& box, double tau, std::vector<Sphere>& out) {
  const BoxPlan plan = plan_box(box.half_extents_m, tau);
  const Eigen::Matrix3d rot = yaw_rotation(box.yaw_deg);
  for (int i = 0; i < plan.n_pieces[0]; ++i) {
    for (int j = 0; j < plan.n_pieces[1]; ++j) {
      for (int k = 0; k < plan.n_pieces[2]; ++k) {
        const std::array<const AxisPiece*, 3> p = {&plan.pieces[0][i], &plan.pieces[1][j], &plan.pieces[2][k]};
        const auto& n = plan.grid[i][j][k];
        Vec3 q;
        for (int a = 0; a < 3; ++a) q[a] = (p[a]->hi - p[a]->lo) / (2.0 * n[a]);
        const double radius = q.norm();
        for (int cx = 0; cx < n[0]; ++cx) {
          for (int cy = 0; cy < n[1]; ++cy) {
            for (int cz = 0; cz < n[2]; ++cz) {
              const Vec3 local(p[0]->lo + (2 * cx + 1) * q.x(), p[1]->lo + (2 * cy + 1) * q.y(),
                               p[2]->lo + (2 * cz + 1) * q.z());
              out.push_back({box.center + rot * local, radius});
            }
          }
        }
      }
    }
  }
}

// ---- Capsule covering.

long long capsule_count(const Capsule& c, double tau) {
  const double r = c.radius_m;
  const double spacing = 2.0 * std::sqrt(2.0 * r * tau + tau * tau);
  return static_cast<long long>(std::ceil((c.b - c.a).norm() / spacing)) + 1;
}

void capsule_spheres(const Capsule& c, double tau, std::vector<Sphere>& out) {
  const long long n = capsule_count(c, tau);
  for (long long i = 0; i < n; ++i) {
    const double s = n > 1 ? static_cast<double>(i) / static_cast<double>(n - 1) : 0.0;
    out.push_back({i + 1 == n && n > 1 ? c.b : Vec3(c.a + s * (c.b - c.a)), c.radius_m + tau});
  }
}

// ---- Canopy covering: a grid on the medial region, which lies in the plane of the two longest
// axes inside the ellipse of semi-axes (a - c^2/a, b - c^2/b) (the points of that plane whose
// nearest surface points lie off it).

// The canopy's grid: its medial ellipse (semi-axes alpha >= beta) in the plane of unit axes u, v.
struct CanopyGrid {
  double alpha = 0, beta = 0;
  Vec3 u, v;
  double g = 0;           // spacing
  long long ni = 0, nj = 0;  // the grid's half-extents in steps
  // Grid point (i, j) lies within tau / 2 of the medial ellipse.
  bool kept(long long i, long long j, double tau) const {
    const double x = static_cast<double>(i) * g, y = static_cast<double>(j) * g;
    return ellipsoid_signed_distance_nd<2>({alpha, beta}, {x, y}) <= 0.5 * tau;
  }
  // The largest j >= 0 kept in row i (the kept set is convex and symmetric, so a row keeps
  // -J..J), or -1 when the row keeps none.
  long long row_reach(long long i, double tau) const {
    if (!kept(i, 0, tau)) return -1;
    long long lo = 0, hi = nj;
    while (lo < hi) {
      const long long mid = (lo + hi + 1) / 2;
      if (kept(i, mid, tau)) lo = mid;
      else hi = mid - 1;
    }
    return lo;
  }
};

CanopyGrid canopy_grid(const Ellipsoid& el, double tau) {
  const Vec3& e = el.semi_axes_m;
  std::array<int, 3> order = {0, 1, 2};
  std::stable_sort(order.begin(), order.end(), [&](int i, int j) { return e[i] > e[j]; });
  const double a = e[order[0]], b = e[order[1]], c = e[order[2]];
  CanopyGrid grid;
  grid.alpha = std::max(0.0, a - c * c / a);
  grid.beta = std::max(0.0, b - c * c / b);
  if (grid.beta <= 1e-12 * a) grid.beta = 0.0;
  grid.u = Vec3::Unit(order[0]);
  grid.v = Vec3::Unit(order[1]);
  if (grid.beta == 0.0) {
    // A segment (or the centre of a sphere): ni + 1 points at most tau apart, both ends included.
    grid.ni = static_cast<long long>(std::ceil(2.0 * grid.alpha / tau));
    return grid;
  }
  // Square grid of spacing tau / sqrt(2): every point of the plane lies within tau / 2 of one;
  // those within tau / 2 of the medial ellipse are kept.
  grid.g = tau / std::sqrt(2.0);
  grid.ni = static_cast<long long>(std::floor((grid.alpha + 0.5 * tau) / grid.g));
  grid.nj = static_cast<long long>(std::floor((grid.beta + 0.5 * tau) / grid.g));
  return grid;
}

// Visits the grid points (world coordinates) in a fixed order.
template <typename Visit>
void for_each_canopy_point(const Ellipsoid& el, double tau, const Visit& visit) {
  const CanopyGrid grid = canopy_grid(el, tau);
  if (grid.beta == 0.0) {
    const long long n = grid.ni + 1;
    for (long long i = 0; i < n; ++i) {
      const double x = n > 1 ? -grid.alpha + 2.0 * grid.alpha * static_cast<double>(i) / static_cast<double>(n - 1) : 0.0;
      visit(Vec3(el.center + x * grid.u));
    }
    return;
  }
  for (long long i = -grid.ni; i <= grid.ni; ++i) {
    const long long reach = grid.row_reach(i, tau);
    for (long long j = -reach; j <= reach; ++j)
      visit(Vec3(el.center + static_cast<double>(i) * grid.g * grid.u + static_cast<double>(j) * grid.g * grid.v));
  }
}

// The number of points for_each_canopy_point visits, a row at a time.
long long canopy_count(const Ellipsoid& el, double tau) {
  const CanopyGrid grid = canopy_grid(el, tau);
  if (grid.beta == 0.0) return grid.ni + 1;
  long long n = 0;
  for (long long i = -grid.ni; i <= grid.ni; ++i) n += 2 * grid.row_reach(i, tau) + 1;
  return n;
}

// The cubature's test of a cell (a ball of radius h about x): 0 when the ball lies outside the
// cone or the shape, 1 inside both, 2 otherwise. It classifies exactly as the signed distances
// would, but skips the canopy's root finding when cheap bounds on its signed distance decide:
// the gauge k = |D^-1 (x - c)| is 1 / min(semi-axis) Lipschitz, so (k - 1) min(semi-axis) is a
// lower bound, and the surface point (x - c) / k bounds |signed distance| from above.
class CellClassifier {
 public:
  CellClassifier(const FovCone& cone, const Shape& shape)
      : cone_(cone),
        shape_(shape),
        rot_(yaw_rotation(shape.box.yaw_deg)),
        sin_a_(std::sin(cone.half_angle_rad)),
        cos_a_(std::cos(cone.half_angle_rad)),
        tan_a_(std::tan(cone.half_angle_rad)),
        inv_semi_(shape.canopy.semi_axes_m.cwiseInverse()),
        min_semi_(shape.canopy.semi_axes_m.minCoeff()) {}

  int operator()(const Vec3& x, double h) const {
    const double s_cone = cone_signed_distance(x);
    if (s_cone > h) return 0;
    const int in_shape = shape_class(x, h);
    if (in_shape == 0) return 0;
    return in_shape == 1 && s_cone < -h ? 1 : 2;
  }

 private:
  double cone_signed_distance(const Vec3& p) const {
    const Vec3 rel = p - cone_.apex;
    const double t = rel.dot(cone_.axis);
    const double d = (rel - t * cone_.axis).norm();
    if (t >= 0.0 && t <= cone_.length_m && d <= t * tan_a_)
      return -std::max(0.0, std::min(t * sin_a_ - d * cos_a_, cone_.length_m - t));
    return distance_to_cone(cone_, p);
  }

  static int of_distance(double sd, double h) { return sd > h ? 0 : sd < -h ? 1 : 2; }

  int canopy_class(const Vec3& x, double h) const {
    const Vec3 rel = x - shape_.canopy.center;
    const double k = rel.cwiseProduct(inv_semi_).norm();
    if (k > 0.0) {
      if ((k - 1.0) * min_semi_ > h) return 0;
      if ((1.0 - k) * min_semi_ > h) return 1;
      if (rel.norm() * std::abs(1.0 - 1.0 / k) <= h) return 2;
    }
    return of_distance(ellipsoid_signed_distance(shape_.canopy, x), h);
  }

  int shape_class(const Vec3& x, double h) const {
    switch (shape_.type) {
      case ShapeType::kCapsule:
        return of_distance(capsule_signed_distance(shape_.capsule, x), h);
      case ShapeType::kBox: {
        const Vec3 q = rot_.transpose() * (x - shape_.box.center);
        const Vec3 d = q.cwiseAbs() - shape_.box.half_extents_m;
        return of_distance(d.cwiseMax(0.0).norm() + std::min(d.maxCoeff(), 0.0), h);
      }
      case ShapeType::kTree: {
        // The union: inside when either part is, outside when both are.
        const int trunk = of_distance(capsule_signed_distance(shape_.capsule, x), h);
        if (trunk == 1) return 1;
        const int canopy = canopy_class(x, h);
        if (canopy == 1) return 1;
        return trunk == 0 && canopy == 0 ? 0 : 2;
      }
    }
    return 2;
  }

  const FovCone& cone_;
  const Shape& shape_;
  Eigen::Matrix3d rot_;
  double sin_a_, cos_a_, tan_a_;
  Vec3 inv_semi_;
  double min_semi_;
};

void check_tolerance(double tolerance_m) {
  SIGHTLINE_CHECK(std::isfinite(tolerance_m) && tolerance_m > 0.0,
                  "covering_spheres: tolerance_m: must be positive and finite (got ", tolerance_m, ")");
}

}  // namespace

Shape Shape::at(double t_s) const {
  Shape out = *this;
  const Vec3 shift = velocity * t_s;
  out.capsule.a += shift;
  out.capsule.b += shift;
  out.box.center += shift;
  out.canopy.center += shift;
  return out;
}

const char* to_string(ShapeType type) {
  switch (type) {
    case ShapeType::kCapsule:
      return "capsule";
    case ShapeType::kBox:
      return "box";
    case ShapeType::kTree:
      return "tree";
  }
  SIGHTLINE_ASSERT(false, "unknown shape type ", static_cast<int>(type));
}

double signed_distance_to_shape(const Shape& shape, const Vec3& p) {
  switch (shape.type) {
    case ShapeType::kCapsule:
      return capsule_signed_distance(shape.capsule, p);
    case ShapeType::kBox:
      return box_signed_distance(shape.box, p);
    case ShapeType::kTree:
      return std::min(capsule_signed_distance(shape.capsule, p), ellipsoid_signed_distance(shape.canopy, p));
  }
  SIGHTLINE_ASSERT(false, "unknown shape type ", static_cast<int>(shape.type));
}

double distance_to_shape(const Shape& shape, const Vec3& p) {
  return std::max(0.0, signed_distance_to_shape(shape, p));
}

bool cone_intersects_shape(const FovCone& cone, const Shape& shape) {
  switch (shape.type) {
    case ShapeType::kCapsule:
      return cone_meets_capsule(cone, shape.capsule);
    case ShapeType::kBox:
      return cone_meets_box(cone, shape.box);
    case ShapeType::kTree:
      return cone_meets_capsule(cone, shape.capsule) || cone_meets_ellipsoid(cone, shape.canopy);
  }
  SIGHTLINE_ASSERT(false, "unknown shape type ", static_cast<int>(shape.type));
}

BoundedVolume intersection_volume(const FovCone& cone, const Shape& shape, double rel_tol) {
  if (!cone_intersects_shape(cone, shape)) return {};
  // Only the part of the shape's box inside the cone's box can hold volume.
  const Aabb sb = shape_aabb(shape), cb = cone_aabb(cone);
  const Vec3 lo = sb.lo.cwiseMax(cb.lo), hi = sb.hi.cwiseMin(cb.hi);
  const Vec3 extent = hi - lo;
  if (!(extent.minCoeff() > 0.0)) return {};
  const double k = std::tan(cone.half_angle_rad);
  const double cone_volume = kPi / 3.0 * k * k * cone.length_m * cone.length_m * cone.length_m;
  const double target = rel_tol * std::min(shape_volume_scale(shape), cone_volume);

  // Root cells: near-cubes tiling the box (at most 8 per axis, so a flat box stays cheap).
  const double side = std::max(extent.minCoeff(), extent.maxCoeff() / 8.0);
  std::array<int, 3> n_root{};
  Vec3 cell;
  for (int i = 0; i < 3; ++i) {
    n_root[i] = std::clamp(static_cast<int>(std::ceil(extent[i] / side - 1e-9)), 1, 8);
    cell[i] = extent[i] / n_root[i];
  }
  // 0 outside, 1 wholly inside both, 2 undecided. The margins absorb the distances' rounding.
  const double slack = 1e-12 * std::max({extent.maxCoeff(), cone.length_m, 1e-300});
  const CellClassifier classifier(cone, shape);
  const auto classify = [&](const Vec3& x, double half_diag) {
    return classifier(x, half_diag * (1.0 + 1e-12) + slack);
  };

  // Breadth first: after each level the undecided cells bound the error, so stopping as soon as
  // half their volume meets the target is honest.
  long long inside_count = 0;
  double volume = 0.0;
  std::vector<Vec3> undecided, next;
  for (int i = 0; i < n_root[0]; ++i) {
    for (int j = 0; j < n_root[1]; ++j) {
      for (int l = 0; l < n_root[2]; ++l) {
        const Vec3 x = lo + Vec3((i + 0.5) * cell.x(), (j + 0.5) * cell.y(), (l + 0.5) * cell.z());
        const int c = classify(x, 0.5 * cell.norm());
        if (c == 1) ++inside_count;
        if (c == 2) undecided.push_back(x);
      }
    }
  }
  double cell_volume = cell.prod();
  volume += static_cast<double>(inside_count) * cell_volume;
  long long undecided_count = static_cast<long long>(undecided.size());
  for (int depth = 0;; ++depth) {
    const double open = static_cast<double>(undecided_count) * cell_volume;
    if (0.5 * open <= target || depth == kMaxVolumeDepth) {
      volume += 0.5 * open;
      return {volume, 0.5 * open};
    }
    cell *= 0.5;
    cell_volume *= 0.125;
    const double half_diag = 0.5 * cell.norm();
    const bool last = depth + 1 == kMaxVolumeDepth;
    inside_count = 0;
    undecided_count = 0;
    next.clear();
    for (const Vec3& parent : undecided) {
      for (int child = 0; child < 8; ++child) {
        const Vec3 x = parent + 0.5 * Vec3((child & 1) ? cell.x() : -cell.x(), (child & 2) ? cell.y() : -cell.y(),
                                           (child & 4) ? cell.z() : -cell.z());
        const int c = classify(x, half_diag);
        if (c == 1) ++inside_count;
        if (c == 2) {
          ++undecided_count;
          if (!last) next.push_back(x);  // the last level is only counted
        }
      }
    }
    volume += static_cast<double>(inside_count) * cell_volume;
    undecided.swap(next);
  }
}

std::vector<Sphere> covering_spheres(const Shape& shape, double tolerance_m) {
  check_tolerance(tolerance_m);
  std::vector<Sphere> out;
  out.reserve(static_cast<std::size_t>(covering_sphere_count(shape, tolerance_m)));
  switch (shape.type) {
    case ShapeType::kCapsule:
      capsule_spheres(shape.capsule, tolerance_m, out);
      break;
    case ShapeType::kBox:
      box_spheres(shape.box, tolerance_m, out);
      break;
    case ShapeType::kTree:
      capsule_spheres(shape.capsule, tolerance_m, out);
      // Radius depth + tau, with the depth signed: a grid point just outside the canopy (near the
      // medial region's rim) gets less, so it still reaches at most tau beyond.
      for_each_canopy_point(shape.canopy, tolerance_m, [&](const Vec3& m) {
        out.push_back({m, tolerance_m - ellipsoid_signed_distance(shape.canopy, m)});
      });
      break;
  }
  return out;
}

long long covering_sphere_count(const Shape& shape, double tolerance_m) {
  check_tolerance(tolerance_m);
  switch (shape.type) {
    case ShapeType::kCapsule:
      return capsule_count(shape.capsule, tolerance_m);
    case ShapeType::kBox:
      return plan_box(shape.box.half_extents_m, tolerance_m).count;
    case ShapeType::kTree: {
      return capsule_count(shape.capsule, tolerance_m) + canopy_count(shape.canopy, tolerance_m);
    }
  }
  SIGHTLINE_ASSERT(false, "unknown shape type ", static_cast<int>(shape.type));
}

}  // namespace sightline
