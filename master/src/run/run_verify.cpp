#include "forage/master/run/run_verify.h"

#include <google/protobuf/util/json_util.h>

#include <cmath>
#include <filesystem>
#include <map>

#include "forage/common/read_file.h"
#include "forage/master/dispatch/evaluator.h"
#include "forage/master/optimiser/ga.h"
#include "forage/master/run/evolution.h"
#include "forage/master/run/validation.h"
#include "forage/proto/convert.h"
#include "forage/proto/reports.pb.h"
#include "forage/sim_core/rng.h"

namespace forage::master {

namespace {

std::string Row(const EvaluationRecord& r) {
  return "the evaluation of generation " + std::to_string(r.generation) + ", individual " +
         std::to_string(r.individual);
}

std::string Num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// The seeds of a GA evaluation of `generation`.
std::vector<uint64_t> GenerationSeeds(uint64_t run_seed, int generation, int trials) {
  std::vector<uint64_t> seeds;
  for (int t = 0; t < trials; ++t) {
    seeds.push_back(
        sim::TrialSeed(run_seed, static_cast<uint64_t>(generation), static_cast<uint64_t>(t)));
  }
  return seeds;
}

// One evaluation (or validation) row on its own, named `row`: parses, its
// trials ran with `seeds`, and its fitness is what they give under `count`.
void CheckEvaluation(const EvaluationRecord& r, const std::string& row,
                     const std::vector<uint64_t>& seeds, sim::FitnessCount count,
                     std::vector<std::string>* problems) {
  pb::Genome genome;
  pb::TrialMetricsList list;
  if (!genome.ParseFromString(r.genome) || !list.ParseFromString(r.trials)) {
    problems->push_back(row + ": its genome or trials do not parse");
    return;
  }
  if (list.trials_size() != static_cast<int>(seeds.size())) {
    problems->push_back(row + ": " + std::to_string(list.trials_size()) +
                        " trials, the config has " + std::to_string(seeds.size()));
    return;
  }
  for (int t = 0; t < list.trials_size(); ++t) {
    if (list.trials(t).seed() != seeds[static_cast<size_t>(t)]) {
      problems->push_back(row + ": trial " + std::to_string(t) +
                          " has another seed than the run gives it");
      return;
    }
  }
  double genes[sim::kGenomeSize];
  proto::GenomeToGenes(genome, genes);
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    const double column = r.gene_columns[static_cast<size_t>(i)];
    if (!std::isnan(column) && column != genes[i]) {
      problems->push_back(row + ": its " + sim::kGenes[i].name + " column (" + Num(column) +
                          ") differs from its genome's (" + Num(genes[i]) + ")");
    }
  }
  const double fitness = MeanFitness(list, count);
  if (fitness != r.fitness) {
    problems->push_back(row + ": stored fitness " + Num(r.fitness) +
                        " differs from its trials' mean " + Num(fitness));
  }
}

// A complete generation against its evaluations.
void CheckGeneration(const GenerationRecord& g, const std::vector<const EvaluationRecord*>& evals,
                     const GaParams& params, std::vector<std::string>* problems) {
  const std::string row = "generation " + std::to_string(g.generation);
  pb::Checkpoint cp;
  if (!cp.ParseFromString(g.checkpoint) || cp.generation() != g.generation) {
    problems->push_back(row + ": its checkpoint does not parse or is of another generation");
    return;
  }
  // A GA generation has the config's population; a CMA-ES one has its
  // samples and mean, as many as its checkpoint lists.
  const int size =
      params.optimiser == OptimiserKind::kGa ? params.population : cp.population_size();
  if (size < 1 || static_cast<int>(evals.size()) != size || cp.population_size() != size ||
      cp.fitness_size() != size) {
    problems->push_back(row + ": " + std::to_string(evals.size()) + " evaluations stored, " +
                        std::to_string(cp.population_size()) +
                        " genomes in its checkpoint; the population is " + std::to_string(size));
    return;
  }
  if ((params.optimiser == OptimiserKind::kCmaEs) != cp.has_cma_es()) {
    problems->push_back(row + ": its checkpoint is of another optimiser than the config names");
    return;
  }
  std::vector<sim::Genome> population;
  std::vector<double> fitness;
  for (int i = 0; i < size; ++i) {
    const EvaluationRecord& e = *evals[static_cast<size_t>(i)];
    if (e.individual != i || e.genome != cp.population(i).SerializeAsString() ||
        e.fitness != cp.fitness(i)) {
      problems->push_back(row + ": individual " + std::to_string(i) +
                          " differs between its evaluation and the checkpoint");
      return;
    }
    population.push_back(FromProtoGenome(cp.population(i)));
    fitness.push_back(e.fitness);
  }
  const GenerationStats s = ComputeStats(g.generation, population, fitness, params.bounds);
  if (s.best != g.best || s.mean != g.mean || s.worst != g.worst || s.sd != g.sd ||
      s.diversity != g.diversity || s.best_individual != g.best_individual ||
      g.best_genome != cp.population(s.best_individual).SerializeAsString()) {
    problems->push_back(row + ": its statistics differ from its evaluations' (best " + Num(g.best) +
                        " stored, " + Num(s.best) + " computed)");
  }
}

// The validation rows: only after the last generation, each of a candidate
// (the run's best distinct genomes), with the validation seeds.
void CheckValidations(RunStore& store, const StoreScan& scan, const GaParams& params,
                      VerifyReport* report) {
  report->validations = static_cast<int>(scan.validations.size());
  if (scan.validations.empty()) return;
  const bool generations_done =
      !scan.generations.empty() && !scan.generations.back().stop_reason.empty();
  if (!generations_done || ValidationTrials(store, params) == 0) {
    report->problems.push_back(std::to_string(scan.validations.size()) +
                               " validation row(s), but " +
                               (generations_done ? "the config has no validation step"
                                                 : "the generations are not finished"));
    return;
  }
  const std::vector<uint64_t> seeds = ValidationSeeds(store.info().seed, params.validation_trials);
  for (const EvaluationRecord& r : scan.validations) {
    CheckEvaluation(r, "the validation of " + Row(r), seeds, params.fitness_count,
                    &report->problems);
  }
  ValidationSummary summary;
  std::string why;
  if (!SummarizeValidation(store, params, &summary, &why)) {
    report->problems.push_back(why);
  }
}

// The exports the finished run wrote beside its store: a best.json that
// records a validation vouches for the validation rows it was made from, so
// rows missing since then are damage, not a run that was never validated.
void CheckAgainstBestJson(RunStore& store, const StoreScan& scan, VerifyReport* report) {
  // A store made before the validation step has no validation table to hold them.
  if (!store.has_validations()) return;
  const std::filesystem::path best =
      std::filesystem::path(store.path()).parent_path() / "best.json";
  std::string text, error;
  std::error_code ec;
  if (!std::filesystem::exists(best, ec) || !ReadInputFile(best.string(), &text, &error)) return;
  pb::BestGenome exported;
  google::protobuf::util::JsonParseOptions lenient;
  lenient.ignore_unknown_fields = true;
  if (!google::protobuf::util::JsonStringToMessage(text, &exported, lenient).ok() ||
      exported.provenance().run_id() != store.info().run_id || !exported.has_validation()) {
    return;
  }
  const int recorded = exported.validation().candidates_size();
  if (static_cast<int>(scan.validations.size()) < recorded) {
    report->problems.push_back(
        best.string() + " records the validation of " + std::to_string(recorded) +
        " candidates, but the store holds " + std::to_string(scan.validations.size()) +
        " validation row(s): rows were removed or lost after the run finished");
  }
}

}  // namespace

