// Random scenario families: instances are a pure function of the seed, redraws are counted and
// deterministic, generated trees stand on the ground, every bad distribution is an InputError
// naming the JSON path, and a written scenario reads back bitwise.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/randomize.h"
#include "core/scenario.h"

namespace sightline {
namespace {

using nlohmann::json;

std::string error_of(const std::string& text, const ScenarioParams& params = {}) {
  try {
    (void)parse_scenario(text, "fam.json", params);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// s1_trees as a family with `randomize` (through extends, as the built-in families are written).
std::string family_text(const json& randomize) {
  return json{{"schema", "sightline.scenario/1"}, {"name", "fam"}, {"extends", "s1_trees"}, {"randomize", randomize}}
      .dump();
}

json default_block() {
  return json::parse(R"({"obstacles": {"center": {"uniform": [1.5, 1.5, 0.75]}, "radius": {"normal": 0.1},
                         "velocity": {"uniform": 0.05}},
                         "main": {"start": {"uniform": 0.5}, "waypoints": {"normal": [0.2, 0.2, 0.1], "clip_sd": 3},
                                  "operator_noise_mps2": [0.02, 0.08]},
                         "aux": {"start": {"uniform": [1, 1, 0.5]}}})");
}

void expect_same(const Scenario& a, const Scenario& b) {
  ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
  for (std::size_t k = 0; k < a.obstacles.size(); ++k) {
    EXPECT_EQ(a.obstacles[k].center, b.obstacles[k].center) << k;
    EXPECT_EQ(a.obstacles[k].radius, b.obstacles[k].radius) << k;
    EXPECT_EQ(a.obstacles[k].velocity, b.obstacles[k].velocity) << k;
  }
  EXPECT_EQ(a.main.start, b.main.start);
  EXPECT_EQ(a.main.waypoints, b.main.waypoints);
  EXPECT_EQ(a.main.operator_noise_mps2, b.main.operator_noise_mps2);
  ASSERT_EQ(a.aux.size(), b.aux.size());
  for (std::size_t i = 0; i < a.aux.size(); ++i) EXPECT_EQ(a.aux[i].start, b.aux[i].start) << i;
}

TEST(Randomize, AScenarioWithoutTheBlockIsItsOwnInstance) {
  const Scenario s = load_scenario("s1_trees");
  EXPECT_EQ(s.family, nullptr);
  int redraws = -1;
  const Scenario i = draw_instance(s, 7, &redraws);
  EXPECT_EQ(redraws, 0);
  expect_same(i, s);
}

TEST(Randomize, InstancesArePureFunctionsOfTheSeedAndDifferAcrossSeeds) {
  const Scenario f = parse_scenario(family_text(default_block()), "fam.json");
  ASSERT_NE(f.family, nullptr);
  const Scenario base = load_scenario("s1_trees");
  for (std::uint64_t seed : {1, 2, 3, 1000}) {
    int r1 = -1, r2 = -2;
    const Scenario a = draw_instance(f, seed, &r1), b = draw_instance(f, seed, &r2);
    EXPECT_EQ(r1, r2);
    expect_same(a, b);
    EXPECT_EQ(a.family, nullptr);
    EXPECT_EQ(instance_problem(a), "");
    // Every jittered value stays within its spread of the base.
    for (std::size_t k = 0; k < a.obstacles.size(); ++k) {
      const Vec3 d = a.obstacles[k].center - base.obstacles[k].center;
      EXPECT_LE(std::fabs(d.x()), 1.5);
      EXPECT_LE(std::fabs(d.z()), 0.75);
      EXPECT_LE(std::fabs(a.obstacles[k].radius - base.obstacles[k].radius), 0.2 + 1e-12);  // 2 sd
      EXPECT_LE(a.obstacles[k].velocity.cwiseAbs().maxCoeff(), 0.05);
    }
    EXPECT_GE(a.main.operator_noise_mps2, 0.02);
    EXPECT_LE(a.main.operator_noise_mps2, 0.08);
    EXPECT_LE((a.main.waypoints[0] - base.main.waypoints[0]).cwiseAbs().maxCoeff(), 0.6 + 1e-12);  // 3 sd
  }
  const Scenario one = draw_instance(f, 1), two = draw_instance(f, 2);
  EXPECT_NE(one.obstacles[0].center, two.obstacles[0].center);
  EXPECT_NE(one.aux[0].start, two.aux[0].start);
}

// A family whose aux start lands in obstacle 0's margin about half the time: some seed needs
// redraws, its count is what the redraw limit must allow, and one fewer fails naming the seed.
TEST(Randomize, RedrawsAreDeterministicCountedAndLimited) {
  json doc = json::parse(family_text({{"aux", {{"start", {{"uniform", 3.0}}}}}}));
  const Scenario s1 = load_scenario("s1_trees");
  doc["aux"] = json::array({{{"start", {s1.obstacles[0].center.x() + 3.0, s1.obstacles[0].center.y(),
                                        s1.obstacles[0].center.z()}}},
                            {{"start", {s1.aux[1].start.x(), s1.aux[1].start.y(), s1.aux[1].start.z()}}}});
  const Scenario f = parse_scenario(doc.dump(), "fam.json");
  std::uint64_t seed = 0;
  int redraws = 0;
  for (std::uint64_t s = 1; s < 200 && redraws < 2; ++s) {
    draw_instance(f, s, &redraws);
    seed = s;
  }
  ASSERT_GE(redraws, 2) << "no seed below 200 needed two redraws";
  int again = -1;
  const Scenario first = draw_instance(f, seed, &again);
  EXPECT_EQ(again, redraws);

  doc["randomize"]["max_redraws"] = redraws;
  int same = -1;
  expect_same(draw_instance(parse_scenario(doc.dump(), "fam.json"), seed, &same), first);
  EXPECT_EQ(same, redraws);

  doc["randomize"]["max_redraws"] = redraws - 1;
  try {
    draw_instance(parse_scenario(doc.dump(), "fam.json"), seed);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("fam.json: scenario fam, seed " + std::to_string(seed) + ": no valid instance in " +
                        std::to_string(redraws) + " draws"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos);
  }
}

TEST(Randomize, GeneratedTreesStandOnTheGroundInTheirRegion) {
  const Scenario forest = load_scenario("forest[density=0.008]");
  const ObstacleGenerator& g = forest.family->generate;
  EXPECT_EQ(g.count, static_cast<int>(std::floor(0.008 * 26 * 16 * 8 + 0.5)));
  for (std::uint64_t seed : {1, 2, 3}) {
    const Scenario s = draw_instance(forest, seed);
    ASSERT_GE(s.obstacles.size(), static_cast<std::size_t>(g.count));
    for (const Obstacle& o : s.obstacles) {
      EXPECT_GE(o.radius, g.radius_m.lo);
      EXPECT_LE(o.radius, g.radius_m.hi);
      // Stacked every radius from the ground: the centre's height is a whole number of radii.
      const double k = o.center.z() / o.radius;
      EXPECT_NEAR(k, std::round(k), 1e-9);
      EXPECT_GE(std::round(k), 1);
      EXPECT_LE(o.center.z() + o.radius, g.height_m.hi + 1e-9);
      EXPECT_GE(o.center.x(), g.region_min.x());
      EXPECT_LE(o.center.y(), g.region_max.y());
      EXPECT_TRUE(o.velocity.isZero());
    }
  }
  // A denser forest has more trees on average: the parameter reaches the generator.
  EXPECT_LT(load_scenario("forest[density=0.002]").family->generate.count, g.count);
}

TEST(Randomize, ParametersReachTheNameAndTheHashInput) {
  const Scenario a = load_scenario("forest[density=0.002]");
  EXPECT_EQ(a.name, "forest[density=0.002]");
  EXPECT_EQ(a.family->block["parameters"]["density"], 0.002);
  EXPECT_EQ(a.family->block["generate"]["density_per_m3"], 0.002);
  EXPECT_EQ(load_scenario("forest").name, "forest");
}

TEST(Randomize, WrittenScenariosReadBackBitwise) {
  for (const std::string& name : builtin_scenario_names()) {
    SCOPED_TRACE(name);
    const Scenario family = load_scenario(name);
    const Scenario instance = draw_instance(family, 5);
    for (const Scenario* s : {&family, &instance}) {
      const Scenario back = parse_scenario(scenario_json(*s).dump(), "back.json");
      expect_same(back, *s);
      EXPECT_EQ(back.name, s->name.substr(0, s->name.find('[')));
      EXPECT_EQ(back.family != nullptr, s->family != nullptr);
      EXPECT_EQ(scenario_json(back).dump(), scenario_json(*s).dump());
    }
  }
}

TEST(Randomize, BadDistributionsNameTheirPath) {
  struct Case {
    json block;
    ScenarioParams params;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {json::parse(R"({"obstacles": {"center": {"uniform": -1}}})"), {}, "/randomize/obstacles/center/uniform: must be >= 0 (got -1)"},
      {json::parse(R"({"obstacles": {"center": {"uniform": [1, -2, 0]}}})"), {}, "/randomize/obstacles/center/uniform/1: must be >= 0 (got -2)"},
      {json::parse(R"({"aux": {"start": {"uniform": 1, "normal": 1}}})"), {}, "/randomize/aux/start: expected exactly one of 'uniform' and 'normal'"},
      {json::parse(R"({"aux": {"start": {"uniform": 1, "clip_sd": 2}}})"), {}, "/randomize/aux/start/clip_sd: applies to a normal spread only"},
      {json::parse(R"({"aux": {"start": {"normal": 1, "clip_sd": 0}}})"), {}, "/randomize/aux/start/clip_sd: must be > 0 (got 0)"},
      {json::parse(R"({"aux": {"strat": {"uniform": 1}}})"), {}, "/randomize/aux/strat: unknown key 'strat' (did you mean 'start'?)"},
      {json::parse(R"({"jitter": 1})"), {}, "/randomize/jitter: unknown key 'jitter'"},
      {json::parse(R"({"main": {"operator_noise_mps2": [0.1, 0.05]}})"), {}, "/randomize/main/operator_noise_mps2: lo must be <= hi (got [0.1, 0.05])"},
      {json::parse(R"({"main": {"operator_noise_mps2": [-0.1, 0.05]}})"), {}, "/randomize/main/operator_noise_mps2/0: must be >= 0 (got -0.1)"},
      {json::parse(R"({"obstacles": {"radius": {"uniform": 1.5}}})"), {}, "/randomize/obstacles/radius: can make /obstacles/1/radius (1.2) <= 0"},
      {json::parse(R"({"max_redraws": -1})"), {}, "/randomize/max_redraws: must be in [0, 10000] (got -1)"},
      {json::parse(R"({"generate": {"count": 5, "region": {"min": [0, 0, 0], "max": [4, 4, 4]}, "radius_m": [1.5, 1]}})"), {},
       "/randomize/generate/radius_m: lo must be <= hi (got [1.5, 1])"},
      {json::parse(R"({"generate": {"count": 5, "region": {"min": [0, 0, 0], "max": [4, 4, 4]}, "radius_m": [0, 1]}})"), {},
       "/randomize/generate/radius_m/0: must be > 0 (got 0)"},
      {json::parse(R"({"generate": {"count": 50, "region": {"min": [0, 0, 0], "max": [4, 4, 4]}, "radius_m": [1, 1]}})"), {},
       "/randomize/generate/count: cannot fit: the spheres would fill"},
      {json::parse(R"({"generate": {"density_per_m3": 100, "region": {"min": [0, 0, 0], "max": [20, 20, 20]}, "radius_m": [0.1, 0.2]}})"), {},
       "/randomize/generate/density_per_m3: gives 800000 obstacles in the region, more than 1024 (got 100)"},
      {json::parse(R"({"generate": {"count": 5, "density_per_m3": 0.1, "region": {"min": [0, 0, 0], "max": [4, 4, 4]}, "radius_m": [1, 1]}})"), {},
       "/randomize/generate: expected exactly one of 'count' and 'density_per_m3'"},
      {json::parse(R"({"generate": {"count": 5, "region": {"min": [0, 0, 0], "max": [4, 0, 4]}, "radius_m": [1, 1]}})"), {},
       "/randomize/generate/region/max/1: must be greater than region/min/1 = 0 (got 0)"},
      {json::parse(R"({"generate": {"count": 5, "trees": true, "region": {"min": [0, 0, 0], "max": [9, 9, 4]}, "radius_m": [1, 1]}})"), {},
       "/randomize/generate: missing required key 'height_m'"},
      {json::parse(R"({"parameters": {"d": 1}, "aux": {"start": {"uniform": "$e"}}})"), {},
       "/randomize/aux/start/uniform: unknown parameter (declared in /randomize/parameters: d) (got \"$e\")"},
      {json::parse(R"({"parameters": {"d": 1}, "aux": {"start": {"uniform": "$d"}}})"), {{"e", 2.0}},
       "/randomize/parameters/e: not a parameter of this family (declared: d)"},
      {json::parse(R"({"parameters": {"d": 1}, "aux": {"start": {"uniform": "$d"}}})"), {{"d", -2.0}},
       "/randomize/aux/start/uniform: must be >= 0 (got -2)"},
  };
  for (const Case& c : cases) {
    const std::string e = error_of(family_text(c.block), c.params);
    EXPECT_EQ(e.rfind("fam.json: " + c.expected, 0), 0u) << "got: " << e << "\nexpected: " << c.expected;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
  // Parameters for a fixed scenario, a base that is not a paper scenario, a malformed list.
  EXPECT_EQ(error_of(json{{"schema", "sightline.scenario/1"}, {"name", "x"}, {"extends", "s1_trees"}}.dump(),
                     {{"density", 1.0}}),
            "fam.json: /randomize: missing: a fixed scenario has no parameters (got 'density')");
  EXPECT_EQ(error_of(json{{"schema", "sightline.scenario/1"}, {"name", "x"}, {"extends", "forest"}}.dump()).rfind(
                "fam.json: /extends: not one of the paper's scenarios", 0), 0u);
  for (const std::string arg : {"forest[density]", "forest[density=abc]", "forest[density=nan]", "forest[density=1",
                                "forest[density=1,density=2]"}) {
    try {
      (void)load_scenario(arg);
      ADD_FAILURE() << arg;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("scenario: ", 0), 0u) << e.what();
    }
  }
}

}  // namespace
}  // namespace sightline
