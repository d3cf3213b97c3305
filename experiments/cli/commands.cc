#include "experiments/cli/commands.h"
#include "experiments/cli/export_sqlite.h"
#include "experiments/cli/outputs.h"
#include "experiments/records/metric_table.h"

#include <cstdio>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <map>
#include <optional>
#include <string>
#include <thread>
#include <filesystem>

#include "core/error.h"
#include "core/randomize.h"
#include "core/scenario.h"
#include "experiments/config/controller_config.h"
#include "experiments/loop/diagnostics.h"
#include "experiments/sweep/progress.h"
#include "experiments/replay/replay.h"
#include "experiments/records/run_output.h"
#include "experiments/loop/simulation.h"
#include "experiments/config/study_file.h"
#include "experiments/sweep/sweep.h"
#include "experiments/sweep/tune.h"

namespace sightline::cli {
namespace {

struct Options {
  std::string scenario;
  bool names_only = false;
  bool paper_only = false;
  std::vector<std::string> params;  // sweep --param NAME=v1,v2 (repeatable)
  std::string variant = "full";
  std::uint64_t seed = 1;
  int threads = 0;  // 0: every core
  std::string out;
  std::vector<std::string> scenarios;
  std::vector<std::string> variants;
  int seeds = 20;
  bool seeds_given = false;
  int shard = -1, num_shards = -1;
  bool quiet = false;
  std::vector<std::string> merge_dirs;
  std::string sqlite_file, study;  // export
  std::string study_file;          // sweep and run --study: a sightline.study/1 file or built-in name
  bool append = false;
  // tune's axes as given ("v1,v2,..."), parsed by parse_tune_axis so every axis reports alike.
  std::map<std::string, std::string> tune_axes;  // flag -> text
  std::vector<std::string> tune_sets;            // --set key=v1,v2 (repeatable)
  int tune_seeds = 5;
  // PIC overrides for run and sweep (unset: RunConfig defaults).
  std::optional<int> pic_samples, pic_horizon;
  std::optional<double> pic_lambda, pic_sigma, pic_ess_target, pic_smoothing;
  std::optional<std::string> pic_precision;
  std::string config_file;  // --config: a sightline.controller/1 file under the flags
  bool allow_mixed_revisions = false;
  std::string write_best;  // tune --write-best: the best cell as a sightline.controller/1 file
  bool diagnostics = false;
  std::optional<int> rollouts;
  std::string replay_run, compare;
  std::string video, frames, video_size = "1280x720";  // replay --video / --frames
  int video_fps = 30;
  bool config_keys = false;  // config --keys: the key table of docs/configuration.md
};
Options opts;
std::map<CLI::App*, std::function<int()>> handlers;

// An integer flag's lower bound, checked on the text before CLI11 converts it (a negative seed
// would wrap around) and said in terms a user can act on.
CLI::Validator at_least(long long min) {
  return CLI::Validator(
      [min](std::string& text) -> std::string {
        const char* end = text.data() + text.size();
        const bool negative = !text.empty() && text[0] == '-';
        std::from_chars_result r;
        long long value = 0;
        unsigned long long big = 0;
        if (negative) r = std::from_chars(text.data(), end, value);
        else r = std::from_chars(text.data(), end, big);
        if (r.ec != std::errc() || r.ptr != end) return concat("must be an integer (got '", text, "')");
        if (negative ? value < min : (min > 0 && big < static_cast<unsigned long long>(min)))
          return concat("must be at least ", min, " (got ", text, ")");
        return "";
      },
      concat("INT>=", min));
}

int cmd_scenarios() {
  for (const auto& name : opts.paper_only ? paper_scenario_names() : builtin_scenario_names()) {
    if (opts.names_only) {
      std::cout << name << "\n";
      continue;
    }
    const Scenario s = load_scenario(name);
    std::cout << name << ": " << s.description << "\n";
  }
  return 0;
}

int cmd_validate() {
  const Scenario s = load_scenario(opts.scenario);
  // With a configuration, what only the two together decide: the starts against its UAV radius.
  if (!opts.config_file.empty()) check_flyable(load_controller_config(opts.config_file), s);
  std::cout << s.name << ": ok (" << s.steps << " steps of " << s.dt << " s, " << s.aux.size()
            << " aux UAVs, " << s.obstacles.size() << " obstacles, ";
  // Shapes, and what they cost the controllers, only where there are some: the line is unchanged otherwise.
  if (!s.shapes.empty())
    std::cout << s.shapes.size() << " shapes as " << s.shape_spheres.size() << " covering spheres at "
              << s.sphere_tolerance_m << " m, ";
  std::cout << s.main.waypoints.size()
            << " main waypoints, fov " << s.fov_deg << " deg, alpha " << s.viewpoint_distance_m
            << " m)\n";
  return 0;
}

// Writes one seed's instance of a random family as a plain scenario file.
int cmd_sample() {
  const Scenario family = load_scenario(opts.scenario);
  SIGHTLINE_CHECK(family.family != nullptr, "--scenario: ", family.name,
                  " is not a random family (it has no randomize block; got '", opts.scenario, "')");
  const std::filesystem::path out(opts.out);
  const std::filesystem::path parent = out.has_parent_path() ? out.parent_path() : ".";
  SIGHTLINE_CHECK(std::filesystem::is_directory(parent), "--out: no such directory (got '", parent.string(), "')");
  int redraws = 0;
  Scenario instance = draw_instance(family, opts.seed, &redraws);
  const std::string base = split_scenario_params(family.name, "--scenario").first;
  instance.name = concat(base, "_seed", opts.seed);
  instance.description = concat("Instance of the random family ", family.name, " for seed ", opts.seed, " (draws rejected before it: ",
                                redraws, "). ", family.description);
  write_file_atomic(out, scenario_json(instance).dump(2) + "\n");
  return 0;
}

void add_config_option(CLI::App* app) {
  app->add_option("--config", opts.config_file,
                  "A sightline.controller/1 file (partial: the rest keeps the defaults); flags override it");
}

// --config and the sampler flags shared by config, run and sweep.
void add_pic_options(CLI::App* app) {
  add_config_option(app);
  app->add_option("--samples", opts.pic_samples, "PIC samples K");
  app->add_option("--horizon", opts.pic_horizon, "PIC horizon H (steps)");
  app->add_option("--lambda", opts.pic_lambda, "PIC temperature (fixed; default: adapted to --ess-target)");
  app->add_option("--sigma", opts.pic_sigma, "PIC noise std, m/s^2 on every axis");
  app->add_option("--ess-target", opts.pic_ess_target,
                  "Adapt the temperature to hold ESS near this fraction of K (default 0.3; 0: off)");
  app->add_option("--smoothing", opts.pic_smoothing, "Exponential smoothing of the nominal update, [0, 1)");
  app->add_option("--precision", opts.pic_precision,
                  "Arithmetic of the PIC rollouts: double (default, the paper's tables) or float (twice the lanes)");
}

RunConfig controller_config() {
  RunConfig c;
  if (!opts.config_file.empty()) c = load_controller_config(opts.config_file);
  const SamplerOverrides flags{.samples = opts.pic_samples,
                               .horizon = opts.pic_horizon,
                               .lambda = opts.pic_lambda,
                               .sigma = opts.pic_sigma,
                               .ess_target = opts.pic_ess_target,
                               .smoothing = opts.pic_smoothing,
                               .precision = opts.pic_precision};
  // A bad value names its flag: "--samples: /sampler/samples: must be in [1, 16777216] (got 0)".
  apply_sampler_overrides(flags, c.pic, [](const std::string& key) {
    if (key == "sigma_mps2") return std::string("--sigma");
    std::string flag = "--" + key;
    std::replace(flag.begin(), flag.end(), '_', '-');
    return flag;
  });
  c.pic.validate();
  return c;
}

int cmd_config() {
  if (opts.config_keys) {
    std::cout << controller_config_keys_markdown();
    return 0;
  }
  std::cout << controller_config_json(controller_config()).dump(2) << "\n";
  return 0;
}

int default_threads() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

int cmd_run() {
  const Scenario s = load_scenario(opts.scenario);
  // A built-in variant, or with --study one of the study's under its study-wide configuration.
  std::optional<Study> study;
  if (!opts.study_file.empty()) study = load_study(opts.study_file);
  VariantSpec variant;
  RunConfig config = controller_config();
  if (study) {
    variant = variant_spec(*study, opts.variant);
    config = study_sweep(*study, config, std::nullopt).config;
  } else {
    variant = parse_builtin_variant(opts.variant);
  }
  const int threads = opts.threads > 0 ? opts.threads : default_threads();
  std::optional<DiagnosticsCollector> diagnostics;
  if (opts.diagnostics || opts.rollouts) {
    const int rollouts = opts.rollouts.value_or(0);
    SIGHTLINE_CHECK(rollouts >= 0 && rollouts <= config.pic.samples,
                    "--rollouts: must be between 0 and the sample count ", config.pic.samples, " (got ", rollouts, ")");
    SIGHTLINE_CHECK(rollouts == 0 || variant.reach_aux == ReachLaw::kPic,
                    "--rollouts: the ", variant.name, " variant's aux UAVs sample no rollouts (got ", rollouts, ")");
    diagnostics.emplace(rollouts, s.dt);
  }
  const RunConfig flown = effective_config(config, variant);
  check_flyable(flown, s);
  if (s.family) check_flyable(flown, draw_instance(s, opts.seed));  // the instance this run flies
  prepare_output_dir(opts.out);
  Progress progress(static_cast<std::size_t>(s.steps), true, "run", "steps", /*terminal_only=*/true);
  const RunResult run =
      simulate(s, variant, opts.seed, threads, config, diagnostics ? &*diagnostics : nullptr, &progress);
  const std::filesystem::path dir(opts.out);
  write_file_atomic(dir / "trajectory.json", trajectory_json(s, variant, opts.seed, run).dump() + "\n");
  if (diagnostics) write_file_atomic(dir / "diagnostics.jsonl", diagnostics->jsonl());
  write_file_atomic(dir / "metrics.json", metrics_json(s, variant, opts.seed, run).dump(2) + "\n");
  std::cerr << s.name << " " << variant.name << " seed " << opts.seed << ": occluded "
            << run.metrics.occluded_percent << "%, collisions " << run.metrics.collisions
            << ", control step " << run.timings.control_step_ms_mean << " ms mean\n";
  return 0;
}

// An integer from the environment (Slurm's array and CPU variables), or `fallback`.
int env_int(const char* name, int fallback) {
  const char* text = std::getenv(name);
  if (!text || !*text) return fallback;
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  if (*end != '\0' || v < 0 || v > 1'000'000)
    throw InputError(concat("environment: ", name, ": not a non-negative integer (got '", text, "')"));
  return static_cast<int>(v);
}

int cmd_sweep() {
  SweepSpec spec;
  if (!opts.study_file.empty()) {
    // The study says what runs; the flags that would say it too are refused, not merged.
    SIGHTLINE_CHECK(opts.scenarios.empty() && opts.variants.empty() && opts.params.empty(),
                    "--study: the study names the scenarios and variants (drop --scenarios, --variants and --param)");
    spec = study_sweep(load_study(opts.study_file), controller_config(),
                       opts.seeds_given ? std::optional<int>(opts.seeds) : std::nullopt);
  } else {
    spec.scenarios =
        expand_scenario_params(opts.scenarios.empty() ? paper_scenario_names() : opts.scenarios, opts.params);
    if (!opts.variants.empty()) {
      spec.variants.clear();
      for (const auto& v : opts.variants) spec.variants.push_back(parse_builtin_variant(v, "--variants"));
    }
    spec.seeds = opts.seeds;
    spec.config = controller_config();
  }
  spec.threads = opts.threads > 0 ? opts.threads : env_int("SLURM_CPUS_PER_TASK", default_threads());
  spec.num_shards = opts.num_shards >= 0 ? opts.num_shards : env_int("SLURM_ARRAY_TASK_COUNT", 1);
  spec.shard = opts.shard >= 0 ? opts.shard : env_int("SLURM_ARRAY_TASK_ID", 0);
  spec.out = opts.out;
  spec.progress = !opts.quiet;
  spec.allow_mixed_revisions = opts.allow_mixed_revisions;
  run_sweep(spec);
  return 0;
}

int cmd_merge() {
  std::vector<std::filesystem::path> dirs(opts.merge_dirs.begin(), opts.merge_dirs.end());
  const auto records = collect_run_records(dirs, opts.allow_mixed_revisions);
  SIGHTLINE_CHECK(!records.empty(), "merge: no run records found in the given directories");
  const std::optional<Study> study = study_of_dirs(dirs);
  nlohmann::json configs = nlohmann::json::object();
  for (const auto& dir : dirs) configs.update(read_configs(dir));
  prepare_output_dir(opts.out);
  if (!configs.empty()) write_configs(opts.out, configs);
  write_tables(records, opts.out, study ? *study : load_study("paper"), study.has_value());
  std::cerr << "merge: " << records.size() << " runs -> " << opts.out << "\n";
  return 0;
}

int cmd_export() {
  ExportSpec spec;
  spec.dirs.assign(opts.merge_dirs.begin(), opts.merge_dirs.end());
  spec.file = opts.sqlite_file;
  // Default: the name of the study the runs belong to, else the first directory's name.
  const std::optional<Study> study = study_of_dirs(spec.dirs);
  const std::string named =
      study ? study->name : std::filesystem::absolute(spec.dirs.front()).lexically_normal().filename().string();
  spec.study = opts.study.empty() ? named : opts.study;
  if (spec.study.empty()) spec.study = std::filesystem::absolute(spec.dirs.front()).parent_path().filename().string();
  spec.append = opts.append;
  spec.allow_mixed_revisions = opts.allow_mixed_revisions;
  const std::size_t runs = export_sqlite(spec);
  std::cerr << "export: " << runs << " runs of study '" << spec.study << "' -> " << opts.sqlite_file << "\n";
  return 0;
}

int cmd_replay() {
  const int outputs = !opts.out.empty() + !opts.video.empty() + !opts.frames.empty();
  SIGHTLINE_CHECK(outputs == 1, "replay: give one of --out PAGE.html, --video OUT.mp4 and --frames DIR");
  if (!opts.out.empty()) {
    write_replay(opts.replay_run, opts.compare, opts.out);
    return 0;
  }
  VideoOptions video;
  video.video = opts.video;
  video.frames = opts.frames;
  video.fps = opts.video_fps;
  int width = 0, height = 0;
  char extra = 0;
  SIGHTLINE_CHECK(std::sscanf(opts.video_size.c_str(), "%dx%d%c", &width, &height, &extra) == 2,
                  "replay: --size: expected WIDTHxHEIGHT (got '", opts.video_size, "')");
  video.width = width;
  video.height = height;
  video.progress = !opts.quiet;
  write_replay_video(opts.replay_run, opts.compare, video);
  std::cerr << "replay: " << (opts.video.empty() ? opts.frames : opts.video) << "\n";
  return 0;
}

// tune's axis flags and the configuration key each one sets, in grid order.
const std::vector<std::pair<std::string, std::string>>& tune_axis_flags() {
  static const std::vector<std::pair<std::string, std::string>> flags = {
      {"--samples", "sampler/samples"},   {"--horizon", "sampler/horizon"},
      {"--sigma", "sampler/sigma_mps2"},  {"--lambda", "sampler/lambda"},
      {"--ess-target", "sampler/ess_target"}};
  return flags;
}

int cmd_tune() {
  TuneSpec spec;
  spec.scenario = opts.scenario;
  // Flag order is the grid order: K, H, sigma, temperature, then the --set keys as given.
  for (const auto& [flag, key] : tune_axis_flags())
    if (auto it = opts.tune_axes.find(flag); it != opts.tune_axes.end())
      spec.axes.push_back(parse_tune_axis(flag, key, it->second));
  for (const std::string& set : opts.tune_sets) spec.axes.push_back(parse_set_axis(set));
  spec.seeds = std::min(opts.tune_seeds, max_seeds_from_environment().value_or(opts.tune_seeds));
  spec.threads = opts.threads > 0 ? opts.threads : default_threads();
  spec.progress = !opts.quiet;
  if (!opts.config_file.empty()) spec.config = load_controller_config(opts.config_file);
  const std::filesystem::path best_path(opts.write_best);
  if (!opts.write_best.empty()) {
    const std::filesystem::path parent = best_path.has_parent_path() ? best_path.parent_path() : ".";
    SIGHTLINE_CHECK(std::filesystem::is_directory(parent), "--write-best: no such directory (got '",
                    parent.string(), "')");
  }
  check_tune_spec(spec);  // every cell's configuration, before anything is written
  prepare_output_dir(opts.out);
  const nlohmann::json tune = run_tune(spec);
  write_file_atomic(std::filesystem::path(opts.out) / "tune.json", tune.dump(2) + "\n");
  if (!opts.write_best.empty())
    write_file_atomic(best_path, controller_config_json(best_tune_config(tune, spec.config)).dump(2) + "\n");
  return 0;
}

}  // namespace

void register_commands(CLI::App& app) {
  auto* scenarios = app.add_subcommand("scenarios", "List the built-in scenarios");
  scenarios->add_flag("--names", opts.names_only, "Print names only, one per line");
  scenarios->add_flag("--paper", opts.paper_only, "Only the paper's five fixed scenarios (the default sweep)");
  handlers[scenarios] = cmd_scenarios;

  auto* config = app.add_subcommand(
      "config", "Print the complete effective controller configuration (sightline.controller/1)");
  add_pic_options(config);
  config->add_flag("--keys", opts.config_keys,
                   "Print every key (unit, default, range, meaning) as docs/configuration.md's Markdown table");
  handlers[config] = cmd_config;

  auto* metrics = app.add_subcommand("metrics", "List every metric a run reports: scope, unit, type, meaning (docs/model.md)");
  handlers[metrics] = [] {
    std::cout << metric_table_markdown();
    return 0;
  };
  auto* outputs = app.add_subcommand("outputs", "List every file the commands write, its schema and keys (docs/usage.md)");
  handlers[outputs] = [] {
    std::cout << outputs_markdown();
    return 0;
  };
  auto* validate = app.add_subcommand("validate", "Check a scenario file and print a summary");
  validate->add_option("--scenario", opts.scenario, "Built-in name or path to a JSON file")->required();
  validate->add_option("--config", opts.config_file,
                       "A sightline.controller/1 file: also check the scenario against it (starts within uav_radius_m)");
  handlers[validate] = cmd_validate;

  auto* run = app.add_subcommand("run", "Simulate one scenario closed loop; write trajectory.json and metrics.json");
  run->add_option("--scenario", opts.scenario, "Built-in name or path to a JSON file")->required();
  run->add_option("--variant", opts.variant, variant_names() + ", or with --study a variant of the study")->capture_default_str();
  run->add_option("--study", opts.study_file, "A sightline.study/1 file or built-in study whose --variant to run");
  run->add_option("--seed", opts.seed, "Random seed (operator noise, PIC sampling)")->capture_default_str()->check(at_least(0));
  run->add_option("--threads", opts.threads, "Sampler threads (default: every core)")->check(at_least(0));
  run->add_option("--out", opts.out, "Output directory")->required();
  add_pic_options(run);
  run->add_flag("--diagnostics", opts.diagnostics, "Also write diagnostics.jsonl: sampler and THC state per step and UAV");
  run->add_option("--rollouts", opts.rollouts, "Keep the N highest-weighted rollouts per step and UAV in diagnostics.jsonl (implies --diagnostics)");
  handlers[run] = cmd_run;

  auto* sample = app.add_subcommand("sample", "Write one seed's instance of a random scenario family as a plain scenario file");
  sample->add_option("--scenario", opts.scenario, "A random family: built-in name or path, optionally NAME[key=value,...]")->required();
  sample->add_option("--seed", opts.seed, "The seed whose instance to write")->capture_default_str()->check(at_least(0));
  sample->add_option("--out", opts.out, "Output scenario file (JSON)")->required();
  handlers[sample] = cmd_sample;

  auto* sweep = app.add_subcommand("sweep", "Run the ablation matrix over seeds; write runs.jsonl, tables and report.md");
  sweep->add_option("--scenarios", opts.scenarios, "Comma-separated scenarios (default: the five built-ins)")->delimiter(',');
  sweep->add_option("--param", opts.params,
                    "NAME=V1,V2,...: a random family's parameter, swept over these values (repeatable)")
      ->expected(1)->take_all();
  sweep->add_option("--variants", opts.variants, "Comma-separated variants (default: every one: " + variant_names() + ")")
      ->delimiter(',');
  sweep->add_option("--study", opts.study_file,
                    "A sightline.study/1 file or a built-in study's name (paper): its scenarios, variants, seeds and tables");
  sweep->add_option("--seeds", opts.seeds, "Seeds per cell (seeds 1..N; with --study, every scenario's, replacing the file's)")
      ->capture_default_str()->check(at_least(1))->each([](const std::string&) { opts.seeds_given = true; });
  sweep->add_option("--threads", opts.threads, "Runs in parallel (default: SLURM_CPUS_PER_TASK or every core)")->check(at_least(0));
  sweep->add_option("--shard", opts.shard, "This shard's index (default: SLURM_ARRAY_TASK_ID or 0)")->check(at_least(0));
  sweep->add_option("--num-shards", opts.num_shards, "Number of shards (default: SLURM_ARRAY_TASK_COUNT or 1)")->check(at_least(1));
  sweep->add_flag("--quiet", opts.quiet, "No progress on stderr");
  sweep->add_option("--out", opts.out, "Output directory")->required();
  add_pic_options(sweep);
  sweep->add_flag("--allow-mixed-revisions", opts.allow_mixed_revisions,
                  "Accept runs recorded by other build revisions (the report lists them)");
  handlers[sweep] = cmd_sweep;

  auto* merge = app.add_subcommand("merge", "Build the tables from the runs of several sweep shards");
  merge->add_option("dirs", opts.merge_dirs, "Directories holding runs*.jsonl")->required();
  merge->add_option("--out", opts.out, "Output directory")->required();
  merge->add_flag("--allow-mixed-revisions", opts.allow_mixed_revisions,
                  "Accept runs recorded by other build revisions (the report lists them)");
  handlers[merge] = cmd_merge;

  auto* exporter = app.add_subcommand("export", "Write sweep directories' runs, metrics and tables to an SQLite database");
  exporter->add_option("dirs", opts.merge_dirs, "Directories holding runs*.jsonl")->required();
  exporter->add_option("--sqlite", opts.sqlite_file, "The database file (created when missing)")->required();
  exporter->add_option("--study", opts.study, "The name the rows are filed under (default: the runs' study, else the first directory's name)");
  exporter->add_flag("--append", opts.append, "Add the study to a file that holds others");
  exporter->add_flag("--allow-mixed-revisions", opts.allow_mixed_revisions,
                     "Accept runs recorded by other build revisions");
  handlers[exporter] = cmd_export;

  auto* tune = app.add_subcommand(
      "tune", "Grid over K, H, sigma, a temperature and configuration keys for the full variant; write tune.json");
  tune->add_option("--scenario", opts.scenario, "Built-in name or path to a JSON file")->required();
  for (const auto& [flag, what] :
       {std::pair{"--samples", "Comma-separated sample counts K"}, std::pair{"--horizon", "Comma-separated horizons H"},
        std::pair{"--sigma", "Comma-separated noise std (m/s^2, every axis)"},
        std::pair{"--lambda", "Comma-separated fixed temperatures (not with --ess-target)"},
        std::pair{"--ess-target", "Comma-separated ESS targets, fractions of K (not with --lambda)"}})
    tune->add_option_function<std::string>(flag, [f = std::string(flag)](const std::string& text) {
      opts.tune_axes[f] = text;
    }, concat(what, " (default: the configuration's)"));
  tune->add_option("--set", opts.tune_sets,
                   "KEY=V1,V2,...: an axis over a sightline.controller/1 key, e.g. aux_weights/velocity=2,5 (repeatable)")
      ->expected(1)->take_all();
  tune->add_option("--seeds", opts.tune_seeds, "Seeds per cell")->capture_default_str()->check(at_least(1));
  tune->add_option("--threads", opts.threads, "Sampler threads (default: every core)")->check(at_least(0));
  tune->add_flag("--quiet", opts.quiet, "No progress on stderr");
  add_config_option(tune);
  tune->add_option("--write-best", opts.write_best,
                   "Write the best cell (least occluded, then shortest aux path) as a sightline.controller/1 file");
  tune->add_option("--out", opts.out, "Output directory")->required();
  handlers[tune] = cmd_tune;

  auto* replay = app.add_subcommand("replay", "Write one self-contained HTML page that replays a run in 3-D");
  replay->add_option("run_dir", opts.replay_run, "Directory of a run (trajectory.json, diagnostics.jsonl if any)")->required();
  replay->add_option("--compare", opts.compare, "A second run shown side by side, in step");
  replay->add_option("--out", opts.out, "Output HTML file");
  replay->add_option("--video", opts.video,
                     "Render the page frame by frame in headless Chromium into this H.264 MP4 (needs node, "
                     "puppeteer-core, Chromium and ffmpeg)");
  replay->add_option("--frames", opts.frames, "Write the frames as PNGs (and frames.json) into this new folder instead");
  replay->add_option("--fps", opts.video_fps, "Frames per simulated second of --video and --frames")->capture_default_str();
  replay->add_option("--size", opts.video_size, "Frame size WIDTHxHEIGHT of --video and --frames")->capture_default_str();
  replay->add_flag("--quiet", opts.quiet, "No progress on stderr");
  handlers[replay] = cmd_replay;
}

int run_selected(CLI::App& app) {
  for (auto* sub : app.get_subcommands()) {
    auto it = handlers.find(sub);
    if (it != handlers.end()) return it->second();
  }
  return 2;
}

}  // namespace sightline::cli
