// Shapes in scenario files: reading and writing them, one clear error per bad input, the scene's
// sphere cap, metrics against the true shapes, and scenes of spheres left as they were.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "core/error.h"
#include "core/metrics.h"
#include "core/randomize.h"
#include "core/scenario.h"

namespace sightline {
namespace {

using nlohmann::json;

constexpr const char* kSource = "shapes.json";

// A valid scene: a box wall between the aux UAV and the main UAV's route, a trunk and a tree.
json base() {
  return json::parse(R"({
  "schema": "sightline.scenario/1",
  "name": "shapes",
  "steps": 50,
  "world": {"min": [0, 0, 0], "max": [30, 20, 15]},
  "main": {"start": [4, 10, 4], "waypoints": [[20, 10, 4]]},
  "aux": [{"start": [4, 3, 4]}],
  "shapes": [
    {"type": "box", "center": [6, 6.5, 3], "half_extents_m": [2, 0.2, 3], "yaw_deg": 10},
    {"type": "capsule", "a": [12, 4, 0], "b": [12, 4, 6], "radius_m": 0.3, "velocity": [0, 0.1, 0]},
    {"type": "tree", "trunk": {"a": [16, 15, 0], "b": [16, 15, 4]}, "canopy": {"center": [16, 15, 4], "semi_axes_m": [1.5, 1.5, 1.9]}}
  ],
  "sphere_tolerance_m": 0.3
})");
}

std::string error_of(const json& doc) {
  try {
    parse_scenario(doc.dump(), kSource);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ScenarioShapes, ShapesReadWithTheirCoveringSpheres) {
  json doc = base();
  doc["shapes"][2]["trunk"]["radius_m"] = 0.25;
  const Scenario s = parse_scenario(doc.dump(), kSource);
  ASSERT_EQ(s.shapes.size(), 3u);
  EXPECT_EQ(s.shapes[0].type, ShapeType::kBox);
  EXPECT_EQ(s.shapes[0].box.yaw_deg, 10.0);
  EXPECT_EQ(s.shapes[1].velocity, Vec3(0, 0.1, 0));
  EXPECT_EQ(s.shapes[2].canopy.semi_axes_m, Vec3(1.5, 1.5, 1.9));
  // Each shape's set, in the shapes' order, each sphere naming its shape and moving with it.
  long long expected = 0;
  for (const Shape& shape : s.shapes) expected += covering_sphere_count(shape, 0.3);
  ASSERT_EQ(static_cast<long long>(s.shape_spheres.size()), expected);
  int last = 0;
  for (const Obstacle& o : s.shape_spheres) {
    EXPECT_GE(o.shape, last);
    last = o.shape;
    EXPECT_EQ(o.velocity, s.shapes[o.shape].velocity);
  }
  EXPECT_EQ(s.all_spheres().size(), s.obstacles.size() + s.shape_spheres.size());
}

TEST(ScenarioShapes, DocumentReadsBackToTheSameShapes) {
  json doc = base();
  doc["shapes"][2]["trunk"]["radius_m"] = 0.25;
  const Scenario s = parse_scenario(doc.dump(), kSource);
  const json written = scenario_json(s);
  const Scenario back = parse_scenario(written.dump(), kSource);
  EXPECT_EQ(scenario_json(back), written);
  ASSERT_EQ(back.shape_spheres.size(), s.shape_spheres.size());
  for (std::size_t i = 0; i < s.shape_spheres.size(); ++i) {
    EXPECT_EQ(back.shape_spheres[i].center, s.shape_spheres[i].center);
    EXPECT_EQ(back.shape_spheres[i].radius, s.shape_spheres[i].radius);
  }
}

TEST(ScenarioShapes, SceneOfSpheresWritesNoShapeKeys) {
  const Scenario s = load_scenario("s1_trees");
  const json j = scenario_json(s);
  EXPECT_FALSE(j.contains("shapes"));
  EXPECT_FALSE(j.contains("sphere_tolerance_m"));
  EXPECT_TRUE(s.shape_spheres.empty());
}

TEST(ScenarioShapes, EveryBadShapeGivesOneLineNamingPathAndValue) {
  struct Case {
    const char* what;
    json::json_pointer at;
    json value;
    std::vector<std::string> expected;
  };
  const std::vector<Case> cases = {
      {"zero radius", json::json_pointer("/shapes/1/radius_m"), 0, {"/shapes/1/radius_m", "must be > 0", "(got 0)"}},
      {"negative radius", json::json_pointer("/shapes/1/radius_m"), -0.3, {"/shapes/1/radius_m", "(got -0.3)"}},
      {"negative half extent", json::json_pointer("/shapes/0/half_extents_m/1"), -0.2,
       {"/shapes/0/half_extents_m/1", "must be > 0", "(got -0.2)"}},
      {"zero semi-axis", json::json_pointer("/shapes/2/canopy/semi_axes_m/2"), 0, {"/shapes/2/canopy/semi_axes_m/2", "(got 0)"}},
      {"degenerate capsule", json::json_pointer("/shapes/1/b"), json::array({12, 4, 0}),
       {"/shapes/1/b", "must differ from a", "(got [12,4,0])"}},
      {"unknown type", json::json_pointer("/shapes/0/type"), "cone", {"/shapes/0/type", "unknown shape type", "(got \"cone\")"}},
      {"unknown key", json::json_pointer("/shapes/0/radius"), 1, {"/shapes/0/radius", "unknown key"}},
      {"zero tolerance", json::json_pointer("/sphere_tolerance_m"), 0, {"/sphere_tolerance_m", "must be > 0", "(got 0)"}},
      {"negative tolerance", json::json_pointer("/sphere_tolerance_m"), -1, {"/sphere_tolerance_m", "(got -1)"}},
      {"NaN-like tolerance", json::json_pointer("/sphere_tolerance_m"), "nan", {"/sphere_tolerance_m", "expected a number"}},
      {"start inside a shape", json::json_pointer("/aux/0/start"), json::array({6, 6.5, 3}),
       {"/aux/0/start", "inside shape /shapes/0", "(got [6, 6.5, 3])"}},
      {"too many spheres", json::json_pointer("/sphere_tolerance_m"), 0.01, {"/shapes/", "spheres, more than 4096", "sphere_tolerance_m 0.01"}},
      {"too large for its tolerance", json::json_pointer("/shapes/0/half_extents_m/0"), 1000,
       {"/shapes/0: ", "m across, more than 2000 times sphere_tolerance_m 0.3"}},
      // Every number bounded, so that nothing derived from it (a rotation, a covering sphere, a
      // position over the run) can overflow.
      {"huge yaw", json::json_pointer("/shapes/0/yaw_deg"), 1e308, {"/shapes/0/yaw_deg", "must be within +-1000000"}},
      {"huge velocity", json::json_pointer("/shapes/1/velocity/0"), 1e308, {"/shapes/1/velocity/0", "must be within +-1000000"}},
      {"far-off box", json::json_pointer("/shapes/0/center/0"), 1e160, {"/shapes/0/center/0", "must be within +-1000000"}},
      {"a shape that leaves the bound", json::json_pointer("/shapes/1/velocity"), json::array({0, 3e5, 0}),
       {"/shapes/1/velocity", "beyond +-1000000 m", "at t = 5 s"}},
  };
  for (const Case& c : cases) {
    json doc = base();
    doc["shapes"][2]["trunk"]["radius_m"] = 0.25;
    doc[c.at] = c.value;
    const std::string message = error_of(doc);
    ASSERT_FALSE(message.empty()) << c.what << ": accepted";
    EXPECT_EQ(message.rfind(std::string(kSource) + ": ", 0), 0u) << c.what << ": " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << c.what << ": " << message;
    for (const std::string& part : c.expected)
      EXPECT_NE(message.find(part), std::string::npos) << c.what << ": '" << part << "' not in: " << message;
  }
  json missing = base();
  EXPECT_NE(error_of(missing).find("/shapes/2/trunk: missing required key 'radius_m'"), std::string::npos) << error_of(missing);
}

// The metrics judge the true shapes: a wall between the aux UAV and the main UAV occludes, a UAV
// within its radius of a box collides, and the covering spheres' verdict is compared state by state.
TEST(ScenarioShapes, MetricsJudgeTheTrueShapes) {
  json doc = base();
  doc["shapes"][2]["trunk"]["radius_m"] = 0.25;
  const Scenario s = parse_scenario(doc.dump(), kSource);
  Trajectory traj;
  traj.dt = 0.1;
  traj.shapes = s.shapes;
  traj.shape_spheres = s.shape_spheres;
  // State 0: aux at y = 3 looks at the main UAV at y = 10 through the wall at y = 6.5.
  // State 1: both south of the wall, 1 m apart in x: clear. State 2: the aux UAV 0.1 m from the wall's face.
  traj.p = {{Vec3(6, 10, 3), Vec3(3, 4, 3), Vec3(3, 4, 3)}, {Vec3(6, 3, 3), Vec3(4, 4, 3), Vec3(6.03, 6.2, 3)}};
  const RunMetrics m = compute_metrics(traj, s.fov_half_angle_rad(), 5.0, 0.15);
  ASSERT_EQ(m.aux.size(), 1u);
  EXPECT_TRUE(m.aux[0].occluded[0]);
  EXPECT_FALSE(m.aux[0].occluded[1]);
  EXPECT_GT(m.aux[0].intersection_volume_m3[0], 0.0);
  EXPECT_EQ(m.aux[0].intersection_volume_m3[1], 0.0);
  EXPECT_EQ(m.aux[0].intersection_volume_error_m3.size(), 3u);
  // The UAV radius counts against a shape: 0.1 m from the face with a 0.15 m radius is a collision.
  const double face = signed_distance_to_shape(s.shapes[0], Vec3(6.03, 6.2, 3));
  ASSERT_GT(face, 0.0);
  ASSERT_LT(face, 0.15);
  EXPECT_EQ(m.collisions, 1);
  EXPECT_NEAR(m.min_clearance_m[1], face - 0.15, 1e-12);
  // The disagreements are checked state by state against independent references in
  // tests/core/shapes_test.cc (SphereSetDisagreementsAgainstTheReferences).
}

// One rule for every body at the start: a UAV is a ball of the run's radius, refused where its
// surface would reach into a sphere or a shape, alike for both.
TEST(ScenarioShapes, StartsWithinTheUavRadiusOfAnyBodyAreRefusedAlike) {
  // The aux UAV 0.1 m from the body's surface: once a sphere, once a box, of the same -y face.
  json sphere = base(), box = base();
  sphere["shapes"] = json::array();
  sphere["obstacles"] = json::parse(R"([{"center": [4, 2.4, 4], "radius": 0.5}])");
  box["shapes"] = json::parse(R"([{"type": "box", "center": [4, 2.4, 4], "half_extents_m": [0.5, 0.5, 0.5]}])");
  for (const json* doc : {&sphere, &box}) {
    const Scenario s = parse_scenario(doc->dump(), kSource);  // outside the body: the loader takes it
    EXPECT_NO_THROW(check_starts_clear(s, 0.0));
    EXPECT_NO_THROW(check_starts_clear(s, 0.09));
    try {
      check_starts_clear(s, 0.25);
      ADD_FAILURE() << doc->dump() << ": accepted";
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind(std::string(kSource) + ": /aux/0/start: within uav_radius_m 0.25 of ", 0), 0u) << m;
      EXPECT_NE(m.find("(its surface 0.1 m away)"), std::string::npos) << m;
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
  }
}

// A sphere set protrudes, so it can see a shape the cone misses: the state is counted.
TEST(ScenarioShapes, DisagreementCountedWhereOnlyTheSpheresMeetTheCone) {
  Shape wall;
  wall.type = ShapeType::kBox;
  wall.box.center = Vec3(0, 0, 0);
  wall.box.half_extents_m = Vec3(4, 0.2, 4);
  Trajectory traj;
  traj.dt = 0.1;
  traj.shapes = {wall};
  for (const Sphere& sp : covering_spheres(wall, 0.5)) traj.shape_spheres.push_back({sp.center, sp.radius, Vec3::Zero(), 0});
  // A thin cone passing just above the wall's top face (z = 4), parallel to it: the covering
  // spheres reach up to 0.5 m above that face, and these do reach the cone.
  traj.p = {{Vec3(-1, -3, 4.08)}, {Vec3(-1, 3, 4.08)}};
  const FovCone cone = make_fov_cone(traj.p[1][0], traj.p[0][0], 0.01);
  bool spheres = false;
  for (const Obstacle& o : traj.shape_spheres) spheres |= cone_intersects_sphere(cone, o.center, o.radius);
  ASSERT_TRUE(spheres);
  const RunMetrics m = compute_metrics(traj, 0.01, 6.0, 0.0);
  EXPECT_FALSE(m.aux[0].occluded[0]);
  ASSERT_EQ(m.aux[0].sphere_set_disagreements, std::vector<int>{0});
}

TEST(ScenarioShapes, FamiliesDrawShapesDeterministically) {
  for (const char* name : {"urban", "forest_trunks"}) {
    SCOPED_TRACE(name);
    const Scenario family = load_scenario(name);
    const Scenario a = draw_instance(family, 7), b = draw_instance(family, 7), c = draw_instance(family, 8);
    ASSERT_FALSE(a.shapes.empty());
    EXPECT_EQ(scenario_json(a), scenario_json(b));
    EXPECT_NE(scenario_json(a), scenario_json(c));
    EXPECT_FALSE(a.shape_spheres.empty());
    EXPECT_LE(static_cast<long long>(a.shape_spheres.size()), kMaxSceneSpheres);
    EXPECT_EQ(instance_problem(a), "");
    // Every start clears every shape by the safety margin.
    for (const Shape& shape : a.shapes) {
      EXPECT_GE(signed_distance_to_shape(shape, a.main.start), a.safety_margin_m);
      for (const AuxUavSpec& aux : a.aux) EXPECT_GE(signed_distance_to_shape(shape, aux.start), a.safety_margin_m);
    }
  }
}

TEST(ScenarioShapes, UrbanStreetKeepsItsWidth) {
  const Scenario family = load_scenario("urban[width=12]");
  const Scenario s = draw_instance(family, 3);
  int buildings = 0;
  for (const Shape& b : s.shapes) {
    if (b.type != ShapeType::kBox) continue;  // the street's trees
    ++buildings;
    const double facade = std::abs(b.box.center.y() - 10.0) - b.box.half_extents_m.y();
    EXPECT_NEAR(facade, 6.0, 1e-9);
  }
  EXPECT_GE(buildings, 4);
}

}  // namespace
}  // namespace sightline

namespace sightline {
namespace {

// The example scene of shapes loads (extending s1_trees), each shape with its covering set.
TEST(ScenarioShapes, ExampleSceneLoads) {
  const Scenario s = load_scenario(std::string(SIGHTLINE_SOURCE_DIR) + "/examples/scenarios/shapes.json");
  EXPECT_EQ(s.name, "s1_shapes");
  ASSERT_EQ(s.shapes.size(), 4u);
  EXPECT_TRUE(s.obstacles.empty());
  std::vector<int> per_shape(s.shapes.size(), 0);
  for (const Obstacle& o : s.shape_spheres) ++per_shape[o.shape];
  for (int n : per_shape) EXPECT_GT(n, 0);
  EXPECT_EQ(s.shapes[3].velocity, Vec3(0.2, 0, 0));
}

}  // namespace
}  // namespace sightline
