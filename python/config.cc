#include "config.h"

#include <cmath>
#include <limits>

#include "core/error.h"

namespace sightline::python {
namespace {

constexpr const char* kConfigSource = "config";
constexpr const char* kSettingNames = "samples, horizon, lambda, sigma, ess_target, smoothing";

std::string shown(const py::handle& value) { return py::repr(value).cast<std::string>(); }

int int_setting(const py::handle& value, const std::string& field) {
  SIGHTLINE_CHECK(py::isinstance<py::int_>(value) && !py::isinstance<py::bool_>(value), field,
                  ": must be an integer (got ", shown(value), ")");
  int overflow = 0;
  const long long v = PyLong_AsLongLongAndOverflow(value.ptr(), &overflow);
  SIGHTLINE_CHECK(overflow == 0 && v >= std::numeric_limits<int>::min() && v <= std::numeric_limits<int>::max(),
                  field, ": out of range (got ", shown(value), ")");
  return static_cast<int>(v);
}

double number_setting(const py::handle& value, const std::string& field) {
  SIGHTLINE_CHECK((py::isinstance<py::int_>(value) || py::isinstance<py::float_>(value)) &&
                      !py::isinstance<py::bool_>(value),
                  field, ": must be a number (got ", shown(value), ")");
  return value.cast<double>();
}

}  // namespace

void apply_sampler_settings(const SamplerSettings& s, const std::string& source, pic::PicConfig& pic) {
  const std::string at = source + ": ";
  if (s.samples) SIGHTLINE_CHECK(*s.samples >= 1, at, "samples: must be at least 1 (got ", *s.samples, ")");
  if (s.horizon) SIGHTLINE_CHECK(*s.horizon >= 1, at, "horizon: must be at least 1 (got ", *s.horizon, ")");
  if (s.lambda)
    SIGHTLINE_CHECK(std::isfinite(*s.lambda) && *s.lambda > 0, at,
                    "lambda: must be positive and finite (got ", *s.lambda, ")");
  if (s.sigma)
    SIGHTLINE_CHECK(std::isfinite(*s.sigma) && *s.sigma > 0, at,
                    "sigma: must be positive and finite (got ", *s.sigma, ")");
  if (s.ess_target)
    SIGHTLINE_CHECK(*s.ess_target >= 0 && *s.ess_target <= 1, at,
                    "ess_target: must be in [0, 1] (got ", *s.ess_target, ")");
  if (s.smoothing)
    SIGHTLINE_CHECK(*s.smoothing >= 0 && *s.smoothing < 1, at,
                    "smoothing: must be in [0, 1) (got ", *s.smoothing, ")");
  if (s.samples) pic.samples = *s.samples;
  if (s.horizon) pic.horizon = *s.horizon;
  if (s.lambda) {
    pic.lambda = *s.lambda;
    pic.adaptive_ess_fraction = 0.0;
  }
  if (s.sigma) pic.sigma = Vec3::Constant(*s.sigma);
  if (s.ess_target) pic.adaptive_ess_fraction = *s.ess_target;
  if (s.smoothing) pic.smoothing = *s.smoothing;
  pic.validate();
}

ControllerConfig controller_config(const py::object& config) {
  ControllerConfig c;
  if (config.is_none()) return c;
  SIGHTLINE_CHECK(py::isinstance<py::dict>(config), kConfigSource, ": expected a dict or None (got ",
                  shown(config), ")");
  SamplerSettings s;
  for (const auto& [key, value] : config.cast<py::dict>()) {
    const std::string name = py::str(key).cast<std::string>();
    const std::string field = concat(kConfigSource, ": ", name);
    if (name == "samples") s.samples = int_setting(value, field);
    else if (name == "horizon") s.horizon = int_setting(value, field);
    else if (name == "lambda") s.lambda = number_setting(value, field);
    else if (name == "sigma") s.sigma = number_setting(value, field);
    else if (name == "ess_target") s.ess_target = number_setting(value, field);
    else if (name == "smoothing") s.smoothing = number_setting(value, field);
    else throw InputError(concat(kConfigSource, ": unknown key (got ", shown(key), "; expected ", kSettingNames, ")"));
  }
  apply_sampler_settings(s, kConfigSource, c.pic);
  return c;
}

}  // namespace sightline::python
