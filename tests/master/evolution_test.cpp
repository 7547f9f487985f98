// The Evolution (GA + run store) over a fake evaluator: deterministic from its
// seed, independent of result order, elitist, and resumable from its store
// after a failure without evaluating anything twice.
#include "forage/master/run/evolution.h"

#include <catch2/catch.hpp>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "../common/process_util.h"
#include "fake_evaluator.h"
#include "forage/master/output/exporters.h"
#include "forage/master/store/run_store.h"

namespace forage::master {
namespace {

using testing::FakeEvaluator;
using testing::TempDir;

constexpr int kPopulation = 8;
constexpr int kGenerations = 5;  // after the initial one: 6 in all
constexpr int kTotal = kPopulation * (kGenerations + 1);

// The GA, or CMA-ES with 7 samples and the mean per generation: 8
// evaluations a generation either way, and CMA-ES's budget is the GA's 48.
GaParams Params(OptimiserKind kind = OptimiserKind::kGa) {
  GaParams p;
  p.population = kPopulation;
  p.generations = kGenerations;
  p.trials = 2;
  p.validation_trials = 0;  // the validation step has its own tests (validation_test.cpp)
  p.optimiser = kind;
  p.cma_es.population = kPopulation - 1;
  return p;
}

const char* KindName(OptimiserKind kind) { return kind == OptimiserKind::kGa ? "GA" : "CMA-ES"; }

std::unique_ptr<RunStore> NewStore(const std::string& dir, uint64_t seed,
                                   OptimiserKind kind = OptimiserKind::kGa) {
  std::string config =
      "algorithm: MPFA\nga { population: 8 generations: 5 trials: 2 validation_trials: 0 }\n";
  if (kind == OptimiserKind::kCmaEs) {
    config += "optimiser { kind: CMA_ES cma_es { population: 7 } }\n";
  }
  return testing::NewFakeStore(dir, "fake-run-" + std::to_string(seed), config, seed);
}

std::vector<GenerationRecord> HistoryOf(RunStore& store) {
  std::vector<GenerationRecord> history;
  std::string error;
  const bool ok = store.History(&history, &error);
  INFO(error);
  REQUIRE(ok);
  return history;
}

auto Fields(const GenerationRecord& r) {
  return std::tie(r.generation, r.best, r.mean, r.worst, r.sd, r.diversity, r.best_individual,
                  r.best_genome, r.best_so_far, r.best_so_far_generation, r.best_so_far_genome,
                  r.stop_reason);
}

void CheckSameHistory(RunStore& a, RunStore& b) {
  const std::vector<GenerationRecord> ha = HistoryOf(a), hb = HistoryOf(b);
  REQUIRE(ha.size() == hb.size());
  for (size_t i = 0; i < ha.size(); ++i) {
    INFO("generation " << i);
    CHECK(Fields(ha[i]) == Fields(hb[i]));
  }
  for (ExportFormat f : {ExportFormat::kCsv, ExportFormat::kArgos}) {
    std::string ea, eb, error;
    REQUIRE(Export(a, f, ExportStyle{}, &ea, &error));
    REQUIRE(Export(b, f, ExportStyle{}, &eb, &error));
    CHECK(ea == eb);
  }
}

// Every stored evaluation: (generation, individual) -> (genome, fitness, trials).
std::map<std::pair<int, int>, std::tuple<std::string, double, std::string>> Evaluations(
    RunStore& store) {
  std::map<std::pair<int, int>, std::tuple<std::string, double, std::string>> out;
  for (int g = 0; g <= kGenerations + 1; ++g) {
    std::vector<EvaluationRecord> records;
    std::string error;
    REQUIRE(store.LoadEvaluations(g, &records, &error));
    for (const EvaluationRecord& r : records) {
      out[{r.generation, r.individual}] = {r.genome, r.fitness, r.trials};
    }
  }
  return out;
}

bool RunEvolution(RunStore& store, uint64_t seed, FakeEvaluator& evaluator, std::string* error,
                  OptimiserKind kind = OptimiserKind::kGa) {
  Evolution evolution(Params(kind), seed, store, evaluator, nullptr);
  return evolution.Run(error);
}

TEST_CASE("an evolution with the same seed gives the same history, whatever the order of results",
          "[master][evolution]") {
  const OptimiserKind kind = GENERATE(OptimiserKind::kGa, OptimiserKind::kCmaEs);
  INFO(KindName(kind));
  TempDir tmp("evolution-seed");
  auto first = NewStore(tmp / "first", 5, kind);
  auto second = NewStore(tmp / "second", 5, kind);
  auto other = NewStore(tmp / "other-seed", 6, kind);
  FakeEvaluator in_order;
  FakeEvaluator reversed(-1, FakeEvaluator::Order::kReversed);
  FakeEvaluator for_other;
  std::string error;
  REQUIRE(RunEvolution(*first, 5, in_order, &error, kind));
  REQUIRE(RunEvolution(*second, 5, reversed, &error, kind));
  REQUIRE(RunEvolution(*other, 6, for_other, &error, kind));

  CHECK(in_order.delivered() == kTotal);
  CHECK(in_order.batches() == kGenerations + 1);
  const std::vector<GenerationRecord> history = HistoryOf(*first);
  REQUIRE(static_cast<int>(history.size()) == kGenerations + 1);
  CHECK(history.back().stop_reason ==
        (kind == OptimiserKind::kGa ? "generation limit" : "evaluation budget"));
  for (size_t i = 0; i + 1 < history.size(); ++i) CHECK(history[i].stop_reason.empty());

  CheckSameHistory(*first, *second);
  CHECK(Evaluations(*first) == Evaluations(*second));

  // The comparison can fail: another seed breeds other genomes.
  std::string csv_first, csv_other;
  REQUIRE(Export(*first, ExportFormat::kCsv, ExportStyle{}, &csv_first, &error));
  REQUIRE(Export(*other, ExportFormat::kCsv, ExportStyle{}, &csv_other, &error));
  CHECK(csv_first != csv_other);
}

TEST_CASE("the last checkpoint holds its generation's statistics, equal to the history row",
          "[master][evolution]") {
  TempDir tmp("evolution-checkpoint");
  auto store = NewStore(tmp / "run", 9);
  FakeEvaluator evaluator;
  std::string error;
  REQUIRE(RunEvolution(*store, 9, evaluator, &error));
  int generation = -1;
  std::string blob;
  bool found = false;
  REQUIRE(store->LastCheckpoint(&generation, &blob, &found, &error));
  REQUIRE(found);
  pb::Checkpoint cp;
  REQUIRE(cp.ParseFromString(blob));
  const GenerationRecord last = HistoryOf(*store).back();
  CHECK(generation == last.generation);
  REQUIRE(cp.has_statistics());
  const pb::GenerationStatistics& st = cp.statistics();
  CHECK(st.best() == last.best);
  CHECK(st.mean() == last.mean);
  CHECK(st.worst() == last.worst);
  CHECK(st.sd() == last.sd);
  CHECK(st.diversity() == last.diversity);
  CHECK(st.best_individual() == last.best_individual);
  CHECK(st.worst() <= st.mean());
  CHECK(st.mean() <= st.best());
  CHECK(cp.fitness(st.best_individual()) == st.best());
}

TEST_CASE("each generation's best genome is re-evaluated unchanged as individual 0 of the next",
          "[master][evolution]") {
  TempDir tmp("evolution-elite");
  auto store = NewStore(tmp / "run", 11);
  FakeEvaluator evaluator;
  std::string error;
  REQUIRE(RunEvolution(*store, 11, evaluator, &error));
  const std::vector<GenerationRecord> history = HistoryOf(*store);
  REQUIRE(static_cast<int>(history.size()) == kGenerations + 1);
  for (int g = 0; g < kGenerations; ++g) {
    INFO("generation " << g);
    std::optional<EvaluationRecord> elite;
    REQUIRE(store->LoadEvaluation(g + 1, 0, &elite, &error));
    REQUIRE(elite);
    CHECK(elite->genome == history[static_cast<size_t>(g)].best_genome);
    // The best so far never decreases.
    if (g > 0)
      CHECK(history[static_cast<size_t>(g)].best_so_far >=
            history[static_cast<size_t>(g - 1)].best_so_far);
  }
}

TEST_CASE(
    "an evolution that failed resumes from its store to the uninterrupted result, evaluating "
    "nothing twice",
    "[master][evolution][resume]") {
  // Mid-generation 0 (no checkpoint yet), at the end of generation 0, just
  // after a checkpoint, mid-generation 2, and in the last generation.
  const OptimiserKind kind = GENERATE(OptimiserKind::kGa, OptimiserKind::kCmaEs);
  const int fail_after = GENERATE(3, 8, 16, 19, 45);
  INFO(KindName(kind) << ": the first evaluator fails after " << fail_after << " results");
  TempDir tmp("evolution-resume");

  auto uninterrupted = NewStore(tmp / "uninterrupted", 21, kind);
  FakeEvaluator whole;
  std::string error;
  REQUIRE(RunEvolution(*uninterrupted, 21, whole, &error, kind));

  const std::string dir = tmp / "interrupted";
  // Results in reverse order, so that what is stored of a generation is not a prefix.
  FakeEvaluator failing(fail_after, FakeEvaluator::Order::kReversed);
  {
    auto store = NewStore(dir, 21, kind);
    error.clear();
    CHECK_FALSE(RunEvolution(*store, 21, failing, &error, kind));
    CHECK(error.find("fake evaluator failure") != std::string::npos);
    CHECK(store->CountEvaluations() == fail_after);
  }
  REQUIRE(failing.delivered() == fail_after);

  std::unique_ptr<RunStore> reopened = RunStore::Open(dir, &error);
  INFO(error);
  REQUIRE(reopened);
  FakeEvaluator working;
  REQUIRE(RunEvolution(*reopened, 21, working, &error, kind));

  // Nothing evaluated twice, nothing missing.
  CHECK(working.delivered() == kTotal - fail_after);
  std::set<std::pair<int, int>> before(failing.evaluated().begin(), failing.evaluated().end());
  std::set<std::pair<int, int>> after(working.evaluated().begin(), working.evaluated().end());
  CHECK(before.size() == failing.evaluated().size());
  CHECK(after.size() == working.evaluated().size());
  for (const auto& key : after) {
    INFO("generation " << key.first << ", individual " << key.second);
    CHECK(before.count(key) == 0);
  }
  CHECK(static_cast<int>(before.size() + after.size()) == kTotal);

  CheckSameHistory(*reopened, *uninterrupted);
  CHECK(Evaluations(*reopened) == Evaluations(*uninterrupted));

  // Resuming a finished run evaluates nothing and changes nothing.
  FakeEvaluator idle;
  REQUIRE(RunEvolution(*reopened, 21, idle, &error, kind));
  CHECK(idle.delivered() == 0);
  CheckSameHistory(*reopened, *uninterrupted);
}

}  // namespace
}  // namespace forage::master
