// Kinematic motion of one robot (docs/model.md: The robot, Bodies and blocked
// moves, Collision avoidance), in two steppers that must give bit-identical
// results:
//   - the reference stepper (reference_stepper.cpp) does the straightforward
//     thing every tick: a front-sector scan and a contact check on every move,
//     the heading error by atan2 on every turning tick;
//   - the fast stepper (fast_stepper.cpp) checks only the neighbours that a
//     conservative distance bound leaves in reach, and decides turns by dot
//     and cross products, falling back to atan2 whenever the cheap test is
//     too close to call.
// Both share the primitives below, so a manoeuvre, once decided, is carried
// out by the same code.
#ifndef FORAGE_SIM_CORE_MOTION_H_
#define FORAGE_SIM_CORE_MOTION_H_

#include <cstddef>
#include <cstdint>

#include "world_state.h"

namespace forage::sim {

enum class MoveOutcome : uint8_t { kMoved, kBlockedByRobot, kBlockedByWall };

// Rotates robot i's heading by `angle` (+ = counter-clockwise). A full turn
// step uses the precomputed sine and cosine.
void RotateBy(WorldState& s, size_t i, double angle);

// The nearest other robot within collision_distance inside robot i's front
// sector; returns its index and sets *bearing (rad, + = on the left), or
// returns -1. Ties in distance go to the lower index.
int DetectFront(const WorldState& s, size_t i, double* bearing);

// Starts the manoeuvre: turn away from a robot at `bearing` by
// extra + |bearing| (right when it is on the left or dead ahead), then run
// straight avoidance_forward.
void StartAvoidance(WorldState& s, size_t i, double bearing);

// Ends the manoeuvre. A searching robot does not go back for the step it was
// pushed off: its next step starts from where it is, with its new heading.
// Travelling robots resume their trip to the same destination.
void EndAvoidance(WorldState& s, size_t i);

// The first robot (in grid order) whose body robot i's body at (nx, ny) would
// overlap while moving closer to it, or -1.
int FindBlocker(const WorldState& s, size_t i, double nx, double ny);

// Moves robot i `distance` along its heading unless that would take its body
// through a wall or closer than 2 x radius to another robot (*blocker is then
// set). The reference stepper's move; the fast one has its own over its lists.
MoveOutcome TryForward(WorldState& s, size_t i, double distance, int* blocker);

// Bearing of robot j seen from robot i, rad (+ = on the left).
double BearingTo(const WorldState& s, size_t i, size_t j);

// The heading error toward (dx, dy) from robot i's heading, rad: exactly the
// value both steppers turn by.
double HeadingError(const WorldState& s, size_t i, double dx, double dy);

// One turning tick toward a heading error of `error` (|error| > tolerance).
void TurnToward(WorldState& s, size_t i, double error);

// One tick of the whole world (World::Step), by the reference stepper
// (reference_stepper.cpp) and by the fast one (fast_stepper.cpp).
void ReferenceStep(WorldState& s);
void FastStep(WorldState& s);

}  // namespace forage::sim

#endif  // FORAGE_SIM_CORE_MOTION_H_
