// IPOP-CMA-ES (docs/optimisers.md) behind the Optimiser interface: the
// distribution of cma_es.h on the genes normalised to [0, 1], with
//  - bounds by reflection: a sample is a point of R^7 that is mirrored into
//    [0, 1] per gene to give the genome evaluated, so no genome out of bounds
//    is ever evaluated, and the distribution learns from its unmirrored
//    samples (repairing them instead would bias the step-size paths);
//  - the distribution's mean evaluated every generation as individual 0 on
//    the generation's common trial seeds, beside lambda samples (1 ...
//    lambda): the estimate CMA-ES recommends under noise, and a candidate of
//    the validation step; its fitness does not steer the distribution;
//  - restarts with the population times population_growth (IPOP) when the
//    distribution has converged in the GA's sense (every gene's sampling
//    standard deviation at most ga.diversity_threshold of its range, and the
//    generation's mean / best at least ga.convergence_ratio), when its
//    fitness stagnates, or when C is ill-conditioned;
//  - a stop before a generation that would exceed the evaluation budget, or
//    when a restart is due and none is left.
// Each start's mean is drawn from the GA's initial distribution.
#ifndef FORAGE_MASTER_OPTIMISER_CMA_ES_OPTIMISER_H_
#define FORAGE_MASTER_OPTIMISER_CMA_ES_OPTIMISER_H_

#include "forage/master/optimiser/cma_es.h"
#include "forage/master/optimiser/optimiser.h"

namespace forage::master {

class CmaEsOptimiser final : public Optimiser {
 public:
  CmaEsOptimiser(const GaParams& params, uint64_t run_seed);

  void Start() override;
  [[nodiscard]] bool Restore(const pb::Checkpoint& cp, std::string* error) override;
  const std::vector<sim::Genome>& Ask() const override { return population_; }
  StopReason Tell(const GenerationStats& stats, const std::vector<double>& fitness) override;
  void SaveState(pb::Checkpoint* cp) const override;
  int GenerationLimit() const override;

  // The genome a point of R^7 (normalised genes, before reflection) stands for.
  sim::Genome Phenotype(const CmaEs::Vector& x) const;

 private:
  // A new distribution of `lambda` samples about a point of the GA's initial distribution.
  void StartDistribution(int lambda);
  // New samples from the distribution, and the generation they make.
  void SamplePopulation();
  // The generation of the distribution's mean and its current samples.
  void BuildPopulation();
  // Why the distribution should restart after this generation; "" if it should not.
  std::string RestartReason(const GenerationStats& stats) const;

  GaParams params_;
  uint64_t run_seed_;
  sim::Rng rng_;
  CmaEs cma_;
  int restart_ = 0;
  int start_generation_ = 0;
  int64_t evaluations_ = 0;
  std::vector<double> generation_best_, generation_median_;  // of this start
  std::string event_;
  // What the generation just told was sampled with.
  CmaEs::Vector sampled_mean_ = CmaEs::Vector::Zero();
  double sampled_sigma_ = 0;
  int sampled_lambda_ = 0;
  std::vector<sim::Genome> population_;
  bool has_next_ = false;
};

// lambda = 4 + floor(3 ln n), CMA-ES's default population for n genes.
int DefaultCmaEsLambda();

}  // namespace forage::master

#endif  // FORAGE_MASTER_OPTIMISER_CMA_ES_OPTIMISER_H_
