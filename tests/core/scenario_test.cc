// The scenario loader: built-ins, documented defaults, and one clear error per bad-input class.
#include "core/scenario.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/json_reader.h"

namespace sightline {
namespace {

namespace fs = std::filesystem;

// A valid document; every mutation below replaces one unique snippet of it.
const std::string kBase = R"({
  "schema": "sightline.scenario/1",
  "name": "mutant",
  "dt": 0.1,
  "steps": 400,
  "world": {"min": [0, 0, 0], "max": [22, 22, 22]},
  "camera": {"fov_deg": 30},
  "viewpoint_distance_m": 5,
  "safety_margin_m": 0.5,
  "los_margin_m": 0.3,
  "limits": {"max_accel_mps2": 3, "max_speed_mps": 3},
  "main": {
    "start": [4, 4, 5],
    "waypoints": [[10, 4, 5], [16, 8, 5]],
    "task_schedule": [{"step": 0, "task": "reachability"}, {"step": 200, "task": "manipulability"}],
    "max_accel_mps2": 1,
    "max_speed_mps": 0.5,
    "operator_noise_mps2": 0.05,
    "waypoint_tolerance_m": 0.5
  },
  "aux": [{"start": [8.7, 4, 6.7]}, {"start": [2.3, 4, 9.7]}],
  "obstacles": [
    {"center": [10, 8, 6], "radius": 1.5, "velocity": [0, 0, 0]},
    {"center": [14, 2, 6], "radius": 1.2, "velocity": [0.2, 0, 0]}
  ]
})";

constexpr const char* kSource = "mutant.json";

std::string replaced(const std::string& find, const std::string& replace) {
  const auto pos = kBase.find(find);
  EXPECT_NE(pos, std::string::npos) << "snippet not in the base document: " << find;
  EXPECT_EQ(kBase.find(find, pos + 1), std::string::npos) << "snippet not unique: " << find;
  std::string text = kBase;
  if (pos != std::string::npos) text.replace(pos, find.size(), replace);
  return text;
}

