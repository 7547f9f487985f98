#include "forage/master/run/evolution.h"

#include <spdlog/spdlog.h>

#include <optional>

#include "forage/master/run/validation.h"
#include "forage/proto/convert.h"

namespace forage::master {

pb::Genome ToProtoGenome(const sim::Genome& genome) { return proto::FromGenome(genome); }
sim::Genome FromProtoGenome(const pb::Genome& genome) { return proto::ToGenome(genome); }

GaParams ParamsFromConfig(const pb::ExperimentConfig& config) {
  const pb::GaSettings& ga = config.ga();
  GaParams p;
  p.population = ga.population();
  p.generations = ga.generations();
  p.trials = ga.trials();
  p.crossover_swap_probability = ga.crossover_swap_probability();
  p.mutation_probability = ga.mutation_probability();
  p.mutation_sd_fraction = ga.mutation_sd_fraction();
  p.elites = ga.elites();
  p.diversity_threshold = ga.diversity_threshold();
  p.convergence_ratio = ga.convergence_ratio();
  p.tournament_size = ga.tournament_size();
  p.init_risd_rate = ga.init_risd_rate();
  p.init_rpd_rate = ga.init_rpd_rate();
  p.validation_trials = ga.validation_trials();
  p.validation_candidates = ga.validation_candidates();
  p.bounds = proto::ToBounds(ga.bounds());
  p.fitness_count = proto::ToModelConstants(config.model()).fitness_count;
  const pb::OptimiserSettings& optimiser = config.optimiser();
  p.optimiser = optimiser.kind() == pb::CMA_ES ? OptimiserKind::kCmaEs : OptimiserKind::kGa;
  p.cma_es.population = optimiser.cma_es().population();
  p.cma_es.initial_sigma = optimiser.cma_es().initial_sigma();
  p.cma_es.max_restarts = optimiser.cma_es().max_restarts();
  p.cma_es.population_growth = optimiser.cma_es().population_growth();
  p.cma_es.evaluations = optimiser.cma_es().evaluations();
  return p;
}

GaParams RunParams(const RunStore& store, const pb::ExperimentConfig& config) {
  GaParams p = ParamsFromConfig(config);
  p.fitness_count = store.info().fitness_count;
  return p;
}

Evolution::Evolution(const GaParams& params, uint64_t seed, RunStore& store, Evaluator& evaluator,
                     ProgressListener* listener)
    : params_(params),
      seed_(seed),
      store_(store),
      evaluator_(evaluator),
      listener_(listener),
      optimiser_(MakeOptimiser(params, seed)) {}

bool Evolution::Restore(std::string* error) {
  int generation = 0;
  std::string blob;
  bool found = false;
  if (!store_.LastCheckpoint(&generation, &blob, &found, error)) return false;
  if (!found) {
    optimiser_->Start();
    generation_ = 0;
    return true;
  }
  pb::Checkpoint cp;
  if (!cp.ParseFromString(blob) || cp.generation() != generation) {
    *error = store_.path() + ": the checkpoint of generation " + std::to_string(generation) +
             " is unreadable";
    return false;
  }
  finished_ = cp.finished();
  generation_ = cp.generation() + 1;
  if (!finished_ && !optimiser_->Restore(cp, error)) {
    *error = store_.path() + ": " + *error;
    return false;
  }
  has_best_ = cp.has_best_genome();
  best_genome_ = cp.best_genome();
  best_fitness_ = cp.best_fitness();
  best_generation_ = cp.best_generation();
  best_individual_ = cp.best_individual();
  return true;
}

bool Evolution::EvaluateGeneration(std::vector<double>* fitness, std::string* error) {
  const std::vector<sim::Genome>& population = optimiser_->Ask();
  const int n = static_cast<int>(population.size());
  fitness->assign(static_cast<size_t>(n), 0.0);
  std::vector<uint64_t> seeds;
  for (int t = 0; t < params_.trials; ++t) {
    seeds.push_back(
        sim::TrialSeed(seed_, static_cast<uint64_t>(generation_), static_cast<uint64_t>(t)));
  }
  std::vector<EvaluationRecord> stored;
  if (!store_.LoadEvaluations(generation_, &stored, error)) return false;
  std::vector<uint8_t> have(static_cast<size_t>(n), 0);
  for (const EvaluationRecord& r : stored) {
    if (r.individual < 0 || r.individual >= n) continue;
    const std::string expected =
        ToProtoGenome(population[static_cast<size_t>(r.individual)]).SerializeAsString();
    if (r.genome != expected) {
      *error = store_.path() + ": the stored evaluation of generation " +
               std::to_string(generation_) + ", individual " + std::to_string(r.individual) +
               " is of another genome than this run breeds (store from another build or config?)";
      return false;
    }
    (*fitness)[static_cast<size_t>(r.individual)] = r.fitness;
    have[static_cast<size_t>(r.individual)] = 1;
  }
  std::vector<EvalTask> tasks;
  for (int i = 0; i < n; ++i) {
    if (have[static_cast<size_t>(i)]) continue;
    EvalTask t;
    t.generation = generation_;
    t.individual = i;
    t.genome = ToProtoGenome(population[static_cast<size_t>(i)]);
    t.seeds = seeds;
    tasks.push_back(std::move(t));
  }
  const int reused = n - static_cast<int>(tasks.size());
  if (reused > 0) {
    spdlog::info("generation {}: reusing {} stored evaluation(s), dispatching {}", generation_,
                 reused, tasks.size());
  }
  if (listener_) listener_->GenerationStarted(generation_, n, reused);
  int done = reused;
  const ResultSink sink = [&](const EvalResult& r, std::string* sink_error) {
    EvaluationRecord rec;
    rec.generation = r.generation;
    rec.individual = r.individual;
    rec.genome = ToProtoGenome(population[static_cast<size_t>(r.individual)]).SerializeAsString();
    rec.fitness = r.fitness;
    rec.trials = r.trials.SerializeAsString();
    rec.worker = r.worker;
    rec.seconds = r.seconds;
    if (r.replaces) {
      // The batch is not over: nothing has used the outvoted fitness yet.
      if (!store_.ReplaceEvaluation(rec, sink_error)) return false;
      (*fitness)[static_cast<size_t>(r.individual)] = r.fitness;
      return true;
    }
    bool duplicate = false;
    if (!store_.SaveEvaluation(rec, &duplicate, sink_error)) return false;
    (*fitness)[static_cast<size_t>(r.individual)] = r.fitness;
    if (listener_) listener_->EvaluationDone(++done, n);
    return true;
  };
  if (!tasks.empty() && !evaluator_.Evaluate(tasks, sink, error)) return false;
  return true;
}

bool Evolution::Run(std::string* error) {
  if (!Restore(error)) return false;
  while (!finished_) {
    std::vector<double> fitness;
    const int64_t before = store_.CountEvaluations();
    if (!EvaluateGeneration(&fitness, error)) return false;
    const int evaluated_now = static_cast<int>(store_.CountEvaluations() - before);
    // A copy: Tell() moves the optimiser on to the next generation.
    const std::vector<sim::Genome> population = optimiser_->Ask();
    const GenerationStats stats = ComputeStats(generation_, population, fitness, params_.bounds);
    const pb::Genome generation_best =
        ToProtoGenome(population[static_cast<size_t>(stats.best_individual)]);
    if (!has_best_ || stats.best > best_fitness_) {
      has_best_ = true;
      best_genome_ = generation_best;
      best_fitness_ = stats.best;
      best_generation_ = generation_;
      best_individual_ = stats.best_individual;
    }
    const StopReason stop = optimiser_->Tell(stats, fitness);

    pb::Checkpoint cp;
    cp.set_generation(generation_);
    for (const sim::Genome& g : population) *cp.add_population() = ToProtoGenome(g);
    for (double f : fitness) cp.add_fitness(f);
    optimiser_->SaveState(&cp);
    *cp.mutable_best_genome() = best_genome_;
    cp.set_best_fitness(best_fitness_);
    cp.set_best_generation(best_generation_);
    cp.set_best_individual(best_individual_);
    cp.set_finished(stop != StopReason::kContinue);
    cp.set_stop_reason(StopReasonText(stop));
    pb::GenerationStatistics* st = cp.mutable_statistics();
    st->set_best(stats.best);
    st->set_mean(stats.mean);
    st->set_worst(stats.worst);
    st->set_sd(stats.sd);
    st->set_diversity(stats.diversity);
    st->set_best_individual(stats.best_individual);

    GenerationRecord rec;
    rec.generation = generation_;
    rec.best = stats.best;
    rec.mean = stats.mean;
    rec.worst = stats.worst;
    rec.sd = stats.sd;
    rec.diversity = stats.diversity;
    rec.best_individual = stats.best_individual;
    rec.best_genome = generation_best.SerializeAsString();
    rec.best_so_far = best_fitness_;
    rec.best_so_far_generation = best_generation_;
    rec.best_so_far_genome = best_genome_.SerializeAsString();
    rec.stop_reason = StopReasonText(stop);
    if (!store_.SaveGeneration(rec, cp.SerializeAsString(), error)) return false;
    if (listener_) listener_->GenerationDone(stats, best_fitness_, evaluated_now, stop);
    if (stop != StopReason::kContinue) {
      finished_ = true;
      break;
    }
    ++generation_;
  }
  // Part of the run: a resumed run that stopped before or during it validates
  // the same candidates on the same placements.
  return RunValidation(params_, seed_, store_, evaluator_, error);
}

}  // namespace forage::master
