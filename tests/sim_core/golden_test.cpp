// Pinned golden digests of whole trials. Each case is a fixed config, genome
// and pair of seeds; its digest covers both trials' final robot poses, targets
// left, waypoints and every metric (tests/common/world_digest.h).
//
// These values are the simulator's results, frozen. A change to sim_core that
// is meant to be a pure optimisation must leave every one of them unchanged.
// A change that is meant to alter behaviour must update the values it alters
// in the same commit, and say in the commit message why they changed. On a
// mismatch the test prints every case's actual digest as a table to paste.
#include <catch2/catch.hpp>
#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "forage/sim_core/config.h"
#include "forage/sim_core/rng.h"
#include "forage/sim_core/world.h"
#include "sim_test_util.h"

namespace forage::sim {
namespace {

using testing::Hasher;
using testing::HashWorld;
using testing::MakeWorld;

struct GoldenCase {
  const char* name;
  std::function<TrialConfig()> config;
  std::function<Genome()> genome;
  uint64_t digest;
};

TrialConfig Setting(Algorithm algorithm, TargetDistribution distribution, int robots, int targets,
                    double seconds) {
  TrialConfig c;
  c.algorithm = algorithm;
  c.distribution = distribution;
  c.robots = robots;
  c.targets = targets;
  c.length_seconds = seconds;
  return c;
}

// A genome drawn uniformly within the GA's bounds from a fixed stream.
Genome RandomGenome(uint64_t seed) {
  Rng rng(seed);
  const GenomeBounds bounds;
  double genes[kGenomeSize];
  for (int g = 0; g < kGenomeSize; ++g) genes[g] = rng.Uniform(bounds.lower[g], bounds.upper[g]);
  return GenomeFromArray(genes);
}

// The constants of the paper's own ARGoS code (as in
// configs/examples/paper_code_constants.textproto).
TrialConfig PaperCodeConstants(Algorithm algorithm, int robots) {
  TrialConfig c = Setting(algorithm, TargetDistribution::kPartiallyClustered, robots, 512, 600);
  ModelConstants& m = c.model;
  m.decision_interval = 5.0;
  m.detection_radius = 0.06;
  m.density_radius = 0.12;
  m.search_step = 0.175;
  m.turn_rate = 1.9;
  m.target_radius = 0.02;
  m.informed_search_rule = InformedSearchRule::kAngleDecay;
  m.arrival_tolerance = 0.1;
  m.heading_tolerance = 0.2618;
  return c;
}

Genome DefaultGenome() { return Genome{}; }

// Pheromones laid often and kept long, so waypoint lists matter.
Genome PheromoneGenome() {
  Genome g;
  g.rlp = 0.5;
  g.rsf = 1.0;
  g.rpd = 0.01;
  return g;
}

constexpr auto kCpfa = Algorithm::kCpfa;
constexpr auto kMpfa = Algorithm::kMpfa;
constexpr auto kRandom = TargetDistribution::kRandom;
constexpr auto kClustered = TargetDistribution::kClustered;
constexpr auto kPartial = TargetDistribution::kPartiallyClustered;

const std::vector<GoldenCase>& Cases() {
  static const std::vector<GoldenCase> cases = {
      // Every algorithm x distribution, with 4 and 64 robots.
      {"cpfa_random_r4", [] { return Setting(kCpfa, kRandom, 4, 256, 900); }, DefaultGenome,
       0x985a5d56cda9f43d},
      {"cpfa_clustered_r4", [] { return Setting(kCpfa, kClustered, 4, 256, 900); }, DefaultGenome,
       0xbe5084eb27b34e36},
      {"cpfa_partial_r4", [] { return Setting(kCpfa, kPartial, 4, 1024, 900); }, DefaultGenome,
       0xe533740ad0c742f3},
      {"mpfa_random_r4", [] { return Setting(kMpfa, kRandom, 4, 256, 900); }, DefaultGenome,
       0xaca517d651c96235},
      {"mpfa_clustered_r4", [] { return Setting(kMpfa, kClustered, 4, 256, 900); }, DefaultGenome,
       0xae2544fca2a95c14},
      {"mpfa_partial_r4", [] { return Setting(kMpfa, kPartial, 4, 1024, 900); }, DefaultGenome,
       0x26010b519a0ed1c3},
      {"cpfa_random_r64", [] { return Setting(kCpfa, kRandom, 64, 1024, 300); }, DefaultGenome,
       0x396d45259c4bb659},
      {"cpfa_clustered_r64", [] { return Setting(kCpfa, kClustered, 64, 1024, 300); },
       DefaultGenome, 0x9885ae86a6311175},
      {"cpfa_partial_r64", [] { return Setting(kCpfa, kPartial, 64, 1024, 300); }, DefaultGenome,
       0x2b3a64cbd9b24e9b},
      {"mpfa_random_r64", [] { return Setting(kMpfa, kRandom, 64, 1024, 300); }, DefaultGenome,
       0x73bc43ce1012d4cf},
      {"mpfa_clustered_r64", [] { return Setting(kMpfa, kClustered, 64, 1024, 300); },
       DefaultGenome, 0xef042a5e85307ad9},
      {"mpfa_partial_r64", [] { return Setting(kMpfa, kPartial, 64, 1024, 300); }, DefaultGenome,
       0x2b0d2222379d39ba},
      // Crowded nests: the CPFA jam, and 64 robots sharing two small MPFA nests.
      {"cpfa_crowded_r64_2048", [] { return Setting(kCpfa, kPartial, 64, 2048, 450); },
       PheromoneGenome, 0x5527d850a47bbdc0},
      {"mpfa_crowded_2nests_r64",
       [] {
         TrialConfig c = Setting(kMpfa, kPartial, 64, 1024, 450);
         c.nests = 2;
         return c;
       },
       PheromoneGenome, 0xc79802dcfacc22cf},
      // Pheromone-heavy genome, many nests on an uneven explicit layout.
      {"mpfa_explicit_nests_r32",
       [] {
         TrialConfig c = Setting(kMpfa, kPartial, 32, 512, 600);
         c.nests = 3;
         c.nest_positions = {{-4.0, -5.0}, {0.5, 3.0}, {5.5, -1.0}};
         return c;
       },
       PheromoneGenome, 0xd197d6eb909a9fbf},
      {"mpfa_16nests_r64",
       [] {
         TrialConfig c = Setting(kMpfa, kPartial, 64, 1024, 300);
         c.nests = 16;
         return c;
       },
       DefaultGenome, 0x704817a6846ed3a9},
      // The paper code's constants (angle-decay informed search, 5 s decisions).
      {"paper_code_cpfa_r16", [] { return PaperCodeConstants(kCpfa, 16); }, PheromoneGenome,
       0xc0ab8ccdd3a39e24},
      {"paper_code_mpfa_r16", [] { return PaperCodeConstants(kMpfa, 16); }, PheromoneGenome,
       0xc4541544f0c6466e},
      // Model variants that reach the rarer branches of motion: a heading
      // tolerance finer than one turn step (partial turns), no straight run
      // after an avoidance turn, a coarse tick, a small arena.
      {"fine_heading_tolerance_r16",
       [] {
         TrialConfig c = Setting(kMpfa, kPartial, 16, 256, 600);
         c.model.heading_tolerance = 0.01;
         return c;
       },
       DefaultGenome, 0xcf637b5fe2a812af},
      {"no_avoidance_run_r32",
       [] {
         TrialConfig c = Setting(kCpfa, kPartial, 32, 512, 300);
         c.model.avoidance_forward = 0.0;
         return c;
       },
       DefaultGenome, 0x41fe931f50bf6e53},
      {"coarse_tick_small_arena_r24",
       [] {
         TrialConfig c = Setting(kMpfa, kClustered, 24, 256, 600);
         c.model.ticks_per_second = 5;
         c.model.arena_size = 8.0;
         c.model.collision_distance = 0.3;
         c.model.collision_half_angle = 1.2;
         return c;
       },
       DefaultGenome, 0x93fac83f2380953b},
      // Genomes drawn within the GA's bounds.
      {"random_genome_a_cpfa_r16", [] { return Setting(kCpfa, kPartial, 16, 512, 600); },
       [] { return RandomGenome(101); }, 0x6b4bdf78c77de136},
      {"random_genome_b_mpfa_r16", [] { return Setting(kMpfa, kPartial, 16, 512, 600); },
       [] { return RandomGenome(202); }, 0x9cd353b4bf693702},
      {"random_genome_c_mpfa_r64", [] { return Setting(kMpfa, kRandom, 64, 512, 300); },
       [] { return RandomGenome(303); }, 0xc5cd410798ec50f0},
  };
  return cases;
}

constexpr uint64_t kSeeds[] = {20240601, 0x9E3779B97F4A7C15ull};

uint64_t Digest(const GoldenCase& c) {
  Hasher h;
  for (uint64_t seed : kSeeds) {
    const auto world = MakeWorld(c.config(), c.genome(), seed);
    world->RunToEnd();
    h.Int(static_cast<int64_t>(HashWorld(*world)));
  }
  return h.value();
}

TEST_CASE("every golden trial reproduces its pinned digest", "[sim_core][determinism][golden]") {
  std::vector<uint64_t> actual;
  bool all_match = true;
  for (const GoldenCase& c : Cases()) {
    REQUIRE(Validate(c.config()).empty());
    REQUIRE(Validate(c.genome(), GenomeBounds{}).empty());
    actual.push_back(Digest(c));
    all_match = all_match && actual.back() == c.digest;
  }
  if (!all_match) {
    std::string table = "actual digests (name, value; * = differs from the pinned one):\n";
    for (size_t i = 0; i < Cases().size(); ++i) {
      char line[160];
      std::snprintf(line, sizeof line, "  %-30s 0x%016" PRIx64 "%s\n", Cases()[i].name, actual[i],
                    actual[i] == Cases()[i].digest ? "" : "  *");
      table += line;
    }
    FAIL(table);
  }
}

}  // namespace
}  // namespace forage::sim
