#include "ga_optimiser.h"

#include "forage/proto/convert.h"

namespace forage::master {

namespace {
// The GA stream's domain, apart from every trial seed domain.
constexpr uint64_t kGaStream = 0x6A5E000000000000ull;
}  // namespace

GaOptimiser::GaOptimiser(const GaParams& params, uint64_t run_seed)
    : params_(params), run_seed_(run_seed), rng_(sim::MixSeed(run_seed, kGaStream)) {}

void GaOptimiser::Start() {
  rng_ = sim::Rng(sim::MixSeed(run_seed_, kGaStream));
  population_ = InitialPopulation(params_, rng_);
  next_.clear();
}

bool GaOptimiser::Restore(const pb::Checkpoint& cp, std::string* error) {
  if (cp.rng_state_size() != 4 || cp.has_cma_es()) {
    *error = "the checkpoint of generation " + std::to_string(cp.generation()) +
             (cp.has_cma_es() ? " is a CMA-ES run's, and the config names the GA"
                              : " has no GA stream state");
    return false;
  }
  uint64_t state[4];
  for (int i = 0; i < 4; ++i) state[i] = cp.rng_state(i);
  rng_.SetState(state);
  population_.clear();
  for (const pb::Genome& g : cp.next_population()) population_.push_back(proto::ToGenome(g));
  if (static_cast<int>(population_.size()) != params_.population) {
    *error = "the checkpoint holds " + std::to_string(population_.size()) +
             " genomes, the config's population is " + std::to_string(params_.population);
    return false;
  }
  return true;
}

StopReason GaOptimiser::Tell(const GenerationStats& stats, const std::vector<double>& fitness) {
  const StopReason stop = ShouldStop(params_, stats);
  next_.clear();
  if (stop == StopReason::kContinue) {
    next_ = NextGeneration(params_, population_, fitness, rng_);
    population_ = next_;
  }
  return stop;
}

void GaOptimiser::SaveState(pb::Checkpoint* cp) const {
  for (const sim::Genome& g : next_) *cp->add_next_population() = proto::FromGenome(g);
  uint64_t state[4];
  rng_.GetState(state);
  for (uint64_t w : state) cp->add_rng_state(w);
}

}  // namespace forage::master
