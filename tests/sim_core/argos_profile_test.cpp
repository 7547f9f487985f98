// The CPFA_ARGOS profile (docs/fidelity.md): its proximity-vector detector,
// its motion primitives with their extra and dead ticks, its start, and its
// determinism, as white-box checks and World scenarios.
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "body_motion.h"
#include "forage/sim_core/world.h"
#include "proximity_sensor.h"
#include "sim_test_util.h"
#include "world_state.h"

namespace forage::sim {
namespace {

using testing::MakeWorld;
using testing::SameBits;
using testing::SmallConfig;

constexpr double kPi = 3.141592653589793;

TrialConfig ArgosArena(int robots, int targets, double seconds) {
  TrialConfig config = SmallConfig(Algorithm::kCpfa, robots, targets, seconds);
  config.model.profile = ModelProfile::kCpfaArgos;
  return config;
}

// A bare state with two robots for the detector: robot 0 at the origin facing
// +x, robot 1 at `distance` m in direction `bearing` (rad, + = left).
struct TwoRobots {
  TwoRobots(double distance, double bearing) : s(1) {
    s.m.profile = ModelProfile::kCpfaArgos;
    s.n = 2;
    s.x = {0.0, distance * std::cos(bearing)};
    s.y = {0.0, distance * std::sin(bearing)};
    s.hx = {1.0, 1.0};
    s.hy = {0.0, 0.0};
    s.grid.Init(2, 7.5, RobotGridCell(s.m));
    s.grid.Update(0, s.x[0], s.y[0]);
    s.grid.Update(1, s.x[1], s.y[1]);
    InitProximityRays(s);
  }
  WorldState s;
};

// A bare state with `n` robots in a row along +x, each just clear of the
// next (gap 1e-4 m), for pushes.
struct RobotsInARow {
  RobotsInARow(int n, int contact_depth) : s(1) {
    s.m.profile = ModelProfile::kCpfaArgos;
    s.m.contact_depth = contact_depth;
    s.n = n;
    const double spacing = 2 * s.m.robot_radius + 1e-4;
    for (int k = 0; k < n; ++k) {
      s.x.push_back(k * spacing);
      s.y.push_back(0.0);
    }
    s.body_limit = 7.0;
    s.contact_d2 = 4 * s.m.robot_radius * s.m.robot_radius;
    s.grid.Init(n, 7.5, RobotGridCell(s.m));
    for (int k = 0; k < n; ++k) s.grid.Update(k, s.x[static_cast<size_t>(k)], 0.0);
  }
  WorldState s;
};

TEST_CASE("a push moves a chain of at most contact_depth bodies", "[argos]") {
  // Robot 0 drives 1 cm into robot 1, which robot 2 blocks.
  const double start0 = 0.0;
  {
    RobotsInARow one_deep(3, 1);  // 1 cannot be pushed: nothing moves
    MoveBody(one_deep.s, 0, 0.01, 0.0);
    CHECK(one_deep.s.x[0] == start0);
    CHECK(one_deep.s.x[1] == RobotsInARow(3, 1).s.x[1]);
    CHECK(one_deep.s.x[2] == RobotsInARow(3, 1).s.x[2]);
  }
  {
    RobotsInARow two_deep(3, 2);  // 1 pushes 2: all three move 1 cm
    const std::vector<double> before = two_deep.s.x;
    MoveBody(two_deep.s, 0, 0.01, 0.0);
    for (size_t k = 0; k < 3; ++k) CHECK(two_deep.s.x[k] == Approx(before[k] + 0.01));
    for (size_t k = 0; k + 1 < 3; ++k) {
      CHECK(two_deep.s.x[k + 1] - two_deep.s.x[k] >= 2 * two_deep.s.m.robot_radius);
    }
  }
  {
    RobotsInARow too_long(4, 2);  // robot 3 blocks 2 beyond the depth: nothing moves
    const std::vector<double> before = too_long.s.x;
    MoveBody(too_long.s, 0, 0.01, 0.0);
    CHECK(too_long.s.x == before);
  }
  {
    // Robot 1 is blocked twice: by 2 ahead and by 3 ahead-left, each free to
    // be pushed. Whichever is pushed first, the other still blocks 1, so that
    // push is taken back and nobody moves.
    RobotsInARow twice(4, 2);
    WorldState& s = twice.s;
    const double gap = 2 * s.m.robot_radius + 1e-4;
    s.x[3] = s.x[1] + gap * std::cos(kPi / 3);
    s.y[3] = gap * std::sin(kPi / 3);
    s.grid.Update(3, s.x[3], s.y[3]);
    const std::vector<double> x = s.x, y = s.y;
    MoveBody(s, 0, 0.01, 0.0);
    CHECK(s.x == x);
    CHECK(s.y == y);
  }
}

TEST_CASE("a proximity ray reads about 0.1 at its full range and 1 at contact", "[argos]") {
  CHECK(ProximityReading(0.1) == Approx(0.1).epsilon(0.01));
  CHECK(ProximityReading(0.0) == 1.0);
  CHECK(ProximityReading(0.05) > ProximityReading(0.08));
}

TEST_CASE("the proximity vector points at a robot ahead, beside, or sees nothing beyond range",
          "[argos]") {
  const LocalVector ahead = ProximityVector(TwoRobots(0.22, 0.0).s, 0);
  CHECK(ahead.x > 0);
  CHECK(ahead.y == Approx(0.0).margin(1e-12));  // the rays are symmetric about the heading
  const LocalVector left = ProximityVector(TwoRobots(0.22, kPi / 2).s, 0);
  CHECK(std::atan2(left.y, left.x) == Approx(kPi / 2).margin(1e-9));
  const LocalVector behind_right = ProximityVector(TwoRobots(0.2, -2.5).s, 0);
  CHECK(std::atan2(behind_right.y, behind_right.x) == Approx(-2.5).margin(0.15));
  // The rays start on the body and reach 0.1 m: another body is seen out to
  // a centre distance of 2 x 0.085 + 0.1 = 0.27 m.
  const LocalVector far = ProximityVector(TwoRobots(0.275, 0.0).s, 0);
  CHECK(far.x == 0.0);
  CHECK(far.y == 0.0);
  // Closer reads stronger.
  CHECK(ProximityVector(TwoRobots(0.18, 0.0).s, 0).x > ahead.x);
}

TEST_CASE("a forward primitive of d m drives ceil(100 d) + 1 ticks after two stopped ones",
          "[argos]") {
  TrialConfig config = ArgosArena(1, 0, 60);
  Genome genome;
  genome.prn = 0.0;
  auto world = MakeWorld(config, genome, 3);
  // Facing +x with its destination 1 m ahead: no turn is needed.
  world->PlaceRobotForTest(0, {0.0, 0.0}, 0.0, RobotMode::kDeparting, {1.0, 0.0}, false);
  // Tick 0 queues the drive, tick 1 starts it; its 100 commanded ticks and the
  // extra one in which the command persists move the robot from tick 2 on.
  for (int t = 0; t < 3; ++t) world->Step();
  CHECK(world->Robot(0).position.x == 0.0);
  for (int t = 0; t < 101; ++t) world->Step();
  CHECK(world->Robot(0).position.x == Approx(1.01).margin(1e-9));
  world->Step();
  CHECK(world->Robot(0).position.x == Approx(1.01).margin(1e-9));
}

TEST_CASE("a turn primitive under-rotates by the controller's guess and is corrected", "[argos]") {
  TrialConfig config = ArgosArena(1, 0, 60);
  Genome genome;
  genome.prn = 0.0;
  auto world = MakeWorld(config, genome, 3);
  // The destination is 90 degrees to the left: the first turn is
  // ceil(16 x 0.105 x 90 / 8) = 19 commanded ticks + 1, at 2 x 0.08 / 0.14
  // rad/s x turn_efficiency.
  world->PlaceRobotForTest(0, {0.0, 0.0}, 0.0, RobotMode::kDeparting, {0.0, 2.0}, false);
  const double per_tick = config.model.turn_efficiency * 2 * 0.08 / 0.14 / 16;
  for (int t = 0; t < 2 + 20 + 1; ++t) world->Step();
  CHECK(world->Robot(0).heading == Approx(20 * per_tick).margin(1e-9));
  CHECK(20 * per_tick < kPi / 2 - config.model.heading_tolerance);  // short of the tolerance
  for (int t = 0; t < 40; ++t) world->Step();
  CHECK(std::fabs(world->Robot(0).heading - kPi / 2) <= config.model.heading_tolerance);
}

TEST_CASE("CPFA_ARGOS robots start facing +x and head for the nest centre first", "[argos]") {
  auto world = MakeWorld(ArgosArena(4, 64, 60), Genome{}, 5);
  for (int i = 0; i < 4; ++i) {
    CHECK(world->Robot(i).heading == 0.0);
    CHECK(world->Robot(i).destination.x == 0.0);
    CHECK(world->Robot(i).destination.y == 0.0);
  }
}

TEST_CASE("CPFA_ARGOS trials forage, keep bodies apart and repeat bit for bit", "[argos]") {
  TrialConfig config = ArgosArena(16, 256, 300);
  config.distribution = TargetDistribution::kClustered;
  auto a = MakeWorld(config, Genome{}, 11);
  auto b = MakeWorld(config, Genome{}, 11);
  double closest = INFINITY;
  for (int64_t t = 0; t < a->total_ticks(); ++t) {
    a->Step();
    b->Step();
    for (int i = 0; i < 16; ++i) {
      for (int j = i + 1; j < 16; ++j) {
        closest = std::min(closest, testing::Distance(a->Robot(i).position, a->Robot(j).position));
      }
    }
  }
  CHECK(closest >= 2 * config.model.robot_radius - 1e-9);
  const TrialMetrics ma = a->Metrics(), mb = b->Metrics();
  CHECK(ma.deliveries > 0);
  CHECK(ma.deliveries == mb.deliveries);
  CHECK(SameBits(ma.collision_seconds, mb.collision_seconds));
  for (int i = 0; i < 16; ++i) {
    CHECK(SameBits(a->Robot(i).position.x, b->Robot(i).position.x));
    CHECK(SameBits(a->Robot(i).position.y, b->Robot(i).position.y));
  }
}

// CPFA-ARGoS stamps a waypoint with clock / ticks per second in integer
// arithmetic and decays weights only on every eighth tick, before its
// controllers run: a waypoint laid on clock c reads 1 until the refresh at
// clock R > c, then exp(-rpd (R / 16 - floor(c / 16))), changing only at
// later refreshes. Without stamps the decay runs from c / 16 itself.
TEST_CASE("CPFA_ARGOS stamps waypoints in whole seconds and decays them every half second",
          "[argos][pheromones]") {
  const double stamp_seconds = GENERATE(1.0, 0.0);
  TrialConfig config = ArgosArena(16, 256, 900);
  config.distribution = TargetDistribution::kClustered;
  config.model.pheromone_stamp = stamp_seconds;
  config.model.pheromone_refresh = 0.5;
  Genome genome;
  genome.rlp = 0.0;    // lay on every delivery
  genome.rpd = 0.004;  // and keep every waypoint for the whole trial
  auto world = MakeWorld(config, genome, 7);
  std::vector<int64_t> laid_at;  // clock of each waypoint, in list order
  // Lays off a whole second tell a stamp from the clock; lays on a whole
  // second or on a refresh tick tell a 1-based clock from a 0-based one and a
  // refresh before the controllers from one after them.
  int decayed_checks = 0, off_second_lays = 0, whole_second_lays = 0, refresh_tick_lays = 0;
  for (int64_t t = 0; t < world->total_ticks(); ++t) {
    world->Step();
    const int64_t clock = t + 1;
    const std::vector<WaypointView> waypoints = world->Waypoints();
    REQUIRE(waypoints.size() >= laid_at.size());
    while (laid_at.size() < waypoints.size()) {
      laid_at.push_back(clock);
      if (clock % 16 != 0) ++off_second_lays;
      if (clock % 16 == 0) ++whole_second_lays;
      if (clock % 8 == 0) ++refresh_tick_lays;
    }
    const int64_t refreshed = clock / 8 * 8;
    for (size_t k = 0; k < waypoints.size(); ++k) {
      if (laid_at[k] >= refreshed) {
        REQUIRE(waypoints[k].strength == 1.0);
      } else {
        const double stamp = stamp_seconds > 0 ? static_cast<double>(laid_at[k] / 16)
                                               : static_cast<double>(laid_at[k]) / 16;
        const double want = std::exp(-genome.rpd * (refreshed / 16.0 - stamp));
        REQUIRE(waypoints[k].strength == Approx(want).epsilon(1e-12));
        ++decayed_checks;
      }
    }
  }
  INFO(laid_at.size() << " waypoints, " << off_second_lays << " laid off a whole second, "
                      << whole_second_lays << " on one, " << refresh_tick_lays
                      << " on a refresh tick; stamp " << stamp_seconds << " s");
  CHECK(laid_at.size() >= 10);
  CHECK(off_second_lays >= 5);
  CHECK(whole_second_lays >= 1);
  CHECK(refresh_tick_lays >= 1);
  CHECK(decayed_checks > 1000);
}

TEST_CASE("pheromone stamps and refreshes count whole ticks, rounded down", "[argos][pheromones]") {
  struct Case {
    int tps;
    double stamp, refresh;
    int64_t stamp_ticks, refresh_ticks;
  };
  // CPFA-ARGoS refreshes every tps / 2 ticks (integer division): 7 at 15.
  for (const Case& c :
       {Case{16, 1.0, 0.5, 16, 8}, Case{15, 1.0, 0.5, 15, 7}, Case{17, 1.0, 0.5, 17, 8},
        Case{100, 0.29, 0.01, 29, 1}, Case{16, 0.0, 0.0, 0, 0}}) {
    ModelConstants m;
    m.ticks_per_second = c.tps;
    m.pheromone_stamp = c.stamp;
    m.pheromone_refresh = c.refresh;
    ArgosRobots a;
    a.Init(1, m, 1.0 / c.tps);
    INFO(c.tps << " ticks/s, stamp " << c.stamp << " s, refresh " << c.refresh << " s");
    CHECK(a.pheromone_stamp_ticks == c.stamp_ticks);
    CHECK(a.pheromone_refresh_ticks == c.refresh_ticks);
  }
}

TEST_CASE("the CPFA_ARGOS constants are validated", "[argos][config]") {
  TrialConfig config = ArgosArena(4, 16, 60);
  config.model.contact_slide = 1.5;
  config.model.proximity_rays = 0;
  config.model.turn_efficiency = 0.0;
  config.model.contact_depth = 0;
  config.model.pheromone_stamp = -1.0;
  config.model.pheromone_refresh = 0.01;  // under one tick
  const std::vector<ConfigProblem> problems = Validate(config);
  auto has = [&](const std::string& field) {
    return std::any_of(problems.begin(), problems.end(),
                       [&](const ConfigProblem& p) { return p.field == field; });
  };
  CHECK(has("model.contact_slide"));
  CHECK(has("model.proximity_rays"));
  CHECK(has("model.turn_efficiency"));
  CHECK(has("model.contact_depth"));
  CHECK(has("model.pheromone_stamp"));
  CHECK(has("model.pheromone_refresh"));
  // SPEC ignores them.
  config.model.profile = ModelProfile::kSpec;
  CHECK(Validate(config).empty());
}

}  // namespace
}  // namespace forage::sim
