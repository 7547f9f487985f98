// Moving a body among others, for the ARGoS-derived profiles
// (docs/fidelity.md): a move into another body slides along it and pushes it
// ahead instead of stopping, as ARGoS's physics pushes rigid bodies apart.
#ifndef FORAGE_SIM_CORE_BODY_MOTION_H_
#define FORAGE_SIM_CORE_BODY_MOTION_H_

#include <cstddef>

#include "world_state.h"

namespace forage::sim {

// Moves robot i by (mx, my) m. A move into another body keeps
// model.contact_slide of its sideways part and pushes the other body ahead by
// model.contact_push of the part that goes into it, when nothing blocks that
// body in turn or what blocks it can be pushed the same way (a chain of at
// most model.contact_depth bodies); a move that would still overlap a body,
// or cross the body limit (the arena's edge or its walls), is not made.
void MoveBody(WorldState& s, size_t i, double mx, double my);

}  // namespace forage::sim

#endif  // FORAGE_SIM_CORE_BODY_MOTION_H_
