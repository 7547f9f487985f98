// Motion of the IANT_ARGOS_* profiles (docs/fidelity.md): wheels commanded
// every tick, steering toward the destination by turning in place when off by
// the heading tolerance, and avoidance by an arc (or pivot) away from the
// proximity vector followed by a window in which the robot drives straight.
#ifndef FORAGE_SIM_CORE_IANT_MOTION_H_
#define FORAGE_SIM_CORE_IANT_MOTION_H_

#include <cstddef>
#include <cstdint>

#include "world_state.h"

namespace forage::sim {

// The physics of one tick for robot i: its last wheel command moves it
// (through MoveBody, so it slides along and pushes other bodies) and turns it.
void ApplyDrive(WorldState& s, size_t i);

// The steering step of robot i's control step at 1-based tick `tick1`: the
// collision test, then the wheel command. A collision counts a collision tick
// unless the robot is near the arena's edge, as the paper's code measures it
// (IantRobots::counted_edge).
void Steer(WorldState& s, size_t i, int64_t tick1);

}  // namespace forage::sim

#endif  // FORAGE_SIM_CORE_IANT_MOTION_H_
