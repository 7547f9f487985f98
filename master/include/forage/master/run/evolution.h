// One evolution: the run's optimiser (optimiser.h: the GA or CMA-ES) driven
// generation by generation over an Evaluator, with every evaluation and checkpoint in a RunStore.
//
// Determinism: the optimiser's stream is seeded from the run seed alone and
// lives in the checkpoint; generation g's trial seeds are TrialSeed(run seed, g, i) for
// every genome (common random numbers); fitness values are used in
// (generation, individual) order, never arrival order. A run resumed from its
// store therefore continues exactly as if it had never stopped, and reuses the
// evaluations already stored for the generation in progress.
#ifndef FORAGE_MASTER_RUN_EVOLUTION_H_
#define FORAGE_MASTER_RUN_EVOLUTION_H_

#include <functional>
#include <string>

#include "forage/master/dispatch/evaluator.h"
#include "forage/master/optimiser/ga.h"
#include "forage/master/optimiser/optimiser.h"
#include "forage/master/store/run_store.h"
#include "forage/proto/wire.pb.h"

namespace forage::master {

// What the evolution tells its user (the CLI prints it).
struct ProgressListener {
  virtual ~ProgressListener() = default;
  // A generation starts: `reused` of `population` evaluations came from the store.
  virtual void GenerationStarted(int generation, int population, int reused) = 0;
  // One more evaluation of the generation in progress is done.
  virtual void EvaluationDone(int done, int population) = 0;
  // A generation is complete and checkpointed.
  virtual void GenerationDone(const GenerationStats& stats, double best_so_far, int evaluated_now,
                              StopReason stop) = 0;
};

class Evolution {
 public:
  // `store`, `evaluator` and `listener` must outlive the Evolution; listener may be null.
  Evolution(const GaParams& params, uint64_t seed, RunStore& store, Evaluator& evaluator,
            ProgressListener* listener);

  // Runs from the store's last checkpoint (or from the start) until the
  // stopping rule fires. False with *error on a failure; whatever was stored
  // stays stored.
  [[nodiscard]] bool Run(std::string* error);

  // The generation in progress (for messages after a failure).
  int generation() const { return generation_; }
  // At most this many generations after the first (an estimate for CMA-ES, for progress only).
  int generation_limit() const { return optimiser_->GenerationLimit(); }

 private:
  [[nodiscard]] bool Restore(std::string* error);
  [[nodiscard]] bool EvaluateGeneration(std::vector<double>* fitness, std::string* error);

  GaParams params_;
  uint64_t seed_;
  RunStore& store_;
  Evaluator& evaluator_;
  ProgressListener* listener_;

  std::unique_ptr<Optimiser> optimiser_;  // the one params_ names
  int generation_ = 0;
  bool has_best_ = false;
  pb::Genome best_genome_;
  double best_fitness_ = 0.0;
  int best_generation_ = 0, best_individual_ = 0;
  bool finished_ = false;
};

// Genome conversions for the master (which does not link the simulator).
pb::Genome ToProtoGenome(const sim::Genome& genome);
sim::Genome FromProtoGenome(const pb::Genome& genome);
// The GA settings of a config (the defaults of docs/ga.md where absent).
GaParams ParamsFromConfig(const pb::ExperimentConfig& config);
// The GA settings of the run in `store`, made from `config` (its stored
// config): those of the config, with the fitness count the run was made
// with (RunInfo::fitness_count), so that a run keeps the meaning of its
// stored fitness whatever later builds make of the config.
GaParams RunParams(const RunStore& store, const pb::ExperimentConfig& config);

}  // namespace forage::master

#endif  // FORAGE_MASTER_RUN_EVOLUTION_H_
