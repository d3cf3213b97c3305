// Strict-priority composition of acceleration-level tasks with smooth activation
// (docs/model.md, "THC": the augmented null space, not a product of single projectors).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "core/types.h"

namespace sightline::thc {

using Mat3 = Eigen::Matrix3d;

/// One priority level: m rows, each a scalar task with Jacobian row J_j (stored as a Vec3), the
/// value b_j that J_j a should take, and an activation h_j in [0, 1] (1 = fully active,
/// 0 = absent). Rows are plain 3-vectors: every product below is a fixed-size 3 x 3 operation.
struct PriorityLevel {
  std::vector<Vec3> jacobian;
  std::vector<double> desired;
  std::vector<double> activation;

  int rows() const { return static_cast<int>(jacobian.size()); }
  /// Appends one row.
  void add(const Vec3& row, double desired_value, double activation_weight);
};

/// Damping of the pseudo-inverses.
struct DampingParams {
  /// lambda^2 floor of the task pseudo-inverse (A^T A + lambda^2 I)^-1 A^T; rows are O(1)
  /// geometric Jacobians, so this costs a relative task error of about 1e-6.
  double damping = 1e-6;
  /// Variable damping (Nakamura / Chiaverini): when the smallest relevant singular value s of
  /// the projected rows falls below singular_threshold, lambda^2 grows continuously to
  /// damping + max_damping (1 - (s / singular_threshold)^2), bounding the gain of a nearly
  /// singular row to about 1 / (2 sqrt(max_damping)) = 1.6 (e.g. Task 3 when the obstacle sits
  /// near the main UAV, where only moving along the Task 2 direction would help).
  double singular_threshold = 0.2;
  double max_damping = 0.1;
  /// Regularisation mu^2 of the null-space projector: a projected row whose residual r (after
  /// the rows already taken) is tiny enters with weight |r|^2 / (|r|^2 + mu^2), so the projector
  /// is continuous through rank changes and exact (to ~mu^2 / |r|^2) elsewhere.
  double projector_regularization = 1e-14;
};

/// pinv_damped(A) y = (A^T A + lambda^2 I)^-1 A^T y, A with rows `rows`, with the variable
/// lambda^2 of DampingParams.
Vec3 damped_pinv_times(const std::vector<Vec3>& rows, const std::vector<double>& y, const DampingParams& damping);

/// Activation-weighted projector onto the row space of A: rows are taken in order of decreasing
/// activation (ties by index), orthogonalised (Gram-Schmidt) against the rows already taken, and
/// each residual direction q enters with weight h_j |r|^2 / (|r|^2 + mu^2):
///   P = sum_j w_j q_j q_j^T,   0 <= P <= I.
/// With every h_j = 1 (and rows not near-dependent) P is the orthogonal projector A^+ A.
Mat3 activation_projector(const std::vector<Vec3>& rows, const std::vector<double>& activation,
                          double regularization);

struct PriorityResult {
  Vec3 accel = Vec3::Zero();
  std::vector<Vec3> level_accel;  ///< contribution of each level, the lowest task last
  Mat3 null_space = Mat3::Identity();  ///< N left for the lowest task
  std::vector<Mat3> level_null_space;  ///< N each level was projected with (identity for the first)
};

/// Strict priority, highest level first:
///   a = 0, N = I;  for each level:  A = J N,  a += pinv_damped(A) H (b - J a),  N = N (I - P(A, H));
///   finally a += N lowest.
/// H = diag(activation). With every row of levels 1..i fully active, N after level i equals the
/// augmented projector I - J_aug^+ J_aug of all their rows (the recursive form of Siciliano and
/// Slotine), a lies in their row space, so N lowest = N (lowest - a) and no lower level changes
/// J a of those rows. For a single row with activation h the row ends at
/// J a = h b + (1 - h) J lowest: the "intermediate desired value" of Mansard et al. 2009,
/// continuous in h, equal to the row being absent at h = 0.
PriorityResult solve_priority(const std::vector<PriorityLevel>& levels, const Vec3& lowest_accel,
                              const DampingParams& damping);

}  // namespace sightline::thc
