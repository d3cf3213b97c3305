// Fast MPPI kernel. Until the SIMD kernel lands, forwards to the reference (same results).
#include "pic/sampler.h"

namespace sightline::pic {

std::unique_ptr<Sampler> make_fast_sampler(const PicConfig& config, int threads) {
  (void)threads;
  return make_reference_sampler(config);
}

}  // namespace sightline::pic
