// The genetic algorithm (docs/ga.md): binary tournament selection with
// replacement, uniform crossover, per-gene Gaussian mutation reflected at the
// bounds, one re-evaluated elite, and the diversity + mean/best stopping rule.
//
// Every random draw comes from the one Rng the caller passes in (the master's
// GA stream, whose state is checkpointed), in a fixed order, so the same state
// and the same fitness values always breed the same next generation.
#ifndef FORAGE_MASTER_OPTIMISER_GA_H_
#define FORAGE_MASTER_OPTIMISER_GA_H_

#include <cstdint>
#include <vector>

#include "forage/sim_core/config.h"
#include "forage/sim_core/rng.h"

namespace forage::master {

// CMA-ES's own settings (pb::CmaEsSettings, docs/optimisers.md); the rest
// of its settings are GaParams' (budget, trials, thresholds, initialisation).
struct CmaEsParams {
  int population = 0;          // samples per generation of the first start; 0 = 4 + floor(3 ln n)
  double initial_sigma = 0.3;  // on genes normalised to [0, 1]
  int max_restarts = 9;
  double population_growth = 2.0;
  int64_t evaluations = 0;  // the budget; 0 = population x (generations + 1)
};

enum class OptimiserKind { kGa, kCmaEs };

// "GA" or "CMA-ES", as status and the run report name the optimiser.
inline const char* OptimiserName(OptimiserKind kind) {
  return kind == OptimiserKind::kCmaEs ? "CMA-ES" : "GA";
}

// A run's optimiser settings: the GA's, and beside them which optimiser
// breeds (the GA unless the config says otherwise) with CMA-ES's own.
struct GaParams {
  int population = 50;
  int generations = 100;                    // at most this many after the initial generation 0
  int trials = 8;                           // trials per evaluation
  double crossover_swap_probability = 0.5;  // per gene
  double mutation_probability = 0.05;       // per gene
  double mutation_sd_fraction = 0.02;       // sd = this x (upper - lower)
  int elites = 1;                           // copied unchanged, re-evaluated
  double diversity_threshold = 0.04;
  double convergence_ratio = 0.95;  // mean / best
  int tournament_size = 2;
  double init_risd_rate = 5.0;  // RISD ~ Exponential(rate) at initialisation
  double init_rpd_rate = 10.0;  // RPD ~ Exponential(rate) at initialisation
  int validation_trials = 32;   // 0: no validation step
  int validation_candidates = 5;
  sim::GenomeBounds bounds;
  // What a trial's fitness counts (the config's model.fitness_count, or its
  // profile's): validation and the run's checks score trials by it.
  sim::FitnessCount fitness_count = sim::FitnessCount::kDeliveries;
  OptimiserKind optimiser = OptimiserKind::kGa;
  CmaEsParams cma_es;
};

// The evaluations a run may spend: the GA's population x (generations + 1),
// or CMA-ES's own budget when it sets one.
int64_t EvaluationBudget(const GaParams& params);

// Folds v into [lo, hi] by reflection at the bounds (repeatedly, for a value
// more than one range away); lo == hi gives lo.
double Reflect(double v, double lo, double hi);

// The initial population: uniform within the bounds, except RISD and RPD
// drawn from exponentials (the paper's scheme) and folded into the bounds.
std::vector<sim::Genome> InitialPopulation(const GaParams& params, sim::Rng& rng);

// Index of the winner of a tournament of `size` uniform draws with
// replacement: the highest fitness, the earliest draw on a tie.
int Tournament(const std::vector<double>& fitness, int size, sim::Rng& rng);

// Swaps each gene of a and b with probability p.
void UniformCrossover(sim::Genome& a, sim::Genome& b, double p, sim::Rng& rng);

// Each gene with probability p gets N(0, sd_fraction x range) added, then is
// reflected into its bounds.
void Mutate(sim::Genome& genome, double p, double sd_fraction, const sim::GenomeBounds& bounds,
            sim::Rng& rng);

// Indices of the population sorted by fitness, best first; ties keep index order.
std::vector<int> RankByFitness(const std::vector<double>& fitness);

// Breeds the next generation from an evaluated one: the `elites` best copied
// unchanged first, then pairs of children of tournament winners, crossed over
// and mutated, until the population is full (the last pair's second child is
// dropped when one place is left).
std::vector<sim::Genome> NextGeneration(const GaParams& params,
                                        const std::vector<sim::Genome>& population,
                                        const std::vector<double>& fitness, sim::Rng& rng);

struct GenerationStats {
  int generation = 0;
  double best = 0.0;
  double mean = 0.0;
  double worst = 0.0;
  double sd = 0.0;         // of fitness, population (ddof 0)
  double diversity = 0.0;  // max over genes of population sd / gene range
  int best_individual = 0;
};

// Statistics of an evaluated generation.
GenerationStats ComputeStats(int generation, const std::vector<sim::Genome>& population,
                             const std::vector<double>& fitness, const sim::GenomeBounds& bounds);

// mean / best, with 0/0 = 1 (a population that all scores 0 has converged in
// fitness) and a positive mean over a non-positive best = 0.
double ConvergenceRatio(const GenerationStats& stats);

enum class StopReason {
  kContinue,
  kGenerationLimit,
  kConverged,
  kEvaluationBudget,  // CMA-ES: the next generation would exceed the budget
  kRestartsUsed,      // CMA-ES: converged or stagnated with every restart used
};

// The words a run store keeps for a stop: "" (kContinue), "generation limit",
// "converged (diversity and mean/best)", "evaluation budget", "converged
// with every restart used".
const char* StopReasonText(StopReason reason);

// The stopping rule (docs/ga.md): stop after generation `generations`, or when
// diversity <= threshold and mean / best >= ratio.
StopReason ShouldStop(const GaParams& params, const GenerationStats& stats);

}  // namespace forage::master

#endif  // FORAGE_MASTER_OPTIMISER_GA_H_
