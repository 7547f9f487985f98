// The fast stepper against the reference stepper: the same config, genome and
// seed must give the same world on every tick, bit for bit. A property test
// over many random configs (crowded and sparse, every algorithm and layout,
// model constants far from the defaults) and genomes, stepped in lockstep and
// compared through World::StateDigest() after every tick.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>

#include "forage/sim_core/config.h"
#include "forage/sim_core/rng.h"
#include "forage/sim_core/world.h"
#include "neighbour_lists.h"
#include "sim_test_util.h"

namespace forage::sim {
namespace {

using testing::MakeStepperPair;
using testing::RequireSameMetrics;

constexpr double kPi = 3.141592653589793;

double Pick(Rng& rng, double lo, double hi) { return rng.Uniform(lo, hi); }

// A random, valid trial config drawn from `rng`: wide ranges on purpose, so
// that rare branches (partial turns, tolerances beyond pi/2, runs of length
// 0, crowded starts, tiny arenas) are reached.
TrialConfig RandomConfig(Rng& rng) {
  for (;;) {
    TrialConfig c;
    c.algorithm = rng.Below(2) == 0 ? Algorithm::kCpfa : Algorithm::kMpfa;
    c.distribution = static_cast<TargetDistribution>(rng.Below(3));
    ModelConstants& m = c.model;
    m.arena_size = Pick(rng, 5.0, 20.0);
    constexpr int kTicksPerSecond[] = {4, 8, 16, 32};
    m.ticks_per_second = kTicksPerSecond[rng.Below(4)];
    m.robot_radius = Pick(rng, 0.04, 0.15);
    m.forward_speed = Pick(rng, 0.05, 0.9) * m.robot_radius * m.ticks_per_second;
    m.turn_rate = Pick(rng, 0.3, 4.0);
    m.heading_tolerance = rng.Below(6) == 0 ? Pick(rng, 1.6, 3.0) : Pick(rng, 0.005, 0.5);
    m.arrival_tolerance = Pick(rng, 0.01, 0.2);
    m.collision_distance = Pick(rng, 0.05, 0.6);
    m.collision_half_angle = Pick(rng, 0.05, 3.0);
    m.avoidance_turn_extra = Pick(rng, 0.0, 1.5);
    m.avoidance_forward = rng.Below(5) == 0 ? 0.0 : Pick(rng, 0.0, 0.3);
    m.decision_interval = Pick(rng, 0.05, 5.0);
    m.scan_interval = Pick(rng, 0.05, 2.0);
    m.start_spacing = 2 * m.robot_radius * Pick(rng, 1.0, 2.0);
    m.search_step = Pick(rng, 0.02, 0.4);
    m.detection_radius = Pick(rng, 0.03, 0.4);
    m.density_radius = Pick(rng, 0.0, 0.5);
    m.informed_search_rule =
        rng.Below(2) == 0 ? InformedSearchRule::kSigmaDecay : InformedSearchRule::kAngleDecay;
    m.target_radius = Pick(rng, 0.01, 0.08);
    // Beyond NeighbourLists::kAllPairsMaxRobots the lists come from the grid.
    constexpr int kRobots[] = {1, 2, 3, 5, 8, 16, 24, 40, 64, 90, 150, 200};
    c.robots = kRobots[rng.Below(12)];
    c.targets = static_cast<int>(rng.Below(700));
    c.length_seconds = Pick(rng, 30.0, 120.0);
    c.nests = 1 + static_cast<int>(rng.Below(9));
    if (c.algorithm == Algorithm::kMpfa && rng.Below(3) == 0) {
      const double range = m.arena_size / 2 - m.forage_margin - m.mpfa_nest_radius - 0.5;
      for (int k = 0; k < c.nests; ++k) {
        c.nest_positions.push_back({Pick(rng, -range, range), Pick(rng, -range, range)});
      }
    }
    if (Validate(c).empty()) return c;
  }
}

Genome RandomGenome(Rng& rng) {
  const GenomeBounds bounds;
  double genes[kGenomeSize];
  for (int g = 0; g < kGenomeSize; ++g) genes[g] = rng.Uniform(bounds.lower[g], bounds.upper[g]);
  return GenomeFromArray(genes);
}

std::string Describe(const TrialConfig& c) {
  std::ostringstream out;
  out << (c.algorithm == Algorithm::kCpfa ? "CPFA" : "MPFA") << " robots=" << c.robots
      << " targets=" << c.targets << " arena=" << c.model.arena_size
      << " tps=" << c.model.ticks_per_second << " speed=" << c.model.forward_speed
      << " radius=" << c.model.robot_radius << " collision=" << c.model.collision_distance
      << " sector=" << c.model.collision_half_angle << " tolerance=" << c.model.heading_tolerance
      << " turn_rate=" << c.model.turn_rate;
  return out.str();
}

TEST_CASE("the fast stepper matches the reference stepper on every tick of random trials",
          "[sim_core][fast_path]") {
  constexpr int kCases = 150;
  int64_t robot_ticks = 0, avoiding_samples = 0, samples = 0;
  int grid_list_cases = 0;  // swarms whose neighbour lists come from the grid
  for (int k = 0; k < kCases; ++k) {
    Rng rng(MixSeed(0xFA57, static_cast<uint64_t>(k)));
    const TrialConfig config = RandomConfig(rng);
    const Genome genome = RandomGenome(rng);
    const uint64_t seed = rng.NextU64();
    INFO("case " << k << ": " << Describe(config));
    std::string error;
    const auto fast = World::Create(config, genome, seed, &error, Stepper::kFast);
    const auto reference = World::Create(config, genome, seed, &error, Stepper::kReference);
    if (!fast || !reference) {  // a layout that cannot be placed fails both alike
      CHECK(!fast);
      CHECK(!reference);
      continue;
    }
    REQUIRE(fast->StateDigest() == reference->StateDigest());
    while (reference->tick() < reference->total_ticks()) {
      fast->Step();
      reference->Step();
      if (fast->StateDigest() != reference->StateDigest()) {
        FAIL("first difference after tick " << reference->tick());
      }
      if (reference->tick() % 64 == 0) {
        for (int i = 0; i < reference->robot_count(); ++i) {
          avoiding_samples += reference->Robot(i).avoiding ? 1 : 0;
          ++samples;
        }
      }
    }
    RequireSameMetrics(fast->Metrics(), reference->Metrics());
    robot_ticks += reference->total_ticks() * reference->robot_count();
    if (reference->robot_count() > NeighbourLists::kAllPairsMaxRobots) ++grid_list_cases;
  }
  // The cases did exercise the simulator, avoidance included, and both ways
  // of building the fast stepper's neighbour lists.
  CHECK(robot_ticks > 1000000);
  CHECK(grid_list_cases >= 5);
  CHECK(avoiding_samples > samples / 50);
}

TEST_CASE("the fast stepper matches the reference on the paper's crowded 64-robot settings",
          "[sim_core][fast_path]") {
  const Algorithm algorithm = GENERATE(Algorithm::kCpfa, Algorithm::kMpfa);
  TrialConfig config;
  config.algorithm = algorithm;
  config.robots = 64;
  config.targets = 1024;
  config.length_seconds = 450;
  for (uint64_t seed : {1u, 2u}) {
    const auto [fast, reference] = MakeStepperPair(config, Genome{}, seed);
    while (reference->tick() < reference->total_ticks()) {
      fast->Step();
      reference->Step();
      if (fast->StateDigest() != reference->StateDigest()) {
        FAIL("seed " << seed << ": first difference after tick " << reference->tick());
      }
    }
  }
}

// Two robots driving head-on from just beyond where the fast stepper's
// neighbour lists leave each other out: a list that held one tick too long
// would miss the other robot by about one tick of closing (2 cm), so the
// steppers would part. Both ways of building lists: from all pairs (2
// robots) and from the grid (150; all but the pair frozen at the nest).
TEST_CASE("the fast stepper's lists hold exactly as long as their distance bound allows",
          "[sim_core][fast_path]") {
  const int robots = GENERATE(2, 150);
  const TrialConfig config = testing::SmallConfig(Algorithm::kCpfa, robots, 0, 20);
  // The bounds as SetFastPathBounds (world.cpp) derives them.
  const ModelConstants& m = config.model;
  const double step = m.forward_speed / m.ticks_per_second;
  const double closing = 2 * (step + 2e-9);
  const double clear =
      std::max(m.collision_distance + 1e-7, 2 * m.robot_radius + step + 2e-9 + 1e-7);
  for (const int k : {8, 9, 17, 33, 60}) {
    for (const double delta : {-1e-10, 1e-12, 1e-10, 1e-8, closing / 2, closing - 1e-10}) {
      const double gap = clear + k * closing + delta;
      INFO(robots << " robots, " << k << " ticks of closing apart, + " << delta << " m");
      const auto [fast, reference] = MakeStepperPair(config, Genome{}, 3);
      for (World* w : {fast.get(), reference.get()}) {
        for (int i = 2; i < robots; ++i) w->FreezeRobotForTest(i);
        w->PlaceRobotForTest(0, {-gap / 2, 5}, 0.0, RobotMode::kDeparting, {3, 5}, false);
        w->PlaceRobotForTest(1, {gap / 2, 5}, kPi, RobotMode::kDeparting, {-3, 5}, false);
      }
      bool avoided = false;
      for (int t = 0; t < k + 10; ++t) {
        fast->Step();
        reference->Step();
        REQUIRE(fast->StateDigest() == reference->StateDigest());
        avoided = avoided || reference->Robot(0).avoiding;
      }
      CHECK(avoided);  // the pair did come within collision distance
    }
  }
}

TEST_CASE("moving a robot by hand keeps the fast stepper exact", "[sim_core][fast_path]") {
  TrialConfig config;
  config.algorithm = Algorithm::kCpfa;
  config.robots = GENERATE(12, 150);  // lists from all pairs, and from the grid
  config.targets = 64;
  config.length_seconds = 60;
  const auto [fast, reference] = MakeStepperPair(config, Genome{}, 7);
  for (int t = 0; t < 200; ++t) {
    fast->Step();
    reference->Step();
  }
  // Teleport robot 3 next to robot 5, heading for it: the fast stepper's
  // distance bounds from before the move no longer hold.
  const Point p = reference->Robot(5).position;
  for (World* w : {fast.get(), reference.get()}) {
    w->PlaceRobotForTest(3, {p.x - 0.3, p.y}, 0.0, RobotMode::kDeparting, {p.x + 1.0, p.y}, false);
  }
  while (reference->tick() < reference->total_ticks()) {
    fast->Step();
    reference->Step();
    REQUIRE(fast->StateDigest() == reference->StateDigest());
  }
}

}  // namespace
}  // namespace forage::sim
