// Foraging scenarios: pickups, deliveries, the nest decision and pheromone
// waypoints (docs/model.md: The controller, Pheromones, Metrics of a trial), on
// whole worlds.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <tuple>
#include <vector>

#include "forage/sim_core/world.h"
#include "sim_test_util.h"

namespace forage::sim {
namespace {

using testing::Distance;
using testing::MakeWorld;
using testing::SmallConfig;

int ClosestNest(const std::vector<Point>& nests, Point p) {
  int best = 0;
  for (size_t k = 1; k < nests.size(); ++k) {
    if (Distance(nests[k], p) < Distance(nests[static_cast<size_t>(best)], p)) {
      best = static_cast<int>(k);
    }
  }
  return best;
}

// Parks every robot but `keep` in a row along the south wall and freezes it.
void IsolateRobot(World& world, int keep) {
  int slot = 0;
  for (int i = 0; i < world.robot_count(); ++i) {
    if (i == keep) continue;
    const Point p{-7.0 + 0.4 * slot++, -7.2};
    world.PlaceRobotForTest(i, p, 0.0, RobotMode::kDeparting, p, false);
    world.FreezeRobotForTest(i);
  }
}

// The target closest to `nest` that has no other target within `clear` m and
// lies at least `min_distance` from the nest centre.
int IsolatedTargetNear(const std::vector<Point>& targets, Point nest, double min_distance,
                       double clear) {
  int best = -1;
  for (size_t t = 0; t < targets.size(); ++t) {
    const double d = Distance(targets[t], nest);
    if (d < min_distance) continue;
    bool isolated = true;
    for (size_t u = 0; u < targets.size() && isolated; ++u) {
      if (u != t && Distance(targets[t], targets[u]) < clear) isolated = false;
    }
    if (!isolated) continue;
    if (best < 0 || d < Distance(targets[static_cast<size_t>(best)], nest)) {
      best = static_cast<int>(t);
    }
  }
  return best;
}

// Steps until robot `i` has delivered once (or `limit_seconds` pass).
bool StepUntilDelivered(World& world, int i, double limit_seconds) {
  const int64_t limit = world.tick() + static_cast<int64_t>(limit_seconds * 16);
  while (world.tick() < limit && world.tick() < world.total_ticks()) {
    world.Step();
    if (world.Metrics().robots[static_cast<size_t>(i)].deliveries > 0) return true;
  }
  return false;
}

TEST_CASE("an MPFA robot that picks up a target near nest k delivers it to nest k, not its home",
          "[sim_core][foraging][mpfa]") {
  TrialConfig config = SmallConfig(Algorithm::kMpfa, 8, 64, 300.0);
  config.distribution = TargetDistribution::kRandom;
  const auto world = MakeWorld(config, Genome{}, 31);
  const std::vector<Point> nests = world->Nests();
  const int k = GENERATE(0, 1, 2, 3);
  INFO("nest " << k);
  // A robot whose home is another nest.
  int robot = -1;
  for (int i = 0; i < world->robot_count() && robot < 0; ++i) {
    if (world->Robot(i).home_nest != k) robot = i;
  }
  REQUIRE(robot >= 0);
  IsolateRobot(*world, robot);
  const std::vector<Point> targets = world->TargetsLeft();
  const int t = IsolatedTargetNear(targets, nests[static_cast<size_t>(k)], 0.8, 0.3);
  REQUIRE(t >= 0);
  const Point target = targets[static_cast<size_t>(t)];
  REQUIRE(ClosestNest(nests, target) == k);
  const Point start{target.x + 0.05, target.y};
  world->PlaceRobotForTest(robot, start, 0.0, RobotMode::kSearching, start, false);

  world->Step();  // tick 0 is a scan tick: the target is within 0.13 m
  RobotView r = world->Robot(robot);
  CHECK(r.carrying);
  CHECK(r.mode == RobotMode::kReturning);
  CHECK(r.return_nest == k);
  CHECK(world->TargetsLeft().size() == targets.size() - 1);
  CHECK(world->Metrics().pickups == 1);

  REQUIRE(StepUntilDelivered(*world, robot, 120.0));
  const TrialMetrics m = world->Metrics();
  CHECK(m.deliveries == 1);
  for (int n = 0; n < 4; ++n) {
    CHECK(m.deliveries_per_nest[static_cast<size_t>(n)] == (n == k ? 1 : 0));
  }
  r = world->Robot(robot);
  CHECK_FALSE(r.carrying);
  CHECK(Distance(r.position, nests[static_cast<size_t>(k)]) <= world->nest_radius() + 0.02);
}

TEST_CASE("a CPFA robot brings a target to the central nest", "[sim_core][foraging][cpfa]") {
  TrialConfig config = SmallConfig(Algorithm::kCpfa, 4, 64, 300.0);
  config.distribution = TargetDistribution::kRandom;
  const auto world = MakeWorld(config, Genome{}, 37);
  IsolateRobot(*world, 0);
  const std::vector<Point> targets = world->TargetsLeft();
  const int t = IsolatedTargetNear(targets, Point{0.0, 0.0}, 2.0, 0.3);
  REQUIRE(t >= 0);
  const Point target = targets[static_cast<size_t>(t)];
  world->PlaceRobotForTest(0, target, 1.0, RobotMode::kSearching, target, false);
  REQUIRE(StepUntilDelivered(*world, 0, 120.0));
  const TrialMetrics m = world->Metrics();
  CHECK(m.deliveries_per_nest == std::vector<int32_t>{1});
  CHECK(m.deliveries_per_minute.size() == 5);
  CHECK(std::accumulate(m.deliveries_per_minute.begin(), m.deliveries_per_minute.end(), 0) == 1);
  CHECK(Distance(world->Robot(0).position, Point{0.0, 0.0}) <= 0.5 + 0.02);
}

TEST_CASE("a searching robot picks up a target within 0.13 m at a scan and not one farther away",
          "[sim_core][foraging]") {
  TrialConfig config = SmallConfig(Algorithm::kCpfa, 2, 16, 60.0);
  config.distribution = TargetDistribution::kRandom;
  const double offset = GENERATE(0.12, 0.14);
  const auto world = MakeWorld(config, Genome{}, 41);
  IsolateRobot(*world, 0);
  const std::vector<Point> targets = world->TargetsLeft();
  const int t = IsolatedTargetNear(targets, Point{0.0, 0.0}, 1.0, 0.5);
  REQUIRE(t >= 0);
  const Point target = targets[static_cast<size_t>(t)];
  const Point start{target.x, target.y + offset};
  world->PlaceRobotForTest(0, start, 0.0, RobotMode::kSearching, start, false);
  world->Step();
  INFO("offset " << offset);
  CHECK(world->Robot(0).carrying == (offset < config.model.detection_radius));
  CHECK(world->Metrics().pickups == (offset < config.model.detection_radius ? 1 : 0));
}

// Two cluster neighbours in reach: the nearer one is picked up, or with
// model.pickup_first_placed the one placed first (the lower index).
TEST_CASE("a scan picks up the nearest target in reach, or the first placed when asked",
          "[sim_core][foraging]") {
  const bool first_placed = GENERATE(false, true);
  TrialConfig config = SmallConfig(Algorithm::kCpfa, 2, 64, 60.0);
  config.distribution = TargetDistribution::kClustered;
  config.model.pickup_first_placed = first_placed;
  const auto world = MakeWorld(config, Genome{}, 43);
  IsolateRobot(*world, 0);
  const std::vector<Point> targets = world->TargetsLeft();  // in placement order
  const double spacing = config.model.cluster_spacing_factor * config.model.target_radius;
  size_t k = 0;
  while (k + 1 < targets.size() && !(targets[k + 1].y == targets[k].y &&
                                     std::fabs(targets[k + 1].x - targets[k].x - spacing) < 1e-9)) {
    ++k;
  }
  REQUIRE(k + 1 < targets.size());
  // 0.09 m from target k, 0.06 m from k + 1, and beyond 0.13 m of every other.
  const Point start{targets[k].x + 0.09, targets[k].y};
  world->PlaceRobotForTest(0, start, 0.0, RobotMode::kSearching, start, false);
  world->Step();
  REQUIRE(world->Robot(0).carrying);
  const std::vector<Point> left = world->TargetsLeft();
  const auto still_there = [&](Point p) {
    return std::any_of(left.begin(), left.end(), [&](Point q) { return q.x == p.x && q.y == p.y; });
  };
  INFO("first_placed " << first_placed);
  CHECK(still_there(targets[k]) == !first_placed);
  CHECK(still_there(targets[k + 1]) == first_placed);
}

TEST_CASE("a carrying robot that enters the nest counts one delivery in the current minute",
          "[sim_core][foraging]") {
  const TrialConfig config = SmallConfig(Algorithm::kCpfa, 2, 0, 180.0);
  const auto world = MakeWorld(config, Genome{}, 43);
  IsolateRobot(*world, 0);
  // Let a minute pass first.
  while (world->tick() < 61 * 16) world->Step();
  world->PlaceRobotForTest(0, Point{2.0, 0.0}, 3.14159, RobotMode::kReturning, Point{0.0, 0.0},
                           true);
  REQUIRE(StepUntilDelivered(*world, 0, 30.0));
  const TrialMetrics m = world->Metrics();
  CHECK(m.deliveries == 1);
  CHECK(m.pickups == 0);  // placed carrying: no pickup was made
  CHECK(m.deliveries_per_minute == std::vector<int32_t>{0, 1, 0});
  CHECK(world->seconds() < 61 + (2.0 - 0.5) / 0.16 + 1.0);
}

TEST_CASE("with a site-fidelity rate of zero a robot goes back to where it found its target",
          "[sim_core][foraging][nest_decision]") {
  TrialConfig config = SmallConfig(Algorithm::kMpfa, 4, 64, 300.0);
  config.distribution = TargetDistribution::kRandom;
  Genome genome;
  genome.rsf = 0.0;   // POIS(k, 0) = 1: always return to the site
  genome.rlp = 20.0;  // and (almost) never lay
  const auto world = MakeWorld(config, genome, 47);
  IsolateRobot(*world, 0);
  const std::vector<Point> nests = world->Nests();
  const std::vector<Point> targets = world->TargetsLeft();
  const int t = IsolatedTargetNear(targets, nests[2], 1.0, 0.3);
  REQUIRE(t >= 0);
  const Point site{targets[static_cast<size_t>(t)].x - 0.03, targets[static_cast<size_t>(t)].y};
  world->PlaceRobotForTest(0, site, 0.0, RobotMode::kSearching, site, false);
  REQUIRE(StepUntilDelivered(*world, 0, 120.0));
  const RobotView r = world->Robot(0);
  CHECK(r.mode == RobotMode::kDeparting);
  CHECK(r.informed);
  CHECK(r.destination.x == Approx(site.x).margin(1e-12));
  CHECK(r.destination.y == Approx(site.y).margin(1e-12));
  CHECK(world->Waypoints().empty());
}

TEST_CASE("with a laying rate of zero a delivery lays a waypoint at the find in that nest's list",
          "[sim_core][foraging][nest_decision][pheromones]") {
  TrialConfig config = SmallConfig(Algorithm::kMpfa, 4, 64, 300.0);
  config.distribution = TargetDistribution::kRandom;
  Genome genome;
  genome.rlp = 0.0;   // POIS(k, 0) = 1: always lay
  genome.rsf = 20.0;  // and (almost) never use site fidelity
  genome.rpd = 0.05;
  const auto world = MakeWorld(config, genome, 53);
  IsolateRobot(*world, 0);
  const std::vector<Point> nests = world->Nests();
  const std::vector<Point> targets = world->TargetsLeft();
  const int t = IsolatedTargetNear(targets, nests[1], 1.0, 0.3);
  REQUIRE(t >= 0);
  const Point site = targets[static_cast<size_t>(t)];
  world->PlaceRobotForTest(0, site, 0.0, RobotMode::kSearching, site, false);
  REQUIRE(StepUntilDelivered(*world, 0, 120.0));
  const std::vector<WaypointView> waypoints = world->Waypoints();
  REQUIRE(waypoints.size() == 1);
  CHECK(waypoints[0].nest == 1);
  CHECK(waypoints[0].position.x == site.x);
  CHECK(waypoints[0].position.y == site.y);
  CHECK(waypoints[0].strength == Approx(1.0).margin(0.01));
  // With no site fidelity the robot follows the only waypoint: the one it laid.
  const RobotView r = world->Robot(0);
  CHECK(r.informed);
  CHECK(r.destination.x == site.x);
  CHECK(r.destination.y == site.y);
}

TEST_CASE("with neither fidelity nor waypoints a robot departs uninformed to the border",
          "[sim_core][foraging][nest_decision]") {
  TrialConfig config = SmallConfig(Algorithm::kCpfa, 2, 64, 300.0);
  config.distribution = TargetDistribution::kRandom;
  Genome genome;
  genome.rlp = 20.0;
  genome.rsf = 20.0;
  const auto world = MakeWorld(config, genome, 59);
  IsolateRobot(*world, 0);
  const std::vector<Point> targets = world->TargetsLeft();
  const int t = IsolatedTargetNear(targets, Point{0.0, 0.0}, 1.5, 0.3);
  REQUIRE(t >= 0);
  const Point site = targets[static_cast<size_t>(t)];
  world->PlaceRobotForTest(0, site, 0.0, RobotMode::kSearching, site, false);
  REQUIRE(StepUntilDelivered(*world, 0, 120.0));
  const RobotView r = world->Robot(0);
  const double range = config.model.arena_size / 2 - config.model.forage_margin;
  CHECK_FALSE(r.informed);
  CHECK(r.mode == RobotMode::kDeparting);
  CHECK((std::fabs(std::fabs(r.destination.x) - range) < 1e-12 ||
         std::fabs(std::fabs(r.destination.y) - range) < 1e-12));
}

// Over many seeds: a lone robot picks up a target that has `neighbours` other
// targets within the density radius, delivers it, and either goes back to the
// site (probability POIS(k, rsf), k = neighbours + 1) or departs otherwise.
// Returns the fraction that went back.
double FidelityFraction(TargetDistribution distribution, int targets, int neighbours, double rsf,
                        int trials) {
  TrialConfig config = SmallConfig(Algorithm::kCpfa, 2, targets, 300.0);
  config.distribution = distribution;
  Genome genome;
  genome.rsf = rsf;
  genome.rlp = 20.0;  // POIS(k <= 5, 20) < 1e-4: no waypoints to follow
  int back = 0, done = 0;
  for (int trial = 0; trial < trials; ++trial) {
    const auto world = MakeWorld(config, genome, 1000 + static_cast<uint64_t>(trial));
    IsolateRobot(*world, 0);
    const std::vector<Point> left = world->TargetsLeft();
    int chosen = -1;
    for (size_t t = 0; t < left.size() && chosen < 0; ++t) {
      if (Distance(left[t], Point{0.0, 0.0}) < 1.0) continue;
      int near = 0;
      for (size_t u = 0; u < left.size(); ++u) {
        if (u != t && Distance(left[t], left[u]) <= config.model.density_radius) ++near;
      }
      if (near == neighbours) chosen = static_cast<int>(t);
    }
    if (chosen < 0) continue;
    const Point site = left[static_cast<size_t>(chosen)];
    world->PlaceRobotForTest(0, site, 0.0, RobotMode::kSearching, site, false);
    if (!StepUntilDelivered(*world, 0, 120.0)) continue;
    ++done;
    const RobotView r = world->Robot(0);
    if (r.informed && r.destination.x == site.x && r.destination.y == site.y) ++back;
  }
  INFO(done << " of " << trials << " trials delivered");
  REQUIRE(done >= trials * 9 / 10);
  return back / static_cast<double>(done);
}

TEST_CASE("the site-fidelity decision uses k = targets left near the find plus the one carried",
          "[sim_core][foraging][nest_decision]") {
  SECTION("a lone target: k = 1, POIS(1, 1) = 0.736") {
    // Were k = 0 the fraction would be POIS(0, 1) = 0.368.
    const double f = FidelityFraction(TargetDistribution::kRandom, 64, 0, 1.0, 200);
    CHECK(f == Approx(2 * std::exp(-1.0)).margin(0.1));
  }
  SECTION("the corner of an 8 x 8 cluster: k = 3 + 1, POIS(4, 4) = 0.629") {
    // k = 3 would give 0.433, k = 5 0.785.
    const double f = FidelityFraction(TargetDistribution::kClustered, 64, 3, 4.0, 200);
    CHECK(f == Approx(std::exp(-4.0) * (1 + 4 + 8 + 32.0 / 3 + 32.0 / 3)).margin(0.1));
  }
}

void CheckDemoTrial(Algorithm algorithm, uint64_t seed) {
  const TrialConfig config = SmallConfig(algorithm, 16, 256, 600.0);
  const auto world = MakeWorld(config, Genome{}, seed);
  world->RunToEnd();
  CHECK(world->tick() == 600 * 16);
  const TrialMetrics m = world->Metrics();
  INFO("deliveries " << m.deliveries << ", pickups " << m.pickups);
  CHECK(m.deliveries > 0);
  CHECK(m.robot_count == 16);
  CHECK(m.length_seconds == 600.0);
  CHECK(std::accumulate(m.deliveries_per_nest.begin(), m.deliveries_per_nest.end(), 0) ==
        m.deliveries);
  CHECK(m.deliveries_per_nest.size() == world->Nests().size());
  CHECK(m.deliveries_per_minute.size() == 10);
  CHECK(std::accumulate(m.deliveries_per_minute.begin(), m.deliveries_per_minute.end(), 0) ==
        m.deliveries);
  // At most one target in each robot's grip at the end.
  CHECK(m.pickups >= m.deliveries);
  CHECK(m.pickups - m.deliveries <= 16);
  CHECK(static_cast<int>(world->TargetsLeft().size()) == 256 - m.pickups);
  int32_t deliveries = 0, pickups = 0;
  double collision = 0.0, travel = 0.0, search = 0.0;
  for (const RobotMetrics& r : m.robots) {
    CHECK(r.travel_seconds + r.search_seconds == Approx(600.0).margin(1e-9));
    CHECK(r.collision_seconds >= 0.0);
    CHECK(r.collision_seconds <= r.travel_seconds + r.search_seconds);
    deliveries += r.deliveries;
    pickups += r.pickups;
    collision += r.collision_seconds;
    travel += r.travel_seconds;
    search += r.search_seconds;
  }
  CHECK(deliveries == m.deliveries);
  CHECK(pickups == m.pickups);
  CHECK(collision == Approx(m.collision_seconds));
  CHECK(travel == Approx(m.travel_seconds));
  CHECK(search == Approx(m.search_seconds));
  CHECK(m.ForagingRate() == Approx(m.deliveries / 16.0 / 10.0));
  CHECK(m.TravelPerRobotPerTarget() == Approx(m.travel_seconds / 16.0 / m.deliveries));
  int carrying = 0;
  for (int i = 0; i < world->robot_count(); ++i) carrying += world->Robot(i).carrying ? 1 : 0;
  CHECK(carrying == m.pickups - m.deliveries);
}

TEST_CASE("a CPFA swarm with the default genome delivers targets on the demo config",
          "[sim_core][foraging][cpfa][scenario]") {
  CheckDemoTrial(Algorithm::kCpfa, 1);
  CheckDemoTrial(Algorithm::kCpfa, 2);
}

TEST_CASE("an MPFA swarm with the default genome delivers targets on the demo config",
          "[sim_core][foraging][mpfa][scenario]") {
  CheckDemoTrial(Algorithm::kMpfa, 1);
  CheckDemoTrial(Algorithm::kMpfa, 2);
}

TEST_CASE("MPFA waypoints stay with the nest closest to them",
          "[sim_core][foraging][mpfa][pheromones]") {
  TrialConfig config = SmallConfig(Algorithm::kMpfa, 16, 256, 600.0);
  Genome genome;
  genome.rlp = 0.5;
  genome.rpd = 0.01;
  const auto world = MakeWorld(config, genome, 61);
  const std::vector<Point> nests = world->Nests();
  const double threshold = config.model.pheromone_threshold;
  std::set<int> nests_with_waypoints;
  size_t most = 0;
  int checks = 0;
  using Key = std::tuple<double, double, int>;
  std::map<Key, double> previous;
  double previous_time = 0.0;
  int decays_checked = 0;
  while (world->tick() < world->total_ticks()) {
    world->Step();
    if (world->tick() % 160 != 0) continue;
    ++checks;
    const std::vector<WaypointView> waypoints = world->Waypoints();
    most = std::max(most, waypoints.size());
    std::map<Key, double> now;
    std::map<Key, int> copies;  // a robot may lay twice on the very same spot
    for (const WaypointView& w : waypoints) ++copies[Key{w.position.x, w.position.y, w.nest}];
    for (const WaypointView& w : waypoints) {
      INFO("t = " << world->seconds() << " waypoint (" << w.position.x << ", " << w.position.y
                  << ") of nest " << w.nest);
      REQUIRE(ClosestNest(nests, w.position) == w.nest);
      REQUIRE(w.strength > threshold);
      REQUIRE(w.strength <= 1.0);
      nests_with_waypoints.insert(w.nest);
      const Key key{w.position.x, w.position.y, w.nest};
      if (copies[key] == 1) now[key] = w.strength;
    }
    // Strength decays as exp(-rpd * elapsed) between two looks (unique spots only).
    for (const auto& [key, strength] : now) {
      const auto it = previous.find(key);
      if (it == previous.end()) continue;
      CHECK(strength / it->second ==
            Approx(std::exp(-genome.rpd * (world->seconds() - previous_time))).epsilon(1e-9));
      ++decays_checked;
    }
    previous = std::move(now);
    previous_time = world->seconds();
  }
  CHECK(checks == 60);
  CHECK(most > 5);
  CHECK(nests_with_waypoints.size() >= 3);
  CHECK(decays_checked > 10);
}

TEST_CASE("waypoints vanish once their strength decays to the threshold",
          "[sim_core][foraging][pheromones]") {
  TrialConfig config = SmallConfig(Algorithm::kCpfa, 4, 64, 300.0);
  config.distribution = TargetDistribution::kRandom;
  Genome genome;
  genome.rlp = 0.0;  // always lay
  genome.rsf = 0.0;  // and go back to the site, so the robot does not follow it
  genome.rpd = 0.5;  // gone after ln(1000) / 0.5 = 13.8 s
  const auto world = MakeWorld(config, genome, 67);
  IsolateRobot(*world, 0);
  const std::vector<Point> targets = world->TargetsLeft();
  const int t = IsolatedTargetNear(targets, Point{0.0, 0.0}, 1.0, 0.3);
  REQUIRE(t >= 0);
  const Point site = targets[static_cast<size_t>(t)];
  world->PlaceRobotForTest(0, site, 0.0, RobotMode::kSearching, site, false);
  REQUIRE(StepUntilDelivered(*world, 0, 120.0));
  REQUIRE(world->Waypoints().size() == 1);
  const double laid = world->seconds();
  const double lifetime = std::log(1000.0) / genome.rpd;
  while (world->seconds() < laid + lifetime - 1.0) {
    world->Step();
    // The robot may find and deliver more; only the first waypoint matters.
    if (world->Metrics().deliveries > 1) break;
  }
  bool first_alive = false;
  for (const WaypointView& w : world->Waypoints()) {
    first_alive = first_alive || (w.position.x == site.x && w.position.y == site.y);
  }
  CHECK(first_alive);
  while (world->seconds() < laid + lifetime + 1.0) world->Step();
  bool first_gone = true;
  for (const WaypointView& w : world->Waypoints()) {
    if (w.position.x == site.x && w.position.y == site.y) first_gone = false;
  }
  CHECK(first_gone);
}

}  // namespace
}  // namespace forage::sim
