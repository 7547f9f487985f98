// One trial's recorded history (sim::Trajectory) as named arrays, the one
// schema (forage.trajectory/1, docs/outputs.md) behind the Python module's
// forage.record() and `forage-sim run --trajectory FILE.npz`, and the .npz
// file (numpy's zip of .npy arrays) that holds them.
#ifndef FORAGE_WORKER_REPORTS_TRAJECTORY_FILE_H_
#define FORAGE_WORKER_REPORTS_TRAJECTORY_FILE_H_

#include <cstdint>
#include <string>
#include <vector>

#include "forage/sim_core/config.h"
#include "forage/sim_core/trajectory.h"

namespace forage::worker {

inline constexpr char kTrajectorySchema[] = "forage.trajectory/1";

// One array: numpy's dtype string, its shape (empty for a scalar) and its
// elements, little-endian in C order.
struct NamedArray {
  std::string name;
  std::string dtype;  // "<f8", "<i8", "<i4", "|u1", "|b1"
  std::vector<int64_t> shape;
  std::vector<char> bytes;
};

// What a trajectory file says about where it came from.
struct TrajectorySource {
  uint64_t seed = 0;        // the run seed
  int32_t trial = 0;        // the trial's index in that run
  uint64_t trial_seed = 0;  // its own seed
  sim::Genome genome;
  int32_t fitness = 0;  // the trial's fitness count
};

// The trajectory's arrays, in the order docs/outputs.md lists them: the
// setting (robots, tick_seconds, ..., targets), the frames (tick, time, x, y,
// heading, state, carrying, avoiding, informed, targets_left,
// deliveries_per_nest, waypoint_*), the events (event_*) and the totals
// (deliveries, pickups).
std::vector<NamedArray> TrajectoryArrays(const sim::Trajectory& trajectory);

// The source as arrays: seed, trial, trial_seed, genome (7 genes in the gene
// table's order), fitness.
std::vector<NamedArray> SourceArrays(const TrajectorySource& source);

// Writes `arrays` to `path` as an .npz file (one NAME.npy per array, deflated),
// with a "schema" array holding kTrajectorySchema first. Replaces the file
// whole or leaves it as it was. Returns false with *error on failure.
bool WriteNpz(const std::string& path, const std::vector<NamedArray>& arrays, std::string* error);

// The .npy file of one array (format version 1.0).
std::string NpyBytes(const NamedArray& array);

}  // namespace forage::worker

#endif  // FORAGE_WORKER_REPORTS_TRAJECTORY_FILE_H_
