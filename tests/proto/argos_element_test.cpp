// The genome as an ARGoS <CPFA>/<MPFA> element: written so that it reads back
// bit for bit, and read from experiment files as people write them.
#include "forage/proto/argos_element.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "forage/proto/config_loader.h"
#include "forage/sim_core/rng.h"

namespace forage::proto {
namespace {

TEST_CASE("every gene value written as an ARGoS attribute reads back bit for bit",
          "[proto][argos]") {
  sim::Rng rng(2024);
  const sim::GenomeBounds bounds;
  for (int k = 0; k < 20000; ++k) {
    double genes[sim::kGenomeSize];
    for (int i = 0; i < sim::kGenomeSize; ++i) {
      const double u = static_cast<double>(rng.NextU64() >> 11) * 0x1p-53;
      genes[i] = bounds.lower[i] + u * (bounds.upper[i] - bounds.lower[i]);
    }
    const std::string element = "<CPFA" + ArgosGeneAttributes(genes) + "/>";
    double back[sim::kGenomeSize];
    std::string error;
    int line = 0;
    REQUIRE(ParseArgosGenome(element, back, &error, &line));
    for (int i = 0; i < sim::kGenomeSize; ++i) {
      INFO(element);
      REQUIRE(back[i] == genes[i]);
    }
  }
  // And the degrees are the degrees: 0.1222 rad is 7.0015 degrees.
  CHECK(std::fabs(std::stod(GeneToArgos(sim::GeneIndex("usv"), 0.1222)) - 7.00154) < 1e-5);
}

TEST_CASE("the genome is read from the first CPFA or MPFA element of an experiment file",
          "[proto][argos]") {
  const std::string file = R"(<?xml version="1.0" ?>
<argos-configuration>
  <!-- <CPFA ProbabilityOfSwitchingToSearching="0.9"/> is a comment, not the element -->
  <loop_functions library="build/source/CPFA/libCPFA_loop_functions" label="CPFA_loop_functions">
    <MPFA ProbabilityOfSwitchingToSearching = "0.5"
          ProbabilityOfReturningToNest      = '0.002'
          UninformedSearchVariation         = "18"
          RateOfInformedSearchDecay         = "0.25"
          RateOfSiteFidelity                = "9.5"
          RateOfLayingPheromone             = "1.5"
          RateOfPheromoneDecay              = "0.05"
          PrintFinalScore                   = "1"/>
    <settings MaxSimTimeInSeconds="3600"/>
  </loop_functions>
</argos-configuration>
)";
  sim::Genome g;
  std::vector<ConfigError> errors;
  REQUIRE(LoadGenomeText(file, "exp.argos", sim::GenomeBounds{}, &g, &errors));
  CHECK(g.pss == 0.5);
  CHECK(g.prn == 0.002);
  CHECK(g.usv == ArgosToGene(sim::GeneIndex("usv"), 18.0));
  CHECK(std::fabs(g.usv - 18.0 * M_PI / 180.0) < 1e-15);
  CHECK(g.rsf == 9.5);
  CHECK(g.rpd == 0.05);
}

TEST_CASE("a broken element is an error naming the attribute and its line", "[proto][argos]") {
  struct Case {
    std::string xml, message;
    int line;
  };
  const Case cases[] = {
      {"<experiment/>", "no <CPFA> or <MPFA> element", 0},
      {"<CPFA\n ProbabilityOfSwitchingToSearching=\"0.5\"/>",
       "the element has no ProbabilityOfReturningToNest attribute", 1},
      {"<CPFA ProbabilityOfSwitchingToSearching=\"0.5\"\n ProbabilityOfReturningToNest=\"x\"/>",
       "ProbabilityOfReturningToNest=\"x\" is not a number", 2},
      {"<CPFA ProbabilityOfSwitchingToSearching=\"0.5\" ProbabilityOfSwitchingToSearching=\"1\"/>",
       "attribute ProbabilityOfSwitchingToSearching is given twice", 1},
  };
  for (const Case& c : cases) {
    INFO(c.xml);
    sim::Genome g;
    std::vector<ConfigError> errors;
    CHECK_FALSE(LoadGenomeText(c.xml, "g.xml", sim::GenomeBounds{}, &g, &errors));
    REQUIRE(errors.size() == 1);
    CHECK(errors[0].message == c.message);
    CHECK(errors[0].line == c.line);
  }
  // A value outside the genome's bounds is named by its ARGoS attribute.
  const std::string out_of_bounds =
      "<CPFA ProbabilityOfSwitchingToSearching=\"1.5\" ProbabilityOfReturningToNest=\"0.001\" "
      "UninformedSearchVariation=\"7\" RateOfInformedSearchDecay=\"0.28\" "
      "RateOfSiteFidelity=\"4.27\" RateOfLayingPheromone=\"3.75\" RateOfPheromoneDecay=\"0.13\"/>";
  sim::Genome g;
  std::vector<ConfigError> errors;
  CHECK_FALSE(LoadGenomeText(out_of_bounds, "g.xml", sim::GenomeBounds{}, &g, &errors));
  REQUIRE_FALSE(errors.empty());
  CHECK(errors[0].message.rfind("ProbabilityOfSwitchingToSearching: ", 0) == 0);
}

}  // namespace
}  // namespace forage::proto
