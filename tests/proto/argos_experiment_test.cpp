// The ARGoS files forage writes for CPFA-ARGoS, against golden files in
// tests/data/argos/ (reviewed by hand when they change; tests/scripts/
// test_argos_files.py checks that they are well-formed and carry every
// attribute CPFA-ARGoS reads). To accept an intended change, run the test with
// FORAGE_UPDATE_GOLDEN=1 and review the diff.
#include "forage/proto/argos_experiment.h"

#include <catch2/catch.hpp>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "forage/proto/argos_element.h"
#include "forage/proto/convert.h"

namespace forage::proto {
namespace {

std::string GoldenPath(const std::string& name) {
  return std::string(FORAGE_SOURCE_DIR) + "/tests/data/argos/" + name;
}

void CheckGolden(const std::string& name, const std::string& actual) {
  const std::string path = GoldenPath(name);
  if (std::getenv("FORAGE_UPDATE_GOLDEN") != nullptr) {
    std::ofstream(path, std::ios::binary) << actual;
  }
  std::ifstream in(path, std::ios::binary);
  std::stringstream golden;
  golden << in.rdbuf();
  INFO("golden file " << path << "; actual:\n" << actual);
  CHECK(golden.str() == actual);
}

// The settings of the golden files: the default MPFA setting (16 robots, 4
// nests, 256 partially clustered targets) and a CPFA one with a robot count
// that does not fill its start grid and a partial last cluster.
sim::TrialConfig Mpfa() { return sim::TrialConfig{}; }

sim::TrialConfig Cpfa() {
  sim::TrialConfig c;
  c.algorithm = sim::Algorithm::kCpfa;
  c.robots = 6;
  c.targets = 200;
  c.distribution = sim::TargetDistribution::kClustered;
  c.length_seconds = 900;
  return c;
}

struct DefaultGenes {
  double value[sim::kGenomeSize];
  DefaultGenes() { GenomeToGenes(FromGenome(sim::Genome{}), value); }
};

TEST_CASE("CPFA-ARGoS loop functions of an MPFA setting match their golden file",
          "[proto][argos]") {
  const DefaultGenes genes;
  CheckGolden("mpfa_loop_functions.xml", CpfaArgosLoopFunctions(Mpfa(), genes.value, ""));
}

TEST_CASE("CPFA-ARGoS experiment files match their golden files", "[proto][argos]") {
  const DefaultGenes genes;
  CheckGolden("mpfa_experiment.argos",
              CpfaArgosExperiment(Mpfa(), genes.value, 42, "the default MPFA setting"));
  CheckGolden("cpfa_experiment.argos",
              CpfaArgosExperiment(Cpfa(), genes.value, 7, "a CPFA setting -- six robots"));
}

TEST_CASE("an exported experiment file gives back its genome bit for bit", "[proto][argos]") {
  const double genes[sim::kGenomeSize] = {0.71,   0.0123, 0.5048839755068074, 0.1352, 7.17,
                                          1.6468, 0.0393};
  for (const sim::TrialConfig& setting : {Mpfa(), Cpfa()}) {
    double back[sim::kGenomeSize];
    std::string error;
    int line = 0;
    // The first element is <CPFA_controller>, which must not be taken for <CPFA>.
    REQUIRE(ParseArgosGenome(CpfaArgosExperiment(setting, genes, 1, "round trip"), back, &error,
                             &line));
    for (int i = 0; i < sim::kGenomeSize; ++i) CHECK(back[i] == genes[i]);
  }
}

TEST_CASE("an XML comment never holds a double hyphen, whatever its text", "[proto][argos]") {
  for (const std::string text : {"plain", "a--b", "---", "ends with -", "-", ""}) {
    const std::string comment = XmlComment(text);
    INFO(comment);
    REQUIRE(comment.rfind("<!-- ", 0) == 0);
    REQUIRE(comment.size() >= 9);
    const std::string inside = comment.substr(4, comment.size() - 7);  // between <!-- and -->
    CHECK(inside.find("--") == std::string::npos);
    CHECK(inside.back() != '-');
  }
}

// How often `needle` occurs in `text`.
int Count(const std::string& text, const std::string& needle) {
  int n = 0;
  for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) {
    ++n;
  }
  return n;
}

TEST_CASE("an experiment file has walls only where its config has them", "[proto][argos]") {
  const DefaultGenes genes;
  sim::TrialConfig setting = Mpfa();
  CHECK(Count(CpfaArgosExperiment(setting, genes.value, 1, ""), "<box ") == 0);
  setting.model.walls = true;
  setting.model.wall_inset = 0.05;
  const std::string walled = CpfaArgosExperiment(setting, genes.value, 1, "");
  CHECK(Count(walled, "<box ") == 4);
  // Inner faces at +-(7.5 - 0.05): 0.05 m thick, centred 0.025 m inside the edge.
  CHECK(Count(walled, "size=\"15, 0.05, 0.5\"") == 2);
  CHECK(Count(walled, "<body position=\"0, 7.475, 0\"") == 1);
}

TEST_CASE("MaxSimTimeInSeconds is whole seconds in digits, as CPFA-ARGoS reads it",
          "[proto][argos]") {
  const DefaultGenes genes;
  sim::TrialConfig setting = Mpfa();
  setting.length_seconds = 100000;  // the shortest form would be 1e+05, read there as 1 s
  CHECK(Count(CpfaArgosLoopFunctions(setting, genes.value, ""), "MaxSimTimeInSeconds=\"100000\"") ==
        1);
  setting.length_seconds = 600.5;  // rounded up, so that the framework's length ends the trial
  CHECK(Count(CpfaArgosLoopFunctions(setting, genes.value, ""), "MaxSimTimeInSeconds=\"601\"") ==
        1);
}

TEST_CASE("the controller turns at the profile's own wheel speed", "[proto][argos]") {
  const DefaultGenes genes;
  sim::TrialConfig setting = Cpfa();
  // SPEC: turn_rate 1.14 rad/s at half the foot-bot's 14-cm wheel separation.
  CHECK(Count(CpfaArgosExperiment(setting, genes.value, 1, ""), "RobotRotationSpeed=\"7.98\"") ==
        1);
  // The ARGoS profiles: turn_wheel_speed, CPFA-ARGoS's 8 cm/s by default.
  setting.model.profile = sim::ModelProfile::kCpfaArgos;
  CHECK(Count(CpfaArgosExperiment(setting, genes.value, 1, ""), "RobotRotationSpeed=\"8\"") == 1);
  setting.model.turn_wheel_speed = 0.133;
  CHECK(Count(CpfaArgosExperiment(setting, genes.value, 1, ""), "RobotRotationSpeed=\"13.3\"") ==
        1);
}

TEST_CASE("ARGoS seeds are non-zero 32-bit numbers", "[proto][argos]") {
  CHECK(ArgosRandomSeed(7) == 7u);
  CHECK(ArgosRandomSeed(UINT32_MAX) == UINT32_MAX);
  CHECK(ArgosRandomSeed(0) == 1u);  // 0 would be a seed from the clock
  CHECK(ArgosRandomSeed(uint64_t{UINT32_MAX} + 5) == 6u);
  CHECK(ArgosRandomSeed(UINT64_MAX) != 0u);
}

TEST_CASE("the food distribution codes are CPFA-ARGoS's", "[proto][argos]") {
  CHECK(ArgosFoodDistribution(sim::TargetDistribution::kRandom) == 0);
  CHECK(ArgosFoodDistribution(sim::TargetDistribution::kClustered) == 1);
  CHECK(ArgosFoodDistribution(sim::TargetDistribution::kPartiallyClustered) == 2);
}

}  // namespace
}  // namespace forage::proto
