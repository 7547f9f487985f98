// Per-robot state of the CPFA_ARGOS profile (docs/fidelity.md): the motion
// primitive under way and the one queued behind it, the wheel command the
// next tick's physics applies, and the controller's survey and start flags.
// Sized in Init() (world.cpp) only for that profile; empty under SPEC.
#ifndef FORAGE_SIM_CORE_ARGOS_STATE_H_
#define FORAGE_SIM_CORE_ARGOS_STATE_H_

#include <cstdint>
#include <vector>

#include "forage/sim_core/config.h"

namespace forage::sim {

// The fast stepper's test of an angle against a threshold without atan2
// (argos_motion.cpp), for the ARGoS-derived profiles: the squared sines of the
// threshold made kAngleMargin narrower and wider; off (< 0) for thresholds
// beyond 1.5 rad, where sin^2 flattens, or within the margin of zero.
struct AngleTest {
  void Init(double threshold);  // rad
  // 1 if atan2(y, x) lies within the threshold, 0 if beyond it, -1 if too
  // close to call (ask atan2). (x, y) need not be a unit vector.
  int Within(double y, double x) const;

  double sin2_in = -1.0, sin2_out = -1.0;
};

// An open-loop motion primitive, and equally a wheel command: stopped,
// turning in place left (counter-clockwise) or right, or driving forward.
enum class Primitive : uint8_t { kStop, kLeft, kRight, kForward };

struct ArgosRobots {
  void Init(int robots, const ModelConstants& m, double dt);

  // Motion: the primitive under way and the ticks it still commands its
  // wheels; at most one primitive waits behind it (the controller queues
  // one only when none waits).
  std::vector<Primitive> primitive;
  std::vector<double> primitive_ticks;
  std::vector<uint8_t> has_queued;
  std::vector<Primitive> queued;
  std::vector<double> queued_size;  // degrees for a turn, m for a forward move
  // The wheel command set by the last control step; the physics of the next
  // tick moves the robot by it (a command takes effect one tick late).
  std::vector<Primitive> wheels;

  // Controller.
  std::vector<uint8_t> surveying;      // turning to the survey headings after a pickup
  std::vector<int32_t> survey_count;   // survey headings reached so far
  std::vector<uint8_t> leaving_start;  // heading for the nest centre at the start: no PSS test

  // Derived constants.
  double turn_cos = 1.0, turn_sin = 0.0;  // one tick of a turn primitive
  double turn_ticks_per_degree = 0.0;     // the controller's turn-time guess
  double forward_ticks_per_metre = 0.0;
  // Pheromone bookkeeping in whole ticks, 0 = off: laying times round down to
  // a multiple of pheromone_stamp; weights decay only every pheromone_refresh.
  int64_t pheromone_stamp_ticks = 0;
  int64_t pheromone_refresh_ticks = 0;
  AngleTest sector;  // collision_half_angle, for the fast stepper
};

// What a robot's wheels do under the IANT_ARGOS_* profiles: drive straight,
// turn in place, or follow an avoidance arc (a pivot when the inner wheel
// stands), each to the left (counter-clockwise) or the right.
enum class Drive : uint8_t { kStraight, kTurnLeft, kTurnRight, kArcLeft, kArcRight, kCount };

// Per-robot state of the IANT_ARGOS_* profiles (iant_controller.cpp).
struct IantRobots {
  void Init(int robots, const ModelConstants& m, double dt);

  std::vector<Drive> drive;             // the last wheel command; it persists
  std::vector<int64_t> wait_until;      // the controller rests while the 1-based tick is below
  std::vector<int64_t> straight_until;  // no turning in place up to this 1-based tick
  std::vector<uint8_t> started;         // the first tick's edge walk is chosen

  // Per Drive: forward travel per tick (m) and the rotation per tick.
  double travel[static_cast<int>(Drive::kCount)] = {};
  double turn_cos[static_cast<int>(Drive::kCount)] = {};
  double turn_sin[static_cast<int>(Drive::kCount)] = {};
  int64_t pause_ticks = 0;
  int64_t pheromone_clock_ticks = 1;
  // Collision ticks count only with the centre within +-counted_edge of the
  // arena's centre in x and y, m (iant_motion.cpp).
  double counted_edge = 0.0;

  // The fast stepper's steering tests: collision_half_angle, heading_tolerance.
  AngleTest sector, heading;
};

}  // namespace forage::sim

#endif  // FORAGE_SIM_CORE_ARGOS_STATE_H_
