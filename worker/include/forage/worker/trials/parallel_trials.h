// Runs many trials of one genome on a pool of threads. Results are stored by
// trial index, so they do not depend on the thread count or on scheduling.
#ifndef FORAGE_WORKER_TRIALS_PARALLEL_TRIALS_H_
#define FORAGE_WORKER_TRIALS_PARALLEL_TRIALS_H_

#include <cstdint>
#include <vector>

#include "forage/sim_core/config.h"
#include "forage/sim_core/world.h"

namespace forage::worker {

// The number of hardware threads (at least 1); used when a caller asks for 0.
int DefaultThreadCount();

// The trial seeds of `forage-sim run --seed seed --trials trials` (and of
// compare, bench and the Python module's evaluate and run): trial i's seed is
// sim::TrialSeed(seed, sim::kEvaluationSeedDomain, i).
std::vector<uint64_t> EvaluationSeeds(uint64_t seed, int64_t trials);

// Runs RunTrial(config, genome, seeds[i]) for every i on `threads` threads
// (0 = DefaultThreadCount()). Blocks until all are done. Thread-safe.
// REQUIRES: sim::Validate(config) is empty.
std::vector<sim::TrialResult> RunTrials(const sim::TrialConfig& config, const sim::Genome& genome,
                                        const std::vector<uint64_t>& seeds, int threads);

// Runs every genome on every seed: result g * seeds.size() + s is
// RunTrial(config, genomes[g], seeds[s]). The genome-trial pairs share one
// pool of `threads` threads (0 = DefaultThreadCount()), so a batch of short
// genomes keeps every thread busy. Blocks until all are done. Thread-safe.
// REQUIRES: sim::Validate(config) is empty.
std::vector<sim::TrialResult> RunTrialGrid(const sim::TrialConfig& config,
                                           const std::vector<sim::Genome>& genomes,
                                           const std::vector<uint64_t>& seeds, int threads);

}  // namespace forage::worker

#endif  // FORAGE_WORKER_TRIALS_PARALLEL_TRIALS_H_
