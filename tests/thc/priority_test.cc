#include "thc/priority.h"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "tests/uniform.h"

namespace sightline::thc {
namespace {

using sightline::testing::Uniform;

// Orthogonal projector onto span(rows) by an eigen-decomposition (independent of Gram-Schmidt).
Mat3 span_projector(const std::vector<Vec3>& rows) {
  Mat3 gram = Mat3::Zero();
  for (const Vec3& r : rows) gram += r * r.transpose();
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(gram);
  Mat3 p = Mat3::Zero();
  for (int i = 0; i < 3; ++i) {
    if (eig.eigenvalues()(i) > 1e-9 * std::max(1.0, eig.eigenvalues()(2))) {
      p += eig.eigenvectors().col(i) * eig.eigenvectors().col(i).transpose();
    }
  }
  return p;
}

PriorityLevel random_level(Uniform& u, int rows, double activation = 1.0) {
  PriorityLevel level;
  for (int j = 0; j < rows; ++j) level.add(u.vec(-1, 1), u(-3, 3), activation);
  return level;
}

TEST(ActivationProjector, FullyActiveRowsGiveTheOrthogonalProjector) {
  Uniform u(11, 0x9a1u);
  for (int trial = 0; trial < 100; ++trial) {
    const int m = 1 + trial % 4;  // 4 rows in 3-D: rank 3
    const PriorityLevel level = random_level(u, m);
    const Mat3 p = activation_projector(level.jacobian, level.activation, 1e-14);
    EXPECT_LT((p - span_projector(level.jacobian)).norm(), 1e-9);
    EXPECT_LT((p * p - p).norm(), 1e-9);
  }
}

// A row dependent on the rows before it (a residual of rounding noise, as when a projected LoS
// row lies in the span of Tasks 1 and 2) adds nothing, and the rows after it keep their own
// directions: the projector is still the one onto the span.
TEST(ActivationProjector, DependentRowWithRoundingNoiseDoesNotTiltLaterRows) {
  const std::vector<Vec3> rows = {Vec3(1, 0, 0), Vec3(1, 3e-16, -2e-16), Vec3(0.3, 1, 0)};
  const std::vector<double> active(3, 1.0);
  const Mat3 p = activation_projector(rows, active, 1e-14);
  EXPECT_LT((p - span_projector({rows[0], rows[2]})).norm(), 1e-12);
  EXPECT_LT((p * Vec3(0, 0, 1)).norm(), 1e-12);
}

// With every row of the higher levels fully active, N = I - J_aug^+ J_aug (augmented, not a
// product of single projectors), and no lower task moves J_high a.
TEST(SolvePriority, AugmentedNullSpaceAndStrictPriority) {
  Uniform u(12, 0x9a1u);
  DampingParams damping;
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<PriorityLevel> levels = {random_level(u, 1), random_level(u, 1)};
    const std::vector<Vec3> all = {levels[0].jacobian[0], levels[1].jacobian[0]};
    // Feasible and well conditioned: the two rows are far from parallel.
    if (span_projector(all).trace() < 1.5 ||
        std::abs(all[0].normalized().dot(all[1].normalized())) > 0.9 || all[0].norm() < 0.3 || all[1].norm() < 0.3) {
      continue;
    }
    const PriorityResult base = solve_priority(levels, u.vec(-3, 3), damping);
    EXPECT_LT((base.null_space - (Mat3::Identity() - span_projector(all))).norm(), 1e-9);
    // The higher tasks reach their desired values (up to the 1e-6 damping floor).
    for (int i = 0; i < 2; ++i) EXPECT_NEAR(all[i].dot(base.accel), levels[i].desired[0], 1e-4);

    // Another lowest task, and an extra level below, change nothing in the higher rows.
    const PriorityResult other_lowest = solve_priority(levels, u.vec(-3, 3), damping);
    std::vector<PriorityLevel> more = levels;
    more.push_back(random_level(u, 2));
    const PriorityResult extra_level = solve_priority(more, u.vec(-3, 3), damping);
    for (int i = 0; i < 2; ++i) {
      EXPECT_NEAR(all[i].dot(other_lowest.accel), all[i].dot(base.accel), 1e-9);
      EXPECT_NEAR(all[i].dot(extra_level.accel), all[i].dot(base.accel), 1e-9);
    }
    // The first level is unaffected by the second.
    const PriorityResult first_only = solve_priority({levels[0]}, u.vec(-3, 3), damping);
    EXPECT_NEAR(all[0].dot(first_only.accel), all[0].dot(base.accel), 1e-9);
  }
}

// A partially active row ends at the intermediate value h b + (1 - h) (value without it).
TEST(SolvePriority, PartialActivationBlendsContinuously) {
  Uniform u(13, 0x9a1u);
  DampingParams damping;
  for (int trial = 0; trial < 50; ++trial) {
    const Vec3 lowest = u.vec(-3, 3);
    PriorityLevel level = random_level(u, 1);
    if (level.jacobian[0].norm() < 0.5) continue;
    const Vec3& j = level.jacobian[0];
    for (const double h : {0.0, 1e-9, 0.3, 0.7, 1.0}) {
      level.activation[0] = h;
      const PriorityResult r = solve_priority({level}, lowest, damping);
      // Tolerance: the 1e-6 damping floor on rows of norm >= 0.5.
      EXPECT_NEAR(j.dot(r.accel), h * level.desired[0] + (1 - h) * j.dot(lowest), 5e-5) << h;
    }
    level.activation[0] = 1e-9;
    EXPECT_LT((solve_priority({level}, lowest, damping).accel - lowest).norm(), 1e-8);
  }
}

TEST(DampedPinv, MatchesLeastSquaresAndStaysBoundedNearSingularity) {
  Uniform u(14, 0x9a1u);
  DampingParams damping;
  const std::vector<Vec3> rows = {Vec3(1, 0, 0), Vec3(0, 2, 0)};
  const Vec3 a = damped_pinv_times(rows, {3.0, 4.0}, damping);
  EXPECT_NEAR((a - Vec3(3.0, 2.0, 0.0)).norm(), 0.0, 1e-5);
  // Two almost parallel rows asking for different values: the exact pseudo-inverse would ask
  // for ~1e6; the variable damping keeps it near the data.
  const std::vector<Vec3> parallel = {Vec3(1, 0, 0), Vec3(1, 1e-6, 0)};
  EXPECT_LT(damped_pinv_times(parallel, {1.0, -1.0}, damping).norm(), 10.0);
}

}  // namespace
}  // namespace sightline::thc
