// Shared helpers of the sim_core tests: small configs, metric comparison and
// hashing of world state.
#ifndef FORAGE_TESTS_SIM_CORE_SIM_TEST_UTIL_H_
#define FORAGE_TESTS_SIM_CORE_SIM_TEST_UTIL_H_

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "../common/world_digest.h"
#include "forage/sim_core/config.h"
#include "forage/sim_core/metrics.h"
#include "forage/sim_core/world.h"

namespace forage::sim::testing {

// A short trial: `robots` robots, `targets` partially clustered targets.
inline TrialConfig SmallConfig(Algorithm algorithm, int robots, int targets, double seconds) {
  TrialConfig c;
  c.algorithm = algorithm;
  c.robots = robots;
  c.targets = targets;
  c.length_seconds = seconds;
  return c;
}

// A short trial under an IANT_ARGOS_* profile, with the constants the
// profile sets through the config layer (its proto defaults) that the tests
// need.
inline TrialConfig IantConfig(ModelProfile profile, Algorithm algorithm, int robots,
                              double seconds) {
  TrialConfig c = SmallConfig(algorithm, robots, 256, seconds);
  c.distribution = TargetDistribution::kPowerLawCopies;
  c.model.profile = profile;
  c.model.turn_wheel_speed = 0.133;
  c.model.heading_tolerance = 0.2617993877991494;
  c.model.collision_half_angle = 0.2617993877991494;
  c.model.arrival_tolerance = 0.1;
  c.model.search_step = 0.175;
  c.model.detection_radius = 0.06;
  c.model.density_radius = 0.12;
  c.model.target_radius = 0.02;
  c.model.forage_margin = 0.04;
  c.model.walls = true;
  c.model.start_layout = StartLayout::kUniformBox;
  if (profile == ModelProfile::kIantArgosCpfa) {
    c.model.decision_interval = 0.0625;
    c.model.avoid_inner_wheel = 0.0;
    c.model.straight_run_min = c.model.straight_run_max = 2.0;
    c.model.pheromone_clock = 1.0;
    c.model.informed_search_rule = InformedSearchRule::kDeterministicDecay;
    c.model.start_box_width = c.model.start_box_height = 2.0;
  } else {
    c.model.decision_interval = 5.0;
    c.model.informed_search_rule = InformedSearchRule::kAngleDecay;
  }
  return c;
}

inline std::unique_ptr<World> MakeWorld(const TrialConfig& config, const Genome& genome,
                                        uint64_t seed, Stepper stepper = Stepper::kFast) {
  std::string error;
  std::unique_ptr<World> world = World::Create(config, genome, seed, &error, stepper);
  INFO("World::Create error: " << error);
  REQUIRE(world != nullptr);
  return world;
}

// One trial under both steppers, for tests that step them in lockstep.
struct StepperPair {
  std::unique_ptr<World> fast, reference;
};
inline StepperPair MakeStepperPair(const TrialConfig& config, const Genome& genome, uint64_t seed) {
  return {MakeWorld(config, genome, seed, Stepper::kFast),
          MakeWorld(config, genome, seed, Stepper::kReference)};
}

inline double Distance(Point a, Point b) { return std::hypot(a.x - b.x, a.y - b.y); }

// Bit-exact equality of doubles (NaN == NaN with the same bits).
inline bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Every field of two metrics, bit for bit.
inline void RequireSameMetrics(const TrialMetrics& a, const TrialMetrics& b) {
  CHECK(a.deliveries == b.deliveries);
  CHECK(a.pickups == b.pickups);
  CHECK(SameBits(a.collision_seconds, b.collision_seconds));
  CHECK(SameBits(a.travel_seconds, b.travel_seconds));
  CHECK(SameBits(a.search_seconds, b.search_seconds));
  CHECK(a.robot_count == b.robot_count);
  CHECK(SameBits(a.length_seconds, b.length_seconds));
  CHECK(a.deliveries_per_nest == b.deliveries_per_nest);
  CHECK(a.deliveries_per_minute == b.deliveries_per_minute);
  REQUIRE(a.robots.size() == b.robots.size());
  for (size_t i = 0; i < a.robots.size(); ++i) {
    INFO("robot " << i);
    CHECK(SameBits(a.robots[i].collision_seconds, b.robots[i].collision_seconds));
    CHECK(SameBits(a.robots[i].travel_seconds, b.robots[i].travel_seconds));
    CHECK(SameBits(a.robots[i].search_seconds, b.robots[i].search_seconds));
    CHECK(a.robots[i].deliveries == b.robots[i].deliveries);
    CHECK(a.robots[i].pickups == b.robots[i].pickups);
  }
}

}  // namespace forage::sim::testing

#endif  // FORAGE_TESTS_SIM_CORE_SIM_TEST_UTIL_H_
