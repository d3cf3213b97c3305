#include "pic/config.h"

#include <cmath>
#include <string>

#include "core/error.h"
#include "pic/sampling_strategy.h"

namespace sightline::pic {
namespace {

constexpr const char* kSource = "pic config";

void check_finite(double value, const char* field) {
  SIGHTLINE_CHECK(std::isfinite(value), kSource, ": ", field, ": must be finite (got ", value, ")");
}

void check_positive(double value, const char* field) {
  check_finite(value, field);
  SIGHTLINE_CHECK(value > 0.0, kSource, ": ", field, ": must be > 0 (got ", value, ")");
}

void check_nonnegative(double value, const char* field) {
  check_finite(value, field);
  SIGHTLINE_CHECK(value >= 0.0, kSource, ": ", field, ": must be >= 0 (got ", value, ")");
}

void check_finite(const Vec3& v, const char* field) {
  for (int i = 0; i < 3; ++i) {
    SIGHTLINE_CHECK(std::isfinite(v[i]), "pic problem: ", field, "[", i, "]: must be finite (got ",
                    v[i], ")");
  }
}

}  // namespace

const char* to_string(Precision precision) { return precision == Precision::kFloat ? "float" : "double"; }

std::optional<Precision> parse_precision(std::string_view name) {
  for (Precision p : {Precision::kDouble, Precision::kFloat})
    if (name == to_string(p)) return p;
  return std::nullopt;
}

void PicConfig::validate() const {
  SIGHTLINE_CHECK(samples >= 1, kSource, ": samples: must be >= 1 (got ", samples, ")");
  SIGHTLINE_CHECK(samples <= kMaxSamples, kSource, ": samples: must be <= ", kMaxSamples, " (got ",
                  samples, ")");
  SIGHTLINE_CHECK(horizon >= 1, kSource, ": horizon: must be >= 1 (got ", horizon, ")");
  SIGHTLINE_CHECK(horizon <= kMaxHorizon, kSource, ": horizon: must be <= ", kMaxHorizon, " (got ",
                  horizon, ")");
  const double sample_steps = static_cast<double>(samples) * horizon;
  SIGHTLINE_CHECK(sample_steps <= kMaxSampleSteps, kSource,
                  ": samples * horizon: must be <= ", kMaxSampleSteps, " (got ", samples, " * ", horizon, " = ",
                  sample_steps, ")");
  check_positive(dt, "dt");
  check_positive(lambda, "lambda");
  SIGHTLINE_CHECK(sigma.size() >= 1, kSource, ": sigma: must have one std per control axis (got none)");
  for (std::size_t i = 0; i < sigma.size(); ++i) check_positive(sigma[i], concat("sigma[", i, "]").c_str());
  check_positive(max_accel, "max_accel");
  check_nonnegative(importance_sampling_scale, "importance_sampling_scale");
  check_finite(adaptive_ess_fraction, "adaptive_ess_fraction");
  SIGHTLINE_CHECK(adaptive_ess_fraction >= 0.0 && adaptive_ess_fraction <= 1.0, kSource,
                  ": adaptive_ess_fraction: must be in [0, 1] (got ", adaptive_ess_fraction, ")");
  check_finite(smoothing, "smoothing");
  SIGHTLINE_CHECK(smoothing >= 0.0 && smoothing < 1.0, kSource,
                  ": smoothing: must be in [0, 1) (got ", smoothing, ")");
  switch (strategy) {
    case SamplingStrategy::kWhite:
      break;
    case SamplingStrategy::kSmooth:
      check_positive(rate_dt_s, "rate_dt_s");
      check_nonnegative(smoothness_weight, "smoothness_weight");
      break;
    case SamplingStrategy::kKernel: {
      const int most = horizon < kMaxSupportPoints ? horizon : kMaxSupportPoints;
      SIGHTLINE_CHECK(support_points >= 2 && support_points <= most, kSource, ": support_points: must be in [2, ",
                      most, "] (the horizon ", horizon, ", at most ", kMaxSupportPoints, ") (got ", support_points, ")");
      check_finite(kernel_width_steps, "kernel_width_steps");
      SIGHTLINE_CHECK(kernel_width_steps >= kMinKernelWidthSteps && kernel_width_steps <= kMaxKernelWidthSteps, kSource,
                      ": kernel_width_steps: must be in [", kMinKernelWidthSteps, ", ", kMaxKernelWidthSteps, "] (got ",
                      shortest(kernel_width_steps), ")");
      (void)make_strategy_tables(*this);  // refuses a width whose kernel matrix is singular
      break;
    }
    case SamplingStrategy::kColored:
      check_positive(cutoff_hz, "cutoff_hz");
      break;
  }
}

const char* to_string(SamplingStrategy strategy) {
  switch (strategy) {
    case SamplingStrategy::kSmooth:
      return "smooth";
    case SamplingStrategy::kKernel:
      return "kernel";
    case SamplingStrategy::kColored:
      return "colored";
    case SamplingStrategy::kWhite:
      break;
  }
  return "white";
}

std::optional<SamplingStrategy> parse_sampling_strategy(std::string_view name) {
  for (SamplingStrategy s : kSamplingStrategies)
    if (name == to_string(s)) return s;
  return std::nullopt;
}

const char* to_string(UavModel model) {
  return model == UavModel::kDoubleIntegratorDrag ? "double_integrator_drag" : "double_integrator";
}

std::optional<UavModel> parse_uav_model(std::string_view name) {
  for (UavModel m : kUavModels)
    if (name == to_string(m)) return m;
  return std::nullopt;
}

void UavModelParams::validate() const {
  constexpr const char* kModel = "uav model";
  SIGHTLINE_CHECK(max_speed > 0.0, kModel, ": max_speed: must be > 0 (got ", max_speed, ")");
  const auto check = [&](double value, const std::string& field) {
    SIGHTLINE_CHECK(std::isfinite(value) && value >= 0.0, kModel, ": ", field, ": must be finite and >= 0 (got ",
                    shortest(value), ")");
  };
  check(obstacle_margin_m, "obstacle_margin_m");
  for (int t = 0; t < UavCostTerms::kCount; ++t) check(weights[t], std::string("weights.") + UavCostTerms::kTable[t].name);
  check(drag_per_m, "drag_per_m");
  SIGHTLINE_CHECK(model == UavModel::kDoubleIntegratorDrag || drag_per_m == 0.0, kModel, ": drag_per_m: ",
                  shortest(drag_per_m), " is the drag of ", to_string(UavModel::kDoubleIntegratorDrag), ", but the model is ",
                  to_string(model));
}

void validate_problem(const PicProblem& problem) {
  check_finite(problem.start.p, "start.p");
  check_finite(problem.start.v, "start.v");
  check_finite(problem.goal, "goal");
  check_finite(problem.goal_velocity, "goal_velocity");
  for (std::size_t j = 0; j < problem.obstacles.size(); ++j) {
    const Obstacle& o = problem.obstacles[j];
    for (int i = 0; i < 3; ++i) {
      SIGHTLINE_CHECK(std::isfinite(o.center[i]) && std::isfinite(o.velocity[i]),
                      "pic problem: obstacles[", j, "]: center and velocity must be finite (got ",
                      o.center.transpose(), " / ", o.velocity.transpose(), ")");
    }
    SIGHTLINE_CHECK(std::isfinite(o.radius) && o.radius >= 0.0, "pic problem: obstacles[", j,
                    "].radius: must be finite and >= 0 (got ", o.radius, ")");
  }
  if (problem.has_view_target) {
    check_finite(problem.view_target.p, "view_target.p");
    check_finite(problem.view_target.v, "view_target.v");
  }
}

}  // namespace sightline::pic
