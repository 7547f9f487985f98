// The GA operators of docs/ga.md (master/include/forage/master/optimiser/ga.h), each with
// the statistics it promises, over many draws of the deterministic GA stream
// (fixed seeds, so these tests give the same numbers on every run).
#include "forage/master/optimiser/ga.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <vector>

namespace forage::master {
namespace {

std::vector<double> Genes(const sim::Genome& g) {
  std::vector<double> out(sim::kGenomeSize);
  sim::GenomeToArray(g, out.data());
  return out;
}

sim::Genome FromGenes(const std::vector<double>& genes) {
  return sim::GenomeFromArray(genes.data());
}

bool BitIdentical(const sim::Genome& a, const sim::Genome& b) {
  const std::vector<double> ga = Genes(a), gb = Genes(b);
  return std::memcmp(ga.data(), gb.data(), sizeof(double) * ga.size()) == 0;
}

// Mid-range genome of the default bounds.
sim::Genome MidGenome(const sim::GenomeBounds& b) {
  std::vector<double> genes(sim::kGenomeSize);
  for (int i = 0; i < sim::kGenomeSize; ++i)
    genes[static_cast<size_t>(i)] = 0.5 * (b.lower[i] + b.upper[i]);
  return FromGenes(genes);
}

double Range(const sim::GenomeBounds& b, int i) { return b.upper[i] - b.lower[i]; }

TEST_CASE("Reflect mirrors a value at the bounds back into them", "[master][ga]") {
  // Dyadic numbers, so that the expected values are exact.
  CHECK(Reflect(0.25, 0.0, 1.0) == 0.25);
  CHECK(Reflect(0.0, 0.0, 1.0) == 0.0);
  CHECK(Reflect(1.0, 0.0, 1.0) == 1.0);
  CHECK(Reflect(1.25, 0.0, 1.0) == 0.75);   // hi + d -> hi - d
  CHECK(Reflect(-0.25, 0.0, 1.0) == 0.25);  // lo - d -> lo + d
  CHECK(Reflect(2.25, 0.0, 1.0) == 0.25);   // hi + range + d -> lo + d
  CHECK(Reflect(-1.25, 0.0, 1.0) == 0.75);  // lo - range - d -> hi - d
  CHECK(Reflect(3.25, 0.0, 1.0) == 0.75);   // two ranges away: period 2 x range
  CHECK(Reflect(20.5, 0.0, 20.0) == 19.5);
  CHECK(Reflect(-3.0, -2.0, 2.0) == -1.0);
  CHECK(Reflect(5.0, 3.0, 3.0) == 3.0);  // lo == hi gives lo
  // Any value lands within the bounds.
  int outside = 0;
  for (double v = -50.0; v <= 50.0; v += 0.0137) {
    const double r = Reflect(v, 0.0, 0.05);
    outside += r < 0.0 || r > 0.05;
  }
  CHECK(outside == 0);
}

TEST_CASE("uniform crossover swaps each gene independently with probability one half",
          "[master][ga]") {
  const std::vector<double> a0 = {0.1, 0.01, 0.2, 0.3, 4.0, 5.0, 0.6};
  const std::vector<double> b0 = {0.9, 0.04, 1.2, 1.7, 16.0, 15.0, 0.4};
  sim::Rng rng(12345);
  const int draws = 20000;
  std::vector<int> swaps(sim::kGenomeSize, 0);
  int both_first_two = 0, neither = 0;
  for (int n = 0; n < draws; ++n) {
    sim::Genome a = FromGenes(a0), b = FromGenes(b0);
    UniformCrossover(a, b, 0.5, rng);
    const std::vector<double> ga = Genes(a), gb = Genes(b);
    for (size_t i = 0; i < ga.size(); ++i) {
      const bool swapped = ga[i] == b0[i] && gb[i] == a0[i];
      const bool kept = ga[i] == a0[i] && gb[i] == b0[i];
      neither += swapped == kept;  // the two children share the parents' genes
      swaps[i] += swapped;
    }
    both_first_two += (ga[0] == b0[0]) && (ga[1] == b0[1]);
  }
  CHECK(neither == 0);
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    INFO("gene " << sim::kGeneNames[i]);
    CHECK(swaps[static_cast<size_t>(i)] / double(draws) == Approx(0.5).margin(0.015));
  }
  CHECK(both_first_two / double(draws) == Approx(0.25).margin(0.015));

