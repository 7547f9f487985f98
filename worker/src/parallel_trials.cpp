#include "forage/worker/parallel_trials.h"

#include <algorithm>
#include <atomic>
#include <thread>

namespace forage::worker {

int DefaultThreadCount() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

std::vector<sim::TrialResult> RunTrials(const sim::TrialConfig& config, const sim::Genome& genome,
                                        const std::vector<uint64_t>& seeds, int threads) {
  std::vector<sim::TrialResult> results(seeds.size());
  if (threads <= 0) threads = DefaultThreadCount();
  threads = std::max(1, std::min<int>(threads, static_cast<int>(seeds.size())));
  std::atomic<size_t> next{0};
  auto work = [&] {
    for (size_t i = next++; i < seeds.size(); i = next++) {
      results[i] = sim::RunTrial(config, genome, seeds[i]);
    }
  };
  if (threads == 1) {
    work();
    return results;
  }
  std::vector<std::thread> pool;
  pool.reserve(static_cast<size_t>(threads));
  for (int t = 0; t < threads; ++t) pool.emplace_back(work);
  for (std::thread& t : pool) t.join();
  return results;
}

}  // namespace forage::worker
