// CMA-ES (docs/optimisers.md): the distribution finds the top of a smooth
// hill, its checkpointed state continues exactly, and the optimiser around it
// never asks for a genome out of bounds, keeps to its budget and restarts
// with a larger population (IPOP) once it has converged.
#include "forage/master/optimiser/cma_es.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "forage/master/optimiser/optimiser.h"
#include "forage/proto/convert.h"

namespace forage::master {
namespace {

using Vector = CmaEs::Vector;

// Highest (100) at x = 0.7 in every gene.
double Hill(const Vector& x) { return 100.0 - 100.0 * (x.array() - 0.7).square().sum(); }

std::vector<double> HillOf(const CmaEs& cma) {
  std::vector<double> f;
  for (int k = 0; k < cma.lambda(); ++k) f.push_back(Hill(cma.Point(k)));
  return f;
}

TEST_CASE("CMA-ES climbs a smooth hill to its top and narrows its distribution",
          "[master][cma_es]") {
  CmaEs cma(10, Vector::Constant(0.2), 0.3);
  sim::Rng rng(3);
  for (int g = 0; g < 300; ++g) {
    cma.Sample(rng);
    cma.Update(HillOf(cma));
  }
  CHECK((cma.mean().array() - 0.7).abs().maxCoeff() < 1e-6);
  CHECK(cma.MaxStandardDeviation() < 1e-6);
  CHECK(cma.ConditionNumber() < 1e3);  // a round hill keeps C round
  CHECK(cma.updates() == 300);
}

TEST_CASE("a CMA-ES state saved and restored continues bit for bit", "[master][cma_es]") {
  CmaEs cma(9, Vector::Constant(0.4), 0.25);
  sim::Rng rng(11);
  for (int g = 0; g < 7; ++g) {
    cma.Sample(rng);
    cma.Update(HillOf(cma));
  }
  cma.Sample(rng);
  pb::CmaEsState state;
  cma.ToState(&state);
  CmaEs restored;
  std::string error;
  REQUIRE(CmaEs::FromState(state, &restored, &error));
  sim::Rng rng_copy = rng;
  for (int g = 0; g < 5; ++g) {
    for (int k = 0; k < cma.lambda(); ++k) CHECK(restored.Point(k) == cma.Point(k));
    cma.Update(HillOf(cma));
    restored.Update(HillOf(restored));
    cma.Sample(rng);
    restored.Sample(rng_copy);
  }
  CHECK(restored.mean() == cma.mean());
  CHECK(restored.sigma() == cma.sigma());
  CHECK(restored.covariance() == cma.covariance());

  pb::CmaEsState broken = state;
  broken.mutable_covariance()->RemoveLast();
  CHECK_FALSE(CmaEs::FromState(broken, &restored, &error));
  CHECK(error.find("wrong shape") != std::string::npos);
}

GaParams CmaParams() {
  GaParams p;
  p.optimiser = OptimiserKind::kCmaEs;
  p.population = 10;
  p.generations = 99;  // a budget of 1000 evaluations
  return p;
}

// Fitness of a generation: the hill, in normalised genes.
std::vector<double> Tell(Optimiser& optimiser, const GaParams& params, int generation,
                         StopReason* stop) {
  std::vector<double> fitness;
  for (const sim::Genome& g : optimiser.Ask()) {
    double genes[sim::kGenomeSize];
    sim::GenomeToArray(g, genes);
    Vector x;
    for (int i = 0; i < sim::kGenomeSize; ++i) {
      x(i) =
          (genes[i] - params.bounds.lower[i]) / (params.bounds.upper[i] - params.bounds.lower[i]);
    }
    fitness.push_back(Hill(x));
  }
  GenerationStats stats = ComputeStats(generation, optimiser.Ask(), fitness, params.bounds);
  *stop = optimiser.Tell(stats, fitness);
  return fitness;
}

TEST_CASE("CMA-ES never asks for a genome out of bounds, even with a wide distribution",
          "[master][cma_es]") {
  GaParams params = CmaParams();
  params.cma_es.initial_sigma = 1.0;  // most raw samples fall outside [0, 1]
  std::unique_ptr<Optimiser> optimiser = MakeOptimiser(params, 5);
  optimiser->Start();
  int outside = 0;
  StopReason stop = StopReason::kContinue;
  for (int g = 0; g < 20 && stop == StopReason::kContinue; ++g) {
    REQUIRE(static_cast<int>(optimiser->Ask().size()) == 9 + 1);  // lambda + the mean
    for (const sim::Genome& genome : optimiser->Ask()) {
      const std::vector<sim::ConfigProblem> problems = sim::Validate(genome, params.bounds);
      outside += static_cast<int>(problems.size());
    }
    Tell(*optimiser, params, g, &stop);
  }
  CHECK(outside == 0);
}

TEST_CASE("a CMA-ES run keeps to its budget and restarts with a doubled population",
          "[master][cma_es]") {
  const GaParams params = CmaParams();
  std::unique_ptr<Optimiser> optimiser = MakeOptimiser(params, 8);
  optimiser->Start();
  int64_t evaluations = 0;
  std::vector<size_t> sizes;
  std::vector<std::string> events;
  StopReason stop = StopReason::kContinue;
  int generation = 0;
  for (; stop == StopReason::kContinue; ++generation) {
    sizes.push_back(optimiser->Ask().size());
    evaluations += static_cast<int64_t>(optimiser->Ask().size());
    Tell(*optimiser, params, generation, &stop);
    pb::Checkpoint cp;
    optimiser->SaveState(&cp);
    if (!cp.cma_es().event().empty()) events.push_back(cp.cma_es().event());
  }
  CHECK(stop == StopReason::kEvaluationBudget);
  CHECK(evaluations <= EvaluationBudget(params));
  CHECK(evaluations + static_cast<int64_t>(sizes.back()) > EvaluationBudget(params) - 19);
  // The hill is easy: the first start converges and the second has 18 samples.
  REQUIRE_FALSE(events.empty());
  CHECK(events.front().find("restart 1 after converged") == 0);
  CHECK(sizes.front() == 10);
  CHECK(std::find(sizes.begin(), sizes.end(), size_t{19}) != sizes.end());
}

TEST_CASE("a CMA-ES optimiser restored from its checkpoint asks and learns as the original",
          "[master][cma_es]") {
  const GaParams params = CmaParams();
  std::unique_ptr<Optimiser> original = MakeOptimiser(params, 13);
  original->Start();
  StopReason stop = StopReason::kContinue;
  for (int g = 0; g < 6; ++g) Tell(*original, params, g, &stop);
  pb::Checkpoint cp;
  cp.set_generation(5);
  original->SaveState(&cp);

  std::unique_ptr<Optimiser> restored = MakeOptimiser(params, 13);
  std::string error;
  REQUIRE(restored->Restore(cp, &error));
  for (int g = 6; g < 12; ++g) {
    REQUIRE(restored->Ask().size() == original->Ask().size());
    for (size_t k = 0; k < original->Ask().size(); ++k) {
      CHECK(proto::FromGenome(restored->Ask()[k]).SerializeAsString() ==
            proto::FromGenome(original->Ask()[k]).SerializeAsString());
    }
    StopReason a, b;
    Tell(*original, params, g, &a);
    Tell(*restored, params, g, &b);
    CHECK(a == b);
  }

  // A GA's checkpoint, or one whose next generation was changed, is refused.
  std::unique_ptr<Optimiser> ga = MakeOptimiser(GaParams{}, 13);
  ga->Start();
  pb::Checkpoint tampered = cp;
  tampered.mutable_next_population(3)->set_pss(0.123);
  CHECK_FALSE(restored->Restore(tampered, &error));
  CHECK(error.find("not the one its CMA-ES state samples") != std::string::npos);
  CHECK_FALSE(ga->Restore(cp, &error));
  CHECK(error.find("CMA-ES run's") != std::string::npos);
}

}  // namespace
}  // namespace forage::master
