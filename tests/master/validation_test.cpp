// The validation step over a fake evaluator: it re-evaluates the run's best
// distinct genomes on seeds of its own, the winner is the best validated
// mean, and a run interrupted during validation resumes to exactly the
// uninterrupted result, evaluating only the candidates not yet stored.
#include "forage/master/run/validation.h"

#include <catch2/catch.hpp>
#include <set>
#include <string>
#include <vector>

#include "../common/process_util.h"
#include "fake_evaluator.h"
#include "forage/master/output/exporters.h"
#include "forage/master/run/evolution.h"
#include "forage/sim_core/rng.h"

namespace forage::master {
namespace {

using testing::FakeEvaluator;
using testing::TempDir;

constexpr int kPopulation = 8;
constexpr int kGenerations = 3;  // after the initial one
constexpr int kCandidates = 4;
constexpr int kValidationTrials = 6;

GaParams Params() {
  GaParams p;
  p.population = kPopulation;
  p.generations = kGenerations;
  p.trials = 2;
  p.validation_trials = kValidationTrials;
  p.validation_candidates = kCandidates;
  return p;
}

std::unique_ptr<RunStore> NewStore(const std::string& dir) {
  return testing::NewFakeStore(dir, "fake-validation-run",
                               "algorithm: MPFA\nga { population: 8 generations: 3 trials: 2 "
                               "validation_trials: 6 validation_candidates: 4 }\n",
                               11);
}

bool RunAll(RunStore& store, Evaluator& evaluator, std::string* error) {
  Evolution evolution(Params(), 11, store, evaluator, nullptr);
  return evolution.Run(error);
}

ValidationSummary Summary(RunStore& store) {
  ValidationSummary s;
  std::string error;
  const bool ok = SummarizeValidation(store, Params(), &s, &error);
  INFO(error);
  REQUIRE(ok);
  return s;
}

TEST_CASE("validation re-evaluates the run's best distinct genomes on seeds of its own",
          "[master][validation]") {
  TempDir tmp("validation");
  std::unique_ptr<RunStore> store = NewStore(tmp / "run");
  FakeEvaluator evaluator;
  std::string error;
  REQUIRE(RunAll(*store, evaluator, &error));
  // Validation tasks come last, under their own task generation, one per rank.
  const auto& asked = evaluator.evaluated();
  REQUIRE(asked.size() == static_cast<size_t>(kPopulation * (kGenerations + 1) + kCandidates));
  for (int k = 0; k < kCandidates; ++k) {
    const auto& [generation, individual] = asked[asked.size() - kCandidates + k];
    CHECK(generation == kValidationTaskGeneration);
    CHECK(individual == k);
  }

  const ValidationSummary s = Summary(*store);
  REQUIRE(s.complete);
  REQUIRE(s.candidates.size() == kCandidates);
  std::set<std::string> genomes;
  std::vector<EvaluationRecord> rows;
  REQUIRE(store->LoadValidations(&rows, &error));
  REQUIRE(rows.size() == kCandidates);
  for (size_t k = 0; k < s.candidates.size(); ++k) {
    const ValidatedCandidate& c = s.candidates[k];
    INFO("rank " << k);
    CHECK(c.validated);
    CHECK(c.trials == kValidationTrials);
    CHECK(genomes.insert(c.candidate.genome).second);  // distinct genomes
    if (k > 0) CHECK(c.candidate.fitness <= s.candidates[k - 1].candidate.fitness);
    CHECK(c.ci95_low <= c.mean);
    CHECK(c.mean <= c.ci95_high);
  }
  // The first candidate is the run's best GA fitness; no other evaluation is higher.
  std::vector<GenerationRecord> history;
  REQUIRE(store->History(&history, &error));
  CHECK(s.candidates[0].candidate.fitness == history.back().best_so_far);
  // The trials ran on the validation seeds.
  const std::vector<uint64_t> seeds = ValidationSeeds(11, kValidationTrials);
  for (const EvaluationRecord& r : rows) {
    pb::TrialMetricsList trials;
    REQUIRE(trials.ParseFromString(r.trials));
    REQUIRE(trials.trials_size() == kValidationTrials);
    for (int t = 0; t < kValidationTrials; ++t) CHECK(trials.trials(t).seed() == seeds[t]);
    CHECK(r.fitness == MeanFitness(trials, sim::FitnessCount::kDeliveries));
  }
  CHECK(seeds[0] != sim::TrialSeed(11, sim::kEvaluationSeedDomain, 0));
  // The winner has the highest validated mean, and best.json exports it.
  for (const ValidatedCandidate& c : s.candidates) {
    CHECK(c.mean <= s.candidates[static_cast<size_t>(s.winner)].mean);
  }
  std::string json;
  REQUIRE(Export(*store, ExportFormat::kJson, ExportStyle{}, &json, &error));
  CHECK(json.find("\"selected_by\": \"validation\"") != std::string::npos);
  CHECK(json.find("\"winner\": " + std::to_string(s.winner)) != std::string::npos);
}

TEST_CASE("a run interrupted during validation resumes to the uninterrupted result",
          "[master][validation]") {
  TempDir tmp("validation-resume");
  std::unique_ptr<RunStore> reference = NewStore(tmp / "reference");
  FakeEvaluator whole;
  std::string error;
  REQUIRE(RunAll(*reference, whole, &error));
  const int generation_tasks = kPopulation * (kGenerations + 1);

  const int validated_before_failure = GENERATE(0, 1, kCandidates - 1);
  INFO(validated_before_failure << " candidate(s) validated before the failure");
  std::unique_ptr<RunStore> store =
      NewStore(tmp / ("run" + std::to_string(validated_before_failure)));
  FakeEvaluator failing(generation_tasks + validated_before_failure);
  CHECK_FALSE(RunAll(*store, failing, &error));
  std::vector<EvaluationRecord> partial;
  REQUIRE(store->LoadValidations(&partial, &error));
  CHECK(static_cast<int>(partial.size()) == validated_before_failure);
  CHECK_FALSE(Summary(*store).complete);

  FakeEvaluator resumed;
  REQUIRE(RunAll(*store, resumed, &error));
  CHECK(resumed.delivered() == kCandidates - validated_before_failure);  // only what was missing
  std::vector<EvaluationRecord> a, b;
  REQUIRE(store->LoadValidations(&a, &error));
  REQUIRE(reference->LoadValidations(&b, &error));
  REQUIRE(a.size() == b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    CHECK(a[i].generation == b[i].generation);
    CHECK(a[i].individual == b[i].individual);
    CHECK(a[i].genome == b[i].genome);
    CHECK(a[i].fitness == b[i].fitness);
    CHECK(a[i].trials == b[i].trials);
  }
  std::string ja, jb;
  REQUIRE(Export(*store, ExportFormat::kJson, ExportStyle{}, &ja, &error));
  REQUIRE(Export(*reference, ExportFormat::kJson, ExportStyle{}, &jb, &error));
  // The same best genome and validation (the two stores share their run id).
  CHECK(ja == jb);
}

TEST_CASE("no validation trials: no validation step, the best by GA fitness",
          "[master][validation]") {
  TempDir tmp("no-validation");
  std::unique_ptr<RunStore> store = NewStore(tmp / "run");
  GaParams params = Params();
  params.validation_trials = 0;
  FakeEvaluator evaluator;
  std::string error;
  Evolution evolution(params, 11, *store, evaluator, nullptr);
  REQUIRE(evolution.Run(&error));
  CHECK(evaluator.delivered() == kPopulation * (kGenerations + 1));
  std::vector<EvaluationRecord> rows;
  REQUIRE(store->LoadValidations(&rows, &error));
  CHECK(rows.empty());
}

TEST_CASE("the validation defaults of the GA are the config's", "[master][validation]") {
  const pb::ExperimentConfig config;
  const GaParams from_config = ParamsFromConfig(config);
  const GaParams defaults;
  CHECK(from_config.validation_trials == defaults.validation_trials);
  CHECK(from_config.validation_candidates == defaults.validation_candidates);
  CHECK(defaults.validation_trials == 32);
  CHECK(defaults.validation_candidates == 5);
}

}  // namespace
}  // namespace forage::master
