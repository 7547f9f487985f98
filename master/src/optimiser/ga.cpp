#include "forage/master/optimiser/ga.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace forage::master {

namespace {
constexpr int kRisd = 3;
constexpr int kRpd = 6;
}  // namespace

int64_t EvaluationBudget(const GaParams& params) {
  if (params.optimiser == OptimiserKind::kCmaEs && params.cma_es.evaluations > 0) {
    return params.cma_es.evaluations;
  }
  return static_cast<int64_t>(params.population) * (params.generations + 1);
}

double Reflect(double v, double lo, double hi) {
  const double range = hi - lo;
  if (!(range > 0.0)) return lo;
  // Reflection is periodic with period 2 x range.
  double t = std::fmod(v - lo, 2 * range);
  if (t < 0) t += 2 * range;
  return t <= range ? lo + t : hi - (t - range);
}

std::vector<sim::Genome> InitialPopulation(const GaParams& params, sim::Rng& rng) {
  std::vector<sim::Genome> population;
  population.reserve(static_cast<size_t>(params.population));
  const sim::GenomeBounds& b = params.bounds;
  for (int k = 0; k < params.population; ++k) {
    double genes[sim::kGenomeSize];
    for (int i = 0; i < sim::kGenomeSize; ++i) {
      if (i == kRisd) {
        genes[i] =
            Reflect(b.lower[i] + rng.Exponential(params.init_risd_rate), b.lower[i], b.upper[i]);
      } else if (i == kRpd) {
        genes[i] =
            Reflect(b.lower[i] + rng.Exponential(params.init_rpd_rate), b.lower[i], b.upper[i]);
      } else {
        genes[i] = rng.Uniform(b.lower[i], b.upper[i]);
      }
    }
    population.push_back(sim::GenomeFromArray(genes));
  }
  return population;
}

int Tournament(const std::vector<double>& fitness, int size, sim::Rng& rng) {
  const uint32_t n = static_cast<uint32_t>(fitness.size());
  int best = static_cast<int>(rng.Below(n));
  for (int k = 1; k < size; ++k) {
    const int other = static_cast<int>(rng.Below(n));
    if (fitness[static_cast<size_t>(other)] > fitness[static_cast<size_t>(best)]) best = other;
  }
  return best;
}

void UniformCrossover(sim::Genome& a, sim::Genome& b, double p, sim::Rng& rng) {
  double ga[sim::kGenomeSize], gb[sim::kGenomeSize];
  sim::GenomeToArray(a, ga);
  sim::GenomeToArray(b, gb);
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    if (rng.Uniform() < p) std::swap(ga[i], gb[i]);
  }
  a = sim::GenomeFromArray(ga);
  b = sim::GenomeFromArray(gb);
}

void Mutate(sim::Genome& genome, double p, double sd_fraction, const sim::GenomeBounds& bounds,
            sim::Rng& rng) {
  double genes[sim::kGenomeSize];
  sim::GenomeToArray(genome, genes);
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    if (rng.Uniform() < p) {
      const double range = bounds.upper[i] - bounds.lower[i];
      genes[i] = Reflect(genes[i] + rng.Normal(0.0, sd_fraction * range), bounds.lower[i],
                         bounds.upper[i]);
    }
  }
  genome = sim::GenomeFromArray(genes);
}

std::vector<int> RankByFitness(const std::vector<double>& fitness) {
  std::vector<int> order(fitness.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return fitness[static_cast<size_t>(a)] > fitness[static_cast<size_t>(b)];
  });
  return order;
}

std::vector<sim::Genome> NextGeneration(const GaParams& params,
                                        const std::vector<sim::Genome>& population,
                                        const std::vector<double>& fitness, sim::Rng& rng) {
  std::vector<sim::Genome> next;
  next.reserve(static_cast<size_t>(params.population));
  const std::vector<int> ranked = RankByFitness(fitness);
  for (int e = 0; e < params.elites && e < static_cast<int>(ranked.size()); ++e) {
    next.push_back(population[static_cast<size_t>(ranked[static_cast<size_t>(e)])]);
  }
  while (static_cast<int>(next.size()) < params.population) {
    sim::Genome a =
        population[static_cast<size_t>(Tournament(fitness, params.tournament_size, rng))];
    sim::Genome b =
        population[static_cast<size_t>(Tournament(fitness, params.tournament_size, rng))];
    UniformCrossover(a, b, params.crossover_swap_probability, rng);
    Mutate(a, params.mutation_probability, params.mutation_sd_fraction, params.bounds, rng);
    Mutate(b, params.mutation_probability, params.mutation_sd_fraction, params.bounds, rng);
    next.push_back(a);
    if (static_cast<int>(next.size()) < params.population) next.push_back(b);
  }
  return next;
}

GenerationStats ComputeStats(int generation, const std::vector<sim::Genome>& population,
                             const std::vector<double>& fitness, const sim::GenomeBounds& bounds) {
  GenerationStats s;
  s.generation = generation;
  const size_t n = fitness.size();
  if (n == 0) return s;
  const std::vector<int> ranked = RankByFitness(fitness);
  s.best_individual = ranked.front();
  s.best = fitness[static_cast<size_t>(ranked.front())];
  s.worst = fitness[static_cast<size_t>(ranked.back())];
  double sum = 0.0;
  for (double f : fitness) sum += f;
  s.mean = sum / static_cast<double>(n);
  double sq = 0.0;
  for (double f : fitness) sq += (f - s.mean) * (f - s.mean);
  s.sd = std::sqrt(sq / static_cast<double>(n));
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    const double range = bounds.upper[i] - bounds.lower[i];
    if (!(range > 0.0)) continue;
    double mean = 0.0;
    std::vector<double> genes(n);
    for (size_t k = 0; k < n; ++k) {
      double g[sim::kGenomeSize];
      sim::GenomeToArray(population[k], g);
      genes[k] = g[i];
      mean += g[i];
    }
    mean /= static_cast<double>(n);
    double var = 0.0;
    for (double g : genes) var += (g - mean) * (g - mean);
    s.diversity = std::max(s.diversity, std::sqrt(var / static_cast<double>(n)) / range);
  }
  return s;
}

double ConvergenceRatio(const GenerationStats& stats) {
  if (stats.best > 0.0) return stats.mean / stats.best;
  return stats.mean == stats.best ? 1.0 : 0.0;
}

StopReason ShouldStop(const GaParams& params, const GenerationStats& stats) {
  if (stats.diversity <= params.diversity_threshold &&
      ConvergenceRatio(stats) >= params.convergence_ratio) {
    return StopReason::kConverged;
  }
  if (stats.generation >= params.generations) return StopReason::kGenerationLimit;
  return StopReason::kContinue;
}

const char* StopReasonText(StopReason reason) {
  switch (reason) {
    case StopReason::kConverged:
      return "converged (diversity and mean/best)";
    case StopReason::kGenerationLimit:
      return "generation limit";
    case StopReason::kEvaluationBudget:
      return "evaluation budget";
    case StopReason::kRestartsUsed:
      return "converged with every restart used";
    case StopReason::kContinue:
      break;
  }
  return "";
}

}  // namespace forage::master
