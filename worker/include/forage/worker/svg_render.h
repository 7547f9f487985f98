// Draws the arena of one trial as SVG, like the paper's Fig. 2: nests, the
// targets still on the ground, every robot with the path it drove lately
// (fading with age), the pheromone waypoints shaded by strength (with a dashed
// line to their nest), a legend and a scale bar in metres.
#ifndef FORAGE_WORKER_SVG_RENDER_H_
#define FORAGE_WORKER_SVG_RENDER_H_

#include <string>

#include "forage/sim_core/world.h"

namespace forage::worker {

// Steps `world` from where it is to `render_at_seconds` (clamped to the
// experiment length), recording each robot's path over the last
// `trail_seconds` at most every second and at most 2,000 points per robot,
// and returns the picture at that moment. `title` is printed in the corner.
std::string RenderArenaSvg(sim::World& world, double arena_size, double render_at_seconds,
                           const std::string& title, double trail_seconds = 120.0);

}  // namespace forage::worker

#endif  // FORAGE_WORKER_SVG_RENDER_H_