  SECTION("with probability 0 nothing is swapped, with 1 everything") {
    sim::Genome a = FromGenes(a0), b = FromGenes(b0);
    UniformCrossover(a, b, 0.0, rng);
    CHECK(Genes(a) == a0);
    CHECK(Genes(b) == b0);
    UniformCrossover(a, b, 1.0, rng);
    CHECK(Genes(a) == b0);
    CHECK(Genes(b) == a0);
  }
}

TEST_CASE("mutation changes each gene with probability 0.05 by a normal step of sd 0.02 x range",
          "[master][ga]") {
  const sim::GenomeBounds bounds;
  const sim::Genome mid = MidGenome(bounds);
  const std::vector<double> mid_genes = Genes(mid);
  sim::Rng rng(777);
  const int draws = 40000;
  std::vector<int> changed(sim::kGenomeSize, 0);
  std::vector<double> sum(sim::kGenomeSize, 0.0), sum_sq(sim::kGenomeSize, 0.0);
  for (int n = 0; n < draws; ++n) {
    sim::Genome g = mid;
    Mutate(g, 0.05, 0.02, bounds, rng);
    const std::vector<double> genes = Genes(g);
    for (size_t i = 0; i < genes.size(); ++i) {
      if (genes[i] == mid_genes[i]) continue;
      ++changed[i];
      // In units of the range; mid-range is 25 sd from either bound, so no
      // reflection disturbs the step.
      const double step = (genes[i] - mid_genes[i]) / Range(bounds, static_cast<int>(i));
      sum[i] += step;
      sum_sq[i] += step * step;
    }
  }
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    INFO("gene " << sim::kGeneNames[i]);
    const size_t k = static_cast<size_t>(i);
    const double rate = changed[k] / double(draws);
    CHECK(rate == Approx(0.05).margin(0.004));
    REQUIRE(changed[k] > 1000);
    const double mean = sum[k] / changed[k];
    const double sd = std::sqrt(sum_sq[k] / changed[k] - mean * mean);
    CHECK(std::abs(mean) < 0.1 * 0.02);
    CHECK(sd == Approx(0.02).epsilon(0.06));
  }
}

TEST_CASE("mutation reflects at the bounds, so genes stay within them and do not pile up there",
          "[master][ga]") {
  const sim::GenomeBounds bounds;
  sim::Rng rng(4242);
  const int draws = 10000;
  for (const bool at_upper : {false, true}) {
    INFO((at_upper ? "starting at the upper bounds" : "starting at the lower bounds"));
    std::vector<double> start(sim::kGenomeSize);
    for (int i = 0; i < sim::kGenomeSize; ++i) {
      start[static_cast<size_t>(i)] = at_upper ? bounds.upper[i] : bounds.lower[i];
    }
    std::vector<double> distance(sim::kGenomeSize, 0.0);
    std::vector<int> on_bound(sim::kGenomeSize, 0);
    int outside = 0;
    for (int n = 0; n < draws; ++n) {
      sim::Genome g = FromGenes(start);
      // Every gene, with a step as large as the range: many go far out.
      Mutate(g, 1.0, 1.0, bounds, rng);
      const std::vector<double> genes = Genes(g);
      for (int i = 0; i < sim::kGenomeSize; ++i) {
        const size_t k = static_cast<size_t>(i);
        outside += genes[k] < bounds.lower[i] || genes[k] > bounds.upper[i];
        on_bound[k] += genes[k] == start[k];
        distance[k] += std::abs(genes[k] - start[k]) / Range(bounds, i);
      }
    }
    CHECK(outside == 0);
    for (int i = 0; i < sim::kGenomeSize; ++i) {
      INFO("gene " << sim::kGeneNames[i]);
      const size_t k = static_cast<size_t>(i);
      // Clamping would leave half of them on the bound.
      CHECK(on_bound[k] < draws / 100);
      // |N(0, range)| folded into the range: the mean distance from the
      // bound is 0.497 x range (numerically; clamping would give 0.63).
      CHECK(distance[k] / draws == Approx(0.497).margin(0.015));
    }
  }

  SECTION("a small step past the upper bound comes back by as much") {
    const double hi = bounds.upper[0], d = 0.125;
    CHECK(Reflect(hi + d, bounds.lower[0], hi) == hi - d);
  }
}

