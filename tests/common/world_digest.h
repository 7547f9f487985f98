// A digest of everything a World shows: robots, targets left, waypoints and
// metrics. The golden tests pin these digests, so what goes into them is part
// of the pinned contract: changing this file changes every golden value.
#ifndef FORAGE_TESTS_COMMON_WORLD_DIGEST_H_
#define FORAGE_TESTS_COMMON_WORLD_DIGEST_H_

#include <cstddef>
#include <cstdint>

#include "forage/sim_core/metrics.h"
#include "forage/sim_core/world.h"

namespace forage::sim::testing {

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

#endif  // FORAGE_TESTS_COMMON_WORLD_DIGEST_H_