bool VerifyRun(RunStore& store, const pb::ExperimentConfig& config, VerifyReport* report,
               std::string* error) {
  *report = VerifyReport{};
  StoreScan scan;
  if (!store.Scan(&scan, error)) return false;
  report->has_digests = scan.has_digests;
  const RunInfo& info = store.info();
  if (info.run_id != RunIdOf(info.config_text, info.seed, info.build_id)) {
    report->problems.push_back("the run's id " + info.run_id +
                               " does not match its stored config, seed and build id (they give " +
                               RunIdOf(info.config_text, info.seed, info.build_id) +
                               "): the run table was changed or damaged after the run was made");
  }
  report->evaluations = static_cast<int64_t>(scan.evaluations.size());
  report->generations = static_cast<int>(scan.generations.size());
  for (const std::string& d : scan.damaged) {
    report->problems.push_back(d + ": does not match its digest");
  }
  const GaParams params = RunParams(store, config);
  std::map<int, std::vector<const EvaluationRecord*>> by_generation;
  for (const EvaluationRecord& r : scan.evaluations) {
    CheckEvaluation(r, Row(r), GenerationSeeds(store.info().seed, r.generation, params.trials),
                    params.fitness_count, &report->problems);
    by_generation[r.generation].push_back(&r);
  }
  double best_so_far = 0.0;
  for (size_t k = 0; k < scan.generations.size(); ++k) {
    const GenerationRecord& g = scan.generations[k];
    if (g.generation != static_cast<int>(k)) {
      report->problems.push_back("generation " + std::to_string(k) + " is missing");
      break;
    }
    CheckGeneration(g, by_generation[g.generation], params, &report->problems);
    if (k == 0 || g.best > best_so_far) best_so_far = g.best;
    if (g.best_so_far != best_so_far) {
      report->problems.push_back("generation " + std::to_string(g.generation) + ": best so far " +
                                 Num(g.best_so_far) + " stored, the generations up to it give " +
                                 Num(best_so_far));
    }
  }
  // Evaluations only of the complete generations and the one in progress.
  const int next = static_cast<int>(scan.generations.size());
  for (const auto& [generation, rows] : by_generation) {
    if (generation > next) {
      report->problems.push_back(std::to_string(rows.size()) + " evaluation(s) of generation " +
                                 std::to_string(generation) + ", which has not started");
    }
  }
  CheckValidations(store, scan, params, report);
  CheckAgainstBestJson(store, scan, report);
  return true;
}

}  // namespace forage::master
