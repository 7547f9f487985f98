// Target layouts (target_layout.h; docs/model.md, Targets).
#include "forage/sim_core/target_layout.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "forage/sim_core/config.h"
#include "forage/sim_core/rng.h"

namespace forage::sim {
namespace {

TargetLayout Layout(const TrialConfig& config, uint64_t seed) {
  Rng rng(seed);
  TargetLayout layout;
  std::string error;
  const bool ok = MakeTargetLayout(config, rng, &layout, &error);
  INFO("MakeTargetLayout error: " << error);
  REQUIRE(ok);
  return layout;
}

// The spacing rules of docs/model.md (Targets), checked on every pair and every
// nest.
void CheckPlacementRules(const TrialConfig& config, const TargetLayout& layout) {
  const ModelConstants& m = config.model;
  const double r = m.target_radius;
  REQUIRE(static_cast<int>(layout.targets.size()) == config.targets);
  const double limit = m.arena_size / 2 - m.forage_margin - r;
  const std::vector<Point> nests = NestCentres(config);
  const double nest_clear = NestRadius(config) + r;
  int bad_bounds = 0, bad_nest = 0, bad_pairs = 0;
  double closest = INFINITY;
  for (size_t i = 0; i < layout.targets.size(); ++i) {
    const Point p = layout.targets[i];
    if (!(std::fabs(p.x) <= limit + 1e-9 && std::fabs(p.y) <= limit + 1e-9)) ++bad_bounds;
    for (const Point& n : nests) {
      if (std::hypot(p.x - n.x, p.y - n.y) < nest_clear - 1e-12) ++bad_nest;
    }
    for (size_t j = i + 1; j < layout.targets.size(); ++j) {
      const Point q = layout.targets[j];
      const double d = std::hypot(p.x - q.x, p.y - q.y);
      closest = std::min(closest, d);
      if (d < 2 * r - 1e-12) ++bad_pairs;
    }
  }
  INFO("closest pair " << closest);
  CHECK(bad_bounds == 0);
  CHECK(bad_nest == 0);
  CHECK(bad_pairs == 0);
  int in_clusters = 0;
  for (const ClusterRecord& c : layout.clusters) in_clusters += c.count;
  CHECK(in_clusters == config.targets);
}

TEST_CASE("every distribution places exactly N targets obeying the spacing, nest and range rules",
          "[sim_core][targets]") {
  const auto algorithm = GENERATE(Algorithm::kCpfa, Algorithm::kMpfa);
  const auto distribution = GENERATE(TargetDistribution::kRandom, TargetDistribution::kClustered,
                                     TargetDistribution::kPartiallyClustered);
  const int n = GENERATE(128, 256, 1000);
  TrialConfig config;
  config.algorithm = algorithm;
  config.distribution = distribution;
  config.targets = n;
  for (uint64_t seed : {1u, 2u, 3u}) {
    INFO("algorithm " << static_cast<int>(algorithm) << " distribution "
                      << static_cast<int>(distribution) << " n " << n << " seed " << seed);
    CheckPlacementRules(config, Layout(config, seed));
  }
}

TEST_CASE("the largest partially clustered layout (2048) obeys the placement rules",
          "[sim_core][targets]") {
  TrialConfig config;
  config.targets = 2048;
  config.algorithm = GENERATE(Algorithm::kCpfa, Algorithm::kMpfa);
  CheckPlacementRules(config, Layout(config, 77));
}

TEST_CASE("targets keep clear of a large custom nest and of a narrow forage range",
          "[sim_core][targets]") {
  TrialConfig config;
  config.algorithm = Algorithm::kCpfa;
  config.model.cpfa_nest_radius = 2.0;
  config.model.forage_margin = 1.5;
  config.targets = 512;
  config.distribution = GENERATE(TargetDistribution::kRandom, TargetDistribution::kClustered,
                                 TargetDistribution::kPartiallyClustered);
  CheckPlacementRules(config, Layout(config, 5));
}

TEST_CASE("a random layout is made of single targets", "[sim_core][targets]") {
  TrialConfig config;
  config.distribution = TargetDistribution::kRandom;
  config.targets = 300;
  const TargetLayout layout = Layout(config, 4);
  REQUIRE(layout.clusters.size() == 300);
  for (const ClusterRecord& c : layout.clusters) {
    CHECK(c.side == 1);
    CHECK(c.count == 1);
  }
}

TEST_CASE("a clustered layout holds N/64 clusters of 8 x 8, the last one partial",
          "[sim_core][targets]") {
  TrialConfig config;
  config.distribution = TargetDistribution::kClustered;
  config.targets = 256;
  TargetLayout layout = Layout(config, 4);
  REQUIRE(layout.clusters.size() == 4);
  for (const ClusterRecord& c : layout.clusters) {
    CHECK(c.side == 8);
    CHECK(c.count == 64);
  }
  config.targets = 300;  // 4 full clusters and one of 44
  layout = Layout(config, 4);
  REQUIRE(layout.clusters.size() == 5);
  CHECK(layout.clusters.back().count == 44);
  CHECK(layout.clusters.back().side == 8);
}

// Each cluster fills its side x side grid row by row from its corner, with a
// grid spacing of `factor` (default three) target radii.
void CheckClusterGrids(const TargetLayout& layout, double target_radius, double factor = 3.0) {
  const double spacing = factor * target_radius;
  size_t next = 0;
  int mismatches = 0;
  for (const ClusterRecord& c : layout.clusters) {
    for (int k = 0; k < c.count; ++k, ++next) {
      REQUIRE(next < layout.targets.size());
      const Point p = layout.targets[next];
      const double ex = c.corner.x + (k % c.side) * spacing;
      const double ey = c.corner.y + (k / c.side) * spacing;
      if (std::fabs(p.x - ex) > 1e-9 || std::fabs(p.y - ey) > 1e-9) ++mismatches;
    }
  }
  CHECK(next == layout.targets.size());
  CHECK(mismatches == 0);
  // Neighbours in a row sit exactly one spacing apart.
  int rows_checked = 0;
  size_t first = 0;
  for (const ClusterRecord& c : layout.clusters) {
    if (c.side > 1 && c.count >= 2) {
      const Point a = layout.targets[first], b = layout.targets[first + 1];
      CHECK(std::hypot(b.x - a.x, b.y - a.y) == Approx(spacing).epsilon(1e-9));
      ++rows_checked;
    }
    first += static_cast<size_t>(c.count);
  }
  CHECK(rows_checked > 0);
}

TEST_CASE("cluster targets sit on a square grid of spacing 3 x target_radius",
          "[sim_core][targets]") {
  TrialConfig config;
  config.targets = 1024;
  config.distribution =
      GENERATE(TargetDistribution::kClustered, TargetDistribution::kPartiallyClustered);
  SECTION("with the default radius (0.15 m grid)") {
    CheckClusterGrids(Layout(config, 11), config.model.target_radius);
  }
  SECTION("with a radius of 0.04 m (0.12 m grid)") {
    config.model.target_radius = 0.04;
    CheckClusterGrids(Layout(config, 11), 0.04);
  }
  SECTION("with a spacing factor of 4 (0.2 m grid)") {
    config.model.cluster_spacing_factor = 4.0;
    CheckClusterGrids(Layout(config, 11), config.model.target_radius, 4.0);
  }
}

TEST_CASE("model.cluster_side sets the side of a clustered layout's clusters",
          "[sim_core][targets]") {
  TrialConfig config;
  config.distribution = TargetDistribution::kClustered;
  config.targets = 100;
  config.model.cluster_side = 4;  // 6 clusters of 16 and one of 4
  const TargetLayout layout = Layout(config, 4);
  REQUIRE(layout.clusters.size() == 7);
  for (size_t i = 0; i < layout.clusters.size(); ++i) {
    CHECK(layout.clusters[i].side == 4);
    CHECK(layout.clusters[i].count == (i < 6 ? 16 : 4));
  }
  CHECK(layout.targets.size() == 100);
  CheckClusterGrids(layout, config.model.target_radius);
}

TEST_CASE("the power-law plan has the minimal level count and quotas summing to N for every N",
          "[sim_core][targets]") {
  for (int n = 1; n <= 2048; ++n) {
    const PowerLawPlan plan = PlanPartiallyClustered(n);
    INFO("n = " << n);
    const int p = plan.levels - 1;
    REQUIRE(p >= 1);
    const auto capacity = [](int q) { return static_cast<long long>(std::pow(4, q)) * (q + 1); };
    REQUIRE(capacity(p) >= n);
    if (p > 1) REQUIRE(capacity(p - 1) < n);
    REQUIRE(plan.quotas.size() == static_cast<size_t>(plan.levels));
    REQUIRE(plan.sides.size() == static_cast<size_t>(plan.levels));
    REQUIRE(plan.max_clusters.size() == static_cast<size_t>(plan.levels));
    int sum = 0;
    for (int h = 0; h < plan.levels; ++h) {
      const size_t hh = static_cast<size_t>(h);
      REQUIRE(plan.sides[hh] == (1 << (plan.levels - 1 - h)));
      REQUIRE(plan.max_clusters[hh] == (1 << (2 * h)));
      REQUIRE(plan.quotas[hh] >= 0);
      // Each level's quota fits in its clusters.
      REQUIRE(plan.quotas[hh] <= plan.max_clusters[hh] * plan.sides[hh] * plan.sides[hh]);
      sum += plan.quotas[hh];
    }
    REQUIRE(sum == n);
  }
}

struct LevelUse {
  int side = 0;
  int clusters = 0;
  int last = 0;   // size of the last cluster of the level
  int total = 0;  // targets of the level
};

std::map<int, LevelUse> LevelsOf(const TargetLayout& layout) {
  std::map<int, LevelUse> levels;
  for (const ClusterRecord& c : layout.clusters) {
    LevelUse& u = levels[c.level];
    if (u.clusters > 0) CHECK(u.side == c.side);
    u.side = c.side;
    ++u.clusters;
    u.last = c.count;
    u.total += c.count;
  }
  return levels;
}

void CheckLevel(const std::map<int, LevelUse>& levels, int level, int side, int clusters, int last,
                int total) {
  INFO("level " << level);
  REQUIRE(levels.count(level) == 1);
  const LevelUse& u = levels.at(level);
  CHECK(u.side == side);
  CHECK(u.clusters == clusters);
  CHECK(u.last == last);
  CHECK(u.total == total);
}

TEST_CASE("128 partially clustered targets use 4 levels of 32", "[sim_core][targets][power_law]") {
  const PowerLawPlan plan = PlanPartiallyClustered(128);
  CHECK(plan.levels == 4);
  CHECK(plan.quotas == std::vector<int>{32, 32, 32, 32});
  CHECK(plan.sides == std::vector<int>{8, 4, 2, 1});
  TrialConfig config;
  config.targets = 128;
  const auto levels = LevelsOf(Layout(config, 3));
  CHECK(levels.size() == 4);
  CheckLevel(levels, 0, 8, 1, 32, 32);
  CheckLevel(levels, 1, 4, 2, 16, 32);
  CheckLevel(levels, 2, 2, 8, 4, 32);
  CheckLevel(levels, 3, 1, 32, 1, 32);
}

TEST_CASE("256 partially clustered targets match iAnt-ARGoS: 1, 4, 16 clusters and 64 singles",
          "[sim_core][targets][power_law]") {
  TrialConfig config;
  config.targets = 256;
  const auto levels = LevelsOf(Layout(config, 3));
  CheckLevel(levels, 0, 8, 1, 64, 64);
  CheckLevel(levels, 1, 4, 4, 16, 64);
  CheckLevel(levels, 2, 2, 16, 4, 64);
  CheckLevel(levels, 3, 1, 64, 1, 64);
}

TEST_CASE("1024 partially clustered targets use 5 levels, quotas 204 and 205 x 4",
          "[sim_core][targets][power_law]") {
  const PowerLawPlan plan = PlanPartiallyClustered(1024);
  CHECK(plan.levels == 5);
  CHECK(plan.quotas == std::vector<int>{204, 205, 205, 205, 205});
  CHECK(plan.sides == std::vector<int>{16, 8, 4, 2, 1});
  TrialConfig config;
  config.targets = 1024;
  config.algorithm = GENERATE(Algorithm::kCpfa, Algorithm::kMpfa);
  const auto levels = LevelsOf(Layout(config, 3));
  CHECK(levels.size() == 5);
  CheckLevel(levels, 0, 16, 1, 204, 204);
  CheckLevel(levels, 1, 8, 4, 13, 205);
  CheckLevel(levels, 2, 4, 13, 13, 205);
  CheckLevel(levels, 3, 2, 52, 1, 205);
  CheckLevel(levels, 4, 1, 205, 1, 205);
}

TEST_CASE("2048 partially clustered targets use 6 levels, quotas 338 and 342 x 5",
          "[sim_core][targets][power_law]") {
  const PowerLawPlan plan = PlanPartiallyClustered(2048);
  CHECK(plan.levels == 6);
  CHECK(plan.quotas == std::vector<int>{338, 342, 342, 342, 342, 342});
  CHECK(plan.sides == std::vector<int>{32, 16, 8, 4, 2, 1});
  TrialConfig config;
  config.targets = 2048;
  const auto levels = LevelsOf(Layout(config, 3));
  CHECK(levels.size() == 6);
  CheckLevel(levels, 0, 32, 1, 338, 338);
  CheckLevel(levels, 1, 16, 2, 86, 342);
  CheckLevel(levels, 2, 8, 6, 22, 342);
  CheckLevel(levels, 3, 4, 22, 6, 342);
  CheckLevel(levels, 4, 2, 86, 2, 342);
  CheckLevel(levels, 5, 1, 342, 1, 342);
}

TEST_CASE("the same layout seed gives the same layout and another seed a different one",
          "[sim_core][targets][determinism]") {
  TrialConfig config;
  config.targets = 512;
  const TargetLayout a = Layout(config, 21), b = Layout(config, 21), c = Layout(config, 22);
  REQUIRE(a.targets.size() == b.targets.size());
  int same = 0, differ = 0;
  for (size_t i = 0; i < a.targets.size(); ++i) {
    same += a.targets[i].x == b.targets[i].x && a.targets[i].y == b.targets[i].y ? 1 : 0;
    differ += a.targets[i].x != c.targets[i].x || a.targets[i].y != c.targets[i].y ? 1 : 0;
  }
  CHECK(same == 512);
  CHECK(differ > 500);
}

TEST_CASE("an impossible layout fails with an error instead of looping", "[sim_core][targets]") {
  TrialConfig config;
  config.distribution = TargetDistribution::kClustered;
  config.targets = 64;
  config.model.arena_size = 1.2;  // an 8 x 8 cluster needs 1.15 m plus the margins
  config.model.forage_margin = 0.05;
  config.model.layout_attempts = 3;
  Rng rng(1);
  TargetLayout layout;
  std::string error;
  CHECK_FALSE(MakeTargetLayout(config, rng, &layout, &error));
  CHECK_FALSE(error.empty());

  // Room for the cluster, but the nest is in the way of every corner.
  TrialConfig crowded;
  crowded.algorithm = Algorithm::kCpfa;
  crowded.distribution = TargetDistribution::kClustered;
  crowded.targets = 64;
  crowded.model.arena_size = 1.6;
  crowded.model.forage_margin = 0.05;
  crowded.model.layout_attempts = 3;
  error.clear();
  CHECK_FALSE(MakeTargetLayout(crowded, rng, &layout, &error));
  CHECK_FALSE(error.empty());
}

}  // namespace
}  // namespace forage::sim
