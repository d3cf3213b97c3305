#include "pic/sampling_strategy.h"

#include <cmath>
#include <numbers>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "core/error.h"

namespace sightline::pic {

StrategyTables make_strategy_tables(const PicConfig& config) {
  StrategyTables s;
  s.kind = config.strategy;
  const int h = config.horizon;
  s.draws = h;
  switch (config.strategy) {
    case SamplingStrategy::kWhite:
      break;
    case SamplingStrategy::kSmooth:
      s.rate_dt = config.rate_dt_s;
      s.smoothness_weight = config.smoothness_weight;
      break;
    case SamplingStrategy::kKernel: {
      const int m = config.support_points;
      s.draws = m;
      const double width = config.kernel_width_steps;
      const auto kernel = [&](double a, double b) { return std::exp(-(a - b) * (a - b) / (2.0 * width * width)); };
      const auto support = [&](int j) { return static_cast<double>(j) * (h - 1) / (m - 1); };
      Eigen::MatrixXd gram(m, m);
      for (int a = 0; a < m; ++a)
        for (int b = 0; b < m; ++b) gram(a, b) = kernel(support(a), support(b));
      const Eigen::LDLT<Eigen::MatrixXd> ldlt(gram);
      // The condition from the spectrum: LDLT's estimate passes a rank-deficient matrix (its
      // solve drops zero pivots), and too wide a kernel is one (all ones).
      const Eigen::VectorXd spectrum = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(gram, Eigen::EigenvaluesOnly).eigenvalues();
      const double rcond = ldlt.info() == Eigen::Success && spectrum.minCoeff() > 0 ? spectrum.minCoeff() / spectrum.maxCoeff() : 0.0;
      SIGHTLINE_CHECK(rcond >= 1e-10, "pic config: kernel_width_steps: the kernel matrix of ", m,
                      " support points over ", h, " steps is singular at width ", shortest(width),
                      " (reciprocal condition ", shortest(rcond), "); use a narrower width or fewer support points");
      // W^T = K(T, T)^-1 K(T, t): one solve for all H columns.
      Eigen::MatrixXd cross(m, h);
      for (int j = 0; j < m; ++j)
        for (int t = 0; t < h; ++t) cross(j, t) = kernel(support(j), t);
      const Eigen::MatrixXd wt = ldlt.solve(cross);
      s.interpolation.resize(static_cast<std::size_t>(h) * m);
      for (int t = 0; t < h; ++t)
        for (int j = 0; j < m; ++j) s.interpolation[static_cast<std::size_t>(t) * m + j] = static_cast<float>(wt(j, t));
      const int half = m / 2, stride = s.mirrored_stride();
      s.mirrored.assign(static_cast<std::size_t>((h + 1) / 2) * stride, 0.0f);
      for (int t = 0; t < (h + 1) / 2; ++t) {
        float* row = s.mirrored.data() + static_cast<std::size_t>(t) * stride;
        for (int j = 0; j < half; ++j) {
          row[j] = static_cast<float>((wt(j, t) + wt(m - 1 - j, t)) / 2);
          row[half + j] = static_cast<float>((wt(j, t) - wt(m - 1 - j, t)) / 2);
        }
        if (m % 2 == 1) row[2 * half] = static_cast<float>(wt(half, t));
      }
      break;
    }
    case SamplingStrategy::kColored: {
      const double alpha = std::exp(-2.0 * std::numbers::pi * config.cutoff_hz * config.dt);
      s.alpha = static_cast<float>(alpha);
      s.beta = static_cast<float>(std::sqrt(1.0 - alpha * alpha));
      break;
    }
  }
  return s;
}

}  // namespace sightline::pic
