// The validation step of a run (docs/ga.md, Validation): after the last
// generation, the run's best `validation_candidates` distinct genomes by GA
// fitness are evaluated again on `validation_trials` fresh placements, the
// same placements for each, and the exported best genome is the one with the
// highest validated mean. The GA's best fitness is the maximum of many noisy
// estimates and is biased upwards (the winner's curse); the validated means
// are not. Everything here is a function of the store and the config, so a
// resumed run validates exactly as an uninterrupted one.
#ifndef FORAGE_MASTER_RUN_VALIDATION_H_
#define FORAGE_MASTER_RUN_VALIDATION_H_

#include <cstdint>
#include <string>
#include <vector>

#include "forage/master/dispatch/evaluator.h"
#include "forage/master/optimiser/ga.h"
#include "forage/master/store/run_store.h"

namespace forage::master {

struct ValidationCandidate {
  int rank = 0;        // 0 = the highest GA fitness
  int generation = 0;  // the evaluation it was chosen from
  int individual = 0;
  double fitness = 0.0;  // its GA fitness there
  std::string genome;    // serialized forage.pb.Genome
};

// The validation trials of the run in `store`: params.validation_trials, or 0
// (no validation step) for a store made before there was one.
int ValidationTrials(const RunStore& store, const GaParams& params);

// Trial i of every candidate: TrialSeed(run_seed, kValidationSeedDomain, i).
std::vector<uint64_t> ValidationSeeds(uint64_t run_seed, int trials);

// The `count` candidates (fewer when the run has fewer distinct genomes).
[[nodiscard]] bool ChooseCandidates(RunStore& store, int count,
                                    std::vector<ValidationCandidate>* out, std::string* error);

struct ValidatedCandidate {
  ValidationCandidate candidate;
  bool validated = false;  // its validation row is stored
  // Of its fitness counts over the validation trials: mean, sample sd, and the
  // two-sided 95 % t interval of the mean (equal to the mean with one trial,
  // where no interval exists: has_ci() is false and reports leave it out).
  double mean = 0.0, sd = 0.0, ci95_low = 0.0, ci95_high = 0.0;
  int trials = 0;
  bool has_ci() const { return trials > 1; }
};

// ", 95 % CI [LOW, HIGH]" of `v`, to 3 decimals; "" when it has none.
std::string CiText(const ValidatedCandidate& v);

struct ValidationSummary {
  std::vector<ValidatedCandidate> candidates;  // by rank
  bool complete = false;                       // every candidate validated
  int winner = -1;  // when complete: the highest mean, the lower rank on a tie
};

// The params.validation_candidates candidates of the run in `store` and what
// the stored validation rows say of them, each trial scored by
// params.fitness_count. False when the store cannot be read or a stored row
// does not belong to a candidate.
[[nodiscard]] bool SummarizeValidation(RunStore& store, const GaParams& params,
                                       ValidationSummary* out, std::string* error);

// The best genome of a run as every export and `status` give it: the
// validation's winner once the validation step is done, else the highest GA
// fitness so far (the last generation's best so far).
struct RunBest {
  pb::Genome genome;
  double fitness = 0.0;       // its GA fitness
  int generation = 0;         // the generation it was evaluated in
  int validation_trials = 0;  // ValidationTrials(): 0 when the run has no validation step
  // Summarized once every generation is stored, when the run validates.
  ValidationSummary validation;

  bool validated() const { return validation.complete; }
  // The run validates but has not finished doing so: `genome` is by fitness for now.
  bool validation_pending() const { return validation_trials > 0 && !validation.complete; }
  // REQUIRES: validated().
  const ValidatedCandidate& winner() const {
    return validation.candidates[static_cast<size_t>(validation.winner)];
  }
};

// The best genome of the run in `store`, whose stored generations are
// `history`. REQUIRES: !history.empty().
[[nodiscard]] bool FindRunBest(RunStore& store, const GaParams& params,
                               const std::vector<GenerationRecord>& history, RunBest* out,
                               std::string* error);

// Runs the validation step of a run whose generations are all stored: the
// candidates not yet validated are evaluated by `evaluator` on
// ValidationSeeds(run_seed, params.validation_trials), and each result is
// stored as it comes. Does nothing when ValidationTrials() is 0. False with
// *error ("validation: ...") when the evaluator fails or leaves a candidate
// unvalidated.
[[nodiscard]] bool RunValidation(const GaParams& params, uint64_t run_seed, RunStore& store,
                                 Evaluator& evaluator, std::string* error);

}  // namespace forage::master

#endif  // FORAGE_MASTER_RUN_VALIDATION_H_
