// Peak memory of the fast sampler at K = 65536, H = 100: with a fixed temperature the noise lives
// in per-thread block scratch, so building the sampler and running one iteration grows the
// process's peak resident set by a few MB, not by the 3 K H doubles (157 MB) a kept noise array
// would take. The adaptive temperature does keep that array, which shows the measurement sees it.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "pic/benchmark_problem.h"
#include "pic/sampler.h"

namespace sightline::pic {
namespace {

// A field of /proc/self/status in kB ("VmRSS", "VmHWM"), or -1.
long status_kb(const std::string& field) {
  std::ifstream in("/proc/self/status");
  std::string key;
  long value = 0;
  while (in >> key) {
    if (key == field + ":" && in >> value) return value;
    in.ignore(1 << 12, '\n');
  }
  return -1;
}

// Linux resets the peak resident set (VmHWM) to the current one when 5 is written to clear_refs.
bool reset_peak_rss() {
  std::ofstream out("/proc/self/clear_refs");
  out << "5";
  out.flush();
  return static_cast<bool>(out);
}

// Growth of the peak resident set, in MB, while a sampler for `config` is built and iterated once.
double peak_growth_mb(const PicConfig& config) {
  if (!reset_peak_rss()) return -1.0;
  const long before = status_kb("VmRSS");
  {
    auto sampler = make_fast_sampler(config, 2);
    sampler->iterate(benchmark_problem(), NoiseKey{3, 0, 0});
    EXPECT_EQ(sampler->weights().size(), static_cast<std::size_t>(config.samples));
  }
  return static_cast<double>(status_kb("VmHWM") - before) / 1024.0;
}

TEST(Memory, OneIterationAtLargeKAndHNeedsNoKTimesHArray) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer's shadow memory and quarantine change the resident set";
#endif
  if (!reset_peak_rss() || status_kb("VmHWM") < 0) GTEST_SKIP() << "no /proc/self/clear_refs or VmHWM";
  constexpr int kSamples = 65536, kHorizon = 100;
  const double noise_array_mb = 3.0 * kSamples * kHorizon * sizeof(double) / (1024.0 * 1024.0);
  PicConfig fixed = benchmark_config(kSamples, kHorizon);
  const double fixed_mb = peak_growth_mb(fixed);
  PicConfig adaptive = fixed;
  adaptive.adaptive_ess_fraction = 0.1;
  const double adaptive_mb = peak_growth_mb(adaptive);
  RecordProperty("fixed_temperature_peak_growth_mb", std::to_string(fixed_mb));
  RecordProperty("adaptive_temperature_peak_growth_mb", std::to_string(adaptive_mb));
  // Per-sample arrays (costs, weights: 1.5 MB), block records (3 H doubles per 64 samples: 2.4 MB),
  // two threads' scratch (0.3 MB) and the threads themselves.
  EXPECT_GE(fixed_mb, 0.0);
  EXPECT_LT(fixed_mb, 10.0) << "a " << noise_array_mb << " MB noise array would be K x H";
  // Most of the array, not all: pages the allocator kept resident from the first measurement
  // count in `before` (measured 149.96 MB against the array's 150 MB), and 80% is still 12 times
  // the fixed path's bound.
  EXPECT_GT(adaptive_mb, 0.8 * noise_array_mb) << "the measurement must see the adaptive path's K x H array";
}

}  // namespace
}  // namespace sightline::pic
