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
};

}  // namespace forage::sim

#endif  // FORAGE_SIM_CORE_ARGOS_STATE_H_
