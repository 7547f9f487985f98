#include "forage/worker/trials/parallel_trials.h"

#include <algorithm>
#include <atomic>
#include <thread>

#include "forage/sim_core/rng.h"

namespace forage::worker {

namespace {

// Calls run(i) for every i in [0, count) on `threads` threads (0 = one per
// core, never more than count).
template <typename Run>
void ForEachIndex(size_t count, int threads, Run&& run) {
  if (threads <= 0) threads = DefaultThreadCount();
  threads = std::max(1, std::min<int>(threads, static_cast<int>(count)));
  std::atomic<size_t> next{0};
  auto work = [&] {
    for (size_t i = next++; i < count; i = next++) run(i);
  };
  if (threads == 1) {
    work();
    return;
  }
  std::vector<std::thread> pool;
  pool.reserve(static_cast<size_t>(threads));
  for (int t = 0; t < threads; ++t) pool.emplace_back(work);
  for (std::thread& t : pool) t.join();
}

}  // namespace

std::vector<uint64_t> EvaluationSeeds(uint64_t seed, int64_t trials) {
  std::vector<uint64_t> seeds;
  for (int64_t i = 0; i < trials; ++i) {
    seeds.push_back(sim::TrialSeed(seed, sim::kEvaluationSeedDomain, static_cast<uint64_t>(i)));
  }
  return seeds;
}

int DefaultThreadCount() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

std::vector<sim::TrialResult> RunTrials(const sim::TrialConfig& config, const sim::Genome& genome,
                                        const std::vector<uint64_t>& seeds, int threads) {
  return RunTrialGrid(config, {genome}, seeds, threads);
}

std::vector<sim::TrialResult> RunTrialGrid(const sim::TrialConfig& config,
                                           const std::vector<sim::Genome>& genomes,
                                           const std::vector<uint64_t>& seeds, int threads) {
  std::vector<sim::TrialResult> results(genomes.size() * seeds.size());
  if (results.empty()) return results;
  ForEachIndex(results.size(), threads, [&](size_t i) {
    results[i] = sim::RunTrial(config, genomes[i / seeds.size()], seeds[i % seeds.size()]);
  });
  return results;
}

}  // namespace forage::worker
