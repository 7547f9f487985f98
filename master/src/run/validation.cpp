#include "forage/master/run/validation.h"

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <map>
#include <utility>

#include "forage/proto/wire.pb.h"
#include "forage/sim_core/rng.h"

namespace forage::master {

int ValidationTrials(const RunStore& store, const GaParams& params) {
  return store.has_validations() ? params.validation_trials : 0;
}

std::vector<uint64_t> ValidationSeeds(uint64_t run_seed, int trials) {
  std::vector<uint64_t> seeds;
  for (int i = 0; i < trials; ++i) {
    seeds.push_back(sim::TrialSeed(run_seed, sim::kValidationSeedDomain, static_cast<uint64_t>(i)));
  }
  return seeds;
}

bool ChooseCandidates(RunStore& store, int count, std::vector<ValidationCandidate>* out,
                      std::string* error) {
  std::vector<RankedEvaluation> ranked;
  if (!store.RankedEvaluations(count, &ranked, error)) return false;
  out->clear();
  for (size_t i = 0; i < ranked.size(); ++i) {
    ValidationCandidate c;
    c.rank = static_cast<int>(i);
    c.generation = ranked[i].generation;
    c.individual = ranked[i].individual;
    c.fitness = ranked[i].fitness;
    c.genome = std::move(ranked[i].genome);
    out->push_back(std::move(c));
  }
  return true;
}

namespace {

void Describe(const pb::TrialMetricsList& trials, sim::FitnessCount count, ValidatedCandidate* v) {
  const int n = trials.trials_size();
  v->trials = n;
  v->mean = MeanFitness(trials, count);
  v->sd = FitnessSd(trials, count);
  const double half =
      n > 1 ? boost::math::quantile(boost::math::students_t(n - 1), 0.975) * v->sd / std::sqrt(n)
            : 0.0;
  v->ci95_low = v->mean - half;
  v->ci95_high = v->mean + half;
}

}  // namespace

std::string CiText(const ValidatedCandidate& v) {
  if (!v.has_ci()) return "";
  return fmt::format(", 95 % CI [{:.3f}, {:.3f}]", v.ci95_low, v.ci95_high);
}

bool SummarizeValidation(RunStore& store, const GaParams& params, ValidationSummary* out,
                         std::string* error) {
  *out = ValidationSummary{};
  std::vector<ValidationCandidate> chosen;
  std::vector<EvaluationRecord> rows;
  if (!ChooseCandidates(store, params.validation_candidates, &chosen, error) ||
      !store.LoadValidations(&rows, error)) {
    return false;
  }
  std::map<std::pair<int, int>, const EvaluationRecord*> by_source;
  for (const EvaluationRecord& r : rows) by_source[{r.generation, r.individual}] = &r;
  out->complete = !chosen.empty();
  for (const ValidationCandidate& c : chosen) {
    ValidatedCandidate v;
    v.candidate = c;
    const auto it = by_source.find({c.generation, c.individual});
    if (it != by_source.end()) {
      pb::TrialMetricsList trials;
      const std::string row = store.path() + ": the validation row of generation " +
                              std::to_string(c.generation) + ", individual " +
                              std::to_string(c.individual);
      if (it->second->genome != c.genome) {
        *error = row + " is not of the candidate's genome";
        return false;
      }
      if (!trials.ParseFromString(it->second->trials)) {
        *error = row + ": its trials do not parse";
        return false;
      }
      v.validated = true;
      Describe(trials, params.fitness_count, &v);
      by_source.erase(it);
    }
    out->complete = out->complete && v.validated;
    out->candidates.push_back(std::move(v));
  }
  if (!by_source.empty()) {
    const auto& [key, row] = *by_source.begin();
    *error = store.path() + ": a validation row (generation " + std::to_string(key.first) +
             ", individual " + std::to_string(key.second) + ") belongs to no candidate";
    return false;
  }
  if (out->complete) {
    out->winner = 0;
    for (size_t i = 1; i < out->candidates.size(); ++i) {
      if (out->candidates[i].mean > out->candidates[static_cast<size_t>(out->winner)].mean) {
        out->winner = static_cast<int>(i);
      }
    }
  }
  return true;
}

bool FindRunBest(RunStore& store, const GaParams& params,
                 const std::vector<GenerationRecord>& history, RunBest* out, std::string* error) {
  *out = RunBest{};
  const GenerationRecord& last = history.back();
  if (!out->genome.ParseFromString(last.best_so_far_genome)) {
    *error = store.path() + ": the stored best genome is unreadable";
    return false;
  }
  out->fitness = last.best_so_far;
  out->generation = last.best_so_far_generation;
  out->validation_trials = ValidationTrials(store, params);
  const bool generations_done = !last.stop_reason.empty();
  if (out->validation_trials == 0 || !generations_done) return true;
  if (!SummarizeValidation(store, params, &out->validation, error)) {
    return false;
  }
  if (!out->validated()) return true;
  const ValidatedCandidate& w = out->winner();
  if (!out->genome.ParseFromString(w.candidate.genome)) {
    *error = store.path() + ": the validated genome is unreadable";
    return false;
  }
  out->fitness = w.candidate.fitness;
  out->generation = w.candidate.generation;
  return true;
}

bool RunValidation(const GaParams& params, uint64_t run_seed, RunStore& store, Evaluator& evaluator,
                   std::string* error) {
  if (ValidationTrials(store, params) == 0) return true;
  ValidationSummary summary;
  if (!SummarizeValidation(store, params, &summary, error)) return false;
  const std::vector<uint64_t> seeds = ValidationSeeds(run_seed, params.validation_trials);
  std::vector<EvalTask> tasks;
  for (const ValidatedCandidate& v : summary.candidates) {
    if (v.validated) continue;
    EvalTask t;
    t.generation = kValidationTaskGeneration;
    t.individual = v.candidate.rank;
    if (!t.genome.ParseFromString(v.candidate.genome)) {
      *error = store.path() + ": the genome of candidate " + std::to_string(v.candidate.rank) +
               " does not parse";
      return false;
    }
    t.seeds = seeds;
    tasks.push_back(std::move(t));
  }
  if (tasks.empty()) return true;
  spdlog::info(
      "validation: the best {} distinct genomes of the run on {} fresh placements ({} "
      "to evaluate)",
      summary.candidates.size(), params.validation_trials, tasks.size());
  const ResultSink sink = [&](const EvalResult& r, std::string* sink_error) {
    const ValidationCandidate& c = summary.candidates[static_cast<size_t>(r.individual)].candidate;
    EvaluationRecord rec;
    rec.generation = c.generation;
    rec.individual = c.individual;
    rec.genome = c.genome;
    rec.fitness = r.fitness;
    rec.trials = r.trials.SerializeAsString();
    rec.worker = r.worker;
    rec.seconds = r.seconds;
    if (r.replaces) return store.ReplaceValidation(rec, sink_error);
    bool duplicate = false;
    return store.SaveValidation(rec, &duplicate, sink_error);
  };
  if (!evaluator.Evaluate(tasks, sink, error)) {
    *error = "validation: " + *error;
    return false;
  }
  if (!SummarizeValidation(store, params, &summary, error)) return false;
  if (!summary.complete) {
    *error = "validation: the evaluator finished with candidates left unvalidated";
    return false;
  }
  const ValidatedCandidate& w = summary.candidates[static_cast<size_t>(summary.winner)];
  spdlog::info(
      "validation: candidate {} (generation {}, individual {}, GA fitness {}) wins with "
      "{:.3f} {} per trial{}",
      w.candidate.rank, w.candidate.generation, w.candidate.individual, w.candidate.fitness, w.mean,
      sim::FitnessCountNoun(params.fitness_count), CiText(w));
  return true;
}

}  // namespace forage::master
