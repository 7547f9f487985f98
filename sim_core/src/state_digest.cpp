// World::StateDigest(): a hash of everything that can influence later ticks.
#include <cstring>

#include "forage/sim_core/world.h"
#include "world_state.h"

namespace forage::sim {

namespace {

// Word-wise FNV-style mixing: cheap enough to call on every tick of a test.
class StateHasher {
 public:
  void Word(uint64_t v) {
    h_ ^= v;
    h_ *= 0x100000001B3ull;
    h_ ^= h_ >> 29;
  }
  void Double(double v) {
    uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    Word(bits);
  }
  template <typename T>
  void Doubles(const std::vector<T>& values) {
    for (T v : values) Double(v);
  }
  template <typename T>
  void Ints(const std::vector<T>& values) {
    for (T v : values) Word(static_cast<uint64_t>(v));
  }
  uint64_t value() const { return h_; }

 private:
  uint64_t h_ = 0xCBF29CE484222325ull;
};

}  // namespace

uint64_t World::StateDigest() const {
  const WorldState& s = *state_;
  StateHasher h;
  h.Word(static_cast<uint64_t>(s.tick));
  h.Doubles(s.x);
  h.Doubles(s.y);
  h.Doubles(s.hx);
  h.Doubles(s.hy);
  h.Doubles(s.dest_x);
  h.Doubles(s.dest_y);
  h.Ints(s.mode);
  h.Ints(s.driving);
  h.Ints(s.avoid);
  h.Doubles(s.avoid_turn);
  h.Doubles(s.avoid_forward);
  h.Ints(s.carrying);
  h.Ints(s.informed);
  h.Ints(s.frozen);
  h.Doubles(s.fid_x);
  h.Doubles(s.fid_y);
  h.Ints(s.density_k);
  h.Ints(s.search_steps);
  h.Ints(s.home_nest);
  h.Ints(s.return_nest);
  h.Ints(s.collision_ticks);
  h.Ints(s.travel_ticks);
  h.Ints(s.search_ticks);
  h.Ints(s.deliveries);
  h.Ints(s.pickups);
  h.Ints(s.deliveries_per_nest);
  h.Ints(s.deliveries_per_minute);
  uint64_t rng[4];
  s.rng.GetState(rng);
  for (uint64_t w : rng) h.Word(w);
  h.Word(static_cast<uint64_t>(s.targets.live_count()));
  for (int t = 0; t < s.targets.size(); ++t) h.Word(s.targets.live(t) ? 1 : 0);
  // The ARGoS-derived profiles' own state (empty vectors under SPEC, which
  // leaves SPEC's digests as they were).
  h.Ints(s.argos.primitive);
  h.Doubles(s.argos.primitive_ticks);
  h.Ints(s.argos.has_queued);
  h.Ints(s.argos.queued);
  h.Doubles(s.argos.queued_size);
  h.Ints(s.argos.wheels);
  h.Ints(s.argos.surveying);
  h.Ints(s.argos.survey_count);
  h.Ints(s.argos.leaving_start);
  h.Ints(s.iant.drive);
  h.Ints(s.iant.wait_until);
  h.Ints(s.iant.straight_until);
  h.Ints(s.iant.started);
  s.pheromones.ForEach(s.pheromone_now(), [&](int nest, Point p, double strength) {
    h.Word(static_cast<uint64_t>(nest));
    h.Double(p.x);
    h.Double(p.y);
    h.Double(strength);
  });
  // Stored weights decay from each waypoint's last refresh (SPEC has none).
  if (s.pheromones.stored_weights()) s.pheromones.ForEachTime([&](double t) { h.Double(t); });
  return h.value();
}

}  // namespace forage::sim
