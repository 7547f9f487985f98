// The Poisson CDF of the nest decision and the pheromone waypoint lists
// (pheromones.h; docs/model.md, The controller and Pheromones).
#include "pheromones.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "forage/sim_core/rng.h"

namespace forage::sim {
namespace {

TEST_CASE("PoissonCdf matches hand-computed values", "[sim_core][pheromones]") {
  CHECK(PoissonCdf(1, 1.17) == Approx(0.674).margin(1e-3));
  CHECK(PoissonCdf(9, 14.0) == Approx(0.109).margin(1e-3));
  CHECK(PoissonCdf(1, 14.0) == Approx(1.2e-5).margin(1e-6));
  CHECK(PoissonCdf(1, 4.27) == Approx(0.074).margin(1e-3));
  // Exact forms: P(X <= 0) = e^-l, P(X <= 1) = e^-l (1 + l).
  CHECK(PoissonCdf(0, 2.0) == Approx(std::exp(-2.0)).epsilon(1e-14));
  CHECK(PoissonCdf(1, 1.17) == Approx(std::exp(-1.17) * 2.17).epsilon(1e-14));
}

TEST_CASE("PoissonCdf rises with k toward 1 and falls with lambda", "[sim_core][pheromones]") {
  for (double lambda : {0.5, 3.75, 14.0}) {
    double previous = 0.0;
    for (int k = 0; k <= 60; ++k) {
      const double p = PoissonCdf(k, lambda);
      // Strictly rising until it saturates at 1 in double precision.
      if (k <= 10) {
        REQUIRE(p > previous);
      } else {
        REQUIRE(p >= previous);
      }
      REQUIRE(p <= 1.0 + 1e-12);
      previous = p;
    }
    CHECK(previous == Approx(1.0).margin(1e-9));
  }
  for (int k : {1, 4, 9}) CHECK(PoissonCdf(k, 2.0) > PoissonCdf(k, 6.0));
  // A zero rate lays (or returns) with certainty.
  CHECK(PoissonCdf(1, 0.0) == 1.0);
}

TEST_CASE("a waypoint's strength after t seconds is exp(-rate t)", "[sim_core][pheromones]") {
  PheromoneLists lists;
  lists.Init(1, 4, 0.25, 0.001);
  lists.Lay(0, Point{1.0, 2.0}, 10.0);
  CHECK(lists.Strength(0, 10.0) == 1.0);
  for (double t : {0.5, 1.0, 4.0, 12.5}) {
    CHECK(lists.Strength(0, 10.0 + t) == Approx(std::exp(-0.25 * t)).epsilon(1e-12));
  }
}

TEST_CASE("a waypoint is removed once its strength falls to the threshold",
          "[sim_core][pheromones]") {
  const double rate = 0.1, threshold = 0.001;
  PheromoneLists lists;
  lists.Init(1, 4, rate, threshold);
  lists.Lay(0, Point{1.0, 1.0}, 0.0);
  const double gone_at = std::log(1.0 / threshold) / rate;  // 69.08 s
  lists.Expire(gone_at - 0.05);
  CHECK_FALSE(lists.Empty(0));
  int seen = 0;
  lists.ForEach(gone_at - 0.05, [&](int, Point, double strength) {
    ++seen;
    CHECK(strength > threshold);
  });
  CHECK(seen == 1);
  lists.Expire(gone_at + 0.05);
  CHECK(lists.Empty(0));
  seen = 0;
  lists.ForEach(gone_at + 0.05, [&](int, Point, double) { ++seen; });
  CHECK(seen == 0);
}

TEST_CASE("expiry drops the oldest waypoints first and keeps younger ones",
          "[sim_core][pheromones]") {
  PheromoneLists lists;
  lists.Init(1, 8, 0.1, 0.001);
  lists.Lay(0, Point{1.0, 0.0}, 0.0);
  lists.Lay(0, Point{2.0, 0.0}, 30.0);
  lists.Expire(75.0);  // the first is 75 s old (0.00055), the second 45 s (0.011)
  REQUIRE_FALSE(lists.Empty(0));
  std::vector<Point> left;
  lists.ForEach(75.0, [&](int, Point p, double) { left.push_back(p); });
  REQUIRE(left.size() == 1);
  CHECK(left[0].x == 2.0);
  // With one waypoint left, every roulette draw picks it.
  CHECK(lists.Pick(0, 75.0, 0.0).x == 2.0);
  CHECK(lists.Pick(0, 75.0, 0.999).x == 2.0);
}

TEST_CASE("each nest keeps its own waypoint list", "[sim_core][pheromones]") {
  PheromoneLists lists;
  lists.Init(3, 8, 0.05, 0.001);
  CHECK(lists.Empty(0));
  CHECK(lists.Empty(1));
  CHECK(lists.Empty(2));
  lists.Lay(1, Point{-1.0, 3.0}, 0.0);
  lists.Lay(2, Point{4.0, 4.0}, 1.0);
  lists.Lay(1, Point{-2.0, 3.0}, 2.0);
  CHECK(lists.Empty(0));
  CHECK_FALSE(lists.Empty(1));
  CHECK_FALSE(lists.Empty(2));
  std::vector<int> count(3, 0);
  lists.ForEach(2.0, [&](int nest, Point p, double) {
    ++count[static_cast<size_t>(nest)];
    if (nest == 1) CHECK(p.y == 3.0);
    if (nest == 2) CHECK(p.x == 4.0);
  });
  CHECK(count == std::vector<int>{0, 2, 1});
  for (int i = 0; i < 20; ++i) CHECK(lists.Pick(2, 2.0, i / 20.0).x == 4.0);
}

TEST_CASE("Pick chooses waypoints in proportion to their current strength",
          "[sim_core][pheromones]") {
  const double rate = 0.2;
  const double half_life = std::log(2.0) / rate;
  PheromoneLists lists;
  lists.Init(1, 8, rate, 0.001);
  lists.Lay(0, Point{0.0, 0.0}, 0.0);
  lists.Lay(0, Point{1.0, 0.0}, half_life);
  lists.Lay(0, Point{2.0, 0.0}, 2 * half_life);
  const double now = 2 * half_life;  // strengths 0.25, 0.5, 1
  lists.Expire(now);
  Rng rng(2024);
  std::vector<int> hits(3, 0);
  const int draws = 70000;
  for (int i = 0; i < draws; ++i) {
    const Point p = lists.Pick(0, now, rng.Uniform());
    ++hits[static_cast<size_t>(std::lround(p.x))];
  }
  CHECK(hits[0] / static_cast<double>(draws) == Approx(1.0 / 7).margin(0.01));
  CHECK(hits[1] / static_cast<double>(draws) == Approx(2.0 / 7).margin(0.01));
  CHECK(hits[2] / static_cast<double>(draws) == Approx(4.0 / 7).margin(0.01));
  // The wheel's ends: u = 0 picks the oldest, u close to 1 the youngest.
  CHECK(lists.Pick(0, now, 0.0).x == 0.0);
  CHECK(lists.Pick(0, now, 0.99).x == 2.0);
}

TEST_CASE("stored weights stay 1 until a refresh and change only at refreshes",
          "[sim_core][pheromones]") {
  PheromoneLists lists;
  lists.Init(1, 4, 0.5, 0.001, /*stored_weights=*/true);
  lists.Lay(0, Point{1.0, 2.0}, 10.0);
  CHECK(lists.Strength(0, 10.0) == 1.0);
  CHECK(lists.Strength(0, 50.0) == 1.0);  // the clock alone does not decay it
  lists.Expire(1000.0);                   // nor expire it
  REQUIRE_FALSE(lists.Empty(0));
  lists.Refresh(10.5);
  CHECK(lists.Strength(0, 99.0) == Approx(std::exp(-0.25)).epsilon(1e-15));
  lists.Refresh(11.0);
  CHECK(lists.Strength(0, 11.0) == Approx(std::exp(-0.5)).epsilon(1e-12));
  // A waypoint laid after that refresh starts at 1 beside the decayed one.
  lists.Lay(0, Point{3.0, 4.0}, 11.0);
  std::vector<double> strengths;
  lists.ForEach(11.0, [&](int, Point, double s) { strengths.push_back(s); });
  REQUIRE(strengths.size() == 2);
  CHECK(strengths[1] == 1.0);
}

TEST_CASE("a refresh drops every waypoint at or below the threshold wherever it stands",
          "[sim_core][pheromones]") {
  PheromoneLists lists;
  lists.Init(1, 8, 1.0, 0.001, /*stored_weights=*/true);
  // Decay runs from each waypoint's given time, so a later one can be older.
  lists.Lay(0, Point{1.0, 0.0}, 5.0);
  lists.Lay(0, Point{2.0, 0.0}, 0.0);  // exp(-8) = 0.00034 at t = 8
  lists.Lay(0, Point{3.0, 0.0}, 5.0);
  lists.Lay(0, Point{4.0, 0.0}, 0.0);  // the tail, dropped as well
  lists.Refresh(8.0);
  lists.Lay(0, Point{5.0, 0.0}, 8.0);  // appended after the new tail
  std::vector<double> xs;
  lists.ForEach(8.0, [&](int, Point p, double) { xs.push_back(p.x); });
  CHECK(xs == std::vector<double>{1.0, 3.0, 5.0});
  CHECK(lists.Pick(0, 8.0, 0.0).x == 1.0);
  CHECK(lists.Pick(0, 8.0, 0.999).x == 5.0);
  lists.Refresh(30.0);  // every weight below the threshold now
  CHECK(lists.Empty(0));
  lists.Lay(0, Point{6.0, 0.0}, 30.0);
  xs.clear();
  lists.ForEach(30.0, [&](int, Point p, double) { xs.push_back(p.x); });
  CHECK(xs == std::vector<double>{6.0});
}

}  // namespace
}  // namespace forage::sim
