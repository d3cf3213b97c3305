#include "thc/priority.h"

#include <algorithm>
#include <numeric>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

namespace sightline::thc {

void PriorityLevel::add(const Vec3& row, double desired_value, double activation_weight) {
  jacobian.push_back(row);
  desired.push_back(desired_value);
  activation.push_back(activation_weight);
}

Vec3 damped_pinv_times(const std::vector<Vec3>& rows, const std::vector<double>& y, const DampingParams& damping) {
  Mat3 gram = Mat3::Zero();
  Vec3 rhs = Vec3::Zero();
  for (size_t j = 0; j < rows.size(); ++j) {
    gram += rows[j] * rows[j].transpose();
    rhs += rows[j] * y[j];
  }
  double lambda_sq = damping.damping;
  const int rank_max = static_cast<int>(std::min<size_t>(rows.size(), 3));
  if (rank_max > 0 && damping.max_damping > 0.0 && damping.singular_threshold > 0.0) {
    // Eigenvalues ascending: the smallest singular value the row count allows is number 3 - rank_max.
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(gram, Eigen::EigenvaluesOnly);
    const double sigma_sq = std::max(0.0, eig.eigenvalues()(3 - rank_max));
    const double ratio_sq = sigma_sq / (damping.singular_threshold * damping.singular_threshold);
    if (ratio_sq < 1.0) lambda_sq += damping.max_damping * (1.0 - ratio_sq);
  }
  return (gram + lambda_sq * Mat3::Identity()).ldlt().solve(rhs);
}

Mat3 activation_projector(const std::vector<Vec3>& rows, const std::vector<double>& activation,
                          double regularization) {
  std::vector<int> order(rows.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int i, int j) { return activation[i] > activation[j]; });
  Mat3 projector = Mat3::Zero();
  Vec3 basis[3];
  int taken = 0;
  for (const int j : order) {
    const double h = activation[j];
    if (!(h > 0.0) || taken == 3) break;
    Vec3 r = rows[j];
    for (int pass = 0; pass < 2; ++pass) {  // twice: one Gram-Schmidt pass loses orthogonality
      for (int k = 0; k < taken; ++k) r -= basis[k].dot(r) * basis[k];
    }
    const double norm_sq = r.squaredNorm();
    if (!(norm_sq > 1e-300)) continue;
    const Vec3 q = r / std::sqrt(norm_sq);
    const double weight = std::min(h, 1.0) * norm_sq / (norm_sq + regularization);
    projector += weight * (q * q.transpose());
    // A residual at the regularization scale is the rounding noise of a row dependent on those
    // taken: its direction is arbitrary, and later rows must not lose their component along it.
    // (Rows are O(1) geometric Jacobians, so 1e-24 is noise even without regularization.)
    if (norm_sq > std::max(regularization, 1e-24)) basis[taken++] = q;
  }
  return projector;
}

PriorityResult solve_priority(const std::vector<PriorityLevel>& levels, const Vec3& lowest_accel,
                              const DampingParams& damping) {
  PriorityResult result;
  Vec3 a = Vec3::Zero();
  Mat3 null_space = Mat3::Identity();
  result.level_accel.reserve(levels.size() + 1);
  result.level_null_space.reserve(levels.size());
  std::vector<Vec3> projected;
  std::vector<double> error;
  for (const PriorityLevel& level : levels) {
    result.level_null_space.push_back(null_space);
    Vec3 delta = Vec3::Zero();
    const int m = level.rows();
    if (m > 0) {
      projected.resize(m);
      error.resize(m);
      for (int j = 0; j < m; ++j) {
        projected[j] = null_space.transpose() * level.jacobian[j];  // row J_j N as a column
        error[j] = level.activation[j] * (level.desired[j] - level.jacobian[j].dot(a));
      }
      delta = damped_pinv_times(projected, error, damping);
      a += delta;
      null_space = null_space * (Mat3::Identity() - activation_projector(projected, level.activation,
                                                                         damping.projector_regularization));
    }
    result.level_accel.push_back(delta);
  }
  // N lowest, not N (lowest - a): the same when N is a projector (a then lies in the row space of
  // the active rows, N a = 0), and with partial activation it makes a single row end exactly at
  // h b + (1 - h) J lowest.
  const Vec3 lowest = null_space * lowest_accel;
  a += lowest;
  result.level_accel.push_back(lowest);
  result.accel = a;
  result.null_space = null_space;
  return result;
}

}  // namespace sightline::thc
