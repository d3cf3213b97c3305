#include "config.h"

#include "core/error.h"
#include "experiments/config/controller_config.h"

namespace sightline::python {
namespace {

constexpr const char* kConfigSource = "config";

std::string shown(const py::handle& value) { return py::repr(value).cast<std::string>(); }

// A Python value as JSON, so that the file reader checks it: a dict key in place of a JSON path.
nlohmann::json to_json(const py::handle& value, const std::string& path) {
  if (value.is_none()) return nullptr;
  if (py::isinstance<py::bool_>(value)) return value.cast<bool>();
  if (py::isinstance<py::int_>(value)) {
    int overflow = 0;
    const long long v = PyLong_AsLongLongAndOverflow(value.ptr(), &overflow);
    SIGHTLINE_CHECK(overflow == 0, kConfigSource, ": ", path, ": out of range (got ", shown(value), ")");
    return v;
  }
  if (py::isinstance<py::float_>(value)) return value.cast<double>();
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::isinstance<py::dict>(value)) {
    nlohmann::json out = nlohmann::json::object();
    for (const auto& [key, item] : value.cast<py::dict>()) {
      SIGHTLINE_CHECK(py::isinstance<py::str>(key), kConfigSource, ": ", path, ": keys must be strings (got ",
                      shown(key), ")");
      const std::string name = key.cast<std::string>();
      out[name] = to_json(item, path + "/" + name);
    }
    return out;
  }
  if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
    nlohmann::json out = nlohmann::json::array();
    std::size_t i = 0;
    for (const auto& item : value) out.push_back(to_json(item, concat(path, "/", i++)));
    return out;
  }
  throw InputError(concat(kConfigSource, ": ", path, ": not a JSON value (got ", shown(value), ")"));
}

}  // namespace

RunConfig controller_config(const py::object& config) {
  if (config.is_none()) return {};
  SIGHTLINE_CHECK(py::isinstance<py::dict>(config), kConfigSource, ": expected a dict or None (got ",
                  shown(config), ")");
  const RunConfig defaults;
  return apply_controller_config(to_json(config, ""), kConfigSource, defaults, false);
}

pic::PicConfig with_sampler_keys(const py::object& keys, const pic::PicConfig& base, const std::string& source) {
  if (keys.is_none()) return base;
  SIGHTLINE_CHECK(py::isinstance<py::dict>(keys), source, ": expected a dict or None (got ", shown(keys), ")");
  RunConfig c;
  c.pic = base;
  const nlohmann::json section = {{"sampler", to_json(keys, "/sampler")}};
  return apply_controller_config(section, source, c, false).pic;
}

}  // namespace sightline::python
