#include "forage/sim_core/rng.h"
#include "forage/sim_core/world.h"

namespace forage::sim {

TrialResult RunTrial(const TrialConfig& config, const Genome& genome, uint64_t seed) {
  TrialResult result;
  std::unique_ptr<World> world = World::Create(config, genome, seed, &result.error);
  if (!world) return result;
  world->RunToEnd();
  result.metrics = world->Metrics();
  return result;
}

}  // namespace forage::sim
