// The controller configuration file: defaults round-trip, a partial file changes only what it
// names, every rejection class is one line naming the file and the JSON path, and the hashes
// tell configurations and scenario contents apart.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/scenario.h"
#include "experiments/config/controller_config.h"
#include "experiments/records/run_identity.h"

namespace sightline {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const RunConfig kDefaults;  // named: GCC 12 misreads temporaries holding a vector

fs::path write_file(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / ("sightline_config_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

std::string with_schema(const std::string& body) {
  return std::string(R"({"schema": "sightline.controller/1")") + (body.empty() ? "" : ", " + body) + "}";
}

TEST(RunConfig, DefaultsRoundTripThroughTheFile) {
  const json doc = controller_config_json(kDefaults);
  EXPECT_EQ(doc["schema"], kControllerSchema);
  const fs::path p = write_file("defaults.json", doc.dump(2));
  const RunConfig back = load_controller_config(p.string());
  EXPECT_EQ(controller_config_json(back).dump(), doc.dump());
  EXPECT_EQ(config_hash(back), config_hash(kDefaults));
}

// The key list is the file: every key it names is printed, every printed key is in it, and the
// docs' table has one row per key with its default as printed.
TEST(RunConfig, KeyListIsEveryKeyOfTheFile) {
  const json doc = controller_config_json(kDefaults);
  std::set<std::string> printed;
  for (const auto& [section, value] : doc.items()) {
    if (section == "schema") continue;
    if (!value.is_object()) printed.insert("/" + section);
    else
      for (const auto& [key, v] : value.items()) printed.insert("/" + section + "/" + key);
  }
  std::set<std::string> listed;
  for (const ConfigKey& k : controller_config_keys()) EXPECT_TRUE(listed.insert(k.path()).second) << k.path();
  EXPECT_EQ(listed, printed);
  const std::string table = controller_config_keys_markdown();
  for (const ConfigKey& k : controller_config_keys()) {
    const std::string row = "| `" + k.path().substr(1) + "` | ";
    const std::size_t at = table.find(row);
    ASSERT_NE(at, std::string::npos) << k.path();
    const std::string line = table.substr(at, table.find('\n', at) - at);
    EXPECT_NE(line.find("`" + doc.at(json::json_pointer(k.path())).dump() + "`"), std::string::npos) << line;
    EXPECT_NE(line.find(k.range()), std::string::npos) << line;
  }
  // Units from the keys' suffixes; the non-numeric keys' ranges name their choices.
  const auto key = [](const std::string& path) {
    for (const ConfigKey& k : controller_config_keys())
      if (k.path() == path) return k;
    ADD_FAILURE() << path;
    return ConfigKey{};
  };
  EXPECT_EQ(key("/sampler/sigma_mps2").unit(), "m/s^2");
  EXPECT_EQ(key("/sampler/sigma_mps2").range(), "each > 0");
  EXPECT_EQ(key("/thc/collision_kd_per_s").unit(), "1/s");
  EXPECT_EQ(key("/thc/los_ki_per_s3").unit(), "1/s^3");
  EXPECT_EQ(key("/pid/integral_limit_m_s").unit(), "m s");
  EXPECT_EQ(key("/sampler/samples").unit(), "");
  EXPECT_EQ(key("/sampler/samples").range(), "[1, 16777216] integer");
  EXPECT_EQ(key("/sampler/smoothing").range(), "[0, 1)");
  EXPECT_EQ(key("/sampler/precision").range(), "double, float");
  EXPECT_EQ(key("/thc/los_margin").range(), "cone_safe, paper");
}

TEST(RunConfig, PartialFileChangesOnlyWhatItNames) {
  const fs::path p = write_file("partial.json", with_schema(R"("sampler": {"samples": 256}, "thc": {"los_margin": "paper"})"));
  const RunConfig c = load_controller_config(p.string());
  json expected = controller_config_json(kDefaults);
  expected["sampler"]["samples"] = 256;
  expected["thc"]["los_margin"] = "paper";
  EXPECT_EQ(controller_config_json(c), expected);
  EXPECT_NE(config_hash(c), config_hash(kDefaults));
}

// The unlimited range is null in the file, printed and read back as null; every perception key
// round-trips and changes the hash.
TEST(RunConfig, PerceptionIsReadWrittenAndHashed) {
  json expected = controller_config_json(kDefaults);
  EXPECT_TRUE(expected["perception"]["range_m"].is_null());
  EXPECT_FALSE(expected["perception"]["shared"].get<bool>());
  EXPECT_TRUE(kDefaults.perception.perfect());
  const RunConfig c = load_controller_config(
      write_file("perception.json",
                 with_schema(R"("perception": {"range_m": 8, "detection_probability": 0.8, "miss_burst_s": 1,
                   "position_sd_m": 0.5, "position_sd_per_m": 0.02, "radius_sd_m": 0.1, "track_memory_s": 0.5,
                   "inflation_sd": 2, "accel_sd_mps2": 0.2, "shared": true})"))
          .string());
  EXPECT_FALSE(c.perception.perfect());
  EXPECT_EQ(c.perception.range_m, 8.0);
  EXPECT_TRUE(c.perception.shared);
  expected["perception"] = {{"range_m", 8.0}, {"detection_probability", 0.8}, {"miss_burst_s", 1.0},
                            {"position_sd_m", 0.5}, {"position_sd_per_m", 0.02}, {"radius_sd_m", 0.1},
                            {"track_memory_s", 0.5}, {"inflation_sd", 2.0}, {"accel_sd_mps2", 0.2}, {"shared", true}};
  EXPECT_EQ(controller_config_json(c), expected);
  EXPECT_NE(config_hash(c), config_hash(kDefaults));
  // null sets the range back to unlimited.
  const RunConfig back = apply_controller_config(json::parse(R"({"perception": {"range_m": null}})"), "t", c, false);
  EXPECT_TRUE(std::isinf(back.perception.range_m));
  EXPECT_TRUE(controller_config_json(back)["perception"]["range_m"].is_null());
}

TEST(RunConfig, PrecisionIsReadWrittenAndHashed) {
  const RunConfig c =
      load_controller_config(write_file("float.json", with_schema(R"("sampler": {"precision": "float"})")).string());
  EXPECT_EQ(c.pic.precision, pic::Precision::kFloat);
  json expected = controller_config_json(kDefaults);
  EXPECT_EQ(expected["sampler"]["precision"], "double");
  expected["sampler"]["precision"] = "float";
  EXPECT_EQ(controller_config_json(c), expected);
  EXPECT_NE(config_hash(c), config_hash(kDefaults));
}

TEST(RunConfig, LambdaAloneFixesTheTemperature) {
  const RunConfig fixed = load_controller_config(write_file("l.json", with_schema(R"("sampler": {"lambda": 2})")).string());
  EXPECT_EQ(fixed.pic.lambda, 2.0);
  EXPECT_EQ(fixed.pic.adaptive_ess_fraction, 0.0);
  const RunConfig both =
      load_controller_config(write_file("le.json", with_schema(R"("sampler": {"lambda": 2, "ess_target": 0.2})")).string());
  EXPECT_EQ(both.pic.adaptive_ess_fraction, 0.2);
}

// The CLI's sampler flags and Python's Sampler keywords: one function, the file's checks and rules.
TEST(RunConfig, SamplerOverridesFollowTheFilesRules) {
  std::vector<std::string> asked;
  const auto source = [&](const std::string& key) {
    asked.push_back(key);
    return "X(" + key + ")";
  };
  const pic::PicConfig defaults = kDefaults.pic;
  ASSERT_GT(defaults.adaptive_ess_fraction, 0.0);
  pic::PicConfig p = defaults;
  apply_sampler_overrides({.lambda = 2.0}, p, source);
  EXPECT_EQ(p.lambda, 2.0);
  EXPECT_EQ(p.adaptive_ess_fraction, 0.0) << "a lambda alone fixes the temperature";
  p = defaults;
  apply_sampler_overrides({.lambda = 2.0, .ess_target = 0.1}, p, source);
  EXPECT_EQ(p.adaptive_ess_fraction, 0.1);
  p = defaults;
  apply_sampler_overrides({.samples = 64, .horizon = 7, .sigma = 0.5, .smoothing = 0.25, .precision = "float"}, p,
                          source);
  EXPECT_EQ(p.samples, 64);
  EXPECT_EQ(p.horizon, 7);
  EXPECT_EQ(p.sigma, std::vector<double>(3, 0.5));
  EXPECT_EQ(p.smoothing, 0.25);
  EXPECT_EQ(p.precision, pic::Precision::kFloat);
  EXPECT_EQ(p.adaptive_ess_fraction, defaults.adaptive_ess_fraction);
  // The source is asked by configuration key (K * H's failure by samples, else horizon).
  EXPECT_EQ(std::set<std::string>(asked.begin(), asked.end()),
            (std::set<std::string>{"lambda", "ess_target", "samples", "horizon", "sigma_mps2", "smoothing", "precision"}));
  const auto error = [&](const SamplerOverrides& o) {
    pic::PicConfig q = defaults;
    try {
      apply_sampler_overrides(o, q, source);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error({.samples = 0}), "X(samples): /sampler/samples: must be in [1, 16777216] (got 0)");
  EXPECT_EQ(error({.sigma = -1.0}), "X(sigma_mps2): /sampler/sigma_mps2: must be > 0 (got -1)");
  EXPECT_EQ(error({.smoothing = 1.0}), "X(smoothing): /sampler/smoothing: must be in [0, 1) (got 1)");
}

TEST(RunConfig, VariantOverrideIsWhatARunRecords) {
  const RunConfig base;
  EXPECT_EQ(effective_config(base, parse_builtin_variant("paper_los")).thc.los_margin, thc::LosMargin::kPaper);
  EXPECT_EQ(config_hash(effective_config(base, parse_builtin_variant("full"))), config_hash(base));
  EXPECT_EQ(config_hash(effective_config(base, parse_builtin_variant("no_los"))), config_hash(base));  // tasks are the variant's
  EXPECT_NE(config_hash(effective_config(base, parse_builtin_variant("paper_los"))), config_hash(base));
}

struct BadFile {
  const char* name;
  std::string text;
  const char* message;  // what follows "<file>: "
};

void PrintTo(const BadFile& bad, std::ostream* os) { *os << bad.name; }

class BadConfigFile : public ::testing::TestWithParam<BadFile> {};

TEST_P(BadConfigFile, IsOneLineNamingTheFileAndPath) {
  const BadFile& bad = GetParam();
  const fs::path p = write_file(std::string(bad.name) + ".json", bad.text);
  try {
    load_controller_config(p.string());
    FAIL() << "accepted " << bad.text;
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what, p.string() + ": " + bad.message);
    EXPECT_EQ(what.find('\n'), std::string::npos);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Rejections, BadConfigFile,
    ::testing::Values(
        BadFile{"typo", with_schema(R"("sampler": {"sampels": 64})"),
                "/sampler/sampels: unknown key 'sampels' (did you mean 'samples'?)"},
        BadFile{"unknown_section", with_schema(R"("optimizer": {})"),
                "/optimizer: unknown key 'optimizer' (known keys: schema, sampler, aux_weights, main_weights, plant, thc, "
                "damping, pid, viewpoints, perception, uav_radius_m)"},
        BadFile{"negative_range", with_schema(R"("perception": {"range_m": -1})"),
                "/perception/range_m: must be > 0 (got -1)"},
        BadFile{"range_type", with_schema(R"("perception": {"range_m": "far"})"),
                "/perception/range_m: expected a number (got \"far\")"},
        BadFile{"negative_sd", with_schema(R"("perception": {"position_sd_m": -0.5})"),
                "/perception/position_sd_m: must be in [0, 1000000] (got -0.5)"},
        BadFile{"negative_radius_sd", with_schema(R"("perception": {"radius_sd_m": -1e-3})"),
                "/perception/radius_sd_m: must be in [0, 1000000] (got -0.001)"},
        BadFile{"huge_process_noise", with_schema(R"("perception": {"accel_sd_mps2": 1e200})"),
                "/perception/accel_sd_mps2: must be in [0, 1000000] (got 1e+200)"},
        BadFile{"probability", with_schema(R"("perception": {"detection_probability": 1.5})"),
                "/perception/detection_probability: must be in [0, 1] (got 1.5)"},
        BadFile{"shared_type", with_schema(R"("perception": {"shared": "yes"})"),
                "/perception/shared: expected true or false (got \"yes\")"},
        BadFile{"shared_number", with_schema(R"("perception": {"shared": 1})"),
                "/perception/shared: expected true or false (got 1)"},
        BadFile{"perception_typo", with_schema(R"("perception": {"range": 8})"),
                "/perception/range: unknown key 'range' (did you mean 'range_m'?)"},
        BadFile{"wrong_type", with_schema(R"("sampler": {"samples": "many"})"),
                "/sampler/samples: expected a number (got \"many\")"},
        BadFile{"not_integer", with_schema(R"("sampler": {"horizon": 2.5})"),
                "/sampler/horizon: must be an integer (got 2.5)"},
        BadFile{"infinite", with_schema(R"("thc": {"los_kp_per_s2": 1e999})"),
                "/thc/los_kp_per_s2: number outside the finite double range (got 1e999)"},
        BadFile{"nan", with_schema(R"("pid": {"kd_per_s": NaN})"),
                "invalid JSON: syntax error while parsing value - invalid literal; last read: '\"kd_per_s\": N' (line 1)"},
        BadFile{"zero_samples", with_schema(R"("sampler": {"samples": 0})"),
                "/sampler/samples: must be in [1, 16777216] (got 0)"},
        BadFile{"negative_gain", with_schema(R"("thc": {"collision_kp_per_s2": -1})"),
                "/thc/collision_kp_per_s2: must be >= 0 (got -1)"},
        BadFile{"negative_prediction", with_schema(R"("thc": {"los_prediction_s": -0.5})"),
                "/thc/los_prediction_s: must be >= 0 (got -0.5)"},
        BadFile{"prediction_type", with_schema(R"("thc": {"los_prediction_s": "soon"})"),
                "/thc/los_prediction_s: expected a number (got \"soon\")"},
        BadFile{"zero_buffer", with_schema(R"("thc": {"los_buffer_m": 0})"), "/thc/los_buffer_m: must be > 0 (got 0)"},
        BadFile{"smoothing_one", with_schema(R"("sampler": {"smoothing": 1})"),
                "/sampler/smoothing: must be in [0, 1) (got 1)"},
        BadFile{"elevation", with_schema(R"("viewpoints": {"top_elevation_rad": 2})"),
                "/viewpoints/top_elevation_rad: must be in [-1.5707963267948966, 1.5707963267948966] (got 2)"},
        BadFile{"margin_mode", with_schema(R"("thc": {"los_margin": "pape"})"),
                "/thc/los_margin: unknown margin mode (expected \"cone_safe\" or \"paper\") (got \"pape\")"},
        BadFile{"precision", with_schema(R"("sampler": {"precision": "half"})"),
                "/sampler/precision: unknown precision (expected \"double\" or \"float\") (got \"half\")"},
        BadFile{"precision_type", with_schema(R"("sampler": {"precision": 32})"),
                "/sampler/precision: expected a string (got 32)"},
        BadFile{"sigma_short", with_schema(R"("sampler": {"sigma_mps2": [1, 2]})"),
                "/sampler/sigma_mps2: expected 3 numbers, not 2 (got [1,2])"},
        BadFile{"sigma_axis", with_schema(R"("sampler": {"sigma_mps2": [1, 0, 1]})"),
                "/sampler/sigma_mps2/1: must be > 0 (got 0)"},
        BadFile{"wrong_schema", R"({"schema": "sightline.controller/2"})",
                "/schema: unsupported schema (expected \"sightline.controller/1\") (got \"sightline.controller/2\")"},
        BadFile{"no_schema", R"({"sampler": {"samples": 64}})", "/: missing required key 'schema'"},
        BadFile{"section_type", with_schema(R"("thc": 3)"), "/thc: expected an object (got 3)"},
        BadFile{"duplicate", with_schema(R"("sampler": {"samples": 64, "samples": 65})"),
                "/sampler/samples: duplicate key (got \"samples\")"},
        BadFile{"unknown_model", with_schema(R"("sampler": {"model": "quadrotor"})"),
                "/sampler/model: unknown model (expected one of double_integrator, double_integrator_drag) (got "
                "\"quadrotor\")"},
        BadFile{"negative_plant_drag", with_schema(R"("plant": {"drag_per_m": -0.1})"),
                "/plant/drag_per_m: must be >= 0 (got -0.1)"},
        BadFile{"negative_sampler_drag",
                with_schema(R"("sampler": {"model": "double_integrator_drag", "drag_per_m": -1})"),
                "/sampler/drag_per_m: must be >= 0 (got -1)"},
        BadFile{"drag_without_drag_model", with_schema(R"("sampler": {"drag_per_m": 0.1})"),
                "/sampler/drag_per_m: is the drag of double_integrator_drag, but sampler/model is double_integrator "
                "(got 0.1)"},
        BadFile{"too_many_sample_steps", with_schema(R"("sampler": {"samples": 16777216, "horizon": 100})"),
                "/sampler: samples * horizon: must be <= 100000000 (got 16777216 * 100 = 1677721600)"}),
    [](const ::testing::TestParamInfo<BadFile>& info) { return std::string(info.param.name); });

TEST(RunIdentity, ScenarioHashFollowsContentNotName) {
  Scenario a = load_scenario("s1_trees");
  Scenario renamed = a;
  renamed.name = "copy_of_s1";
  renamed.source = "elsewhere.json";
  EXPECT_EQ(scenario_hash(a), scenario_hash(renamed));
  Scenario edited = a;
  edited.obstacles[0].radius += 0.1;
  EXPECT_NE(scenario_hash(a), scenario_hash(edited));
  EXPECT_NE(scenario_hash(a), scenario_hash(load_scenario("s3_tall_trees")));
  EXPECT_EQ(scenario_hash(a).size(), 16u);
}

// Shapes join a scene's hash only when it has some: the scenes of spheres keep the hashes their
// runs were recorded under before shapes existed, and a shape or its tolerance changes the hash.
TEST(RunIdentity, ScenarioHashOfSpheresUnchangedByShapes) {
  const std::pair<const char*, const char*> recorded[] = {
      {"s1_trees", "45b2927e8d3ccbaa"}, {"s2_flying_obstacles", "08761b88c9f3b293"}, {"s3_tall_trees", "35f455a477a6a171"},
      {"s4_task_switch", "b12661098acfa8b2"}, {"s5_figure_eight", "4fda0eb3b0ba7149"}, {"s1_trees_random", "7466c4fcc793f3d6"}};
  for (const auto& [name, hash] : recorded) EXPECT_EQ(scenario_hash(load_scenario(name)), hash) << name;
  Scenario a = load_scenario("s1_trees");
  a.sphere_tolerance_m = 0.5;  // no shapes: the tolerance says nothing
  EXPECT_EQ(scenario_hash(a), "45b2927e8d3ccbaa");
  Shape pole;
  pole.capsule = {Vec3(20, 20, 0), Vec3(20, 20, 5), 0.2};
  a.shapes = {pole};
  const std::string with_pole = scenario_hash(a);
  EXPECT_NE(with_pole, "45b2927e8d3ccbaa");
  a.sphere_tolerance_m = 0.3;
  EXPECT_NE(scenario_hash(a), with_pole);
}

}  // namespace
}  // namespace sightline
