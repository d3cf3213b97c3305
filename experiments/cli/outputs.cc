#include "experiments/cli/outputs.h"

#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/scenario.h"
#include "experiments/analysis/pooled.h"
#include "experiments/config/study_file.h"
#include "experiments/cli/export_sqlite.h"
#include "experiments/config/controller_config.h"
#include "experiments/loop/diagnostics.h"
#include "experiments/records/run_output.h"
#include "experiments/records/run_record.h"
#include "experiments/loop/simulation.h"
#include "experiments/sweep/tune.h"

namespace sightline::cli {
namespace {

using nlohmann::json;

// The keys of an object, in the files' (sorted) order; auxN_ for the per-UAV fields of a record.
std::string keys(const json& j) {
  std::string out;
  for (const auto& [key, value] : j.items()) {
    std::string k = key;
    if (k.rfind("aux", 0) == 0 && k.size() > 4 && k[3] >= '1' && k[3] <= '9') {
      if (k[3] != '1') continue;
      k = "auxN" + k.substr(4);
    }
    out += (out.empty() ? "`" : ", `") + k + "`";
  }
  return out;
}

// A two-step run that has every optional part: a shape, noisy sensing, diagnostics with one
// rollout. Its files' keys are the ones every run writes, optional ones included.
struct Example {
  json trajectory, metrics, diagnostics, record;
};

Example example_run() {
  json doc = scenario_json(load_scenario("s1_trees"));
  doc["steps"] = 2;
  doc["main"]["task_schedule"] = json::array({{{"step", 0}, {"task", "reachability"}}});
  doc["shapes"] = json::array({{{"type", "box"}, {"center", {20, 2, 2}}, {"half_extents_m", {0.5, 0.5, 0.5}}}});
  const Scenario s = parse_scenario(doc.dump(), "outputs example");
  RunConfig config;
  config.pic.samples = 16;
  config.pic.horizon = 4;
  config.perception.position_sd_m = 0.1;
  const VariantSpec variant = parse_builtin_variant("full");
  DiagnosticsCollector diagnostics(1, s.dt);
  const RunResult run = simulate(s, variant, 1, 1, config, &diagnostics);
  Example e;
  e.trajectory = trajectory_json(s, variant, 1, run);
  e.metrics = metrics_json(s, variant, 1, run);
  e.diagnostics = json::parse(diagnostics.jsonl().substr(0, diagnostics.jsonl().find('\n')));
  e.record = make_run_record(s, variant.name, 1, config, run).to_json();
  return e;
}

}  // namespace

std::string outputs_markdown() {
  const Example e = example_run();
  std::ostringstream md;
  md << "| file | written by | schema | keys or columns |\n|---|---|---|---|\n";
  const auto row = [&](const std::string& file, const std::string& writer, const std::string& schema,
                       const std::string& what) {
    md << "| " << file << " | " << writer << " | " << schema << " | " << what << " |\n";
  };
  const json& main = e.trajectory.at("uavs").at(0);
  const json& aux = e.trajectory.at("uavs").at(1);
  row("`DIR/trajectory.json`", "`run`", "`sightline.trajectory/1`",
      keys(e.trajectory) + "; each of `uavs`: " + keys(main) + ", an aux UAV's also " + [&] {
        json extra = aux;
        for (const auto& [k, v] : main.items()) extra.erase(k);
        return keys(extra);
      }());
  row("`DIR/metrics.json`", "`run`", "`sightline.metrics/1`",
      keys(e.metrics) + "; each of `uavs`: " + keys(e.metrics.at("uavs").at(1)));
  row("`DIR/diagnostics.jsonl`", "`run --diagnostics`", std::string("`") + kDiagnosticsSchema + "`",
      "a line per step and UAV: " + keys(e.diagnostics) + "; `thc`: " + keys(e.diagnostics.at("thc")) +
          "; `sampler`: " + keys(e.diagnostics.at("sampler")));
  row("`DIR/runs.jsonl`", "`sweep` (`runs-shard-I.jsonl` for a shard)", "a flat record a line",
      keys(e.record) + "; a study's sweep adds `study_hash`, a random family's record `instance_redraws`");
  row("`DIR/table_NAME.json`", "`sweep`, `merge`", "a list of rows",
      "`table`, `scenario`, `uav`, `metric`, `variant`, `mean`, `ci95_low`, `ci95_high`, `n`, `paper`");
  row("`DIR/table_robustness.json`", "`sweep`, `merge`", "a list of rows",
      "`table`, `scenario`, `uav`, `metric`, `treated`, `ablated`, `n`, `treated_mean`, `treated_ci95`, `ablated_mean`, "
      "`ablated_ci95`, `effect_mean`, `effect_ci95`, `treated_lower_fraction`, `tie_fraction`");
  const Study study = parse_study(json::parse(R"({"schema": "sightline.study/1", "name": "example", "seeds": 1,
      "scenarios": ["s1_trees"], "variants": ["full", {"name": "k32", "from": "full", "config": {"sampler": {"samples": 32}}}],
      "factors": {"K": "/sampler/samples"}, "pooled": [{"name": "example", "metrics": ["occluded_percent"], "baseline": {"K": 32}}]})"),
                                  "outputs example");
  const json pooled = build_pooled(study.pooled.front(), study, study.levels, {RunRecord::from_json(e.record, "outputs example")});
  row("`DIR/pooled_NAME.json`", "`sweep --study`, `merge`", std::string("`") + kPooledSchema + "`",
      keys(pooled) + "; each of `levels` and of `by_scenario`'s lists: " + keys(pooled.at("levels").at(0)) +
          "; per metric `mean` and `minus_baseline`, each " + keys(pooled.at("levels").at(0).at("metrics").at("occluded_percent").at("mean")) +
          " or null");
  row("`DIR/pooled_NAME.md`", "`sweep --study`, `merge`", "Markdown", "the block's report section (`report.md` has it too)");
  row("`DIR/report.md`", "`sweep`, `merge`", "Markdown", "the tables beside the paper's, the robustness section, each pooled block's section");
  row("`DIR/study.json`", "`sweep --study`, `merge`", "`sightline.study/1`", "the effective study, every variant spelled out");
  row("`DIR/configs.json`", "`sweep`", "an object", "configuration hash -> its complete `sightline.controller/1` document");
  row("`DIR/tune.json`", "`tune`", "`sightline.tune/2`",
      "the grid's cells (`values`, K, H, sigma, `lambda` or `ess_target`, `config_hash`, the metrics with their 95% CIs and "
      "`paired_difference`), `base_config_hash`, `scenario_hash`");
  row("`FILE.sqlite`", "`export`", "SQLite", sqlite_tables_markdown());
  row("`FILE.json`", "`sample`", "`sightline.scenario/1`", "every key in `core/scenario.h`");
  row("`FILE.json`", "`config`, `tune --write-best`", "`sightline.controller/1`",
      "[Keys](configuration.md#keys)");
  row("`FILE.html`", "`replay`", "HTML", "one page, the viewer and the runs inlined");
  row("`OUT.mp4`, `DIR/frame_NNNNNN.png` and `DIR/frames.json`", "`replay --video`, `replay --frames`", "H.264, PNG",
      "`frames.json`: each frame's simulated time");
  return md.str();
}

}  // namespace sightline::cli
