// The simulated world of one trial: arena, nests, targets, robots and their
// CPFA / MPFA controllers (docs/model.md), advanced one fixed tick at a time.
//
// A World is deterministic: the same config, genome and seed give the same
// sequence of states on every run and every thread. It is not thread-safe;
// run one World per thread. It allocates only in Create(): Step() never does.
#ifndef FORAGE_SIM_CORE_WORLD_H_
#define FORAGE_SIM_CORE_WORLD_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "forage/sim_core/config.h"
#include "forage/sim_core/metrics.h"
#include "forage/sim_core/rng.h"

namespace forage::sim {

struct WorldState;  // internal (sim_core/src/world_state.h)

enum class RobotMode : uint8_t { kDeparting, kSearching, kReturning };

// A read-only view of one robot, for drawing and tests.
struct RobotView {
  Point position;
  double heading = 0.0;  // radians, counter-clockwise from +x
  RobotMode mode = RobotMode::kDeparting;
  bool carrying = false;
  bool informed = false;
  bool avoiding = false;  // inside a collision-avoidance manoeuvre this tick
  int home_nest = 0;
  int return_nest = 0;  // the nest it is heading to while returning
  Point destination;
};

struct WaypointView {
  Point position;
  double strength = 0.0;  // current strength in (threshold, 1]
  int nest = 0;           // whose list holds it
};

// How World::Step() advances the robots. Both give bit-identical results;
// kReference is the straightforward model (a neighbour scan on every move, an
// atan2 on every turning tick, every proximity ray tested against every body
// in reach), kept as the oracle that tests and `forage-sim bench --reference`
// compare the fast one with.
enum class Stepper : uint8_t { kFast, kReference };

class World {
 public:
  // Builds the world of one trial: nests, a fresh target layout and the
  // robots' start poses, all drawn from `seed`. REQUIRES: Validate(config) is
  // empty. Returns nullptr and sets *error when the targets cannot be placed.
  static std::unique_ptr<World> Create(const TrialConfig& config, const Genome& genome,
                                       uint64_t seed, std::string* error,
                                       Stepper stepper = Stepper::kFast);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Advances one tick (1 / ticks_per_second s). Tick order, per robot in index
  // order: controller (arrivals, decisions, pickups, nest decisions), then
  // motion (collision detection, avoidance, steering, a blocked move counts as
  // collision time); then pheromone expiry; then the clock.
  void Step();

  // Runs Step() until the experiment length is reached.
  void RunToEnd();

  int64_t tick() const;
  int64_t total_ticks() const;  // experiment length in ticks
  double seconds() const;       // simulated time, s
  double tick_seconds() const;  // length of one tick, s

  // Metrics so far (final once tick() == total_ticks()). Unfinished intervals
  // are already included: time is credited tick by tick.
  TrialMetrics Metrics() const;

  // Views for drawing and tests. Each call copies; not for the tick loop.
  int robot_count() const;
  RobotView Robot(int index) const;
  std::vector<Point> TargetsLeft() const;
  std::vector<Point> Nests() const;
  double nest_radius() const;
  std::vector<WaypointView> Waypoints() const;

  // Reads that neither copy nor allocate, cheap enough to call every tick
  // (the trajectory recorder, forage/sim_core/trajectory.h, does).
  int nest_count() const;
  int32_t RobotPickups(int index) const;     // so far
  int32_t RobotDeliveries(int index) const;  // so far
  int32_t NestDeliveries(int nest) const;    // so far, every robot's
  int target_count() const;                  // every target placed at the start
  int targets_left() const;
  Point TargetPosition(int target) const;  // where it was placed; 0 <= target < target_count()
  bool TargetLive(int target) const;       // not picked up yet

  // A hash of the whole simulated state (robots, controllers, counters, the
  // random stream, targets, waypoints), excluding the fast stepper's private
  // bounds: two worlds with equal digests behave identically from here on.
  // For tests that step a fast and a reference world in lockstep.
  uint64_t StateDigest() const;

  // Test hook: place robot `index` at a pose and give it a destination,
  // leaving its controller in `mode`. Used by scenario tests only.
  void PlaceRobotForTest(int index, Point position, double heading, RobotMode mode,
                         Point destination, bool carrying);
  // Test hook: robots with these indices are frozen in place (neither move nor
  // decide) so that a scenario can isolate a few robots.
  void FreezeRobotForTest(int index);

 private:
  explicit World(std::unique_ptr<WorldState> state);
  std::unique_ptr<WorldState> state_;
};

struct TrialResult {
  TrialMetrics metrics;
  std::string error;  // empty on success
  bool ok() const { return error.empty(); }
};

// Runs one whole trial. REQUIRES: Validate(config) is empty. Thread-safe
// (shares nothing between calls).
TrialResult RunTrial(const TrialConfig& config, const Genome& genome, uint64_t seed);

}  // namespace forage::sim

#endif  // FORAGE_SIM_CORE_WORLD_H_
