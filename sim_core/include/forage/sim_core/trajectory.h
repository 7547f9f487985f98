// One trial's history, for replays, trajectory files and the Python module's
// forage.record(): the robots' poses and states at sampled ticks, the targets,
// the pheromone waypoints and the deliveries per nest at those ticks, and every
// pickup and delivery at the tick it happened, so that sampling never hides an
// event.
//
// Recording only reads the World between steps: a recorded trial is the same
// trial as sim::RunTrial() of the same config, genome and seed (its metrics
// are equal, field for field).
#ifndef FORAGE_SIM_CORE_TRAJECTORY_H_
#define FORAGE_SIM_CORE_TRAJECTORY_H_

#include <cstdint>
#include <string>
#include <vector>

#include "forage/sim_core/config.h"
#include "forage/sim_core/metrics.h"

namespace forage::sim {

enum class TrajectoryEventKind : uint8_t { kPickup = 0, kDelivery = 1 };

struct TrajectoryEvent {
  int64_t tick = 0;  // the event happened in the step that ended at this tick (1-based)
  int32_t robot = 0;
  TrajectoryEventKind kind = TrajectoryEventKind::kPickup;
  int32_t target = -1;  // pickup: index into Trajectory::targets; delivery: -1
  int32_t nest = -1;    // delivery: index into Trajectory::nests; pickup: -1
  Point position;       // the robot's position at the end of that step, m
};

// Per-frame arrays are frame-major: element (f, r) of a frames x robots array
// is at f * robots + r. A frame is the state after `frame_ticks[f]` steps:
// frame 0 is the start (tick 0), the last frame is the end of the trial.
struct Trajectory {
  // The setting, fixed for the trial.
  int32_t robots = 0;
  double tick_seconds = 0.0;  // s per tick
  int64_t total_ticks = 0;
  double arena_size = 0.0;                 // side of the square arena centred on (0, 0), m
  std::vector<Point> nests;                // centres, m
  double nest_radius = 0.0;                // m
  std::vector<Point> targets;              // every target as placed, m
  std::vector<int64_t> target_taken_tick;  // per target: the pickup's tick, -1 if never

  // Sampled frames.
  std::vector<int64_t> frame_ticks;
  std::vector<double> x, y;     // frames x robots, m
  std::vector<double> heading;  // frames x robots, rad, counter-clockwise from +x
  std::vector<uint8_t> mode;  // frames x robots, RobotMode (0 departing, 1 searching, 2 returning)
  std::vector<uint8_t> carrying;  // frames x robots, 0 / 1
  std::vector<uint8_t> avoiding;  // frames x robots, 0 / 1: in a collision-avoidance manoeuvre
  std::vector<uint8_t> informed;  // frames x robots, 0 / 1: following site fidelity or pheromone
  std::vector<int32_t> targets_left;     // per frame
  std::vector<int32_t> nest_deliveries;  // frames x nests, cumulative
  // The live waypoints of frame f are entries waypoint_begin[f] ..
  // waypoint_begin[f + 1] - 1 of the waypoint_* arrays (frames + 1 offsets).
  std::vector<int64_t> waypoint_begin;
  std::vector<double> waypoint_x, waypoint_y;  // m
  std::vector<double> waypoint_strength;       // in (threshold, 1]
  std::vector<int32_t> waypoint_nest;          // whose list holds it

  std::vector<TrajectoryEvent> events;  // in tick order, then robot order
  TrialMetrics metrics;                 // at the end, equal to RunTrial()'s

  int64_t frame_count() const { return static_cast<int64_t>(frame_ticks.size()); }
};

// The whole ticks between frames `seconds` apart at `ticks_per_second`
// (rounded, at least 1), or 0 when `seconds` is not a finite interval of at
// least one tick. What every caller of RecordTrial turns its interval into.
int64_t FrameIntervalTicks(double seconds, int ticks_per_second);

// Runs the trial of (config, genome, seed) to its end, recording a frame
// every `every_ticks` ticks (>= 1) from tick 0, and always the last tick.
// REQUIRES: Validate(config) and Validate(genome, bounds) are empty. Returns
// false and sets *error when the trial cannot start (its targets cannot be
// placed) or every_ticks < 1. Thread-safe (shares nothing between calls).
bool RecordTrial(const TrialConfig& config, const Genome& genome, uint64_t seed,
                 int64_t every_ticks, Trajectory* out, std::string* error);

}  // namespace forage::sim

#endif  // FORAGE_SIM_CORE_TRAJECTORY_H_