TEST_CASE("a tournament of two uniform draws with replacement picks the fitter one",
          "[master][ga]") {
  const std::vector<double> fitness = {3.0, 1.0, 4.0, 0.0, 2.0};  // ranks: 2 0 3 4 1 (0 = best)
  const int n = static_cast<int>(fitness.size());
  const int draws = 100000;

  SECTION("each individual wins as often as it is the better of two draws") {
    sim::Rng rng(31337);
    std::vector<int> wins(fitness.size(), 0);
    for (int k = 0; k < draws; ++k) ++wins[static_cast<size_t>(Tournament(fitness, 2, rng))];
    for (int i = 0; i < n; ++i) {
      // Individual i beats the `below` ones ranked under it: P(win) =
      // ((below + 1)^2 - below^2) / n^2; the best (below = n - 1) wins
      // 1 - ((n - 1) / n)^2 = 9/25 of the time.
      int below = 0;
      for (double f : fitness) below += f < fitness[static_cast<size_t>(i)];
      const double p = ((below + 1.0) * (below + 1.0) - below * below) / (n * n);
      INFO("individual " << i << " (fitness " << fitness[static_cast<size_t>(i)] << ")");
      CHECK(wins[static_cast<size_t>(i)] / double(draws) == Approx(p).margin(0.006));
    }
    CHECK(wins[2] / double(draws) == Approx(1.0 - (4.0 / 5.0) * (4.0 / 5.0)).margin(0.006));
  }

  SECTION("the winner is the better of the next two uniform draws, the first on a tie") {
    const std::vector<double> tied = {1.0, 2.0, 2.0, 0.0, 2.0};
    sim::Rng rng(99), copy(99);
    for (int k = 0; k < 2000; ++k) {
      const int a = static_cast<int>(copy.Below(static_cast<uint32_t>(n)));
      const int b = static_cast<int>(copy.Below(static_cast<uint32_t>(n)));
      const int expected = tied[static_cast<size_t>(b)] > tied[static_cast<size_t>(a)] ? b : a;
      REQUIRE(Tournament(tied, 2, rng) == expected);
    }
  }

  SECTION("a tournament of three favours the best as the best of three draws") {
    sim::Rng rng(5);
    int best_wins = 0;
    for (int k = 0; k < draws; ++k) best_wins += Tournament(fitness, 3, rng) == 2;
    CHECK(best_wins / double(draws) == Approx(1.0 - std::pow(4.0 / 5.0, 3)).margin(0.006));
  }
}

TEST_CASE("the best genome is copied unchanged as individual 0 of the next generation",
          "[master][ga]") {
  GaParams params;
  params.population = GENERATE(7, 8);  // odd: the last pair's second child is dropped
  sim::Rng rng(2024);
  const std::vector<sim::Genome> population = InitialPopulation(params, rng);
  std::vector<double> fitness;
  for (int i = 0; i < params.population; ++i) fitness.push_back(std::fmod(i * 3.7, 5.0));
  const std::vector<int> ranked = RankByFitness(fitness);
  const std::vector<sim::Genome> next = NextGeneration(params, population, fitness, rng);
  REQUIRE(static_cast<int>(next.size()) == params.population);
  CHECK(BitIdentical(next[0], population[static_cast<size_t>(ranked[0])]));

  SECTION("ties go to the earliest individual") {
    std::vector<double> tied(static_cast<size_t>(params.population), 1.0);
    tied[3] = tied[5] = 2.0;
    const std::vector<sim::Genome> after = NextGeneration(params, population, tied, rng);
    CHECK(BitIdentical(after[0], population[3]));
  }

  SECTION("with two elites, the two best in order") {
    params.elites = 2;
    const std::vector<sim::Genome> after = NextGeneration(params, population, fitness, rng);
    CHECK(BitIdentical(after[0], population[static_cast<size_t>(ranked[0])]));
    CHECK(BitIdentical(after[1], population[static_cast<size_t>(ranked[1])]));
  }

  SECTION("every child lies within the bounds") {
    for (const sim::Genome& g : next) {
      const std::vector<double> genes = Genes(g);
      for (int i = 0; i < sim::kGenomeSize; ++i) {
        CHECK(genes[static_cast<size_t>(i)] >= params.bounds.lower[i]);
        CHECK(genes[static_cast<size_t>(i)] <= params.bounds.upper[i]);
      }
    }
  }
}

