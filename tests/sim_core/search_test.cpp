// The controller's random decisions and search walk (docs/model.md, The
// controller): PSS, PRN and the correlated random walk of uninformed and
// informed searches.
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

// Runs robot 0 alone (robot 1 parked and frozen) until it has started `steps`
// search steps, and returns the turn between each step's direction and the
// one before (the direction of a step = new destination - position). The
// length of every step goes to *lengths when given.
std::vector<double> SearchTurns(World& world, int steps, std::vector<double>* lengths = nullptr) {
  std::vector<double> turns;
  Point last_dest = world.Robot(0).destination;
  double last_direction = NAN;
  const int64_t limit = world.tick() + 16 * 600;
  while (static_cast<int>(turns.size()) < steps && world.tick() < limit) {
    const Point before = world.Robot(0).position;
    const bool was_searching = world.Robot(0).mode == RobotMode::kSearching;
    world.Step();
    const RobotView r = world.Robot(0);
    REQUIRE(r.mode == RobotMode::kSearching);
    if (r.destination.x == last_dest.x && r.destination.y == last_dest.y) continue;
    last_dest = r.destination;
    const double direction = std::atan2(r.destination.y - before.y, r.destination.x - before.x);
    if (lengths != nullptr) lengths->push_back(Distance(r.destination, before));
    if (was_searching && !std::isnan(last_direction)) {
      turns.push_back(Wrap(direction - last_direction));
    }
    last_direction = direction;
  }
  return turns;
}

double MeanAbs(const std::vector<double>& v, size_t from, size_t to) {
  double sum = 0.0;
  for (size_t i = from; i < to; ++i) sum += std::fabs(v[i]);
  return sum / static_cast<double>(to - from);
}

std::unique_ptr<World> LoneSearcher(const Genome& genome, uint64_t seed) {
  const TrialConfig config = SmallConfig(Algorithm::kCpfa, 2, 0, 1200.0);
  auto world = MakeWorld(config, genome, seed);
  world->PlaceRobotForTest(1, Point{6.5, 6.5}, 0.0, RobotMode::kDeparting, Point{6.5, 6.5}, false);
  world->FreezeRobotForTest(1);
  return world;
}

TEST_CASE("an uninformed search walks in 0.08 m steps turning by N(0, USV) from its heading",
          "[sim_core][search]") {
  const double usv = GENERATE(0.05, 0.2);
  INFO("usv " << usv);
  Genome genome;
  genome.prn = 0.0;
  genome.usv = usv;
  std::vector<double> turns, lengths;
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    const auto world = LoneSearcher(genome, seed);
    const Point start{-2.0, -2.0};
    world->PlaceRobotForTest(0, start, 0.0, RobotMode::kSearching, start, false);
    const std::vector<double> t = SearchTurns(*world, 50, &lengths);
    REQUIRE(t.size() == 50);
    turns.insert(turns.end(), t.begin(), t.end());
    CHECK_FALSE(world->Robot(0).informed);
  }
  double sum_abs = 0.0, sum2 = 0.0, largest = 0.0;
  for (double t : turns) {
    sum_abs += std::fabs(t);
    sum2 += t * t;
    largest = std::max(largest, std::fabs(t));
  }
  const double n = static_cast<double>(turns.size());
  // E|N(0, s)| = s sqrt(2 / pi); 400 draws give both within a few percent.
  CHECK(sum_abs / n == Approx(usv * std::sqrt(2 / kPi)).epsilon(0.1));
  CHECK(std::sqrt(sum2 / n) == Approx(usv).epsilon(0.1));
  CHECK(largest < 5 * usv);
  for (double l : lengths) REQUIRE(l == Approx(0.08).margin(1e-9));
}

TEST_CASE("an informed search turns sharply at first and narrows to USV as RISD decays it",
          "[sim_core][search]") {
  const auto rule = GENERATE(InformedSearchRule::kSigmaDecay, InformedSearchRule::kAngleDecay);
  INFO("rule " << static_cast<int>(rule));
  Genome genome;
  genome.prn = 0.0;
  genome.usv = 0.1;
  auto informed_turns = [&](double risd, uint64_t seed) {
    genome.risd = risd;
    TrialConfig config = SmallConfig(Algorithm::kCpfa, 2, 0, 1200.0);
    config.model.informed_search_rule = rule;
    auto world = MakeWorld(config, genome, seed);
    world->PlaceRobotForTest(1, Point{6.5, 6.5}, 0.0, RobotMode::kDeparting, Point{6.5, 6.5},
                             false);
    world->FreezeRobotForTest(1);
    // Sent to a site, it starts an informed search on arrival.
    world->PlaceRobotForTest(0, Point{-2.0, -2.5}, kPi / 2, RobotMode::kDeparting,
                             Point{-2.0, -2.0}, false);
    while (world->Robot(0).mode == RobotMode::kDeparting) world->Step();
    REQUIRE(world->Robot(0).informed);
    return SearchTurns(*world, 80);
  };
  // Slow decay: the first steps turn widely (sigma-decay: sigma > 2.9 rad, near
  // uniform turns, mean |turn| ~ pi/2; angle-decay: 2 pi e^(-0.1 t) wrapped,
  // mean |turn| ~ 2 over steps 1-8). (The angle-decay rule at RISD = 0 never
  // turns at all: g + (2 pi - g) = 2 pi, as in the paper's own ARGoS code.)
  const std::vector<double> wide = informed_turns(0.1, 5);
  REQUIRE(wide.size() == 80);
  CHECK(MeanAbs(wide, 0, 8) > 1.0);
  // Fast decay: after a few steps it turns little, as an uninformed search does.
  const std::vector<double> narrow = informed_turns(2.0, 5);
  REQUIRE(narrow.size() == 80);
  CHECK(MeanAbs(narrow, 10, narrow.size()) < 0.25);
}

