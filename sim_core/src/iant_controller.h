// The profiles IANT_ARGOS_MPFA and IANT_ARGOS_CPFA (docs/fidelity.md): the
// paper's own ARGoS code, its MPFA and its CPFA, whose controllers differ in
// their decision cadence, scan ticks, avoidance response, straight-run window,
// informed-search angle and pheromone clock (all model constants, set by each
// profile) and in one quirk each (below).
#ifndef FORAGE_SIM_CORE_IANT_CONTROLLER_H_
#define FORAGE_SIM_CORE_IANT_CONTROLLER_H_

#include <cstddef>

#include "world_state.h"

namespace forage::sim {

// One tick of the whole world: the physics of every robot (its last wheel
// command), then each robot's controller in index order, which ends with the
// steering step that sets the next command; then pheromone expiry.
void IantStep(WorldState& s);

// The first tick's destination and every uninformed trip's: that code's edge
// rule, which favours the (-x, -y) corner, pulled 0.2 m inside the range.
void SetEdgeDestination(WorldState& s, size_t i);

}  // namespace forage::sim

#endif  // FORAGE_SIM_CORE_IANT_CONTROLLER_H_
