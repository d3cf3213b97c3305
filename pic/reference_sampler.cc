// The reference sampler of the UAV models, in the configuration's precision.
#include "pic/double_integrator_model.h"
#include "pic/model_reference_sampler.h"

#include <utility>

namespace sightline::pic {

std::unique_ptr<Sampler> make_reference_sampler(const PicConfig& config, const UavModelParams& params) {
  return with_uav_model(config.precision, params, [&](auto model) { return make_reference_sampler(config, std::move(model)); });
}

}  // namespace sightline::pic
