// The files a run writes (docs/usage.md, "Files"): trajectory.json and metrics.json.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "core/scenario.h"
#include "experiments/records/durable_file.h"  // write_file_atomic, for every caller that writes run files
#include "experiments/loop/simulation.h"
#include "experiments/records/run_record.h"

namespace sightline {


/// `sightline.trajectory/1`: times, every UAV's p and v per step, per-aux occlusion and
/// intersection volume per step, obstacle centers per step. No timings: the same seed gives
/// byte-identical files for any thread count.
nlohmann::json trajectory_json(const Scenario& scenario, const VariantSpec& variant, std::uint64_t seed,
                               const RunResult& run);

/// `sightline.metrics/1`: the run's metrics, its timings, seed, variant and git revision.
nlohmann::json metrics_json(const Scenario& scenario, const VariantSpec& variant, std::uint64_t seed,
                            const RunResult& run);

/// What the aux UAVs' samplers did: iterations, whether the temperature adapted, its mean and
/// 5th/95th percentiles, and (fixed temperature only) the mean ESS. In metrics.json and run records.
/// The record of a finished run of `scenario` under the sweep's configuration `base`
/// (experiments/records/run_record.h).
RunRecord make_run_record(const Scenario& scenario, const std::string& variant, std::uint64_t seed,
                          const RunConfig& base, const RunResult& run);

nlohmann::json sampler_summary_json(const SamplerSummary& summary);

/// The build's git revision (configure time), or "unknown".
std::string git_revision();


/// Creates `dir` (and parents) if needed and checks it is writable; InputError otherwise.
void prepare_output_dir(const std::filesystem::path& dir, const std::string& flag = "--out");

}  // namespace sightline
