// The harness's statistics for Python scripts: the one 95% t-interval the tables and pooled
// blocks report, and a UAV metric reduced over a run's UAVs as a pooled block reduces it
// (experiments/analysis/pooled.h), so that no script computes either a second way.
#include <pybind11/stl.h>

#include "bindings.h"
#include "core/error.h"
#include "experiments/analysis/pooled.h"
#include "experiments/analysis/tables.h"

namespace sightline::python {

void bind_analysis(py::module_& m) {
  m.def(
      "summarize",
      [](const std::vector<double>& xs) {
        const Summary s = summarize(xs);
        py::dict out;
        out["mean"] = xs.empty() ? py::object(py::none()) : py::object(py::float_(s.mean));
        out["ci95_low"] = s.n >= 2 ? py::object(py::float_(s.ci95_low)) : py::object(py::none());
        out["ci95_high"] = s.n >= 2 ? py::object(py::float_(s.ci95_high)) : py::object(py::none());
        out["n"] = s.n;
        return out;
      },
      py::arg("xs"),
      "Mean and 95% Student-t interval of xs, as the tables and pooled blocks report them: "
      "{mean, ci95_low, ci95_high, n}, the interval None below two values (mean None for none).");
  m.def(
      "reduce_uavs",
      [](const std::vector<py::dict>& uavs, const std::string& metric, const std::string& over, const std::string& reduce) {
        // A run's UAVs as metrics.json lists them (the main UAV first), reduced by the engine's rule.
        RunRecord record;
        for (const py::dict& u : uavs) {
          std::map<std::string, double> values;
          if (u.contains(metric.c_str())) values[metric] = u[metric.c_str()].cast<double>();
          record.uavs.push_back(std::move(values));
        }
        PooledMetric m;
        m.metric = metric;
        m.uavs = over;
        m.reduce = reduce;
        SIGHTLINE_CHECK(over == "aux" || over == "all" || over == "main", "reduce_uavs: over: expected aux, all or main (got '", over, "')");
        SIGHTLINE_CHECK(reduce == "mean" || reduce == "sum" || reduce == "min" || reduce == "max",
                        "reduce_uavs: reduce: expected mean, sum, min or max (got '", reduce, "')");
        const std::optional<double> x = pooled_value(record, m);
        SIGHTLINE_CHECK(x.has_value(), "reduce_uavs: no UAV of the run has ", metric);
        return *x;
      },
      py::arg("uavs"), py::arg("metric"), py::arg("over") = "aux", py::arg("reduce") = "mean",
      "A UAV metric of one run reduced over its UAVs (uavs: metrics.json's list, the main UAV first; over: "
      "aux, all or main; reduce: mean, sum, min or max), as a pooled block's metric is.");
}

}  // namespace sightline::python
