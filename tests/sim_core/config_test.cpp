// Validation and derived values of the config structs (config.h).
#include "forage/sim_core/config.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace forage::sim {
namespace {

std::string Describe(const std::vector<ConfigProblem>& problems) {
  std::ostringstream out;
  for (const ConfigProblem& p : problems) out << p.field << ": " << p.message << "\n";
  return out.str();
}

bool Names(const std::vector<ConfigProblem>& problems, const std::string& field) {
  for (const ConfigProblem& p : problems) {
    if (p.field == field) return !p.message.empty();
  }
  return false;
}

TEST_CASE("the default config is valid for both algorithms", "[sim_core][config]") {
  TrialConfig config;
  config.algorithm = GENERATE(Algorithm::kCpfa, Algorithm::kMpfa);
  const auto problems = Validate(config);
  INFO(Describe(problems));
  CHECK(problems.empty());
}

TEST_CASE("the paper's largest settings are valid", "[sim_core][config]") {
  TrialConfig config;
  config.algorithm = GENERATE(Algorithm::kCpfa, Algorithm::kMpfa);
  SECTION("64 robots, 1024 targets") {
    config.robots = 64;
    config.targets = 1024;
  }
  SECTION("32 robots, 2048 targets") {
    config.robots = 32;
    config.targets = 2048;
  }
  const auto problems = Validate(config);
  INFO(Describe(problems));
  CHECK(problems.empty());
}

TEST_CASE("Validate rejects a robot count of zero or less, naming robots", "[sim_core][config]") {
  TrialConfig config;
  config.robots = GENERATE(0, -3);
  const auto problems = Validate(config);
  INFO(Describe(problems));
  CHECK(Names(problems, "robots"));
  CHECK(problems.size() == 1);
}

TEST_CASE("Validate rejects a nest outside the arena, naming its entry of nest_positions",
          "[sim_core][config]") {
  TrialConfig config;
  config.algorithm = Algorithm::kMpfa;
  config.nests = 2;
  config.nest_positions = {Point{20.0, 0.0}, Point{-3.0, 0.0}};
  auto problems = Validate(config);
  INFO(Describe(problems));
  CHECK(Names(problems, "nest_positions[0]"));
  CHECK_FALSE(Names(problems, "nest_positions[1]"));

  // A nest whose disc pokes out of the forage range is outside too.
  config.nest_positions = {Point{0.0, 0.0}, Point{0.0, -7.3}};
  problems = Validate(config);
  INFO(Describe(problems));
  CHECK(Names(problems, "nest_positions[1]"));
  CHECK_FALSE(Names(problems, "nest_positions[0]"));

  config.nest_positions = {Point{0.0, 0.0}, Point{0.0, std::nan("")}};
  CHECK(Names(Validate(config), "nest_positions[1]"));

  config.nest_positions = {Point{2.0, 2.0}, Point{-2.0, -2.0}};
  problems = Validate(config);
  INFO(Describe(problems));
  CHECK(problems.empty());
}

TEST_CASE("Validate rejects nests so close that robots would start overlapping",
          "[sim_core][config]") {
  TrialConfig config;
  config.algorithm = Algorithm::kMpfa;
  config.robots = 16;  // 8 a nest: 3 x 3 grids of 0.2 m, bodies 0.17 m across
  config.nests = 2;
  SECTION("nests at one place") { config.nest_positions = {Point{3.0, 3.0}, Point{3.0, 3.0}}; }
  SECTION("grids 0.1 m apart") { config.nest_positions = {Point{3.0, 3.0}, Point{3.3, 3.0}}; }
  SECTION("interleaved grids, points 0.14 m apart") {
    config.nest_positions = {Point{3.0, 3.0}, Point{3.1, 3.1}};
  }
  const auto problems = Validate(config);
  INFO(Describe(problems));
  CHECK(Names(problems, "nest_positions"));
  CHECK(problems.size() == 1);
}

TEST_CASE("Validate accepts nests whose start grids are close but keep bodies apart",
          "[sim_core][config]") {
  TrialConfig config;
  config.algorithm = Algorithm::kMpfa;
  config.robots = 16;
  config.nests = 2;
  SECTION("grids 0.37 m apart") { config.nest_positions = {Point{3.0, 3.0}, Point{3.77, 3.0}}; }
  SECTION("interleaved grids, points 0.28 m apart") {
    config.model.start_spacing = 0.4;
    config.nest_positions = {Point{3.0, 3.0}, Point{3.2, 3.2}};
  }
  const auto problems = Validate(config);
  INFO(Describe(problems));
  CHECK(problems.empty());
}

TEST_CASE("Validate names the cause, not what follows from it", "[sim_core][config]") {
  TrialConfig config;
  config.algorithm = Algorithm::kMpfa;
  SECTION("a negative radius, not the speed that would move a robot past it") {
    config.model.robot_radius = -0.1;
    const auto problems = Validate(config);
    INFO(Describe(problems));
    CHECK(Names(problems, "model.robot_radius"));
    CHECK_FALSE(Names(problems, "model.forward_speed"));
  }
  SECTION("a nest outside the arena, not its robots' start grid") {
    config.nests = 2;
    config.nest_positions = {Point{30.0, 3.0}, Point{-3.0, 3.0}};
    const auto problems = Validate(config);
    INFO(Describe(problems));
    CHECK(Names(problems, "nest_positions[0]"));
    CHECK(problems.size() == 1);
  }
  SECTION("nests that cover the forage range, not the targets that find no room") {
    config.nests = 1024;
    config.model.mpfa_nest_radius = 0.3;
    const auto problems = Validate(config);
    INFO(Describe(problems));
    CHECK(Names(problems, "nests"));
    CHECK(problems.size() == 1);
  }
}

TEST_CASE("Validate rejects nest positions whose count differs from nests", "[sim_core][config]") {
  TrialConfig config;
  config.algorithm = Algorithm::kMpfa;
  config.nests = 4;
  config.nest_positions = {Point{1.0, 1.0}, Point{-1.0, -1.0}};
  CHECK(Names(Validate(config), "nest_positions"));
}

TEST_CASE("Validate rejects more targets than can be placed, naming targets",
          "[sim_core][config]") {
  TrialConfig config;
  config.targets = 100000;
  auto problems = Validate(config);
  INFO(Describe(problems));
  CHECK(Names(problems, "targets"));
  config.targets = -1;
  CHECK(Names(Validate(config), "targets"));
  // A small arena holds fewer.
  config.targets = 2048;
  config.model.arena_size = 4.0;
  config.nest_positions.clear();
  config.algorithm = Algorithm::kCpfa;
  CHECK(Names(Validate(config), "targets"));
}

TEST_CASE("Validate rejects non-positive lengths, naming the field path", "[sim_core][config]") {
  TrialConfig config;
  SECTION("model.robot_radius = 0") {
    config.model.robot_radius = 0.0;
    const auto problems = Validate(config);
    INFO(Describe(problems));
    CHECK(Names(problems, "model.robot_radius"));
  }
  SECTION("length_seconds = -1") {
    config.length_seconds = -1.0;
    const auto problems = Validate(config);
    INFO(Describe(problems));
    CHECK(Names(problems, "length_seconds"));
    CHECK(problems.size() == 1);
  }
  SECTION("length_seconds = NaN") {
    config.length_seconds = std::numeric_limits<double>::quiet_NaN();
    CHECK(Names(Validate(config), "length_seconds"));
  }
  SECTION("model.arena_size = -15") {
    config.model.arena_size = -15.0;
    CHECK(Names(Validate(config), "model.arena_size"));
  }
  SECTION("model.forward_speed = 0") {
    config.model.forward_speed = 0.0;
    CHECK(Names(Validate(config), "model.forward_speed"));
  }
  SECTION("model.target_radius = -0.05") {
    config.model.target_radius = -0.05;
    CHECK(Names(Validate(config), "model.target_radius"));
  }
  SECTION("model.ticks_per_second = 0") {
    config.model.ticks_per_second = 0;
    CHECK(Names(Validate(config), "model.ticks_per_second"));
  }
}

TEST_CASE("a CPFA config ignores its nests field but is still checked for targets and robots",
          "[sim_core][config]") {
  TrialConfig config;
  config.algorithm = Algorithm::kCpfa;
  config.nests = GENERATE(0, -1);
  CHECK(Validate(config).empty());
  config.targets = 100000;
  CHECK(Names(Validate(config), "targets"));
  config.targets = 256;
  config.robots = 10000;
  CHECK(Names(Validate(config), "robots"));
}

TEST_CASE("Validate rejects an MPFA config without nests, naming nests", "[sim_core][config]") {
  TrialConfig config;
  config.algorithm = Algorithm::kMpfa;
  config.nests = 0;
  CHECK(Names(Validate(config), "nests"));
}

TEST_CASE("Validate rejects robots that cannot fit on their start grid", "[sim_core][config]") {
  TrialConfig config;
  config.algorithm = Algorithm::kCpfa;
  config.robots = 10000;  // a 100 x 100 grid of 0.2 m = 20 m > 15 m
  CHECK(Names(Validate(config), "robots"));
}

TEST_CASE("the default genome is inside the default bounds", "[sim_core][config][genome]") {
  const auto problems = Validate(Genome{}, GenomeBounds{});
  INFO(Describe(problems));
  CHECK(problems.empty());
}

TEST_CASE("genomes on the bounds are valid", "[sim_core][config][genome]") {
  const GenomeBounds bounds;
  CHECK(Validate(GenomeFromArray(bounds.lower), bounds).empty());
  CHECK(Validate(GenomeFromArray(bounds.upper), bounds).empty());
}

TEST_CASE("Validate rejects a gene out of bounds or NaN, naming the gene",
          "[sim_core][config][genome]") {
  const GenomeBounds bounds;
  for (int i = 0; i < kGenomeSize; ++i) {
    INFO("gene " << kGeneNames[i]);
    double genes[kGenomeSize];
    GenomeToArray(Genome{}, genes);
    genes[i] = bounds.upper[i] + 0.5;
    auto problems = Validate(GenomeFromArray(genes), bounds);
    REQUIRE(problems.size() == 1);
    CHECK(problems[0].field == kGeneNames[i]);

    genes[i] = bounds.lower[i] - 1e-9;
    problems = Validate(GenomeFromArray(genes), bounds);
    REQUIRE(problems.size() == 1);
    CHECK(problems[0].field == kGeneNames[i]);

    genes[i] = std::numeric_limits<double>::quiet_NaN();
    problems = Validate(GenomeFromArray(genes), bounds);
    REQUIRE(problems.size() == 1);
    CHECK(problems[0].field == kGeneNames[i]);
  }
}

TEST_CASE("genes convert to an array in the order pss, prn, usv, risd, rsf, rlp, rpd",
          "[sim_core][config][genome]") {
  Genome g;
  g.pss = 1;
  g.prn = 2;
  g.usv = 3;
  g.risd = 4;
  g.rsf = 5;
  g.rlp = 6;
  g.rpd = 7;
  double genes[kGenomeSize];
  GenomeToArray(g, genes);
  for (int i = 0; i < kGenomeSize; ++i) CHECK(genes[i] == i + 1);
  const Genome back = GenomeFromArray(genes);
  CHECK(back.pss == 1);
  CHECK(back.rpd == 7);
  CHECK(std::string(kGeneNames[0]) == "pss");
  CHECK(std::string(kGeneNames[6]) == "rpd");
}

TEST_CASE("CPFA has one nest at the origin and MPFA four at (+-W/4, +-W/4)",
          "[sim_core][config][nests]") {
  TrialConfig config;
  config.algorithm = Algorithm::kCpfa;
  auto nests = NestCentres(config);
  REQUIRE(nests.size() == 1);
  CHECK(nests[0].x == 0.0);
  CHECK(nests[0].y == 0.0);
  CHECK(NestRadius(config) == 0.5);

  config.algorithm = Algorithm::kMpfa;
  nests = NestCentres(config);
  REQUIRE(nests.size() == 4);
  for (const Point& p : nests) {
    CHECK(std::fabs(p.x) == Approx(3.75));
    CHECK(std::fabs(p.y) == Approx(3.75));
  }
  // All four quadrants, once each.
  int quadrants = 0;
  for (const Point& p : nests) quadrants |= 1 << ((p.x > 0 ? 1 : 0) + (p.y > 0 ? 2 : 0));
  CHECK(quadrants == 0xF);
  CHECK(NestRadius(config) == 0.25);
}

TEST_CASE("MPFA nests of other counts sit at the centres of a grid of cells",
          "[sim_core][config][nests]") {
  TrialConfig config;
  config.algorithm = Algorithm::kMpfa;
  config.nests = 2;
  auto nests = NestCentres(config);
  REQUIRE(nests.size() == 2);
  CHECK(nests[0].x == Approx(-3.75));
  CHECK(nests[1].x == Approx(3.75));
  CHECK(nests[0].y == Approx(0.0).margin(1e-12));

  config.nests = 16;
  nests = NestCentres(config);
  REQUIRE(nests.size() == 16);
  for (const Point& p : nests) {
    // Cell centres of a 4 x 4 grid over 15 m: +-1.875, +-5.625.
    CHECK((std::fabs(std::fabs(p.x) - 1.875) < 1e-9 || std::fabs(std::fabs(p.x) - 5.625) < 1e-9));
    CHECK((std::fabs(std::fabs(p.y) - 1.875) < 1e-9 || std::fabs(std::fabs(p.y) - 5.625) < 1e-9));
  }
  CHECK(Validate(config).empty());

  config.nests = 2;
  config.nest_positions = {Point{1.0, 2.0}, Point{-1.0, -2.0}};
  nests = NestCentres(config);
  REQUIRE(nests.size() == 2);
  CHECK(nests[1].y == -2.0);
}

}  // namespace
}  // namespace forage::sim
