// Operations on the nominal control sequence shared by both samplers.
#pragma once

#include <limits>
#include <vector>

#include "core/error.h"
#include "pic/config.h"
#include "pic/sampler.h"
#include "pic/sampling_strategy.h"

namespace sightline::pic {

/// nominal_t += delta~_t, with delta~ the exponentially smoothed update
/// (delta~_0 = delta_0, delta~_t = s * delta~_{t-1} + (1 - s) * delta_t; s = 0 is the plain MPPI
/// update), then clamped to the acceleration box. `delta` is axis-major: delta[i * H + t].
/// With `rate` (the smooth strategy, pic/sampling_strategy.h) delta is the rate's update:
/// rate_t += delta~_t, then nominal_t += rate_dt_s * rate_t, clamped.
template <class Control>
void apply_update(const PicConfig& config, const double* delta, std::vector<Control>& nominal,
                  std::vector<Control>* rate = nullptr) {
  const int horizon = config.horizon;
  const double s = config.smoothing;
  const double a = config.max_accel;
  for (int i = 0; i < Control::RowsAtCompileTime; ++i) {
    double smoothed = delta[i * horizon];
    for (int t = 0; t < horizon; ++t) {
      if (t > 0) smoothed = s * smoothed + (1.0 - s) * delta[i * horizon + t];
      double step = smoothed;
      if (rate != nullptr) {
        double& r = (*rate)[t][i];
        r += smoothed;
        step = config.rate_dt_s * r;
      }
      double u = nominal[t][i] + step;
      u = u < -a ? -a : u;
      u = u > a ? a : u;
      nominal[t][i] = u;
    }
  }
}

/// Warm start: drop the first control, repeat the last.
template <class Control>
void shift_nominal(std::vector<Control>& nominal) {
  for (std::size_t t = 1; t < nominal.size(); ++t) nominal[t - 1] = nominal[t];
}

/// What both samplers share: the validated configuration, its strategy's tables and the nominal
/// sequence (with the smooth strategy also the nominal rate), with the Sampler accessors over
/// them. Starts from a zero nominal (and rate).
template <class Problem, int D>
class NominalSampler : public BasicSampler<Problem, D> {
 public:
  using Control = typename BasicSampler<Problem, D>::Control;

  /// `model_precision` is the precision of the model's rollouts; the configuration must name it,
  /// and one noise std per control axis.
  NominalSampler(const PicConfig& config, Precision model_precision) : config_(config) {
    config_.validate();
    SIGHTLINE_CHECK(config_.precision == model_precision, "pic sampler: precision: the model rolls out in ",
                    to_string(model_precision), " but the configuration asks for ", to_string(config_.precision));
    SIGHTLINE_CHECK(config_.sigma.size() == static_cast<std::size_t>(D), "pic sampler: sigma: the model has ", D,
                    " controls per step but the configuration gives ", config_.sigma.size(), " noise stds");
    nominal_.assign(static_cast<std::size_t>(config_.horizon), Control::Zero());
    strategy_ = make_strategy_tables(config_);
    if (strategy_.smooth()) rate_ = nominal_;
  }
  Control first_control() const override { return nominal_.front(); }
  /// The rate shifts as pytorch_mppi's SMPPI shifts it: its new last step is zero.
  void shift() override {
    shift_nominal(nominal_);
    if (!rate_.empty()) {
      shift_nominal(rate_);
      rate_.back() = Control::Zero();
    }
  }
  const std::vector<Control>& rate() const override { return rate_; }
  const std::vector<Control>& nominal() const override { return nominal_; }
  void set_nominal(const std::vector<Control>& nominal) override {
    SIGHTLINE_CHECK(nominal.size() == nominal_.size(), "pic sampler: nominal: must have horizon = ",
                    nominal_.size(), " controls (got ", nominal.size(), ")");
    nominal_ = nominal;
    for (Control& r : rate_) r = Control::Zero();
  }
  const PicConfig& config() const override { return config_; }

  // One pass of one task: the whole iterate(), for samplers with no finer split.
  int max_threads() const override { return std::numeric_limits<int>::max(); }
  int begin_iteration(const Problem& problem, const NoiseKey& key) override {
    pending_problem_ = &problem;
    pending_key_ = key;
    return 1;
  }
  void run_task(int /*pass*/, int /*task*/) override { pending_stats_ = this->iterate(*pending_problem_, pending_key_); }
  int end_pass(int /*pass*/) override { return 0; }
  IterationStats end_iteration() override { return pending_stats_; }

 protected:
  /// The iteration's update from the weighted noise `delta` (axis-major), for the strategy.
  void update_nominal(const double* delta) { apply_update(config_, delta, nominal_, rate_.empty() ? nullptr : &rate_); }

  PicConfig config_;
  StrategyTables strategy_;
  std::vector<Control> nominal_;
  std::vector<Control> rate_;  // smooth only: the nominal rate r_t, else empty

 private:
  const Problem* pending_problem_ = nullptr;
  NoiseKey pending_key_;
  IterationStats pending_stats_;
};

}  // namespace sightline::pic
