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

inline std::unique_ptr<World> MakeWorld(const TrialConfig& config, const Genome& genome,
                                        uint64_t seed) {
  std::string error;
  std::unique_ptr<World> world = World::Create(config, genome, seed, &error);
  INFO("World::Create error: " << error);
  REQUIRE(world != nullptr);
  return world;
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

// FNV-1a, 64 bit.
class Hasher {
 public:
  void Bytes(const void* data, size_t size) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < size; ++i) {
      h_ ^= p[i];
      h_ *= 0x100000001B3ull;
    }
  }
  void Double(double v) { Bytes(&v, sizeof v); }
  void Int(int64_t v) { Bytes(&v, sizeof v); }
  uint64_t value() const { return h_; }

 private:
  uint64_t h_ = 0xCBF29CE484222325ull;
};

inline void HashMetrics(const TrialMetrics& m, Hasher& h) {
  h.Int(m.deliveries);
  h.Int(m.pickups);
  h.Double(m.collision_seconds);
  h.Double(m.travel_seconds);
  h.Double(m.search_seconds);
  h.Int(m.robot_count);
  h.Double(m.length_seconds);
  for (int32_t v : m.deliveries_per_nest) h.Int(v);
  for (int32_t v : m.deliveries_per_minute) h.Int(v);
  for (const RobotMetrics& r : m.robots) {
    h.Double(r.collision_seconds);
    h.Double(r.travel_seconds);
    h.Double(r.search_seconds);
    h.Int(r.deliveries);
    h.Int(r.pickups);
  }
}

// Hash of everything a World shows: robots, targets left, waypoints, metrics.
inline uint64_t HashWorld(const World& world) {
  Hasher h;
  h.Int(world.tick());
  for (int i = 0; i < world.robot_count(); ++i) {
    const RobotView r = world.Robot(i);
    h.Double(r.position.x);
    h.Double(r.position.y);
    h.Double(r.heading);
    h.Int(static_cast<int>(r.mode));
    h.Int(r.carrying);
    h.Int(r.informed);
    h.Int(r.avoiding);
    h.Int(r.home_nest);
    h.Int(r.return_nest);
    h.Double(r.destination.x);
    h.Double(r.destination.y);
  }
  for (const Point& p : world.TargetsLeft()) {
    h.Double(p.x);
    h.Double(p.y);
  }
  for (const WaypointView& w : world.Waypoints()) {
    h.Double(w.position.x);
    h.Double(w.position.y);
    h.Double(w.strength);
    h.Int(w.nest);
  }
  HashMetrics(world.Metrics(), h);
  return h.value();
}

}  // namespace forage::sim::testing

#endif  // FORAGE_TESTS_SIM_CORE_SIM_TEST_UTIL_H_
