// Draws the arena of one trial as SVG, like the paper's Fig. 2: nests, the
// targets still on the ground, every robot with the path it drove lately
// (fading with age), the pheromone waypoints shaded by strength (with a dashed
// line to their nest), a legend and a scale bar in metres.
#ifndef FORAGE_WORKER_REPORTS_SVG_RENDER_H_
#define FORAGE_WORKER_REPORTS_SVG_RENDER_H_

#include <cstdint>
#include <string>
#include <vector>

#include "forage/sim_core/trajectory.h"
#include "forage/sim_core/world.h"

namespace forage::worker {

// Everything one picture of the arena shows, whatever it comes from: a World
// stepped to a moment (RenderArenaSvg) or a frame of a recorded trajectory
// (TrajectoryScene, for videos).
struct ArenaScene {
  struct Robot {
    sim::Point position;   // m
    double heading = 0.0;  // rad
    bool carrying = false;
  };
  double arena_size = 0.0;  // m
  std::vector<sim::Point> nests;
  double nest_radius = 0.0;         // m
  std::vector<sim::Point> targets;  // those on the ground
  std::vector<sim::WaypointView> waypoints;
  std::vector<Robot> robots;
  std::vector<std::vector<sim::Point>> paths;  // per robot, oldest first, all of one length
  std::string title;
  double seconds = 0.0;  // the moment shown
  int32_t deliveries = 0;
  double trail_seconds = 120.0;  // the span `paths` covers, for the legend
};

// The picture of `scene`.
std::string DrawArenaSvg(const ArenaScene& scene);

// The scene at frame `frame` of `trajectory`, with each robot's path over
// the last `trail_seconds` taken from the earlier frames (at most 2,000
// points). REQUIRES: 0 <= frame < trajectory.frame_count().
ArenaScene TrajectoryScene(const sim::Trajectory& trajectory, int64_t frame,
                           const std::string& title, double trail_seconds = 120.0);

// Steps `world` from where it is to `render_at_seconds` (clamped to the
// experiment length), recording each robot's path over the last
// `trail_seconds` at most every second and at most 2,000 points per robot,
// and returns the picture at that moment. `title` is printed in the corner.
std::string RenderArenaSvg(sim::World& world, double arena_size, double render_at_seconds,
                           const std::string& title, double trail_seconds = 120.0);

}  // namespace forage::worker

#endif  // FORAGE_WORKER_REPORTS_SVG_RENDER_H_
