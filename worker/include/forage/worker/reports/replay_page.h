// The replay of one trial as one self-contained HTML page (forage-sim
// replay): the trajectory recorder's frames and events, quantised and
// base64-encoded into the page beside the player's script and style, so
// that it opens offline from disk (docs/outputs.md, Replays).
#ifndef FORAGE_WORKER_REPORTS_REPLAY_PAGE_H_
#define FORAGE_WORKER_REPORTS_REPLAY_PAGE_H_

#include <cstdint>
#include <string>

#include "forage/sim_core/config.h"
#include "forage/sim_core/trajectory.h"

namespace forage::worker {

// What the page's side panel says about the trial.
struct ReplayInfo {
  std::string title;        // e.g. the config's name
  std::string config_text;  // the config as run
  std::string build_id;
  std::string algorithm;  // "CPFA" / "MPFA"
  std::string profile;    // "SPEC", "CPFA_ARGOS", ...
  uint64_t seed = 0;      // the run seed
  int32_t trial = 0;
  uint64_t trial_seed = 0;
  sim::Genome genome;
  int32_t fitness = 0;
  std::string fitness_noun;    // "deliveries" / "pickups"
  double robot_radius = 0.0;   // m
  double frame_seconds = 0.0;  // s between the trajectory's frames
};

// The page. Positions are kept to 1/60000 of the arena's side, headings to
// 1e-4 rad and pheromone strengths to 1/255; ticks and events exactly.
// Returns false with *error when the trajectory is too large to encode
// (over 2^31 waypoint entries).
bool ReplayHtml(const sim::Trajectory& trajectory, const ReplayInfo& info, std::string* html,
                std::string* error);

}  // namespace forage::worker

#endif  // FORAGE_WORKER_REPORTS_REPLAY_PAGE_H_
