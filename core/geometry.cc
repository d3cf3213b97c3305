#include "core/geometry.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "core/error.h"

namespace sightline {
namespace {

constexpr double kPi = std::numbers::pi;
// Target accuracy of the lens integral relative to the smaller body's volume.
constexpr double kVolumeRelTol = 1e-11;

// Coordinates of a point in the cone's frame: axial t along the axis from the apex, radial
// distance d >= 0 from the axis. The solid cone is rotationally symmetric, so (t, d) is all that
// matters for distances and volumes.
struct AxialRadial {
  double t;
  double d;
};

AxialRadial axial_radial(const FovCone& cone, const Vec3& point) {
  const Vec3 rel = point - cone.apex;
  const double t = rel.dot(cone.axis);
  return {t, (rel - t * cone.axis).norm()};
}

// Distance from (t, y), y >= 0, to the cone's cross-section: the triangle apex (0, 0),
// rim (L, L tan a), (L, 0), mirrored in y. Zero inside. For y >= 0 the nearest point of the
// mirrored triangle always lies on the upper slant edge or the upper half of the cap edge.
double distance_to_section(double t, double y, double length_m, double tan_a) {
  const double rim_y = length_m * tan_a;
  if (t >= 0 && t <= length_m && y <= t * tan_a) return 0.0;
  // Slant edge from the apex to the rim.
  const double s =
      std::clamp((t * length_m + y * rim_y) / (length_m * length_m + rim_y * rim_y), 0.0, 1.0);
  const double slant = std::hypot(t - s * length_m, y - s * rim_y);
  // Cap edge: the disk at t = L, radius rim_y.
  const double cap = std::hypot(t - length_m, std::max(0.0, y - rim_y));
  return std::min(slant, cap);
}

// Depth of an inside point (t, y) below the cone's boundary: nearest of the slant surface and
// the cap (the axis is not a boundary of the solid).
double depth_in_section(double t, double y, double length_m, double half_angle_rad) {
  const double slant = t * std::sin(half_angle_rad) - y * std::cos(half_angle_rad);
  return std::max(0.0, std::min(slant, length_m - t));
}

// Any unit vector perpendicular to the unit vector a.
Vec3 any_perpendicular(const Vec3& a) {
  const Vec3 helper = std::abs(a.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  return a.cross(helper).normalized();
}

// Area of a circular segment of radius r whose chord subtends 2 * half_angle at the center:
// r^2 (a - sin a cos a). Series for small angles, where the direct form cancels.
double segment_area(double r, double half_angle) {
  const double x = 2.0 * half_angle;
  double x_minus_sin;
  if (x < 0.1) {
    const double x2 = x * x;
    x_minus_sin = x * x2 / 6.0 *
                  (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0 * (1.0 - x2 / 72.0 * (1.0 - x2 / 110.0))));
  } else {
    x_minus_sin = x - std::sin(x);
  }
  return 0.5 * r * r * x_minus_sin;
}

// Gauss-Kronrod 10/21-point rule on [-1, 1] (QUADPACK qk21): abscissae, Kronrod weights, and
// the 10-point Gauss weights of the odd-indexed abscissae.
constexpr std::array<double, 11> kXgk = {0.995657163025808080735527280689003,
                                         0.973906528517171720077964012084452,
                                         0.930157491355708226001207180059508,
                                         0.865063366688984510732096688423493,
                                         0.780817726586416897063717578345042,
                                         0.679409568299024406234327365114874,
                                         0.562757134668604683339000099272694,
                                         0.433395394129247190799265943165784,
                                         0.294392862701460198131126603103866,
                                         0.148874338981631210884826001129720,
                                         0.0};
constexpr std::array<double, 11> kWgk = {
    0.011694638867371874278064396062192, 0.032558162307964727478818972459390,
    0.054755896574351996031381300244580, 0.075039674810919952767043140916190,
    0.093125454583697605535065465083366, 0.109387158802297641899210590325805,
    0.123491976262065851077208977223419, 0.134709217311473325928054001771707,
    0.142775938577060080797094273138717, 0.147739104901338491374841515972068,
    0.149445554002916905664936468389821};
constexpr std::array<double, 5> kWg = {
    0.066671344308688137593568809893332, 0.149451349150580593145776339657697,
    0.219086362515982043995534934228163, 0.269266719309996355091226921569469,
    0.295524224714752870173892994651338};

struct RuleResult {
  double kronrod;
  double error;  // QUADPACK's estimate from |K21 - G10|
};

// One Gauss-Kronrod 21-point evaluation of f on [a, b].
template <typename F>
RuleResult gauss_kronrod21(const F& f, double a, double b) {
  const double half = 0.5 * (b - a);
  const double mid = 0.5 * (a + b);
  const double f_mid = f(mid);
  double kronrod = kWgk[10] * f_mid;
  double gauss = 0.0;
  std::array<double, 21> values{};
  values[20] = f_mid;
  for (int j = 0; j < 10; ++j) {
    const double f1 = f(mid - half * kXgk[j]);
    const double f2 = f(mid + half * kXgk[j]);
    values[2 * j] = f1;
    values[2 * j + 1] = f2;
    kronrod += kWgk[j] * (f1 + f2);
    if (j % 2 == 1) gauss += kWg[j / 2] * (f1 + f2);
  }
  // QUADPACK's scaling: the raw |K - G| is the error of G10, far above that of K21.
  const double mean = 0.5 * kronrod;
  double resasc = kWgk[10] * std::abs(f_mid - mean);
  for (int j = 0; j < 10; ++j) {
    resasc += kWgk[j] * (std::abs(values[2 * j] - mean) + std::abs(values[2 * j + 1] - mean));
  }
  resasc *= std::abs(half);
  double error = std::abs((kronrod - gauss) * half);
  if (resasc != 0.0 && error != 0.0)
    error = resasc * std::min(1.0, std::pow(200.0 * error / resasc, 1.5));
  return {kronrod * half, error};
}

// The sphere's section seen along the axis, parameterised by the polar angle phi in [0, pi]
// of the sphere: t = tc - r cos(phi), section radius s = r sin(phi). In phi the sphere's own
// square-root branch points at its poles disappear, so only the lens's tangency points
// (piece ends) are singular.
struct Slicing {
  double tc, d, r, tan_a;
  double integrand(double phi) const {
    const double t = tc - r * std::cos(phi);
    const double s = r * std::sin(phi);
    return lens_area(t * tan_a, s, d) * s;  // dt = r sin(phi) dphi = s dphi
  }
};

// Integral over [phi_a, phi_b] where the two section disks partially overlap. At a tangency
// end the lens area behaves like (phi - phi*)^(3/2); the substitution phi - phi* ~ u^2 makes
// the integrand analytic there. Near-tangencies inside the piece (complex tangency points close
// to the real axis) are handled by adaptive bisection of the Gauss-Kronrod rule.
double integrate_partial(const Slicing& slicing, double phi_a, double phi_b, bool singular_a,
                         bool singular_b, double abs_tol) {
  const double span = phi_b - phi_a;
  const auto f = [&](double u) {
    double g, dg;
    if (singular_a && singular_b) {
      g = u * u * (3.0 - 2.0 * u);
      dg = 6.0 * u * (1.0 - u);
    } else if (singular_a) {
      g = u * u;
      dg = 2.0 * u;
    } else if (singular_b) {
      g = u * (2.0 - u);
      dg = 2.0 * (1.0 - u);
    } else {
      g = u;
      dg = 1.0;
    }
    return slicing.integrand(phi_a + span * g) * dg * span;
  };
  // Local criterion with a tolerance proportional to the interval's width; bounded depth.
  struct Interval {
    double a, b;
    int depth;
  };
  std::array<Interval, 64> stack;
  int top = 0;
  stack[top++] = {0.0, 1.0, 0};
  double sum = 0.0;
  while (top > 0) {
    const Interval iv = stack[--top];
    const RuleResult res = gauss_kronrod21(f, iv.a, iv.b);
    if (res.error <= abs_tol * (iv.b - iv.a) || iv.depth >= 40 ||
        top + 2 > static_cast<int>(stack.size())) {
      sum += res.kronrod;
      continue;
    }
    const double m = 0.5 * (iv.a + iv.b);
    stack[top++] = {m, iv.b, iv.depth + 1};
    stack[top++] = {iv.a, m, iv.depth + 1};
  }
  return sum;
}

// Axial coordinate t and sphere angle phi of one piece boundary.
struct Cut {
  double t;
  double phi;
  bool tangency;  // a tangency of the section disks or a pole of the sphere (not t = 0 or L)
};

}  // namespace

FovCone make_fov_cone(const Vec3& aux, const Vec3& main, double half_angle_rad) {
  const Vec3 los = main - aux;
  const double length_m = los.norm();
  SIGHTLINE_CHECK(std::isfinite(length_m) && length_m > 0.0,
                  "make_fov_cone: main: must differ from aux and be finite (got |main - aux| = ",
                  length_m, ")");
  SIGHTLINE_CHECK(half_angle_rad > 0.0 && half_angle_rad < kPi / 2,
                  "make_fov_cone: half_angle_rad: must be in (0, pi/2) (got ", half_angle_rad, ")");
  FovCone cone;
  cone.apex = aux;
  cone.axis = los / length_m;
  cone.length_m = length_m;
  cone.half_angle_rad = half_angle_rad;
  return cone;
}

LosPoints los_points(const FovCone& cone, const Vec3& center, double radius) {
  const double t_center = (center - cone.apex).dot(cone.axis);
  const double t1 = std::clamp(t_center, 0.0, cone.length_m);
  LosPoints out;
  out.p1 = cone.apex + t1 * cone.axis;
  // Inside the segment, center - p1 is perpendicular to the LoS. Beyond an end, p1 is that end
  // and the ray runs from it straight to the center: this keeps the clearance continuous and at
  // the apex end equal to the apex's distance to the sphere.
  const Vec3 to_center = center - out.p1;
  const double h = to_center.norm();
  out.direction =
      h > 1e-12 * std::max(1.0, cone.length_m) ? Vec3(to_center / h) : any_perpendicular(cone.axis);
  const double cone_radius = t1 * std::tan(cone.half_angle_rad);
  out.p2 = out.p1 + cone_radius * out.direction;
  out.p3 = center - radius * out.direction;
  // p3 - p2 = direction * (h - r - cone_radius): the paper's ||q3 - q1|| - ||q2 - q1||.
  out.los_clearance_m = h - radius - cone_radius;
  return out;
}

bool cone_contains(const FovCone& cone, const Vec3& point) {
  const AxialRadial ar = axial_radial(cone, point);
  return ar.t >= 0 && ar.t <= cone.length_m && ar.d <= ar.t * std::tan(cone.half_angle_rad);
}

double distance_to_cone(const FovCone& cone, const Vec3& point) {
  const AxialRadial ar = axial_radial(cone, point);
  return distance_to_section(ar.t, ar.d, cone.length_m, std::tan(cone.half_angle_rad));
}

bool cone_intersects_sphere(const FovCone& cone, const Vec3& center, double radius) {
  return distance_to_cone(cone, center) <= radius;
}

double cone_sphere_clearance(const FovCone& cone, const Vec3& center, double radius) {
  const AxialRadial ar = axial_radial(cone, center);
  const double dist = distance_to_section(ar.t, ar.d, cone.length_m, std::tan(cone.half_angle_rad));
  if (dist > 0.0) return dist - radius;
  return -(depth_in_section(ar.t, ar.d, cone.length_m, cone.half_angle_rad) + radius);
}

double lens_area(double r1, double r2, double d) {
  r1 = std::max(r1, 0.0);
  r2 = std::max(r2, 0.0);
  d = std::abs(d);
  if (r1 == 0.0 || r2 == 0.0 || d >= r1 + r2) return 0.0;
  if (d <= std::abs(r1 - r2)) {
    const double r_min = std::min(r1, r2);
    return kPi * r_min * r_min;
  }
  // Half chord from the four non-negative factors (no cancellation beyond the inputs'), then the
  // two segment half-angles by atan2, accurate near tangency where acos is not.
  const double prod = (r1 + r2 + d) * (r1 + r2 - d) * (d + r1 - r2) * (d - r1 + r2);
  const double half_chord = std::sqrt(std::max(prod, 0.0)) / (2.0 * d);
  const double x1 = (d * d + r1 * r1 - r2 * r2) / (2.0 * d);  // center 1 to the chord, signed
  const double x2 = d - x1;
  return segment_area(r1, std::atan2(half_chord, x1)) +
         segment_area(r2, std::atan2(half_chord, x2));
}

double intersection_volume(const FovCone& cone, const Vec3& center, double radius) {
  if (!(radius > 0.0)) return 0.0;
  const AxialRadial c = axial_radial(cone, center);
  const double len = cone.length_m;
  const double k = std::tan(cone.half_angle_rad);
  const double r = radius;
  if (c.t - r >= len || c.t + r <= 0.0) return 0.0;
  if (distance_to_section(c.t, c.d, len, k) >= r) return 0.0;

  // Piece boundaries on [max(0, tc - r), min(L, tc + r)]. The form of the slice (disjoint,
  // one disk inside the other, lens) changes only where an end of the sphere's chord d -+ s
  // crosses a cone line y = +-k t, i.e. where the circle (t - tc)^2 + (y - d)^2 = r^2 meets
  // y = sigma k t: (1 + k^2) t^2 - 2 (tc + sigma k d) t + tc^2 + d^2 - r^2 = 0.
  std::array<Cut, 6> cuts;  // two ends, at most two per cone line
  int n_cuts = 0;
  const auto phi_at = [&](double t, double s) { return std::atan2(s, c.t - t); };
  const auto sphere_s = [&](double t) {
    const double dt = t - c.t;
    return std::sqrt(std::max(0.0, (r - dt) * (r + dt)));
  };
  const double t_lo = std::max(0.0, c.t - r);
  const double t_hi = std::min(len, c.t + r);
  if (c.t - r >= 0.0) {
    cuts[n_cuts++] = {t_lo, 0.0, true};
  } else {
    cuts[n_cuts++] = {t_lo, phi_at(0.0, sphere_s(0.0)), false};
  }
  if (c.t + r <= len) {
    cuts[n_cuts++] = {t_hi, kPi, true};
  } else {
    cuts[n_cuts++] = {t_hi, phi_at(len, sphere_s(len)), false};
  }
  const double qa = 1.0 + k * k;
  const double qc = (c.t - r) * (c.t + r) + c.d * c.d;
  for (const double sigma : {1.0, -1.0}) {
    const double qb = c.t + sigma * k * c.d;
    const double disc = qb * qb - qa * qc;
    if (disc <= 0.0) {
      // No crossing, but a near-tangency (the circle passes close to the line) makes the lens
      // integrand nearly singular at the foot point tf = qb / qa: cut there so the feature sits at
      // a piece end, where the substitution and the adaptive rule resolve it.
      const double tf = qb / qa;
      const double gap = std::abs(sigma * k * c.t - c.d) / std::sqrt(qa) - r;
      if (gap < 0.5 * r && tf > t_lo && tf < t_hi) {
        cuts[n_cuts++] = {tf, phi_at(tf, sphere_s(tf)), true};
      }
      continue;
    }
    // Stable roots: q = qb + sign(qb) sqrt(disc); roots q / qa and qc / q.
    const double q = qb + std::copysign(std::sqrt(disc), qb);
    for (const double t : {q / qa, q != 0.0 ? qc / q : 0.0}) {
      if (t <= t_lo || t >= t_hi) continue;
      // On the line, the chord end is at distance |sigma k t - d| = s from the chord center.
      cuts[n_cuts++] = {t, phi_at(t, std::abs(sigma * k * t - c.d)), true};
    }
  }
  for (int i = 1; i < n_cuts; ++i) {  // insertion sort of the few cuts
    for (int j = i; j > 0 && cuts[j].t < cuts[j - 1].t; --j) std::swap(cuts[j], cuts[j - 1]);
  }

  const Slicing slicing{c.t, c.d, r, k};
  // Absolute tolerance per unit of the (0, 1) parameter: relative to the smaller of the two
  // bodies, which bounds the volume.
  const double abs_tol =
      kVolumeRelTol * std::min(4.0 / 3.0 * kPi * r * r * r, kPi / 3.0 * k * k * len * len * len);
  double volume = 0.0;
  for (int i = 0; i + 1 < n_cuts; ++i) {
    const Cut& a = cuts[i];
    const Cut& b = cuts[i + 1];
    if (!(b.t > a.t)) continue;
    // Classify the piece at its middle; the form is constant between cuts.
    const double phi_mid = 0.5 * (a.phi + b.phi);
    const double t_mid = c.t - r * std::cos(phi_mid);
    const double rho = t_mid * k;
    const double s = r * std::sin(phi_mid);
    if (rho + s <= c.d) continue;  // disjoint
    if (s >= rho + c.d) {
      // Cone section inside the sphere section: integral of pi k^2 t^2.
      volume += kPi * k * k * (b.t * b.t * b.t - a.t * a.t * a.t) / 3.0;
    } else if (rho >= s + c.d) {
      // Sphere section inside the cone section: integral of pi (r^2 - (t - tc)^2).
      const double ua = a.t - c.t, ub = b.t - c.t;
      volume += kPi * (r * r * (ub - ua) - (ub * ub * ub - ua * ua * ua) / 3.0);
    } else {
      volume += integrate_partial(slicing, a.phi, b.phi, a.tangency, b.tangency, abs_tol);
    }
  }
  return std::max(volume, 0.0);
}

bool view_occluded(const Vec3& aux, const Vec3& main, double half_angle_rad, const std::vector<Obstacle>& obstacles) {
  if (aux == main)
    return std::any_of(obstacles.begin(), obstacles.end(),
                       [&](const Obstacle& o) { return (o.center - aux).norm() <= o.radius; });
  const FovCone cone = make_fov_cone(aux, main, half_angle_rad);
  return std::any_of(obstacles.begin(), obstacles.end(),
                     [&](const Obstacle& o) { return cone_intersects_sphere(cone, o.center, o.radius); });
}

}  // namespace sightline
