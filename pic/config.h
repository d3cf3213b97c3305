// Configuration and problem of the path integral (MPPI) sampler (docs/model.md, "PIC").
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string_view>
#include <vector>

#include "core/types.h"
#include "pic/cost_terms.h"

namespace sightline::pic {

/// Weights of the running and terminal costs of the UAV model (pic/double_integrator_model.h),
/// indexed by UavCostTerms::Term (another rollout model brings its own, as pic/drag_box_model.h
/// does).
using CostWeights = TermWeights<UavCostTerms>;

/// The most controls per step a rollout model may have (pic/model.h): a noise draw's 4 D words
/// stay in registers.
inline constexpr int kMaxControlDim = 8;

/// The arithmetic of the rollouts (noise, dynamics, costs): double, or float in twice the lanes
/// per register. The weights, the sums over samples and the update are in double for both.
enum class Precision { kDouble, kFloat };

/// "double" or "float".
const char* to_string(Precision precision);
/// The precision named `name` ("double" or "float"), nullopt for any other name.
std::optional<Precision> parse_precision(std::string_view name);

/// The precision whose rollouts are in E.
template <class E>
inline constexpr Precision kPrecisionOf = sizeof(E) == sizeof(float) ? Precision::kFloat : Precision::kDouble;

/// How a sample's noise is drawn over the horizon (pic/sampling_strategy.h, docs/model.md,
/// "Sampling strategies"):
enum class SamplingStrategy {
  kWhite,    ///< "white": an independent normal per step and axis (the paper's MPPI)
  kSmooth,   ///< "smooth": noise on the control's rate, a smoothness cost (pytorch_mppi's SMPPI)
  kKernel,   ///< "kernel": normals at support points, RBF-interpolated over the horizon (KMPPI)
  kColored,  ///< "colored": white noise through a first-order low-pass filter over the horizon
};

/// "white", "smooth", "kernel" or "colored".
const char* to_string(SamplingStrategy strategy);
/// The strategy named `name`, nullopt for any other name.
std::optional<SamplingStrategy> parse_sampling_strategy(std::string_view name);
/// Every strategy, in the order of the configuration's choices.
inline constexpr SamplingStrategy kSamplingStrategies[] = {SamplingStrategy::kWhite, SamplingStrategy::kSmooth,
                                                           SamplingStrategy::kKernel, SamplingStrategy::kColored};

/// MPPI settings, whatever the model: K, H, the temperature or its ESS target, gamma, the noise,
/// the control box, the smoothing and the precision. The per-axis box [-max_accel, max_accel] is
/// applied to every sampled control u = u_nom + eps; the noise used everywhere after that (rollout
/// and the importance-sampling term) is the clamped one, eps = clamp(u_nom + eps) - u_nom. A
/// model's own parameters (weights, margins, limits) live with the model (UavModelParams,
/// DragBoxParams).
///
/// Two scales: the softmax temperature (`lambda`, or the adaptive one) and the importance-sampling
/// scale gamma (`importance_sampling_scale`, as nav2's MPPI calls it) in the total cost
///   S_k = C_k + gamma * sum_t u_nom_t^T Sigma^-1 eps_t.
/// The MPPI of Williams et al. has gamma = lambda; keeping gamma separate (default 1) lets the
/// adaptive temperature move without changing the cost it weighs, so ESS stays monotone in it.
struct PicConfig {
  static constexpr int kMaxSamples = 1 << 24;          ///< the sample index is a 32-bit counter word
  static constexpr int kMaxHorizon = 100000;
  static constexpr double kMaxSampleSteps = 1e8;       ///< K*H; scratch is about 40 bytes per sample-step
  int samples = 1024;                       ///< K
  int horizon = 30;                         ///< H steps (the closed loop's too: one default)
  double dt = 0.1;                          ///< s
  double lambda = 1.0;                      ///< temperature
  /// Noise std per control axis (m/s^2 for the UAV): one per axis of the model's control.
  std::vector<double> sigma = {1.0, 1.0, 1.0};
  double max_accel = 3.0;                   ///< |u| per axis, m/s^2
  double importance_sampling_scale = 1.0;   ///< gamma >= 0 (see above); 0 drops the term
  /// > 0: choose the softmax temperature each iteration so that ESS ~ this fraction of K
  /// (reported in IterationStats::lambda) instead of using `lambda`.
  double adaptive_ess_fraction = 0.0;
  double smoothing = 0.0;                   ///< in [0,1): exponential smoothing of the nominal update
  Precision precision = Precision::kDouble; ///< of the rollouts; double reproduces the paper's tables
  static constexpr int kMaxSupportPoints = 256;  ///< kernel: the W table is H x M floats
  SamplingStrategy strategy = SamplingStrategy::kWhite;
  /// smooth: the sampled action is a_t + rate_dt_s (r_t + sigma z_t), r the nominal rate.
  double rate_dt_s = 1.0;
  /// smooth: weight w of w sum_t |a_{t+1} - a_t|^2 over each sample's actions.
  double smoothness_weight = 1.0;
  int support_points = 10;                  ///< kernel: M, spread evenly over steps 0 .. H - 1
  double kernel_width_steps = 5.0;          ///< kernel: the RBF's sigma, in steps
  /// kernel_width_steps' range: below it the kernel is the identity to the last bit (the noise
  /// vanishes between support points), above it 2 w^2 leaves the range where the kernel matrix
  /// can be told from all ones.
  static constexpr double kMinKernelWidthSteps = 0.01, kMaxKernelWidthSteps = 1000.0;
  double cutoff_hz = 1.0;                   ///< colored: the low-pass filter's cutoff frequency
  /// Throws InputError naming the field when a value is out of range or not finite: K or H < 1 or
  /// too large, K*H > kMaxSampleSteps, dt, lambda, sigma or max_accel <= 0 or not finite, no sigma,
  /// negative importance_sampling_scale, adaptive_ess_fraction outside [0, 1], smoothing outside [0, 1);
  /// and the chosen strategy's own keys: rate_dt_s <= 0 or a negative smoothness_weight (smooth),
  /// support_points outside [2, min(H, kMaxSupportPoints)], kernel_width_steps outside
  /// [kMinKernelWidthSteps, kMaxKernelWidthSteps] or one whose kernel matrix is singular (kernel),
  /// cutoff_hz <= 0 (colored). The other strategies' keys are not read.
  void validate() const;
};

/// The rollout models of the UAV (pic/double_integrator_model.h) the samplers can plan with.
enum class UavModel {
  kDoubleIntegrator,      ///< "double_integrator": the paper's eq. (1)
  kDoubleIntegratorDrag,  ///< "double_integrator_drag": the same with quadratic drag -c |v| v
};

/// "double_integrator" or "double_integrator_drag".
const char* to_string(UavModel model);
/// The model named `name`, nullopt for any other name.
std::optional<UavModel> parse_uav_model(std::string_view name);
/// Every UAV model, in the order of the configuration's choices.
inline constexpr UavModel kUavModels[] = {UavModel::kDoubleIntegrator, UavModel::kDoubleIntegratorDrag};

/// The UAV model's parameters: which model the rollouts use, its cost weights, the obstacles'
/// inflation, its speed limit and its drag.
struct UavModelParams {
  UavModel model = UavModel::kDoubleIntegrator;
  CostWeights weights;
  double obstacle_margin_m = 0.5;           ///< inflation of every obstacle
  /// |v| bound of the rollouts, m/s; infinity (the default) never clamps. The closed loop sets
  /// the plant's (core/dynamics.h).
  double max_speed = std::numeric_limits<double>::infinity();
  double drag_per_m = 0.0;                  ///< c of double_integrator_drag; 0 for double_integrator
  /// Throws InputError naming the field: a negative or non-finite weight, margin or drag, max_speed
  /// <= 0 or NaN, or a drag given to the model without drag.
  void validate() const;
};

/// One planning problem: where the UAV is, where it should go, what to avoid.
struct PicProblem {
  UavState start;
  Vec3 goal = Vec3::Zero();
  /// The goal moves at this velocity over the horizon (goal + goal_velocity * t) and the
  /// velocity cost penalizes v - goal_velocity: a moving viewpoint is tracked, not chased.
  Vec3 goal_velocity = Vec3::Zero();
  std::vector<Obstacle> obstacles;          ///< centers at the current time; moving ones predicted along velocity
  bool has_view_target = false;             ///< occlusion term active
  UavState view_target;                     ///< main UAV, predicted at constant velocity
};

/// Throws InputError naming the field when a position, velocity or obstacle is not finite or an
/// obstacle radius is negative.
void validate_problem(const PicProblem& problem);

/// Per-iteration diagnostics.
struct IterationStats {
  double min_cost = 0;
  double mean_cost = 0;
  double effective_sample_size = 0;         ///< 1 / sum w^2, in [1, K]
  double weight_entropy = 0;                ///< -sum w log w, nats
  double lambda = 0;                        ///< temperature used (after adaptation)
};

/// Random stream identity: results are a pure function of (key, nominal, problem, config).
struct NoiseKey {
  std::uint64_t seed = 0;
  std::uint32_t uav = 0;
  std::uint64_t control_step = 0;
};

}  // namespace sightline::pic
