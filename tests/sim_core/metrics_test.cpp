// The per-robot, per-minute and per-target helpers of TrialMetrics (docs/model.md,
// Metrics of a trial).
#include "forage/sim_core/metrics.h"

#include <catch2/catch.hpp>
#include <cmath>

namespace forage::sim {
namespace {

TrialMetrics Sample() {
  TrialMetrics m;
  m.deliveries = 30;
  m.robot_count = 5;
  m.length_seconds = 120.0;
  m.collision_seconds = 45.0;
  m.travel_seconds = 300.0;
  m.search_seconds = 150.0;
  return m;
}

TEST_CASE("the foraging rate is deliveries per robot per minute", "[sim_core][metrics]") {
  const TrialMetrics m = Sample();
  CHECK(m.ForagingRate() == Approx(30.0 / 5 / 2));
  TrialMetrics half = m;
  half.length_seconds = 90.0;
  CHECK(half.ForagingRate() == Approx(30.0 / 5 / 1.5));
}

TEST_CASE("collision, travel and search times are reported per robot per target",
          "[sim_core][metrics]") {
  const TrialMetrics m = Sample();
  CHECK(m.CollisionPerRobotPerTarget() == Approx(45.0 / 5 / 30));
  CHECK(m.TravelPerRobotPerTarget() == Approx(300.0 / 5 / 30));
  CHECK(m.SearchPerRobotPerTarget() == Approx(150.0 / 5 / 30));
}

TEST_CASE("the per-target times are NaN when nothing was delivered", "[sim_core][metrics]") {
  TrialMetrics m = Sample();
  m.deliveries = 0;
  CHECK(std::isnan(m.CollisionPerRobotPerTarget()));
  CHECK(std::isnan(m.TravelPerRobotPerTarget()));
  CHECK(std::isnan(m.SearchPerRobotPerTarget()));
  // No deliveries is a rate of zero, not an undefined rate.
  CHECK(m.ForagingRate() == 0.0);
}

TEST_CASE("every helper is NaN for a trial without robots or time", "[sim_core][metrics]") {
  TrialMetrics m = Sample();
  m.robot_count = 0;
  CHECK(std::isnan(m.ForagingRate()));
  CHECK(std::isnan(m.CollisionPerRobotPerTarget()));
  m = Sample();
  m.length_seconds = 0.0;
  CHECK(std::isnan(m.ForagingRate()));
}

}  // namespace
}  // namespace forage::sim
