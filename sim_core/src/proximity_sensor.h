// The proximity-vector collision detector of the CPFA_ARGOS profile
// (docs/fidelity.md): a ring of rays starting on the body surface, each
// reading how close the nearest other body lies along it, averaged as vectors.
#ifndef FORAGE_SIM_CORE_PROXIMITY_SENSOR_H_
#define FORAGE_SIM_CORE_PROXIMITY_SENSOR_H_

#include <cstddef>

#include "world_state.h"

namespace forage::sim {

// A vector in robot i's frame: x ahead, y to the left.
struct LocalVector {
  double x = 0.0;
  double y = 0.0;
};

// The mean over robot i's model.proximity_rays rays of each ray's reading as
// a vector along that ray. A ray reads 0 when no other body lies within
// model.proximity_range of the body surface along it, else a value that grows
// as the body comes closer (the foot-bot sensor's response: about 0.1 at
// 0.1 m, 1 at contact). Walls are seen when model.walls is set; targets never.
// Under the fast stepper only the rays that can meet a body are tested against
// it (the result is the same, bit for bit).
LocalVector ProximityVector(const WorldState& s, size_t i);

// Sizes and fills s.ray_cos / s.ray_sin for model.proximity_rays rays, evenly
// spaced, the first half a spacing left of ahead (7.5 deg of 15 for 24).
void InitProximityRays(WorldState& s);

// atan2(y, x) within 0.004 rad, without a libm call: the bearing from which
// the fast stepper picks the rays that can see a body (exposed for tests).
double BearingApprox(double y, double x);

// The reading of a ray that meets a body `distance` m from where it starts.
double ProximityReading(double distance);

}  // namespace forage::sim

#endif  // FORAGE_SIM_CORE_PROXIMITY_SENSOR_H_
