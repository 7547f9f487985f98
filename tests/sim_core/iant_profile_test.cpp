// The IANT_ARGOS_* profiles (docs/fidelity.md) and the layout and walls they
// bring: iAnt-ARGoS's power law, the start boxes, walls the rays see, and
// whole trials that forage, keep bodies apart and repeat bit for bit.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <map>

#include "forage/sim_core/target_layout.h"
#include "forage/sim_core/world.h"
#include "proximity_sensor.h"
#include "sim_test_util.h"
#include "world_state.h"

namespace forage::sim {
namespace {

using testing::Distance;
using testing::IantConfig;
using testing::MakeWorld;
using testing::SameBits;
using testing::SmallConfig;

TEST_CASE("POWER_LAW_COPIES places N/256 copies of 1 x 8x8, 4 x 4x4, 16 x 2x2 and 64 singles",
          "[iant][layout]") {
  TrialConfig config = SmallConfig(Algorithm::kCpfa, 4, 1024, 60);
  config.distribution = TargetDistribution::kPowerLawCopies;
  config.model.target_radius = 0.02;
  REQUIRE(Validate(config).empty());
  Rng rng(9);
  TargetLayout layout;
  std::string error;
  REQUIRE(MakeTargetLayout(config, rng, &layout, &error));
  CHECK(layout.targets.size() == 1024);
  // Every target keeps 2 radii from every other.
  for (size_t a = 0; a < layout.targets.size(); ++a) {
    for (size_t b = a + 1; b < layout.targets.size(); ++b) {
      CHECK(Distance(layout.targets[a], layout.targets[b]) >= 2 * 0.02 - 1e-12);
    }
  }
  config.targets = 1000;
  const std::vector<ConfigProblem> problems = Validate(config);
  REQUIRE(problems.size() == 1);
  CHECK(problems[0].field == "targets");
}

TEST_CASE("a wall the rays reach shows in the proximity vector only with walls on", "[iant]") {
  // One robot facing the +x wall from 0.05 m beyond its body.
  WorldState s(1);
  s.m.profile = ModelProfile::kIantArgosMpfa;
  s.m.walls = true;
  s.n = 1;
  s.wall_face = s.m.arena_size / 2 - s.m.wall_inset;
  s.x = {s.wall_face - s.m.robot_radius - 0.05};
  s.y = {0.0};
  s.hx = {1.0};
  s.hy = {0.0};
  s.grid.Init(1, s.m.arena_size / 2, RobotGridCell(s.m));
  s.grid.Update(0, s.x[0], s.y[0]);
  InitProximityRays(s);
  const LocalVector seen = ProximityVector(s, 0);
  CHECK(seen.x > 0);
  CHECK(seen.y == Approx(0.0).margin(1e-12));
  s.m.walls = false;
  CHECK(ProximityVector(s, 0).x == 0.0);
  // Far from every wall, nothing is seen.
  s.m.walls = true;
  s.x = {0.0};
  s.grid.Update(0, 0.0, 0.0);
  CHECK(ProximityVector(s, 0).x == 0.0);
}

TEST_CASE("IANT_ARGOS robots start in their nests' boxes without overlap", "[iant]") {
  for (const ModelProfile p : {ModelProfile::kIantArgosMpfa, ModelProfile::kIantArgosCpfa}) {
    const Algorithm a = p == ModelProfile::kIantArgosMpfa ? Algorithm::kMpfa : Algorithm::kCpfa;
    TrialConfig config = IantConfig(p, a, 24, 60);
    auto world = MakeWorld(config, Genome{}, 4);
    const std::vector<Point> nests = world->Nests();
    std::map<int, int> per_nest;
    for (int i = 0; i < 24; ++i) {
      const RobotView r = world->Robot(i);
      const Point c = nests[static_cast<size_t>(r.home_nest)];
      CHECK(std::fabs(r.position.x - c.x) <= config.model.start_box_width / 2);
      CHECK(std::fabs(r.position.y - c.y) <= config.model.start_box_height / 2);
      ++per_nest[r.home_nest];
      for (int j = 0; j < i; ++j) {
        CHECK(Distance(r.position, world->Robot(j).position) >= 2 * config.model.robot_radius);
      }
    }
    for (const auto& [nest, count] : per_nest) CHECK(count == 24 / static_cast<int>(nests.size()));
  }
}

TEST_CASE("IANT_ARGOS trials forage, keep bodies apart and repeat bit for bit", "[iant]") {
  for (const ModelProfile p : {ModelProfile::kIantArgosMpfa, ModelProfile::kIantArgosCpfa}) {
    const Algorithm a = p == ModelProfile::kIantArgosMpfa ? Algorithm::kMpfa : Algorithm::kCpfa;
    const TrialConfig config = IantConfig(p, a, 16, 300);
    Genome genome;
    genome.prn = 0.0;
    auto x = MakeWorld(config, genome, 21);
    auto y = MakeWorld(config, genome, 21);
    double closest = INFINITY, farthest = 0.0;
    for (int64_t t = 0; t < x->total_ticks(); ++t) {
      x->Step();
      y->Step();
      for (int i = 0; i < 16; ++i) {
        const Point pi = x->Robot(i).position;
        farthest = std::max({farthest, std::fabs(pi.x), std::fabs(pi.y)});
        for (int j = i + 1; j < 16; ++j)
          closest = std::min(closest, Distance(pi, x->Robot(j).position));
      }
    }
    CHECK(closest >= 2 * config.model.robot_radius - 1e-9);
    // Inside the walls.
    CHECK(farthest <=
          config.model.arena_size / 2 - config.model.wall_inset - config.model.robot_radius);
    const TrialMetrics mx = x->Metrics(), my = y->Metrics();
    CHECK(mx.pickups > 0);
    CHECK(mx.pickups == my.pickups);
    CHECK(SameBits(mx.collision_seconds, my.collision_seconds));
    for (int i = 0; i < 16; ++i) CHECK(SameBits(x->Robot(i).position.x, y->Robot(i).position.x));
  }
}

TEST_CASE("IANT_ARGOS collision time leaves out the arena's edge as each code measures it",
          "[iant]") {
  // In the 15-m arena the MPFA code counts only within 7 - 0.3 m of the
  // centre (its half-size cast to an integer), the CPFA code within 7.5 - 0.25.
  struct Case {
    ModelProfile profile;
    Algorithm algorithm;
    double x;
    bool counted;
  };
  const Case cases[] = {
      {ModelProfile::kIantArgosMpfa, Algorithm::kMpfa, 6.5, true},
      {ModelProfile::kIantArgosMpfa, Algorithm::kMpfa, -6.9, false},
      {ModelProfile::kIantArgosMpfa, Algorithm::kMpfa, 7.1, false},
      {ModelProfile::kIantArgosCpfa, Algorithm::kCpfa, 6.9, true},
      {ModelProfile::kIantArgosCpfa, Algorithm::kCpfa, -7.1, true},
      {ModelProfile::kIantArgosCpfa, Algorithm::kCpfa, 7.2, true},
      {ModelProfile::kIantArgosCpfa, Algorithm::kCpfa, -7.3, false},
  };
  for (const Case& c : cases) {
    TrialConfig config = IantConfig(c.profile, c.algorithm, 2, 10);
    config.targets = 0;
    REQUIRE(config.model.arena_size == 15.0);
    const auto world = MakeWorld(config, Genome{}, 5);
    world->Step();  // the first tick only picks the edge walks
    // Robot 1 stands beside robot 0, well within the rays' reach and far
    // outside the clear sector: a collision on every tick.
    world->PlaceRobotForTest(0, {c.x, 0.0}, 0.0, RobotMode::kDeparting, {c.x, 2.0}, false);
    world->PlaceRobotForTest(1, {c.x, 0.2}, 0.0, RobotMode::kDeparting, {c.x, 2.0}, false);
    world->FreezeRobotForTest(1);
    world->Step();
    INFO("profile " << static_cast<int>(c.profile) << ", x " << c.x);
    CHECK((world->Metrics().robots[0].collision_seconds > 0) == c.counted);
  }
}

TEST_CASE("IANT_ARGOS_CPFA scans every tick when scans are every tick", "[iant]") {
  TrialConfig config = IantConfig(ModelProfile::kIantArgosCpfa, Algorithm::kCpfa, 8, 300);
  config.model.scan_interval = 1.0 / 16;
  auto world = MakeWorld(config, Genome{}, 3);
  world->RunToEnd();
  CHECK(world->Metrics().pickups > 0);
}

TEST_CASE("the IANT_ARGOS constants are validated, naming each field", "[iant][config]") {
  auto fields = [](const TrialConfig& config) {
    std::vector<std::string> out;
    for (const ConfigProblem& p : Validate(config)) out.push_back(p.field);
    return out;
  };
  auto has = [&](const TrialConfig& config, const std::string& field) {
    const std::vector<std::string> f = fields(config);
    return std::find(f.begin(), f.end(), field) != f.end();
  };
  TrialConfig base = IantConfig(ModelProfile::kIantArgosMpfa, Algorithm::kMpfa, 16, 60);
  REQUIRE(Validate(base).empty());
  TrialConfig c = base;
  c.model.straight_run_max = INFINITY;
  CHECK(has(c, "model.straight_run_max"));
  c = base;
  c.model.pickup_pause = 1e300;
  CHECK(has(c, "model.pickup_pause"));
  c = base;
  c.model.pheromone_clock = 0.0;
  CHECK(has(c, "model.pheromone_clock"));
  c = base;
  c.model.avoid_outer_wheel = c.model.avoid_inner_wheel = 0.0;
  CHECK(has(c, "model.avoid_outer_wheel"));
  c = base;
  c.model.avoid_outer_wheel = 5.0;  // more than a body radius per tick
  CHECK(has(c, "model.avoid_outer_wheel"));
  c = base;
  c.model.heading_tolerance = 0.01;  // under half a turn tick: turns never end
  CHECK(has(c, "model.heading_tolerance"));
  c = base;
  c.model.start_box_width = INFINITY;
  CHECK(has(c, "model.start_box_width"));
  c = base;
  c.robots = 400;  // 100 per nest in a 1 x 2 m box
  CHECK(has(c, "robots"));
  c = base;
  c.model.wall_inset = 8.0;
  CHECK(has(c, "model.wall_inset"));
  c = base;
  c.model.profile = ModelProfile::kSpec;
  c.model.informed_search_rule = InformedSearchRule::kDeterministicDecay;
  CHECK(has(c, "model.informed_search_rule"));  // only the IANT_ARGOS controllers have it
  c.model.profile = ModelProfile::kCpfaArgos;
  CHECK(has(c, "model.informed_search_rule"));
}

}  // namespace
}  // namespace forage::sim
