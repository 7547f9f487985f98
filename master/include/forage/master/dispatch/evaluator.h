// The master's only view of simulation: an Evaluator takes a batch of genomes
// of one generation and reports each one's trials as they complete. The GA
// never links the simulator; it sees this interface, implemented by the
// ZeroMQ dispatcher (remote or local worker processes) and by a fake in tests.
#ifndef FORAGE_MASTER_DISPATCH_EVALUATOR_H_
#define FORAGE_MASTER_DISPATCH_EVALUATOR_H_

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "forage/proto/forage.pb.h"
#include "forage/proto/wire.pb.h"
#include "forage/sim_core/config.h"

namespace forage::master {

// The generation number of validation tasks on the wire (task ids), above
// every GA generation (at most 1e6); the stored rows are keyed by the
// candidate's own generation and individual instead.
inline constexpr int kValidationTaskGeneration = 0x7FFFFFF0;

struct EvalTask {
  int generation = 0;
  int individual = 0;
  pb::Genome genome;
  std::vector<uint64_t> seeds;  // one trial per seed, in order
};

struct EvalResult {
  int generation = 0;
  int individual = 0;
  double fitness = 0.0;         // MeanFitness of the trials
  pb::TrialMetricsList trials;  // by trial index
  std::string worker;           // display only
  double seconds = 0.0;         // display only
  // A result already given for this task was outvoted by two others: this one
  // replaces it (it comes before the batch ends).
  bool replaces = false;
};

// Called once per task, in arrival order (again, with `replaces`, for an
// accepted result that was outvoted); must store or copy what it keeps.
// Returning false (with *error set) aborts the batch.
using ResultSink = std::function<bool(const EvalResult& result, std::string* error)>;

class Evaluator {
 public:
  virtual ~Evaluator() = default;
  // Evaluates every task; calls `sink` for each result. Returns false with
  // *error on a failure that ends the run (a task failed too often, the sink
  // failed, or an interrupt).
  [[nodiscard]] virtual bool Evaluate(const std::vector<EvalTask>& tasks, const ResultSink& sink,
                                      std::string* error) = 0;
};

// A trial's fitness: the count the run's model.fitness_count names
// (deliveries unless a profile or the config says pickups).
int32_t TrialFitness(const pb::TrialMetrics& trial, sim::FitnessCount count);
// Fitness of a result: the mean of its trials' TrialFitness, summed in trial
// order so that every evaluator computes it bit for bit the same way.
double MeanFitness(const pb::TrialMetricsList& trials, sim::FitnessCount count);
// The sample standard deviation (n - 1) of the trials' fitness about
// MeanFitness(); 0 with fewer than two trials.
double FitnessSd(const pb::TrialMetricsList& trials, sim::FitnessCount count);

}  // namespace forage::master

#endif  // FORAGE_MASTER_DISPATCH_EVALUATOR_H_
