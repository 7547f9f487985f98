// The paper's GA (ga.h) behind the Optimiser interface, exactly as the
// Evolution ran it before there was an interface: the same stream, the same
// draws in the same order, the same checkpoint fields, so that every GA run
// keeps its pinned history.
#ifndef FORAGE_MASTER_OPTIMISER_GA_OPTIMISER_H_
#define FORAGE_MASTER_OPTIMISER_GA_OPTIMISER_H_

#include "forage/master/optimiser/optimiser.h"

namespace forage::master {

class GaOptimiser final : public Optimiser {
 public:
  GaOptimiser(const GaParams& params, uint64_t run_seed);

  void Start() override;
  [[nodiscard]] bool Restore(const pb::Checkpoint& cp, std::string* error) override;
  const std::vector<sim::Genome>& Ask() const override { return population_; }
  StopReason Tell(const GenerationStats& stats, const std::vector<double>& fitness) override;
  void SaveState(pb::Checkpoint* cp) const override;
  int GenerationLimit() const override { return params_.generations; }

 private:
  GaParams params_;
  uint64_t run_seed_;
  sim::Rng rng_;
  std::vector<sim::Genome> population_;
  std::vector<sim::Genome> next_;
};

}  // namespace forage::master

#endif  // FORAGE_MASTER_OPTIMISER_GA_OPTIMISER_H_
