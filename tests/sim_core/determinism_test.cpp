// The determinism contract: the same config, genome and seed give the same
// trial, on every run and every thread.
#include <catch2/catch.hpp>
#include <cstdint>
#include <ios>
#include <thread>
#include <vector>

#include "forage/sim_core/world.h"
#include "sim_test_util.h"

namespace forage::sim {
namespace {

using testing::HashWorld;
using testing::MakeWorld;
using testing::RequireSameMetrics;
using testing::SameBits;
using testing::SmallConfig;

TEST_CASE("the same seed gives identical metrics", "[sim_core][determinism]") {
  const Algorithm algorithm = GENERATE(Algorithm::kCpfa, Algorithm::kMpfa);
  const TrialConfig config = SmallConfig(algorithm, 16, 256, 120.0);
  const TrialResult a = RunTrial(config, Genome{}, 1234);
  const TrialResult b = RunTrial(config, Genome{}, 1234);
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  CHECK(a.metrics.pickups > 0);  // something happened worth comparing
  RequireSameMetrics(a.metrics, b.metrics);
}

TEST_CASE("different seeds give different metrics", "[sim_core][determinism]") {
  const TrialConfig config = SmallConfig(Algorithm::kMpfa, 16, 256, 120.0);
  const TrialResult a = RunTrial(config, Genome{}, 1);
  const TrialResult b = RunTrial(config, Genome{}, 2);
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  int differing = 0;
  for (size_t i = 0; i < a.metrics.robots.size(); ++i) {
    differing += a.metrics.robots[i].search_seconds != b.metrics.robots[i].search_seconds ? 1 : 0;
  }
  CHECK(differing > 0);
}

TEST_CASE("different seeds give different target layouts", "[sim_core][determinism]") {
  const TrialConfig config = SmallConfig(Algorithm::kMpfa, 16, 256, 60.0);
  const auto a = MakeWorld(config, Genome{}, 1)->TargetsLeft();
  const auto b = MakeWorld(config, Genome{}, 2)->TargetsLeft();
  const auto a2 = MakeWorld(config, Genome{}, 1)->TargetsLeft();
  REQUIRE(a.size() == 256);
  REQUIRE(b.size() == 256);
  REQUIRE(a2.size() == 256);
  int same_as_other = 0, same_as_self = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    same_as_other += a[i].x == b[i].x && a[i].y == b[i].y ? 1 : 0;
    same_as_self += a[i].x == a2[i].x && a[i].y == a2[i].y ? 1 : 0;
  }
  CHECK(same_as_other == 0);
  CHECK(same_as_self == 256);
}

TEST_CASE("the layout and start poses depend on the seed only, not on the genome",
          "[sim_core][determinism]") {
  const TrialConfig config = SmallConfig(Algorithm::kMpfa, 16, 256, 60.0);
  Genome other;
  other.pss = 0.1;
  other.usv = 1.0;
  other.rpd = 0.5;
  const auto a = MakeWorld(config, Genome{}, 99);
  const auto b = MakeWorld(config, other, 99);
  const auto ta = a->TargetsLeft(), tb = b->TargetsLeft();
  REQUIRE(ta.size() == tb.size());
  for (size_t i = 0; i < ta.size(); ++i) {
    CHECK(ta[i].x == tb[i].x);
    CHECK(ta[i].y == tb[i].y);
  }
  for (int i = 0; i < a->robot_count(); ++i) {
    CHECK(a->Robot(i).position.x == b->Robot(i).position.x);
    CHECK(a->Robot(i).position.y == b->Robot(i).position.y);
    CHECK(a->Robot(i).heading == b->Robot(i).heading);
    CHECK(a->Robot(i).home_nest == b->Robot(i).home_nest);
  }
}

TEST_CASE("two worlds stepped in lockstep are bit-identical at every 100th tick",
          "[sim_core][determinism]") {
  const Algorithm algorithm = GENERATE(Algorithm::kCpfa, Algorithm::kMpfa);
  const TrialConfig config = SmallConfig(algorithm, 16, 256, 120.0);
  Genome genome;
  genome.rlp = 0.5;  // lay pheromones often, so the waypoint lists are compared too
  const auto a = MakeWorld(config, genome, 4242);
  const auto b = MakeWorld(config, genome, 4242);
  int compared = 0;
  bool saw_waypoints = false;
  while (a->tick() < a->total_ticks()) {
    if (a->tick() % 100 == 0) {
      INFO("tick " << a->tick());
      REQUIRE(b->tick() == a->tick());
      for (int i = 0; i < a->robot_count(); ++i) {
        const RobotView ra = a->Robot(i), rb = b->Robot(i);
        REQUIRE(SameBits(ra.position.x, rb.position.x));
        REQUIRE(SameBits(ra.position.y, rb.position.y));
        REQUIRE(SameBits(ra.heading, rb.heading));
        REQUIRE(SameBits(ra.destination.x, rb.destination.x));
        REQUIRE(SameBits(ra.destination.y, rb.destination.y));
        REQUIRE(ra.mode == rb.mode);
        REQUIRE(ra.carrying == rb.carrying);
        REQUIRE(ra.informed == rb.informed);
        REQUIRE(ra.avoiding == rb.avoiding);
        REQUIRE(ra.return_nest == rb.return_nest);
      }
      const auto wa = a->Waypoints(), wb = b->Waypoints();
      REQUIRE(wa.size() == wb.size());
      for (size_t w = 0; w < wa.size(); ++w) {
        REQUIRE(SameBits(wa[w].strength, wb[w].strength));
        REQUIRE(wa[w].nest == wb[w].nest);
      }
      saw_waypoints = saw_waypoints || !wa.empty();
      REQUIRE(a->TargetsLeft().size() == b->TargetsLeft().size());
      REQUIRE(HashWorld(*a) == HashWorld(*b));
      ++compared;
    }
    a->Step();
    b->Step();
  }
  CHECK(compared == 20);
  CHECK(saw_waypoints);
  RequireSameMetrics(a->Metrics(), b->Metrics());
}

TEST_CASE("RunTrial gives the same results on 1 thread and on 4 threads",
          "[sim_core][determinism][threads]") {
  const TrialConfig config = SmallConfig(Algorithm::kMpfa, 16, 256, 90.0);
  const Genome genome;
  constexpr int kTrials = 8;
  auto seed_of = [](int trial) { return TrialSeed(77, 3, static_cast<uint64_t>(trial)); };

  std::vector<TrialResult> serial(kTrials);
  for (int t = 0; t < kTrials; ++t)
    serial[static_cast<size_t>(t)] = RunTrial(config, genome, seed_of(t));

  std::vector<TrialResult> parallel(kTrials);
  std::vector<std::thread> threads;
  for (int w = 0; w < 4; ++w) {
    threads.emplace_back([&, w] {
      for (int t = w; t < kTrials; t += 4) {
        parallel[static_cast<size_t>(t)] = RunTrial(config, genome, seed_of(t));
      }
    });
  }
  for (std::thread& th : threads) th.join();

  for (int t = 0; t < kTrials; ++t) {
    INFO("trial " << t);
    REQUIRE(serial[static_cast<size_t>(t)].ok());
    REQUIRE(parallel[static_cast<size_t>(t)].ok());
    RequireSameMetrics(serial[static_cast<size_t>(t)].metrics,
                       parallel[static_cast<size_t>(t)].metrics);
  }
  // The trials themselves differ (each index has its own seed).
  CHECK(serial[0].metrics.search_seconds != serial[1].metrics.search_seconds);
}

TEST_CASE("RunTrial gives the same metrics as stepping a World to the end",
          "[sim_core][determinism]") {
  const TrialConfig config = SmallConfig(Algorithm::kCpfa, 16, 256, 60.0);
  const TrialResult r = RunTrial(config, Genome{}, 5);
  const auto world = MakeWorld(config, Genome{}, 5);
  while (world->tick() < world->total_ticks()) world->Step();
  REQUIRE(r.ok());
  RequireSameMetrics(r.metrics, world->Metrics());
}

}  // namespace
}  // namespace forage::sim
