// The example model of docs/extending.md (examples/rollout_model/my_model.h): it is a
// RolloutModel in both precisions, and its fast sampler equals its reference sampler.
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "pic/model_fast_sampler.h"
#include "pic/model_reference_sampler.h"
#include "examples/rollout_model/my_model.h"
#include "sampler_equality.h"

namespace sightline::pic {
namespace {

static_assert(RolloutModel<MyModel<double>>);
static_assert(RolloutModel<MyModel<float>>);

PicConfig example_config(Precision precision) {
  PicConfig c;
  c.samples = 300;
  c.horizon = 12;
  c.lambda = 5.0;
  c.precision = precision;
  return c;
}

MyProblem example_problem() {
  MyProblem p;
  p.start.p = Vec3(0, 0, 1);
  p.start.v = Vec3::Zero();
  p.goal = Vec3(3, 2, 1);
  return p;
}

TEST(ExampleModel, FastSamplerEqualsReferenceInDouble) {
  const PicConfig c = example_config(Precision::kDouble);
  auto fast = make_fast_sampler(c, MyModel{}, 2);
  auto ref = make_reference_sampler(c, MyModel{});
  testing::expect_fast_equals_reference(*fast, *ref, example_problem(), 3);
}

TEST(ExampleModel, FloatSamplerEqualsItsReferenceAndIsIdenticalAcrossThreads) {
  const PicConfig c = example_config(Precision::kFloat);
  auto fast = make_fast_sampler(c, MyModel<float>{}, 2);
  auto ref = make_reference_sampler(c, MyModel<float>{});
  const NoiseKey key{3, 0, 0};
  fast->iterate(example_problem(), key);
  ref->iterate(example_problem(), key);
  for (int k = 0; k < c.samples; ++k) ASSERT_EQ(fast->costs()[k], ref->costs()[k]) << k;
  std::vector<std::unique_ptr<BasicSampler<MyProblem>>> samplers;
  for (int threads : {1, 2, 8}) samplers.push_back(make_fast_sampler(c, MyModel<float>{}, threads));
  testing::expect_bitwise_identical(samplers, example_problem(), 3);
}

}  // namespace
}  // namespace sightline::pic
