// Motion of the CPFA_ARGOS profile (docs/fidelity.md), as CPFA-ARGoS moves
// its robots: a stack of open-loop primitives (turn in place by a tick count
// computed from the controller's own guess of the turn time, drive forward by
// a tick count), each followed by a tick in which the old wheel command still
// runs and two ticks at zero speed; a proximity-vector collision test on
// every tick; and bodies that slide along each other instead of stopping.
#ifndef FORAGE_SIM_CORE_ARGOS_MOTION_H_
#define FORAGE_SIM_CORE_ARGOS_MOTION_H_

#include <cstddef>

#include "world_state.h"

namespace forage::sim {

// The physics of one tick for robot i: turns or drives it by the wheel
// command its last control step set. A forward move into another body keeps
// only its sideways part (scaled by model.contact_slide); a move that would
// still overlap a body, or would cross the arena's edge, is not made.
void ApplyWheels(WorldState& s, size_t i);

// The motion step of robot i's control step: the collision test (which on a
// detection counts a collision tick, drops the queued primitive and starts
// the avoidance turn with a forward move queued behind it), then one tick of
// the primitive under way, which sets the wheel command.
void StepPrimitives(WorldState& s, size_t i);

// Ends the primitive under way at once (the wheels keep their command until
// the next control step sets one); a queued primitive stays queued.
void StopPrimitive(WorldState& s, size_t i);

// Sets robot i's destination as CPFA-ARGoS does: one outside the forage range
// is replaced by the robot's own position and a turn right by the avoidance
// angle, which starts at once in place of the primitive under way.
void SetArgosDestination(WorldState& s, size_t i, double x, double y);

// Robot i's heading, rad in (-pi, pi].
double HeadingAngle(const WorldState& s, size_t i);

// An angle wrapped into (-pi, pi].
double WrapToPi(double angle);

}  // namespace forage::sim

#endif  // FORAGE_SIM_CORE_ARGOS_MOTION_H_