// The message of the InputError that parsing `text` throws ("" when it does not throw).
std::string error_of(const std::string& text) {
  try {
    parse_scenario(text, kSource);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// n copies of `item` with "#" replaced by the index, comma-separated.
std::string repeated(int n, const std::string& item) {
  std::string out;
  for (int i = 0; i < n; ++i) {
    std::string s = item;
    s.replace(s.find('#'), 1, std::to_string(i));
    out += (i ? ", " : "") + s;
  }
  return out;
}

TEST(Scenario, BaseDocumentIsValid) {
  const Scenario s = parse_scenario(kBase, kSource);
  EXPECT_EQ(s.name, "mutant");
  EXPECT_EQ(s.source, kSource);
  ASSERT_EQ(s.main.waypoints.size(), 2u);
  EXPECT_EQ(s.main.waypoints[1], Vec3(16, 8, 5));
  EXPECT_EQ(s.main.bounds.max_speed, 0.5);
  ASSERT_EQ(s.obstacles.size(), 2u);
  EXPECT_EQ(s.obstacles[1].velocity, Vec3(0.2, 0, 0));
  EXPECT_EQ(s.obstacles[1].radius, 1.2);
  EXPECT_EQ(s.aux[1].start, Vec3(2.3, 4, 9.7));
}

struct BadCase {
  const char* what;
  std::string find, replace;
  std::vector<std::string> expected;  // substrings of the message besides the file name
};

std::vector<BadCase> bad_cases() {
  const std::string far_aux = R"({"start": [#.5, 20, 20]})";
  return {
      {"unknown top-level key", R"("dt": 0.1,)", R"("dt": 0.1, "obstacels": [],)",
       {"/obstacels", "unknown key 'obstacels'", "did you mean 'obstacles'?"}},
      {"unknown nested key", R"("radius": 1.5,)", R"("raduis": 1.5,)",
       {"/obstacles/0/raduis", "unknown key 'raduis'", "did you mean 'radius'?"}},
      {"unknown key, nothing close", R"({"fov_deg": 30})", R"({"fov_deg": 30, "zoom": 2})",
       {"/camera/zoom", "unknown key 'zoom'", "known keys: fov_deg"}},
      {"unknown key in an array element", R"({"start": [8.7, 4, 6.7]})", R"({"start": [8.7, 4, 6.7], "strat": 1})",
       {"/aux/0/strat", "did you mean 'start'?"}},
      {"duplicate key", R"("dt": 0.1,)", R"("dt": 0.1, "dt": 0.2,)", {"/dt", "duplicate key", "\"dt\""}},
      {"string for a number", R"("dt": 0.1)", R"("dt": "0.1")", {"/dt", "expected a number", "(got \"0.1\")"}},
      {"bool for a number", R"("steps": 400)", R"("steps": true)", {"/steps", "expected a number", "(got true)"}},
      {"object for an array", R"("aux": [{"start": [8.7, 4, 6.7]}, {"start": [2.3, 4, 9.7]}])", R"("aux": {})",
       {"/aux", "expected an array", "(got {})"}},
      {"number for a string", R"("name": "mutant")", R"("name": 5)", {"/name", "expected a string", "(got 5)"}},
      {"number for an object", R"("camera": {"fov_deg": 30})", R"("camera": 30)",
       {"/camera", "expected an object", "(got 30)"}},
      {"overflowing number", R"("dt": 0.1)", R"("dt": 1e999)", {"/dt", "finite", "(got 1e999)"}},
      {"overflowing number in a vector", R"("start": [4, 4, 5])", R"("start": [4, -1e999, 5])",
       {"/main/start/1", "finite", "(got -1e999)"}},
      {"zero dt", R"("dt": 0.1)", R"("dt": 0)", {"/dt", "must be > 0", "(got 0)"}},
      {"negative dt", R"("dt": 0.1)", R"("dt": -0.1)", {"/dt", "must be > 0", "(got -0.1)"}},
      {"zero steps", R"("steps": 400)", R"("steps": 0)", {"/steps", "must be in [1, 1000000]", "(got 0)"}},
      {"negative steps", R"("steps": 400)", R"("steps": -5)", {"/steps", "(got -5)"}},
      {"fractional steps", R"("steps": 400)", R"("steps": 400.5)", {"/steps", "integer", "(got 400.5)"}},
      {"steps beyond the cap", R"("steps": 400)", R"("steps": 1000001)", {"/steps", "1000000", "(got 1000001)"}},
      {"negative radius", R"("radius": 1.5)", R"("radius": -1)", {"/obstacles/0/radius", "must be > 0", "(got -1)"}},
      {"zero radius", R"("radius": 1.2)", R"("radius": 0)", {"/obstacles/1/radius", "must be > 0", "(got 0)"}},
      {"zero viewpoint distance", R"("viewpoint_distance_m": 5)", R"("viewpoint_distance_m": 0)",
       {"/viewpoint_distance_m", "must be > 0", "(got 0)"}},
      {"zero safety margin", R"("safety_margin_m": 0.5)", R"("safety_margin_m": 0)", {"/safety_margin_m", "(got 0)"}},
      {"negative LoS margin", R"("los_margin_m": 0.3)", R"("los_margin_m": -0.3)", {"/los_margin_m", "(got -0.3)"}},
      {"zero aux speed limit", R"("max_speed_mps": 3})", R"("max_speed_mps": 0})",
       {"/limits/max_speed_mps", "must be > 0", "(got 0)"}},
      {"negative main accel", R"("max_accel_mps2": 1,)", R"("max_accel_mps2": -1,)",
       {"/main/max_accel_mps2", "must be > 0", "(got -1)"}},
      {"negative operator noise", R"("operator_noise_mps2": 0.05)", R"("operator_noise_mps2": -0.05)",
       {"/main/operator_noise_mps2", "must be >= 0", "(got -0.05)"}},
      {"zero waypoint tolerance", R"("waypoint_tolerance_m": 0.5)", R"("waypoint_tolerance_m": 0)",
       {"/main/waypoint_tolerance_m", "(got 0)"}},
      {"short vector", R"("start": [4, 4, 5])", R"("start": [4, 4])", {"/main/start", "expected 3 numbers", "(got [4,4])"}},
      {"long vector", R"("velocity": [0.2, 0, 0])", R"("velocity": [0.2, 0, 0, 0])",
       {"/obstacles/1/velocity", "expected 3 numbers", "(got [0.2,0,0,0])"}},
      {"scalar for a vector", R"("center": [10, 8, 6])", R"("center": 10)", {"/obstacles/0/center", "(got 10)"}},
      {"string inside a vector", R"([16, 8, 5])", R"([16, "8", 5])", {"/main/waypoints/1/1", "expected a number", "(got \"8\")"}},
      {"zero fov", R"("fov_deg": 30)", R"("fov_deg": 0)", {"/camera/fov_deg", "(0, 180)", "(got 0)"}},
      {"fov of 180", R"("fov_deg": 30)", R"("fov_deg": 180)", {"/camera/fov_deg", "(0, 180)", "(got 180)"}},
      {"negative fov", R"("fov_deg": 30)", R"("fov_deg": -5)", {"/camera/fov_deg", "(got -5)"}},
      {"unknown task", R"("task": "manipulability")", R"("task": "grasping")",
       {"/main/task_schedule/1/task", "unknown task", "(got \"grasping\")"}},
      {"unknown schema version", R"("sightline.scenario/1")", R"("sightline.scenario/2")",
       {"/schema", "unsupported schema", "(got \"sightline.scenario/2\")"}},
      {"missing schema", R"("schema": "sightline.scenario/1",)", "", {"/", "missing required key 'schema'"}},
      {"schedule not starting at 0", R"({"step": 0, "task": "reachability"})", R"({"step": 5, "task": "reachability"})",
       {"/main/task_schedule/0/step", "step 0", "(got 5)"}},
      {"schedule not increasing", R"({"step": 200, "task": "manipulability"})", R"({"step": 0, "task": "manipulability"})",
       {"/main/task_schedule/1/step", "greater than", "(got 0)"}},
      {"schedule beyond steps", R"({"step": 200, "task": "manipulability"})", R"({"step": 401, "task": "manipulability"})",
       {"/main/task_schedule/1/step", "<= steps = 400", "(got 401)"}},
      {"empty schedule", R"([{"step": 0, "task": "reachability"}, {"step": 200, "task": "manipulability"}])", "[]",
       {"/main/task_schedule", "must not be empty", "(got [])"}},
      {"world min >= max", R"("max": [22, 22, 22])", R"("max": [22, 22, 0])",
       {"/world/max/2", "greater than /world/min/2", "(got 0)"}},
      {"main start outside the world", R"("start": [4, 4, 5])", R"("start": [-1, 4, 5])",
       {"/main/start", "outside the world", "(got [-1, 4, 5])"}},
      {"aux start outside the world", R"("start": [2.3, 4, 9.7])", R"("start": [2.3, 4, 30])",
       {"/aux/1/start", "outside the world", "(got [2.3, 4, 30])"}},
      {"waypoint outside the world", R"([16, 8, 5])", R"([23, 8, 5])",
       {"/main/waypoints/1", "outside the world", "(got [23, 8, 5])"}},
      {"coordinate beyond the bound", R"("center": [10, 8, 6])", R"("center": [1e160, 8, 6])",
       {"/obstacles/0/center/0", "must be within +-1000000"}},
      {"huge velocity", R"("velocity": [0.2, 0, 0])", R"("velocity": [1e308, 0, 0])",
       {"/obstacles/1/velocity/0", "must be within +-1000000"}},
      {"an obstacle that leaves the bound", R"("velocity": [0.2, 0, 0])", R"("velocity": [0, 3e4, 0])",
       {"/obstacles/1/velocity", "beyond +-1000000 m", "at t = 40 s"}},
      {"main start inside an obstacle", R"("start": [4, 4, 5])", R"("start": [10, 8.5, 6])",
       {"/main/start", "inside obstacle /obstacles/0", "(got [10, 8.5, 6])"}},
      {"aux start inside an obstacle", R"("start": [8.7, 4, 6.7])", R"("start": [14, 2.5, 6.5])",
       {"/aux/0/start", "inside obstacle /obstacles/1", "(got [14, 2.5, 6.5])"}},
      {"coincident starts", R"("start": [8.7, 4, 6.7])", R"("start": [4, 4, 5])",
       {"/aux/0/start", "coincides with /main/start", "(got [4, 4, 5])"}},
      {"no aux UAV", R"("aux": [{"start": [8.7, 4, 6.7]}, {"start": [2.3, 4, 9.7]}])", R"("aux": [])",
       {"/aux", "must not be empty", "(got [])"}},
      {"missing aux", R"("aux": [{"start": [8.7, 4, 6.7]}, {"start": [2.3, 4, 9.7]}],)", "",
       {"/", "missing required key 'aux'"}},
      {"aux without start", R"({"start": [2.3, 4, 9.7]})", "{}", {"/aux/1", "missing required key 'start'"}},
      {"no waypoints", R"("waypoints": [[10, 4, 5], [16, 8, 5]])", R"("waypoints": [])",
       {"/main/waypoints", "must not be empty"}},
      {"too many aux UAVs", R"("aux": [{"start": [8.7, 4, 6.7]}, {"start": [2.3, 4, 9.7]}])",
       "\"aux\": [" + repeated(65, far_aux) + "]", {"/aux", "more than 64 entries", "(got 65)"}},
      {"too many obstacles", R"("obstacles": [)", "\"obstacles\": [" + repeated(1025, R"({"center": [#, 0, 0], "radius": 0.1})") + ",",
       {"/obstacles", "more than 1024 entries", "(got 1027)"}},
      {"too many waypoints", R"("waypoints": [[10, 4, 5], [16, 8, 5]])",
       "\"waypoints\": [" + repeated(10001, "[1, 1, 1#e-5]") + "]", {"/main/waypoints", "more than 10000 entries"}},
      {"bad name", R"("name": "mutant")", R"("name": "my scenario!")", {"/name", "(got \"my scenario!\")"}},
      {"root not an object", kBase, "[1, 2]", {"/", "expected an object", "(got [1,2])"}},
      {"nesting too deep", R"("dt": 0.1)", "\"dt\": " + std::string(100, '[') + std::string(100, ']'),
       {"/dt", "nesting deeper than 32"}},
  };
}

TEST(Scenario, EveryBadInputClassGivesOneLineNamingFilePathAndValue) {
  for (const BadCase& c : bad_cases()) {
    const std::string message = error_of(replaced(c.find, c.replace));
    ASSERT_FALSE(message.empty()) << c.what << ": accepted";
    EXPECT_EQ(message.rfind(std::string(kSource) + ": ", 0), 0u) << c.what << ": " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << c.what << ": " << message;
    for (const std::string& part : c.expected) {
      EXPECT_NE(message.find(part), std::string::npos) << c.what << ": '" << part << "' not in: " << message;
    }
  }
}

TEST(Scenario, RecordedStateCapCountsUavsAndObstacles) {
  // 10^6 steps are fine with 2 aux UAVs and 2 obstacles (5 bodies), not with 60 obstacles.
  const std::string ok = replaced(R"("steps": 400)", R"("steps": 1000000)");
  EXPECT_NO_THROW(parse_scenario(ok, kSource));
  std::string crowded = ok;
  crowded.replace(crowded.find(R"("obstacles": [)"), 14,
                  "\"obstacles\": [" + repeated(60, R"({"center": [20, 20, 0.#], "radius": 0.01})") + ",");
  const std::string message = error_of(crowded);
  EXPECT_NE(message.find("/steps"), std::string::npos) << message;
  EXPECT_NE(message.find("exceeds 50000000"), std::string::npos) << message;
}

TEST(Scenario, MalformedJsonNamesFileAndLine) {
  // Line 4 of the base document is the dt line; a doubled comma there is a syntax error.
  const std::string message = error_of(replaced(R"("dt": 0.1,)", R"("dt": 0.1,,)"));
  EXPECT_EQ(message.rfind("mutant.json: invalid JSON: ", 0), 0u) << message;
  EXPECT_NE(message.find("(line 4)"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos);
  EXPECT_NE(error_of("").find("invalid JSON"), std::string::npos);
  EXPECT_NE(error_of("{\"schema\": \"sightline.scenario/1\"").find("(line 1)"), std::string::npos);
  // Comments are not JSON.
  EXPECT_NE(error_of("// hi\n" + kBase).find("invalid JSON"), std::string::npos);
}

TEST(Scenario, ControlCharactersInKeysStayOnOneLine) {
  const std::string message = error_of(replaced(R"("dt": 0.1,)", "\"dt\": 0.1, \"d\\nt\": 1,"));
  EXPECT_NE(message.find("unknown key"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

TEST(Scenario, ClosestKeySuggestion) {
  const std::vector<std::pair<std::string, std::string>> typos = {
      {"waypionts", "waypoints"}, {"task_shedule", "task_schedule"}, {"max_speed", "max_speed_mps"},
      {"Start", "start"}, {"operator_noise", "operator_noise_mps2"}};
  for (const auto& [typo, key] : typos) {
    const std::string message = error_of(replaced(R"("max_speed_mps": 0.5,)", "\"max_speed_mps\": 0.5, \"" + typo + "\": 1,"));
    EXPECT_NE(message.find("/main/" + typo), std::string::npos) << message;
    EXPECT_NE(message.find("did you mean '" + key + "'?"), std::string::npos) << message;
  }
  const std::string top = error_of(replaced(R"("dt": 0.1,)", R"("dt": 0.1, "viewpoint_distance": 5,)"));
  EXPECT_NE(top.find("did you mean 'viewpoint_distance_m'?"), std::string::npos) << top;
}

TEST(Scenario, DefaultsApplied) {
  const std::string minimal = R"({"schema": "sightline.scenario/1", "name": "minimal",
    "main": {"start": [1, 1, 1], "waypoints": [[5, 5, 5]]},
    "aux": [{"start": [2, 2, 2]}],
    "obstacles": [{"center": [10, 10, 10], "radius": 1}]})";
  const Scenario s = parse_scenario(minimal, "minimal.json");
  const Scenario d;  // the header's defaults
  EXPECT_EQ(s.description, "");
  EXPECT_EQ(s.dt, 0.1);
  EXPECT_EQ(s.steps, 400);
  EXPECT_EQ(s.world_min, Vec3::Zero());
  EXPECT_EQ(s.world_max, Vec3::Constant(22.0));
  EXPECT_EQ(s.fov_deg, 30.0);
  EXPECT_EQ(s.viewpoint_distance_m, 5.0);
  EXPECT_EQ(s.safety_margin_m, d.safety_margin_m);
  EXPECT_EQ(s.los_margin_m, d.los_margin_m);
  EXPECT_EQ(s.aux_bounds.max_accel, 3.0);
  EXPECT_EQ(s.aux_bounds.max_speed, 3.0);
  EXPECT_EQ(s.main.bounds.max_accel, 1.0);
  EXPECT_EQ(s.main.bounds.max_speed, 0.6);
  EXPECT_EQ(s.main.operator_noise_mps2, 0.05);
  EXPECT_EQ(s.main.waypoint_tolerance_m, 0.5);
  ASSERT_EQ(s.main.task_schedule.size(), 1u);
  EXPECT_EQ(s.main.task_schedule[0].step, 0);
  EXPECT_EQ(s.main.task_schedule[0].task, MainTask::kReachability);
  EXPECT_EQ(s.obstacles[0].velocity, Vec3::Zero());
  // Obstacles may be left out altogether; world bounds can be given one at a time.
  const std::string bare = R"({"schema": "sightline.scenario/1", "name": "bare", "world": {"max": [5, 5, 5]},
    "main": {"start": [1, 1, 1], "waypoints": [[4, 4, 4]]}, "aux": [{"start": [2, 2, 2]}]})";
  const Scenario b = parse_scenario(bare, "bare.json");
  EXPECT_TRUE(b.obstacles.empty());
  EXPECT_EQ(b.world_min, Vec3::Zero());
  EXPECT_EQ(b.world_max, Vec3::Constant(5.0));
}

TEST(Scenario, NumbersWrittenAsFloatsOrIntegers) {
  const Scenario s = parse_scenario(replaced(R"("steps": 400)", R"("steps": 4e2)"), kSource);
  EXPECT_EQ(s.steps, 400);
}

TEST(Scenario, TaskAtStepFollowsTheSchedule) {
  const Scenario s = parse_scenario(kBase, kSource);
  EXPECT_EQ(s.main_task_at(0), MainTask::kReachability);
  EXPECT_EQ(s.main_task_at(199), MainTask::kReachability);
  EXPECT_EQ(s.main_task_at(200), MainTask::kManipulability);
  EXPECT_EQ(s.main_task_at(399), MainTask::kManipulability);
  EXPECT_STREQ(to_string(MainTask::kReachability), "reachability");
  EXPECT_STREQ(to_string(MainTask::kManipulability), "manipulability");
  EXPECT_DOUBLE_EQ(s.fov_half_angle_rad(), std::numbers::pi / 12.0);
  // A switch at the very last step is accepted (it never takes effect within the run).
  const Scenario last = parse_scenario(replaced(R"("step": 200)", R"("step": 400)"), kSource);
  EXPECT_EQ(last.main_task_at(399), MainTask::kReachability);
}

double polyline_length(const Scenario& s) {
  double length = 0;
  Vec3 prev = s.main.start;
  for (const Vec3& w : s.main.waypoints) length += (w - prev).norm(), prev = w;
  return length;
}

double distance_to_polyline(const Scenario& s, const Vec3& c) {
  double best = INFINITY;
  Vec3 a = s.main.start;
  for (const Vec3& b : s.main.waypoints) {
    const double t = std::clamp((c - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + t * (b - a) - c).norm());
    a = b;
  }
  return best;
}

TEST(Scenario, BuiltinsLoadWithThePapersCounts) {
  const std::vector<std::string> names = paper_scenario_names();
  ASSERT_EQ(names, (std::vector<std::string>{"s1_trees", "s2_flying_obstacles", "s3_tall_trees", "s4_task_switch",
                                             "s5_figure_eight"}));
  const std::vector<std::string> all = builtin_scenario_names();
  ASSERT_EQ(std::vector<std::string>(all.begin(), all.begin() + 5), names);
  const int steps[] = {400, 300, 400, 400, 900};
  for (std::size_t i = 0; i < names.size(); ++i) {
    SCOPED_TRACE(names[i]);
    const Scenario s = load_scenario(names[i]);
    EXPECT_EQ(s.name, names[i]);
    EXPECT_EQ(s.source, builtin_scenario_dir() + "/" + names[i] + ".json");
    EXPECT_NE(s.description.find("reconstruction"), std::string::npos);
    EXPECT_EQ(s.steps, steps[i]);
    EXPECT_EQ(s.dt, 0.1);
    EXPECT_EQ(s.aux.size(), 2u);
    EXPECT_EQ(s.obstacles.size(), 3u);
    EXPECT_EQ(s.world_min, Vec3::Zero());
    EXPECT_EQ(s.world_max, Vec3::Constant(22.0));
    EXPECT_EQ(s.fov_deg, 30.0);
    EXPECT_EQ(s.viewpoint_distance_m, 5.0);
    // The main UAV's path: the paper's lengths, and time to fly it at max speed within the run.
    const double length = polyline_length(s);
    if (i < 4) {
      EXPECT_GE(length, 15.0);
      EXPECT_LE(length, 23.0);
    } else {
      EXPECT_NEAR(length, 55.0, 2.0);
      EXPECT_LT((s.main.waypoints.back() - s.main.start).norm(), 1e-9) << "the 8 is a closed loop";
    }
    EXPECT_LT(length / s.main.bounds.max_speed, s.steps * s.dt);
    for (const Obstacle& o : s.obstacles) {
      EXPECT_GE(o.radius, 1.2);
      EXPECT_LE(o.radius, 2.0);
      // Static obstacles stay off the main UAV's route (it never has to fly through one).
      if (o.velocity.isZero()) {
        EXPECT_GE(distance_to_polyline(s, o.center), o.radius + 1.0);
      }
    }
    // Same scenario by path as by name.
    EXPECT_EQ(load_scenario(s.source).main.waypoints, s.main.waypoints);
  }
  EXPECT_EQ(load_scenario("s4_task_switch").main_task_at(200), MainTask::kManipulability);
  EXPECT_EQ(load_scenario("s4_task_switch").main_task_at(199), MainTask::kReachability);
  for (const Obstacle& o : load_scenario("s2_flying_obstacles").obstacles) {
    EXPECT_GE(o.velocity.norm(), 0.3);
    EXPECT_LE(o.velocity.norm(), 0.6);
  }
  // Tall trees: crowns above the main UAV's altitude, unlike scenario 1.
  const Scenario s3 = load_scenario("s3_tall_trees");
  for (const Obstacle& o : s3.obstacles) EXPECT_GT(o.center.z(), s3.main.start.z() + 1.0);
}

class TempDir {
 public:
  TempDir() : path_(fs::temp_directory_path() / ("sightline_scenario_test_" + std::to_string(::getpid()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::string load_error(const std::string& arg) {
  try {
    load_scenario(arg);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Scenario, LoadReportsUnreadableFiles) {
  TempDir dir;
  const std::string missing = (dir.path() / "missing.json").string();
  EXPECT_EQ(load_error(missing).rfind(missing + ": cannot read file", 0), 0u) << load_error(missing);
  const std::string unknown = load_error("s9_nonexistent");
  EXPECT_EQ(unknown.rfind("s9_nonexistent: cannot read file", 0), 0u) << unknown;
  for (const auto& name : builtin_scenario_names()) EXPECT_NE(unknown.find(name), std::string::npos) << unknown;
  EXPECT_EQ(load_error(dir.path().string()), dir.path().string() + ": cannot read file");
  const fs::path bad = dir.path() / "bad.json";
  std::ofstream(bad) << "{\"schema\": 1}";
  EXPECT_EQ(load_error(bad.string()).rfind(bad.string() + ": /schema: expected a string", 0), 0u)
      << load_error(bad.string());
}

TEST(Scenario, ScenarioDirFromEnvironment) {
  TempDir dir;
  std::string text = replaced(R"("name": "mutant")", R"("name": "s1_trees")");
  std::ofstream(dir.path() / "s1_trees.json") << text;
  const std::string compiled = builtin_scenario_dir();
  ASSERT_EQ(::setenv("SIGHTLINE_SCENARIO_DIR", dir.path().c_str(), 1), 0);
  EXPECT_EQ(builtin_scenario_dir(), dir.path().string());
  const Scenario s = load_scenario("s1_trees");
  EXPECT_EQ(s.main.waypoints.size(), 2u);  // the copy, not the built-in
  const std::string missing = load_error("s2_flying_obstacles");
  ::unsetenv("SIGHTLINE_SCENARIO_DIR");
  EXPECT_EQ(missing, (dir.path() / "s2_flying_obstacles.json").string() + ": cannot read file");
  EXPECT_EQ(builtin_scenario_dir(), compiled);
}

// A path is kept as given, however long: only messages cut it.
TEST(Scenario, LongPathsAreKeptAndReadBack) {
  TempDir dir;
  fs::path deep = dir.path();
  while (deep.string().size() <= 220) deep /= "a_folder_with_a_long_name_for_the_path_test";
  fs::create_directories(deep);
  const fs::path file = deep / "s1_copy.json";
  fs::copy_file(builtin_scenario_dir() + "/s1_trees.json", file);
  ASSERT_GT(file.string().size(), 200u);
  const Scenario s = load_scenario(file.string());
  EXPECT_EQ(s.source, file.string());
  EXPECT_EQ(load_scenario(s.source).main.waypoints, s.main.waypoints);
  const fs::path family = deep / "s1_random_copy.json";
  fs::copy_file(builtin_scenario_dir() + "/s1_trees_random.json", family);
  EXPECT_EQ(load_scenario(family.string()).source, family.string());
  // Its error messages are one line with the path cut.
  const fs::path bad = deep / "bad.json";
  std::ofstream(bad) << "{\"schema\": 1}";
  const std::string error = load_error(bad.string());
  EXPECT_NE(error.find(": /schema: expected a string"), std::string::npos) << error;
  EXPECT_EQ(error.find(bad.string()), std::string::npos) << "the message cuts the path: " << error;
  EXPECT_EQ(error.find('\n'), std::string::npos);
}

}  // namespace
}  // namespace sightline

namespace sightline {
namespace {

// Every file a user gives is read by one bounded reader: a missing file, a folder and a file
// over the bound are one line naming the file; a file within it is read whole.
TEST(ReadTextFile, MissingFoldersAndFilesOverTheBoundAreOneLine) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("sightline_read_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string file = (dir / "f.json").string();
  std::ofstream(file) << "0123456789";
  EXPECT_EQ(jsonio::read_text_file(file, 10), "0123456789");
  const auto error_of = [](const std::string& path, std::uintmax_t bound) {
    try {
      (void)jsonio::read_text_file(path, bound);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(error_of(file, 9), file + ": file larger than 9 bytes (got 10)");
  EXPECT_EQ(error_of((dir / "none.json").string(), 100), (dir / "none.json").string() + ": cannot read file");
  EXPECT_EQ(error_of(dir.string(), 100), dir.string() + ": cannot read file");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace sightline
