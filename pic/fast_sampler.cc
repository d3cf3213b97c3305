// The fast sampler of the UAV model.
#include "pic/double_integrator_model.h"
#include "pic/model_fast_sampler.h"

namespace sightline::pic {

std::unique_ptr<Sampler> make_fast_sampler(const PicConfig& config, int threads) {
  return make_fast_sampler(config, DoubleIntegratorModel{}, threads);
}

}  // namespace sightline::pic
