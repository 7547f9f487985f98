// The trajectory recorder: the recorded trial is RunTrial()'s trial, and its
// events are the trial's pickups and deliveries, each at its tick.
#include "forage/sim_core/trajectory.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <string>

#include "sim_test_util.h"

namespace forage::sim {
namespace {

using testing::IantConfig;
using testing::RequireSameMetrics;
using testing::SmallConfig;

int CountEvents(const Trajectory& t, TrajectoryEventKind kind) {
  int n = 0;
  for (const TrajectoryEvent& e : t.events) n += e.kind == kind ? 1 : 0;
  return n;
}

void RequireFaithfulRecording(const TrialConfig& config, uint64_t seed, int64_t every) {
  Trajectory t;
  std::string error;
  REQUIRE(RecordTrial(config, Genome{}, seed, every, &t, &error));
  const TrialResult plain = RunTrial(config, Genome{}, seed);
  REQUIRE(plain.ok());
  RequireSameMetrics(t.metrics, plain.metrics);

  REQUIRE(t.frame_ticks.front() == 0);
  REQUIRE(t.frame_ticks.back() == t.total_ticks);
  const size_t cells = t.frame_ticks.size() * static_cast<size_t>(t.robots);
  REQUIRE(t.x.size() == cells);
  REQUIRE(t.mode.size() == cells);
  REQUIRE(t.waypoint_begin.size() == t.frame_ticks.size() + 1);
  REQUIRE(t.nest_deliveries.size() == t.frame_ticks.size() * t.nests.size());

  REQUIRE(CountEvents(t, TrajectoryEventKind::kPickup) == plain.metrics.pickups);
  REQUIRE(CountEvents(t, TrajectoryEventKind::kDelivery) == plain.metrics.deliveries);
  std::vector<int32_t> per_nest(t.nests.size(), 0);
  int64_t last_tick = 0;
  for (const TrajectoryEvent& e : t.events) {
    REQUIRE(e.tick >= last_tick);
    REQUIRE(e.tick >= 1);
    REQUIRE(e.tick <= t.total_ticks);
    last_tick = e.tick;
    if (e.kind == TrajectoryEventKind::kPickup) {
      REQUIRE(e.target >= 0);
      REQUIRE(t.target_taken_tick[static_cast<size_t>(e.target)] == e.tick);
    } else {
      REQUIRE(e.nest >= 0);
      ++per_nest[static_cast<size_t>(e.nest)];
    }
  }
  REQUIRE(per_nest == plain.metrics.deliveries_per_nest);
}

TEST_CASE("a recorded trial is RunTrial's trial, with every event at its tick",
          "[sim_core][trajectory]") {
  SECTION("SPEC CPFA, every tick") {
    RequireFaithfulRecording(SmallConfig(Algorithm::kCpfa, 6, 64, 240), 3, 1);
  }
  SECTION("SPEC MPFA, every 17 ticks (the last frame is not on the grid)") {
    RequireFaithfulRecording(SmallConfig(Algorithm::kMpfa, 8, 64, 240), 4, 17);
  }
  SECTION("CPFA_ARGOS") {
    TrialConfig config = SmallConfig(Algorithm::kCpfa, 6, 64, 240);
    config.model.profile = ModelProfile::kCpfaArgos;
    RequireFaithfulRecording(config, 5, 16);
  }
  SECTION("IANT_ARGOS_MPFA and IANT_ARGOS_CPFA") {
    RequireFaithfulRecording(IantConfig(ModelProfile::kIantArgosMpfa, Algorithm::kMpfa, 6, 240), 6,
                             16);
    RequireFaithfulRecording(IantConfig(ModelProfile::kIantArgosCpfa, Algorithm::kCpfa, 6, 240), 7,
                             16);
  }
}

TEST_CASE("a frame interval below one tick is refused", "[sim_core][trajectory]") {
  Trajectory t;
  std::string error;
  REQUIRE_FALSE(RecordTrial(SmallConfig(Algorithm::kCpfa, 2, 8, 10), Genome{}, 1, 0, &t, &error));
  REQUIRE(error.find("at least one tick") != std::string::npos);
}

TEST_CASE("a frame interval in seconds is whole ticks, at least one", "[sim_core][trajectory]") {
  CHECK(FrameIntervalTicks(1.0, 16) == 16);
  CHECK(FrameIntervalTicks(0.8, 16) == 13);  // 12.8 ticks, rounded
  CHECK(FrameIntervalTicks(0.0625, 16) == 1);
  CHECK(FrameIntervalTicks(0.06, 16) == 0);  // shorter than one tick
  CHECK(FrameIntervalTicks(std::nan(""), 16) == 0);
  CHECK(FrameIntervalTicks(std::numeric_limits<double>::infinity(), 16) == 0);
  CHECK(FrameIntervalTicks(1e300, 16) > 0);  // no overflow
}

}  // namespace
}  // namespace forage::sim
