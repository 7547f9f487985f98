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

}  // namespace forage::master
