// The adaptive temperature (pic/weights.h): log ESS's slope against finite differences, the
// safeguarded Newton search against the target, its ends, its cost against bisection.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "pic/weights.h"

namespace sightline::pic {
namespace {

// Costs spread like a sampler's: a few near the best, a long tail.
std::vector<double> costs(int k, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::gamma_distribution<double> tail(1.5, 40.0);
  std::vector<double> c(k);
  for (double& x : c) x = 120.0 + tail(rng);
  return c;
}

// The sums at temperature T, in plain double.
WeightSums sums_of(const std::vector<double>& c, double temperature) {
  WeightSums s;
  s.min_cost = *std::min_element(c.begin(), c.end());
  for (double x : c) {
    const double d = x - s.min_cost;
    const double e = std::exp(-d / temperature);
    s.sum_cost += x;
    s.z += e;
    s.sum_sq += e * e;
    s.sum_e_delta += e * d;
    s.sum_sq_delta += e * e * d;
  }
  return s;
}

double spread(const std::vector<double>& c) {
  return *std::max_element(c.begin(), c.end()) - *std::min_element(c.begin(), c.end());
}

TEST(LogEss, SlopeMatchesFiniteDifferences) {
  const std::vector<double> c = costs(3000, 1);
  for (double temperature : {0.05, 0.5, 3.0, 20.0, 400.0}) {
    const WeightSums s = sums_of(c, temperature);
    const LogEss g = log_ess(s, temperature);
    const double h = 1e-5;  // in log(lambda)
    const double up = log_ess(sums_of(c, temperature * std::exp(h)), temperature * std::exp(h)).value;
    const double down = log_ess(sums_of(c, temperature * std::exp(-h)), temperature * std::exp(-h)).value;
    const double central = (up - down) / (2 * h);
    EXPECT_NEAR(g.slope, central, 1e-6 * std::max(1.0, std::abs(central))) << "T " << temperature;
    EXPECT_NEAR(std::exp(g.value), s.z * s.z / s.sum_sq, 1e-9 * std::exp(g.value));
    EXPECT_GE(g.slope, 0.0);  // ESS grows with the temperature
  }
}

TEST(AdaptLambda, ReachesTheTargetToRoundingInFewerEvaluationsThanBisection) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const std::vector<double> c = costs(2048, seed);
    for (double fraction : {0.01, 0.05, 0.2, 0.5, 0.9}) {
      const double target = fraction * c.size();
      int evaluations = 0;
      const double lambda = adapt_lambda(spread(c), target, 1.0, [&](double t) {
        ++evaluations;
        return sums_of(c, t);
      });
      const WeightSums s = sums_of(c, lambda);
      EXPECT_NEAR(s.z * s.z / s.sum_sq / target, 1.0, 1e-12) << "seed " << seed << " fraction " << fraction;
      // Bisection to the same tolerance needs 36 evaluations.
      EXPECT_LE(evaluations, 14) << "seed " << seed << " fraction " << fraction;
    }
  }
}

TEST(AdaptLambda, ReturnsTheNearerEndForATargetOutsideTheBracket) {
  const std::vector<double> c = costs(500, 4);
  const double d = spread(c);
  const auto sums_at = [&](double t) { return sums_of(c, t); };
  // More than K: not even the hottest end reaches it.
  EXPECT_NEAR(adapt_lambda(d, 600.0, 1.0, sums_at), d * kAdaptiveHigh, 1e-8 * d * kAdaptiveHigh);
  // Below 1: every temperature reaches it, the coldest end is returned.
  EXPECT_NEAR(adapt_lambda(d, 0.5, 1.0, sums_at), d * kAdaptiveLow, 1e-8 * d * kAdaptiveLow);
}

TEST(AdaptLambda, EqualCostsKeepTheFallback) {
  const std::vector<double> c(100, 7.0);
  int evaluations = 0;
  EXPECT_EQ(adapt_lambda(spread(c), 20.0, 2.5,
                         [&](double t) {
                           ++evaluations;
                           return sums_of(c, t);
                         }),
            2.5);
  EXPECT_EQ(evaluations, 0);
}

}  // namespace
}  // namespace sightline::pic
