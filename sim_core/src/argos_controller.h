// The controller of the CPFA_ARGOS profile (docs/fidelity.md): CPFA-ARGoS's
// CPFA state machine, with the nest decision, pickups and pheromones shared
// with the SPEC controller (controller.h).
#ifndef FORAGE_SIM_CORE_ARGOS_CONTROLLER_H_
#define FORAGE_SIM_CORE_ARGOS_CONTROLLER_H_

#include <cstddef>

#include "world_state.h"

namespace forage::sim {

// Robot i's controller phase of one tick. `half_second` marks the ticks on
// which a departing robot tests PSS and a searching robot scans, tests PRN
// and takes its next step (every ticks_per_second / 2 ticks).
void ControlArgosRobot(WorldState& s, size_t i, bool half_second);

// One tick of the whole world under the CPFA_ARGOS profile: the physics of
// every robot (the wheel commands of the last tick), then each robot's
// controller and motion step in index order, then pheromone expiry.
void ArgosStep(WorldState& s);

}  // namespace forage::sim

#endif  // FORAGE_SIM_CORE_ARGOS_CONTROLLER_H_