TEST_CASE("statistics of a generation: fitness summary and diversity as the largest sd over range",
          "[master][ga]") {
  const sim::GenomeBounds bounds;
  sim::Genome a = MidGenome(bounds), b = MidGenome(bounds);
  a.pss = 0.0;
  b.pss = 1.0;  // sd 0.5 over range 1
  a.rsf = 9.0;
  b.rsf = 11.0;  // sd 1 over range 20
  const GenerationStats s = ComputeStats(4, {a, b}, {1.0, 3.0}, bounds);
  CHECK(s.generation == 4);
  CHECK(s.best == 3.0);
  CHECK(s.mean == 2.0);
  CHECK(s.worst == 1.0);
  CHECK(s.sd == 1.0);
  CHECK(s.best_individual == 1);
  CHECK(s.diversity == Approx(0.5));
}

TEST_CASE(
    "the evolution stops when diversity <= 0.04 and mean/best >= 0.95, or at the generation "
    "limit",
    "[master][ga]") {
  GaParams params;
  params.generations = 10;
  GenerationStats s;
  s.generation = 3;
  s.best = 1.0;
  s.mean = 0.95;
  s.diversity = 0.04;
  CHECK(ShouldStop(params, s) == StopReason::kConverged);  // both at their thresholds
  s.diversity = 0.0401;
  CHECK(ShouldStop(params, s) == StopReason::kContinue);
  s.diversity = 0.01;
  s.mean = 0.9499;
  CHECK(ShouldStop(params, s) == StopReason::kContinue);
  s.mean = 1.0;
  CHECK(ShouldStop(params, s) == StopReason::kConverged);

  s.diversity = 0.5;
  s.mean = 0.5;
  s.generation = 9;
  CHECK(ShouldStop(params, s) == StopReason::kContinue);
  s.generation = 10;
  CHECK(ShouldStop(params, s) == StopReason::kGenerationLimit);
  // Converged at the limit: converged says more.
  s.diversity = 0.0;
  s.mean = 1.0;
  CHECK(ShouldStop(params, s) == StopReason::kConverged);

  SECTION("mean/best of a population that scores nothing") {
    GenerationStats zero;
    CHECK(ConvergenceRatio(zero) == 1.0);  // 0 / 0: converged in fitness
    zero.mean = 0.5;
    CHECK(ConvergenceRatio(zero) == 0.0);
    GenerationStats half;
    half.best = 4.0;
    half.mean = 2.0;
    CHECK(ConvergenceRatio(half) == 0.5);
  }
}

TEST_CASE(
    "the initial population is uniform within the bounds except RISD ~ Exp(5) and RPD ~ "
    "Exp(10)",
    "[master][ga]") {
  GaParams params;
  params.population = 20000;
  sim::Rng rng(8);
  const std::vector<sim::Genome> population = InitialPopulation(params, rng);
  REQUIRE(static_cast<int>(population.size()) == params.population);
  std::vector<double> sum(sim::kGenomeSize, 0.0), sum_sq(sim::kGenomeSize, 0.0);
  int risd_below_mean = 0, outside = 0;
  for (const sim::Genome& g : population) {
    const std::vector<double> genes = Genes(g);
    for (int i = 0; i < sim::kGenomeSize; ++i) {
      const size_t k = static_cast<size_t>(i);
      outside += genes[k] < params.bounds.lower[i] || genes[k] > params.bounds.upper[i];
      sum[k] += genes[k];
      sum_sq[k] += genes[k] * genes[k];
    }
    risd_below_mean += g.risd < 0.2;
  }
  CHECK(outside == 0);
  const double n = params.population;
  for (int i = 0; i < sim::kGenomeSize; ++i) {
    INFO("gene " << sim::kGeneNames[i]);
    const size_t k = static_cast<size_t>(i);
    const double mean = sum[k] / n;
    const double sd = std::sqrt(sum_sq[k] / n - mean * mean);
    if (i == 3) {  // RISD: mean 1/5 (and sd 1/5)
      CHECK(mean == Approx(0.2).margin(0.006));
      CHECK(sd == Approx(0.2).margin(0.01));
    } else if (i == 6) {  // RPD: mean 1/10
      CHECK(mean == Approx(0.1).margin(0.003));
      CHECK(sd == Approx(0.1).margin(0.005));
    } else {  // uniform: mid-range, sd range / sqrt(12)
      const double range = Range(params.bounds, i);
      CHECK(mean ==
            Approx(0.5 * (params.bounds.lower[i] + params.bounds.upper[i])).margin(0.01 * range));
      CHECK(sd == Approx(range / std::sqrt(12.0)).margin(0.01 * range));
    }
  }
  // Exponential, not uniform: P(X < mean) = 1 - 1/e.
  CHECK(risd_below_mean / n == Approx(1.0 - std::exp(-1.0)).margin(0.01));
}

}  // namespace
}  // namespace forage::master
