// The metric table is the one list of metrics: a run's record, its metrics.json and a study's
// metric names hold every row and nothing else, each with the row's type, and a record reads back.
#include <set>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "experiments/records/metric_table.h"
#include "experiments/records/run_output.h"
#include "experiments/records/run_record.h"
#include "tests/experiments/support.h"

namespace sightline {
namespace {

using nlohmann::json;

TEST(MetricTable, RecordsAndMetricsFilesHoldEveryRowWithItsType) {
  const Scenario s = test::shortened("s1_trees", 5);
  const VariantSpec& full = parse_builtin_variant("full");
  const RunResult run = simulate(s, full, 1, 1, test::small_config(16, 4));
  const json record = make_run_record(s, full.name, 1, test::small_config(16, 4), run).to_json();
  const json metrics = metrics_json(s, full, 1, run);
  const std::size_t uavs = metrics.at("uavs").size();
  ASSERT_EQ(uavs, 1 + s.aux.size());
  std::set<std::string> expected_record_keys;
  for (const MetricRow& row : metric_table()) {
    const auto check = [&](const json& v, const std::string& where) {
      ASSERT_TRUE(v.is_number()) << where;
      EXPECT_EQ(v.is_number_integer(), row.integer) << where;
    };
    if (row.scope == MetricScope::kRun) {
      check(record.at(row.name), row.name);
      check(metrics.at(row.name), row.name);
      expected_record_keys.insert(row.name);
      continue;
    }
    for (std::size_t i = 0; i < uavs; ++i) {
      const std::string key = uav_name(static_cast<int>(i)) + "_" + row.name;
      const bool has = row.scope == MetricScope::kEveryUav || i > 0;
      EXPECT_EQ(record.contains(key), has) << key;
      EXPECT_EQ(metrics.at("uavs").at(i).contains(row.name), has) << key;
      if (!has) continue;
      check(record.at(key), key);
      check(metrics.at("uavs").at(i).at(row.name), key);
      EXPECT_EQ(record.at(key), metrics.at("uavs").at(i).at(row.name)) << key;
      expected_record_keys.insert(key);
    }
  }
  // Nothing beside the table's metrics looks like one: the other keys are the run's key, hashes, timings.
  for (const auto& [key, value] : record.items())
    if (key.rfind("main_", 0) == 0 || key.rfind("aux", 0) == 0) EXPECT_TRUE(expected_record_keys.count(key)) << key;
  EXPECT_EQ(RunRecord::from_json(record, "record").to_json(), record);
  // A study's names are the table's.
  std::size_t run_rows = 0, uav_rows = 0;
  for (const MetricRow& row : metric_table()) (row.scope == MetricScope::kRun ? run_rows : uav_rows) += 1;
  EXPECT_EQ(RunRecord::run_metrics().size(), run_rows);
  EXPECT_EQ(RunRecord::uav_metrics().size(), uav_rows);
  EXPECT_NE(find_metric("occluded_percent", false), find_metric("occluded_percent", true));
  EXPECT_EQ(find_metric("no_such_metric", true), nullptr);
}

// A record written before a later metric existed reads it as 0; one missing an original metric is refused.
TEST(MetricTable, LaterMetricsAreZeroInOlderRecords) {
  RunRecord r;
  r.scenario = "a";
  r.uavs.resize(2);
  r.sampler = json::object();
  json old = r.to_json();
  for (const MetricRow& row : metric_table())
    if (row.added_later) old.erase("aux1_" + std::string(row.name));
  const RunRecord back = RunRecord::from_json(old, "old");
  for (const MetricRow& row : metric_table())
    if (row.added_later) EXPECT_EQ(back.metric("aux1", row.name), 0.0) << row.name;
  old.erase("aux1_distance_error_mean_m");
  EXPECT_THROW((void)RunRecord::from_json(old, "old"), InputError);
}

}  // namespace
}  // namespace sightline
