// The internal state of a World: plain struct-of-arrays robot state plus the
// shared structures of the tick loop. Everything is sized in CreateState();
// the tick loop (controller.cpp, motion.cpp, world.cpp) never allocates.
#ifndef FORAGE_SIM_CORE_WORLD_STATE_H_
#define FORAGE_SIM_CORE_WORLD_STATE_H_

#include <cstdint>
#include <vector>

#include "argos_state.h"
#include "forage/sim_core/config.h"
#include "forage/sim_core/rng.h"
#include "forage/sim_core/world.h"
#include "neighbour_lists.h"
#include "pheromones.h"
#include "robot_grid.h"
#include "target_field.h"

namespace forage::sim {

enum class Avoid : uint8_t { kNone, kTurning, kForward };

struct WorldState {
  explicit WorldState(uint64_t behaviour_seed) : rng(behaviour_seed) {}

  TrialConfig config;
  ModelConstants m;
  Genome genome;
  Rng rng;  // every behavioural draw of every robot, in tick and robot order

  // Derived constants.
  double dt = 0.0;           // s per tick
  double step_length = 0.0;  // forward travel per tick, m
  double turn_step = 0.0;    // in-place turn per tick, rad
  double cos_turn = 1.0, sin_turn = 0.0;
  double forage_range = 0.0;  // destinations lie within +-forage_range
  double body_limit = 0.0;    // robot centres stay within +-body_limit
  double wall_face = 0.0;     // walls' inner faces at +-wall_face (ARGoS-derived profiles), m
  double cos_sector = 0.0;    // cos(collision_half_angle)
  double collision_d2 = 0.0;  // collision_distance^2
  double contact_d2 = 0.0;    // (2 * robot_radius)^2
  double nest_radius2 = 0.0;
  double arrival_d2 = 0.0;  // arrival_tolerance^2
  int decision_ticks = 1, scan_ticks = 1;

  // Which stepper runs the trial. Under a profile other than SPEC there is one
  // tick loop, and kFast only turns on its exact shortcuts (the proximity
  // rays' window, the steering test without atan2).
  Stepper stepper = Stepper::kFast;

  // Fast stepper only (fast_stepper.cpp); the reference stepper ignores these.
  // Two robots at least clear_distance apart can neither detect nor touch
  // each other this tick, and stay so for (distance - clear_distance) /
  // closing_per_tick more ticks; a robot whose nearest neighbour is at least
  // sqrt(contact_clear_d2) away cannot touch one with this tick's move.
  double clear_distance = 0.0;    // m
  double contact_clear_d2 = 0.0;  // squared, m^2
  double closing_per_tick = 0.0;  // the most two robots can close in one tick, m
  // Squared sines of the heading thresholds, widened by a relative margin so
  // that a cross/dot-product test decides only when atan2 would agree; < 0 =
  // the cheap test is off (threshold at or beyond pi/2).
  double sin2_aligned = -1.0;    // sin^2(heading_tolerance) x (1 - margin)
  double sin2_full_turn = -1.0;  // sin^2(max(heading_tolerance, turn_step)) x (1 + margin)
  int64_t total_ticks = 0;
  int64_t tick = 0;
  int64_t ticks_per_minute = 1;

  std::vector<Point> nests;

  // Robots, struct of arrays (hot fields first).
  int n = 0;
  std::vector<double> x, y;    // centre, m
  std::vector<double> hx, hy;  // heading as a unit vector
  std::vector<double> dest_x, dest_y;
  std::vector<RobotMode> mode;
  std::vector<uint8_t> driving;  // straight run toward dest under way
  std::vector<Avoid> avoid;
  std::vector<double> avoid_turn;     // signed turn still to make, rad (+ = left)
  std::vector<double> avoid_forward;  // straight run still to make, m
  std::vector<uint8_t> carrying, informed, frozen;
  std::vector<double> fid_x, fid_y;   // fidelity site (the last pickup position)
  std::vector<int32_t> density_k;     // k sensed at the last pickup (>= 1)
  std::vector<int32_t> search_steps;  // informed steps since the search began
  std::vector<int32_t> home_nest, return_nest;

  // Per-robot counters, ticks or counts.
  std::vector<int64_t> collision_ticks, travel_ticks, search_ticks;
  std::vector<int32_t> deliveries, pickups;
  std::vector<int32_t> deliveries_per_nest, deliveries_per_minute;

  TargetField targets;
  RobotGrid grid;
  NeighbourLists neighbours;  // fast stepper only
  PheromoneLists pheromones;
  // The proximity rays' directions relative to the heading (every profile but
  // SPEC; proximity_sensor.h).
  std::vector<double> ray_cos, ray_sin;
  ArgosRobots argos;  // profile CPFA_ARGOS only
  IantRobots iant;    // profiles IANT_ARGOS_* only

  double now() const { return static_cast<double>(tick) * dt; }
  // The pheromones' clock: seconds, or under IANT_ARGOS_* whole units of
  // model.pheromone_clock, counted on the 1-based tick of the step that ran last.
  double pheromone_now() const {
    return IsIantProfile(m.profile) ? static_cast<double>(tick / iant.pheromone_clock_ticks)
                                    : now();
  }
};

// Sets a new destination (clamped into the forage range) and cancels the
// straight run toward the old one.
void SetDestination(WorldState& s, int i, double x, double y);

// A uniform point on the forage-range border: a side chosen uniformly, then a
// uniform position along it (docs/model.md, The controller).
void SetBorderDestination(WorldState& s, int i);

}  // namespace forage::sim

#endif  // FORAGE_SIM_CORE_WORLD_STATE_H_
