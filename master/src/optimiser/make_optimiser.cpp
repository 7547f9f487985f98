#include "cma_es_optimiser.h"
#include "forage/master/optimiser/optimiser.h"
#include "ga_optimiser.h"

namespace forage::master {

std::unique_ptr<Optimiser> MakeOptimiser(const GaParams& params, uint64_t run_seed) {
  switch (params.optimiser) {
    case OptimiserKind::kCmaEs:
      return std::make_unique<CmaEsOptimiser>(params, run_seed);
    case OptimiserKind::kGa:
      break;
  }
  return std::make_unique<GaOptimiser>(params, run_seed);
}

bool ReadCmaEsGeneration(const pb::Checkpoint& cp, int generation, CmaEsGeneration* out) {
  if (!cp.has_cma_es() || cp.population_size() == 0) return false;
  const pb::CmaEsState& state = cp.cma_es();
  out->evaluations = cp.population_size();
  out->sigma = state.sampled_sigma();
  // The state is the one after the generation: a restart it decided on has
  // begun a new start with the next generation.
  out->restart = state.start_generation() > generation ? state.restart() - 1 : state.restart();
  out->mean = cp.population(0);
  return true;
}

}  // namespace forage::master
