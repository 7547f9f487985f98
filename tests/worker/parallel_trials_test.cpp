// The trial pool: a grid of genomes x seeds gives, cell for cell, the trials
// RunTrial gives one at a time, at any thread count.
#include "forage/worker/trials/parallel_trials.h"

#include <catch2/catch.hpp>

#include "forage/sim_core/rng.h"

namespace forage::worker {
namespace {

sim::TrialConfig SmallTrial() {
  sim::TrialConfig c;
  c.algorithm = sim::Algorithm::kMpfa;
  c.robots = 4;
  c.targets = 32;
  c.length_seconds = 60;
  return c;
}

TEST_CASE("a genome x seed grid is the trials of each pair, at any thread count",
          "[worker][parallel_trials]") {
  const sim::TrialConfig config = SmallTrial();
  sim::Genome poor;
  poor.pss = 0.05;
  poor.usv = 1.2;
  const std::vector<sim::Genome> genomes = {sim::Genome{}, poor, sim::Genome{}};
  const std::vector<uint64_t> seeds = EvaluationSeeds(11, 3);
  REQUIRE(seeds.size() == 3);
  REQUIRE(seeds[1] == sim::TrialSeed(11, sim::kEvaluationSeedDomain, 1));
  for (int threads : {1, 2, 5}) {
    INFO("threads " << threads);
    const std::vector<sim::TrialResult> grid = RunTrialGrid(config, genomes, seeds, threads);
    REQUIRE(grid.size() == 9);
    for (size_t g = 0; g < genomes.size(); ++g) {
      for (size_t s = 0; s < seeds.size(); ++s) {
        const sim::TrialResult one = sim::RunTrial(config, genomes[g], seeds[s]);
        const sim::TrialResult& cell = grid[g * seeds.size() + s];
        REQUIRE(cell.ok());
        REQUIRE(cell.metrics.deliveries == one.metrics.deliveries);
        REQUIRE(cell.metrics.travel_seconds == one.metrics.travel_seconds);
      }
    }
  }
  REQUIRE(RunTrialGrid(config, {}, seeds, 2).empty());
  REQUIRE(RunTrialGrid(config, genomes, {}, 2).empty());
}

}  // namespace
}  // namespace forage::worker
