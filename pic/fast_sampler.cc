// The fast sampler of the UAV models, in the configuration's precision.
#include "pic/double_integrator_model.h"
#include "pic/model_fast_sampler.h"

#include <utility>

namespace sightline::pic {

std::unique_ptr<Sampler> make_fast_sampler(const PicConfig& config, const UavModelParams& params, int threads) {
  return with_uav_model(config.precision, params, [&](auto model) { return make_fast_sampler(config, std::move(model), threads); });
}

}  // namespace sightline::pic