TEST_CASE("with PSS 0 no robot ever stops to search", "[sim_core][search]") {
  Genome genome;
  genome.pss = 0.0;
  const TrialConfig config = SmallConfig(Algorithm::kMpfa, 16, 256, 120.0);
  const auto world = MakeWorld(config, genome, 9);
  while (world->tick() < world->total_ticks()) {
    world->Step();
    for (int i = 0; i < world->robot_count(); ++i) {
      REQUIRE(world->Robot(i).mode == RobotMode::kDeparting);
    }
  }
  const TrialMetrics m = world->Metrics();
  CHECK(m.search_seconds == 0.0);
  CHECK(m.pickups == 0);
  for (const RobotMetrics& r : m.robots) CHECK(r.travel_seconds == Approx(120.0));
}

TEST_CASE("with PSS 1 every robot starts searching at its first decision", "[sim_core][search]") {
  Genome genome;
  genome.pss = 1.0;
  const TrialConfig config = SmallConfig(Algorithm::kCpfa, 16, 256, 60.0);
  const auto world = MakeWorld(config, genome, 9);
  world->Step();  // tick 0 is a decision tick
  for (int i = 0; i < world->robot_count(); ++i) {
    CHECK(world->Robot(i).mode == RobotMode::kSearching);
    CHECK_FALSE(world->Robot(i).informed);
  }
}

TEST_CASE("departing robots switch to searching at the rate PSS per half-second decision",
          "[sim_core][search]") {
  Genome genome;
  genome.pss = 0.1;
  const TrialConfig config = SmallConfig(Algorithm::kMpfa, 64, 0, 60.0);
  const auto world = MakeWorld(config, genome, 13);
  // After d decisions a robot is still departing with probability (1 - PSS)^d.
  const int decisions = 10;
  while (world->tick() < decisions * 8) world->Step();
  int departing = 0;
  for (int i = 0; i < world->robot_count(); ++i) {
    departing += world->Robot(i).mode == RobotMode::kDeparting ? 1 : 0;
  }
  CHECK(departing / 64.0 == Approx(std::pow(0.9, decisions)).margin(0.15));
}

TEST_CASE("a robot that gives up returns empty-handed to the nest closest to it",
          "[sim_core][search]") {
  Genome genome;
  genome.prn = 1.0;  // give up at the first decision
  TrialConfig config = SmallConfig(Algorithm::kMpfa, 4, 0, 120.0);
  const auto world = MakeWorld(config, genome, 17);
  const std::vector<Point> nests = world->Nests();
  for (int i = 1; i < 4; ++i) {
    const Point p{-7.0 + 0.4 * i, -7.2};
    world->PlaceRobotForTest(i, p, 0.0, RobotMode::kDeparting, p, false);
    world->FreezeRobotForTest(i);
  }
  const Point start{nests[3].x - 1.0, nests[3].y + 1.5};  // near nest 3
  world->PlaceRobotForTest(0, start, 0.0, RobotMode::kSearching, start, false);
  world->Step();
  RobotView r = world->Robot(0);
  CHECK(r.mode == RobotMode::kReturning);
  CHECK_FALSE(r.carrying);
  CHECK(r.return_nest == 3);
  while (world->Robot(0).mode == RobotMode::kReturning && world->tick() < world->total_ticks()) {
    world->Step();
  }
  r = world->Robot(0);
  CHECK(r.mode == RobotMode::kDeparting);
  CHECK(Distance(r.position, nests[3]) <= world->nest_radius() + 0.02);
  const TrialMetrics m = world->Metrics();
  CHECK(m.deliveries == 0);
  CHECK(m.deliveries_per_nest == std::vector<int32_t>{0, 0, 0, 0});
  CHECK(world->Waypoints().empty());
}

}  // namespace
}  // namespace forage::sim
