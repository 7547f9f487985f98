#include "experiment_checks.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "forage/common/decimal.h"
#include "forage/proto/convert.h"
#include "forage/proto/protocol.h"

namespace forage::proto {

namespace {

std::string Num(double v) { return common::ShortestDecimal(v); }

class Problems {
 public:
  void Add(std::string field, std::string message) {
    list_.push_back({std::move(field), std::move(message)});
  }
  void Within(const std::string& field, int v, int lowest, int highest) {
    if (!(v >= lowest && v <= highest)) {
      Add(field, "must be within [" + std::to_string(lowest) + ", " + std::to_string(highest) +
                     "] (got " + std::to_string(v) + ")");
    }
  }
  // The double checks are written so that NaN fails them too.
  void InRange(const std::string& field, double v, double lo, double hi) {
    if (!(v >= lo && v <= hi)) {
      Add(field, "must be within [" + Num(lo) + ", " + Num(hi) + "] (got " + Num(v) + ")");
    }
  }
  void FiniteNonNegative(const std::string& field, double v) {
    if (!(std::isfinite(v) && v >= 0)) Add(field, "must be finite and >= 0 (got " + Num(v) + ")");
  }
  void FinitePositive(const std::string& field, double v) {
    if (!(std::isfinite(v) && v > 0)) Add(field, "must be finite and > 0 (got " + Num(v) + ")");
  }

  std::vector<sim::ConfigProblem> Take() { return std::move(list_); }

 private:
  std::vector<sim::ConfigProblem> list_;
};

// Returns true when every gene has finite bounds with lower < upper.
bool CheckBounds(const pb::GenomeBounds& message, Problems* problems) {
  const sim::GenomeBounds bounds = ToBounds(message);
  const auto written = [&message](const std::string& name) {
    return message.GetReflection()->HasField(message,
                                             message.GetDescriptor()->FindFieldByName(name));
  };
  bool usable = true;
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    const std::string gene = sim::kGeneNames[i];
    const std::string lower = "ga.bounds." + gene + "_lower";
    const std::string upper = "ga.bounds." + gene + "_upper";
    const double lo = bounds.lower[i];
    const double hi = bounds.upper[i];
    if (!std::isfinite(lo)) problems->Add(lower, "must be finite (got " + Num(lo) + ")");
    if (!std::isfinite(hi)) problems->Add(upper, "must be finite (got " + Num(hi) + ")");
    if (!std::isfinite(lo) || !std::isfinite(hi)) {
      usable = false;
    } else if (!(lo < hi)) {
      // Name the bound the user wrote; the other one is a default.
      const bool only_upper_written = written(gene + "_upper") && !written(gene + "_lower");
      problems->Add(only_upper_written ? upper : lower,
                    "the lower bound of " + gene + " (" + Num(lo) +
                        ") must be smaller than its upper bound (" + Num(hi) + ")");
      usable = false;
    }
  }
  return usable;
}

void CheckGa(const pb::GaSettings& ga, Problems* problems) {
  problems->Within("ga.population", ga.population(), 2, kMaxPopulation);
  problems->Within("ga.generations", ga.generations(), 0, kMaxGenerations);
  problems->Within("ga.trials", ga.trials(), 1, kMaxTrialsPerTask);
  problems->InRange("ga.crossover_swap_probability", ga.crossover_swap_probability(), 0, 1);
  problems->InRange("ga.mutation_probability", ga.mutation_probability(), 0, 1);
  problems->FiniteNonNegative("ga.mutation_sd_fraction", ga.mutation_sd_fraction());
  if (!(ga.elites() >= 0 && ga.elites() < ga.population())) {
    problems->Add("ga.elites", "must be within [0, population) = [0, " +
                                   std::to_string(ga.population()) + ") (got " +
                                   std::to_string(ga.elites()) + ")");
  }
  problems->FiniteNonNegative("ga.diversity_threshold", ga.diversity_threshold());
  problems->InRange("ga.convergence_ratio", ga.convergence_ratio(), 0, 1);
  problems->Within("ga.tournament_size", ga.tournament_size(), 1, std::max(1, ga.population()));
  problems->FinitePositive("ga.init_risd_rate", ga.init_risd_rate());
  problems->FinitePositive("ga.init_rpd_rate", ga.init_rpd_rate());
  problems->Within("ga.validation_trials", ga.validation_trials(), 0, kMaxTrialsPerTask);
  problems->Within("ga.validation_candidates", ga.validation_candidates(), 1, kMaxPopulation);
}

void CheckOptimiser(const pb::OptimiserSettings& optimiser, Problems* problems) {
  const pb::CmaEsSettings& cma = optimiser.cma_es();
  if (cma.population() != 0) {
    problems->Within("optimiser.cma_es.population", cma.population(), 2, kMaxPopulation);
  }
  if (!(cma.initial_sigma() > 0 && cma.initial_sigma() <= 1)) {
    problems->Add("optimiser.cma_es.initial_sigma",
                  "must be within (0, 1] (got " + Num(cma.initial_sigma()) + ")");
  }
  problems->Within("optimiser.cma_es.max_restarts", cma.max_restarts(), 0, 1000);
  problems->InRange("optimiser.cma_es.population_growth", cma.population_growth(), 1, 100);
  if (cma.evaluations() < 0) {
    problems->Add("optimiser.cma_es.evaluations",
                  "must be >= 0 (got " + std::to_string(cma.evaluations()) + ")");
  }
}

}  // namespace

std::vector<sim::ConfigProblem> CheckExperiment(const pb::ExperimentConfig& config) {
  Problems problems;
  problems.Within("trials", config.trials(), 1, kMaxTrialsPerTask);
  // sim_core ignores them for a CPFA (one nest at the origin): say so rather
  // than run something other than what the file describes.
  if (config.algorithm() == pb::CPFA && config.nest_positions_size() > 0) {
    problems.Add("nest_positions", "is for MPFA only: a CPFA has one nest at (0, 0)");
  }
  CheckGa(config.ga(), &problems);
  CheckOptimiser(config.optimiser(), &problems);
  if (CheckBounds(config.ga().bounds(), &problems)) {
    for (sim::ConfigProblem& p :
         sim::Validate(ToGenome(config.genome()), ToBounds(config.ga().bounds()))) {
      problems.Add("genome." + p.field, p.message + " (the GA bounds, ga.bounds)");
    }
  }
  // What a worker sends back must fit in one message.
  for (const auto& [field, trials] :
       {std::pair<const char*, int>{"ga.trials", config.ga().trials()},
        {"ga.validation_trials", config.ga().validation_trials()},
        {"trials", config.trials()}}) {
    const double bytes = EstimatedResultBytes(config, trials);
    // Within every field's bounds a result stays far below 1e18 bytes; beyond,
    // the field out of bounds (a length of inf, say) is the problem to report,
    // and the estimate would not even convert to an integer.
    if (!(bytes < 1e18)) continue;
    if (trials >= 1 && bytes > static_cast<double>(kMaxMessageBytes)) {
      problems.Add(field, "a result of " + std::to_string(trials) + " trials of " +
                              std::to_string(config.robots()) + " robots would be about " +
                              std::to_string(static_cast<int64_t>(bytes / (1 << 20))) +
                              " MiB, more than a message may hold (" +
                              std::to_string(kMaxMessageBytes >> 20) + " MiB)");
    }
  }
  return problems.Take();
}

}  // namespace forage::proto
