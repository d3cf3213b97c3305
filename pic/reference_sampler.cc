// The reference sampler of the UAV model, in the configuration's precision.
#include "pic/double_integrator_model.h"
#include "pic/model_reference_sampler.h"

namespace sightline::pic {

std::unique_ptr<Sampler> make_reference_sampler(const PicConfig& config) {
  if (config.precision == Precision::kFloat) return make_reference_sampler(config, DoubleIntegratorModel<float>{});
  return make_reference_sampler(config, DoubleIntegratorModel<double>{});
}

}  // namespace sightline::pic
