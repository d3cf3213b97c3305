// The reference sampler of the UAV model.
#include "pic/double_integrator_model.h"
#include "pic/model_reference_sampler.h"

namespace sightline::pic {

std::unique_ptr<Sampler> make_reference_sampler(const PicConfig& config) {
  return make_reference_sampler(config, DoubleIntegratorModel{});
}

}  // namespace sightline::pic
