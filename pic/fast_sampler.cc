// The fast sampler of the UAV model, in the configuration's precision.
#include "pic/double_integrator_model.h"
#include "pic/model_fast_sampler.h"

namespace sightline::pic {

std::unique_ptr<Sampler> make_fast_sampler(const PicConfig& config, int threads) {
  if (config.precision == Precision::kFloat) return make_fast_sampler(config, DoubleIntegratorModel<float>{}, threads);
  return make_fast_sampler(config, DoubleIntegratorModel<double>{}, threads);
}

}  // namespace sightline::pic
