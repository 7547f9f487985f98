// Robot motion, bodies and collision avoidance (docs/model.md), as scenarios
// built with the World test hooks.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "forage/sim_core/world.h"
#include "sim_test_util.h"

namespace forage::sim {
namespace {

using testing::Distance;
using testing::MakeWorld;
using testing::SmallConfig;

constexpr double kPi = 3.141592653589793;

double Wrap(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

// Two robots and no targets: an empty CPFA arena for motion scenarios.
TrialConfig EmptyArena(int robots, double seconds) {
  TrialConfig config = SmallConfig(Algorithm::kCpfa, robots, 0, seconds);
  return config;
}

// The smallest centre distance over all pairs.
double ClosestPair(const World& world) {
  double closest = INFINITY;
  for (int i = 0; i < world.robot_count(); ++i) {
    for (int j = i + 1; j < world.robot_count(); ++j) {
      closest = std::min(closest, Distance(world.Robot(i).position, world.Robot(j).position));
    }
  }
  return closest;
}

double FarthestFromCentre(const World& world) {
  double far = 0.0;
  for (int i = 0; i < world.robot_count(); ++i) {
    const Point p = world.Robot(i).position;
    far = std::max({far, std::fabs(p.x), std::fabs(p.y)});
  }
  return far;
}

TEST_CASE(
    "a robot sent to a point turns in place, drives straight there and starts an informed "
    "search",
    "[sim_core][motion]") {
  const TrialConfig config = EmptyArena(2, 60.0);
  const auto world = MakeWorld(config, Genome{}, 1);
  world->PlaceRobotForTest(1, Point{6.0, -6.0}, 0.0, RobotMode::kDeparting, Point{6.0, -6.0},
                           false);
  world->FreezeRobotForTest(1);
  // Facing -x, sent 2 m along +x: first a half turn in place (pi / 1.14 rad/s = 2.76 s).
  const Point start{-3.0, 2.0}, goal{-1.0, 2.0};
  world->PlaceRobotForTest(0, start, kPi, RobotMode::kDeparting, goal, false);
  const int turn_ticks = static_cast<int>((kPi - config.model.heading_tolerance) /
                                          config.model.turn_rate * config.model.ticks_per_second);
  for (int t = 0; t < turn_ticks - 1; ++t) {
    world->Step();
    REQUIRE(Distance(world->Robot(0).position, start) < 1e-12);
  }
  // Then it drives: 2 m at 0.16 m/s is 12.5 s.
  int arrived_at = -1;
  while (world->tick() < 20 * 16) {
    world->Step();
    if (world->Robot(0).mode == RobotMode::kSearching) {
      arrived_at = static_cast<int>(world->tick());
      break;
    }
    // Straight: it never strays from the line y = 2.
    REQUIRE(std::fabs(world->Robot(0).position.y - 2.0) < 0.01);
  }
  REQUIRE(arrived_at > 0);
  const double expected_ticks = turn_ticks + 2.0 / config.model.forward_speed * 16;
  CHECK(arrived_at == Approx(expected_ticks).margin(8));
  CHECK(Distance(world->Robot(0).position, goal) <= config.model.arrival_tolerance + 1e-9);
  CHECK(world->Robot(0).informed);
  CHECK(world->Metrics().robots[0].collision_seconds == 0.0);
}

// A run whose length is a whole number of ticks' travel (a search step of
// 0.08 m is 8 ticks at 0.01 m) must end on its destination with the heading it
// drove on: the next search step turns relative to that heading.
TEST_CASE("a straight run of a whole number of ticks keeps its heading up to the arrival",
          "[sim_core][motion]") {
  const double length = GENERATE(0.08, 0.16, 0.5);
  const TrialConfig config = EmptyArena(2, 60.0);
  const auto world = MakeWorld(config, Genome{}, 2);
  world->PlaceRobotForTest(1, Point{6.5, 6.5}, 0.0, RobotMode::kDeparting, Point{6.5, 6.5}, false);
  world->FreezeRobotForTest(1);
  int bad = 0;
  for (int k = 0; k < 36; ++k) {
    const double theta = Wrap(-kPi + (k + 0.37) * 2 * kPi / 36);
    const Point start{-1.0 + 0.013 * k, 0.7 - 0.029 * k};
    const Point goal{start.x + length * std::cos(theta), start.y + length * std::sin(theta)};
    world->PlaceRobotForTest(0, start, theta, RobotMode::kDeparting, goal, false);
    bool off = false;
    Point last_departing = start;
    for (int t = 0; t < 100 && world->Robot(0).mode == RobotMode::kDeparting; ++t) {
      world->Step();
      const RobotView r = world->Robot(0);
      if (r.mode != RobotMode::kDeparting) continue;
      last_departing = r.position;
      if (off) continue;
      if (std::fabs(Wrap(r.heading - theta)) > 1e-6) {
        off = true;
        ++bad;
        UNSCOPED_INFO("direction " << theta << ": heading " << r.heading << " at "
                                   << Distance(r.position, goal) << " m from the goal");
      }
    }
    REQUIRE(world->Robot(0).mode == RobotMode::kSearching);
    CHECK(Distance(last_departing, goal) < 1e-9);
  }
  INFO("run length " << length);
  CHECK(bad == 0);
}

TEST_CASE("two robots driving head-on never overlap and both accumulate collision time",
          "[sim_core][motion][collision]") {
  const TrialConfig config = EmptyArena(2, 40.0);
  const auto world = MakeWorld(config, Genome{}, 3);
  const Point a{-1.0, 2.0}, b{1.0, 2.0};
  world->PlaceRobotForTest(0, a, 0.0, RobotMode::kDeparting, b, false);
  world->PlaceRobotForTest(1, b, kPi, RobotMode::kDeparting, a, false);
  const double contact = 2 * config.model.robot_radius;
  double closest = INFINITY;
  bool avoided[2] = {false, false};
  int avoiding_ticks[2] = {0, 0};
  int arrived[2] = {-1, -1};
  while (world->tick() < world->total_ticks()) {
    world->Step();
    const double d = Distance(world->Robot(0).position, world->Robot(1).position);
    closest = std::min(closest, d);
    INFO("tick " << world->tick());
    REQUIRE(d >= contact - 1e-9);
    for (int i = 0; i < 2; ++i) {
      avoided[i] = avoided[i] || world->Robot(i).avoiding;
      avoiding_ticks[i] += world->Robot(i).avoiding ? 1 : 0;
      if (arrived[i] < 0 && world->Robot(i).mode == RobotMode::kSearching) {
        arrived[i] = static_cast<int>(world->tick());
      }
    }
  }
  const TrialMetrics m = world->Metrics();
  CHECK(closest < config.model.collision_distance);  // they did meet
  CHECK(avoided[0]);
  CHECK(avoided[1]);
  // Every tick of the manoeuvre is collision time: at least a 37.5 degree
  // turn (10 ticks) and the 0.08 m run (8 ticks).
  for (int i = 0; i < 2; ++i) {
    INFO("robot " << i << ": " << avoiding_ticks[i] << " ticks avoiding");
    CHECK(m.robots[static_cast<size_t>(i)].collision_seconds >= avoiding_ticks[i] / 16.0);
    CHECK(m.robots[static_cast<size_t>(i)].collision_seconds >= 18 / 16.0);
  }
  CHECK(m.collision_seconds == m.robots[0].collision_seconds + m.robots[1].collision_seconds);
  // ... and got past each other to their goals.
  CHECK(arrived[0] > 0);
  CHECK(arrived[1] > 0);
}

TEST_CASE("a robot in free space accumulates no collision time", "[sim_core][motion][collision]") {
  const TrialConfig config = EmptyArena(2, 60.0);
  const auto world = MakeWorld(config, Genome{}, 5);
  world->PlaceRobotForTest(1, Point{6.5, -6.5}, 0.0, RobotMode::kDeparting, Point{6.5, -6.5},
                           false);
  world->FreezeRobotForTest(1);
  const Point start{-4.0, 3.0};
  world->PlaceRobotForTest(0, start, 0.3, RobotMode::kDeparting, Point{-4.0, -1.0}, false);
  double travelled = 0.0;
  Point last = start;
  while (world->tick() < world->total_ticks()) {
    world->Step();
    travelled += Distance(world->Robot(0).position, last);
    last = world->Robot(0).position;
    REQUIRE_FALSE(world->Robot(0).avoiding);
  }
  const TrialMetrics m = world->Metrics();
  CHECK(travelled > 4.0);
  CHECK(m.robots[0].collision_seconds == 0.0);
  CHECK(m.robots[0].travel_seconds + m.robots[0].search_seconds == Approx(60.0));
}

TEST_CASE("a robot driving at a parked robot stops short of it and spends collision time",
          "[sim_core][motion][collision]") {
  const TrialConfig config = EmptyArena(2, 60.0);
  const auto world = MakeWorld(config, Genome{}, 6);
  const Point parked{2.0, 2.0};
  world->PlaceRobotForTest(1, parked, 0.0, RobotMode::kDeparting, parked, false);
  world->FreezeRobotForTest(1);
  // Aimed straight through the parked robot at a point beyond it.
  world->PlaceRobotForTest(0, Point{0.0, 2.0}, 0.0, RobotMode::kDeparting, Point{4.0, 2.0}, false);
  bool arrived = false;
  while (world->tick() < world->total_ticks()) {
    world->Step();
    REQUIRE(Distance(world->Robot(0).position, parked) >= 2 * config.model.robot_radius - 1e-9);
    arrived = arrived || world->Robot(0).mode == RobotMode::kSearching;
  }
  CHECK(world->Metrics().robots[0].collision_seconds > 0.0);
  CHECK(world->Metrics().robots[1].collision_seconds == 0.0);  // frozen: no time at all
  CHECK(arrived);                                              // it went round
}

TEST_CASE(
    "a robot turns away from a robot ahead: right when it is on the left, left when on the "
    "right",
    "[sim_core][motion][collision]") {
  const double side = GENERATE(1.0, -1.0);  // +1: the parked robot is on the left
  INFO("side " << side);
  const TrialConfig config = EmptyArena(2, 20.0);
  const auto world = MakeWorld(config, Genome{}, 8);
  const Point parked{2.0, 2.0 + side * 0.06};
  world->PlaceRobotForTest(1, parked, 0.0, RobotMode::kDeparting, parked, false);
  world->FreezeRobotForTest(1);
  world->PlaceRobotForTest(0, Point{1.0, 2.0}, 0.0, RobotMode::kDeparting, Point{4.0, 2.0}, false);
  while (!world->Robot(0).avoiding && world->tick() < world->total_ticks()) world->Step();
  REQUIRE(world->Robot(0).avoiding);
  CHECK(Distance(world->Robot(0).position, parked) < config.model.collision_distance);
  // Turn by 37.5 degrees + |bearing| (bearing = atan(0.06 / ~0.24), ~14 degrees).
  for (int t = 0; t < 12; ++t) world->Step();
  const double heading = world->Robot(0).heading;
  CHECK(heading * side < 0.0);
  CHECK(std::fabs(heading) > config.model.avoidance_turn_extra);
  CHECK(std::fabs(heading) < config.model.avoidance_turn_extra + 0.5);
}

TEST_CASE("a robot passing 0.2 m beside another does not avoid it",
          "[sim_core][motion][collision]") {
  const TrialConfig config = EmptyArena(2, 30.0);
  const auto world = MakeWorld(config, Genome{}, 9);
  const Point parked{2.0, 2.2};
  world->PlaceRobotForTest(1, parked, 0.0, RobotMode::kDeparting, parked, false);
  world->FreezeRobotForTest(1);
  world->PlaceRobotForTest(0, Point{1.0, 2.0}, 0.0, RobotMode::kDeparting, Point{3.0, 2.0}, false);
  double closest = INFINITY;
  while (world->Robot(0).mode == RobotMode::kDeparting && world->tick() < world->total_ticks()) {
    world->Step();
    closest = std::min(closest, Distance(world->Robot(0).position, parked));
    REQUIRE_FALSE(world->Robot(0).avoiding);
    REQUIRE(std::fabs(world->Robot(0).position.y - 2.0) < 1e-9);
  }
  CHECK(closest < config.model.collision_distance);  // inside the range, outside the sector
  CHECK(world->Robot(0).mode == RobotMode::kSearching);
  CHECK(world->Metrics().robots[0].collision_seconds == 0.0);
}

TEST_CASE("robots converging on one point never overlap", "[sim_core][motion][collision]") {
  const int n = 16;
  const TrialConfig config = EmptyArena(n, 60.0);
  const auto world = MakeWorld(config, Genome{}, 7);
  const Point centre{3.0, 3.0};
  for (int i = 0; i < n; ++i) {
    const double a = 2 * kPi * i / n;
    const Point p{centre.x + 1.5 * std::cos(a), centre.y + 1.5 * std::sin(a)};
    const Point opposite{centre.x - 1.5 * std::cos(a), centre.y - 1.5 * std::sin(a)};
    world->PlaceRobotForTest(i, p, a + kPi, RobotMode::kDeparting, opposite, false);
  }
  double closest = INFINITY;
  while (world->tick() < world->total_ticks()) {
    world->Step();
    const double d = ClosestPair(*world);
    closest = std::min(closest, d);
    INFO("tick " << world->tick());
    REQUIRE(d >= 2 * config.model.robot_radius - 1e-9);
  }
  CHECK(closest < 0.2);  // they really crowded
  const TrialMetrics m = world->Metrics();
  for (int i = 0; i < n; ++i) CHECK(m.robots[static_cast<size_t>(i)].collision_seconds > 0.0);
}

TEST_CASE("64 robots on the default start grid never overlap and never leave the arena",
          "[sim_core][motion][collision]") {
  const Algorithm algorithm = GENERATE(Algorithm::kCpfa, Algorithm::kMpfa);
  const TrialConfig config = SmallConfig(algorithm, 64, 256, 250.0);  // 4000 ticks
  Genome genome;
  genome.pss = 0.02;  // long departures, so the swarm reaches the walls
  const auto world = MakeWorld(config, genome, 11);
  const double contact = 2 * config.model.robot_radius;
  const double wall = config.model.arena_size / 2 - config.model.robot_radius;
  double closest = INFINITY, farthest = 0.0;
  REQUIRE(ClosestPair(*world) >= config.model.start_spacing - 1e-9);
  while (world->tick() < world->total_ticks()) {
    world->Step();
    const double d = ClosestPair(*world);
    const double f = FarthestFromCentre(*world);
    closest = std::min(closest, d);
    farthest = std::max(farthest, f);
    INFO("tick " << world->tick());
    REQUIRE(d >= contact - 1e-9);
    REQUIRE(f <= wall + 1e-9);
  }
  INFO("closest pair " << closest << ", farthest coordinate " << farthest);
  CHECK(world->Metrics().collision_seconds > 0.0);
  CHECK(farthest > 6.0);  // they did spread out toward the walls
}

TEST_CASE("robots pushed toward a wall stay inside the arena", "[sim_core][motion]") {
  const int n = 8;
  const TrialConfig config = EmptyArena(n, 40.0);
  const auto world = MakeWorld(config, Genome{}, 13);
  const double wall = config.model.arena_size / 2 - config.model.robot_radius;
  // A column of robots near the east wall, all sent to the same wall point.
  for (int i = 0; i < n; ++i) {
    world->PlaceRobotForTest(i, Point{6.0, -1.4 + 0.4 * i}, 0.0, RobotMode::kDeparting,
                             Point{20.0, 0.0}, false);
  }
  while (world->tick() < world->total_ticks()) {
    world->Step();
    for (int i = 0; i < n; ++i) {
      const Point p = world->Robot(i).position;
      REQUIRE(std::fabs(p.x) <= wall + 1e-9);
      REQUIRE(std::fabs(p.y) <= wall + 1e-9);
    }
    REQUIRE(ClosestPair(*world) >= 2 * config.model.robot_radius - 1e-9);
  }
  // Destinations are clamped into the forage range.
  const double range = config.model.arena_size / 2 - config.model.forage_margin;
  for (int i = 0; i < n; ++i) CHECK(world->Robot(i).destination.x <= range + 1e-12);
}

TEST_CASE("CPFA robots start on a 0.2 m grid centred on the nest", "[sim_core][motion][start]") {
  const TrialConfig config = SmallConfig(Algorithm::kCpfa, 16, 64, 60.0);
  const auto world = MakeWorld(config, Genome{}, 17);
  std::vector<int> column_hits(4, 0), row_hits(4, 0);
  for (int i = 0; i < 16; ++i) {
    const Point p = world->Robot(i).position;
    const double cx = (p.x + 0.3) / 0.2, cy = (p.y + 0.3) / 0.2;
    REQUIRE(std::fabs(cx - std::round(cx)) < 1e-9);
    REQUIRE(std::fabs(cy - std::round(cy)) < 1e-9);
    REQUIRE(std::lround(cx) >= 0);
    REQUIRE(std::lround(cx) < 4);
    REQUIRE(std::lround(cy) >= 0);
    REQUIRE(std::lround(cy) < 4);
    ++column_hits[static_cast<size_t>(std::lround(cx))];
    ++row_hits[static_cast<size_t>(std::lround(cy))];
    CHECK(world->Robot(i).mode == RobotMode::kDeparting);
    CHECK_FALSE(world->Robot(i).informed);
  }
  CHECK(column_hits == std::vector<int>{4, 4, 4, 4});
  CHECK(row_hits == std::vector<int>{4, 4, 4, 4});
}

TEST_CASE("MPFA robots get balanced home nests and start around them",
          "[sim_core][motion][start]") {
  const TrialConfig config = SmallConfig(Algorithm::kMpfa, 18, 64, 60.0);
  const auto world = MakeWorld(config, Genome{}, 19);
  const std::vector<Point> nests = world->Nests();
  REQUIRE(nests.size() == 4);
  std::vector<int> per_nest(4, 0);
  for (int i = 0; i < world->robot_count(); ++i) {
    const RobotView r = world->Robot(i);
    REQUIRE(r.home_nest >= 0);
    REQUIRE(r.home_nest < 4);
    ++per_nest[static_cast<size_t>(r.home_nest)];
    // A 3 x 3 grid of 0.2 m around the nest reaches 0.2 m in x and y.
    CHECK(std::fabs(r.position.x - nests[static_cast<size_t>(r.home_nest)].x) <= 0.2 + 1e-9);
    CHECK(std::fabs(r.position.y - nests[static_cast<size_t>(r.home_nest)].y) <= 0.2 + 1e-9);
  }
  std::sort(per_nest.begin(), per_nest.end());
  CHECK(per_nest == std::vector<int>{4, 4, 5, 5});
  // The assignment is random: another seed gives another assignment.
  const auto other = MakeWorld(config, Genome{}, 20);
  int moved = 0;
  for (int i = 0; i < world->robot_count(); ++i) {
    moved += world->Robot(i).home_nest != other->Robot(i).home_nest ? 1 : 0;
  }
  CHECK(moved > 0);
}

TEST_CASE("first trips are uninformed departures to a point on the forage-range border",
          "[sim_core][motion][start]") {
  const TrialConfig config = SmallConfig(Algorithm::kMpfa, 32, 64, 60.0);
  const auto world = MakeWorld(config, Genome{}, 23);
  const double range = config.model.arena_size / 2 - config.model.forage_margin;
  int sides = 0;
  for (int i = 0; i < world->robot_count(); ++i) {
    const Point d = world->Robot(i).destination;
    const bool on_x = std::fabs(std::fabs(d.x) - range) < 1e-12;
    const bool on_y = std::fabs(std::fabs(d.y) - range) < 1e-12;
    CHECK((on_x || on_y));
    CHECK(std::fabs(d.x) <= range + 1e-12);
    CHECK(std::fabs(d.y) <= range + 1e-12);
    if (on_x) sides |= d.x > 0 ? 1 : 2;
    if (on_y) sides |= d.y > 0 ? 4 : 8;
  }
  CHECK(sides == 0xF);  // all four sides are used
}

}  // namespace
}  // namespace forage::sim
