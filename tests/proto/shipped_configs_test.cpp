// Every config under configs/ loads, validates and says what it claims to.
#include <algorithm>
#include <catch2/catch.hpp>
#include <filesystem>
#include <string>
#include <vector>

#include "forage/proto/config_loader.h"

namespace forage::proto {
namespace {

namespace fs = std::filesystem;

const fs::path kConfigs = fs::path(FORAGE_SOURCE_DIR) / "configs";

LoadedConfig LoadShipped(const std::string& relative) {
  LoadedConfig loaded;
  std::vector<ConfigError> errors;
  const bool ok = LoadExperimentFile((kConfigs / relative).string(), &loaded, &errors);
  INFO(FormatErrors(errors));
  REQUIRE(ok);
  return loaded;
}

void CheckDefaultGenome(const sim::Genome& genome) {
  CHECK(genome.pss == 0.504);
  CHECK(genome.prn == 0.001);
  CHECK(genome.usv == 0.1222);
  CHECK(genome.risd == 0.28);
  CHECK(genome.rsf == 4.27);
  CHECK(genome.rlp == 3.75);
  CHECK(genome.rpd == 0.03);
}

TEST_CASE("every shipped config loads and validates", "[proto][config][configs]") {
  std::vector<fs::path> files;
  for (const fs::directory_entry& entry : fs::recursive_directory_iterator(kConfigs)) {
    if (entry.is_regular_file() && entry.path().extension() == ".textproto") {
      files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  // demo, the paper's 20 settings, and the examples.
  CHECK(files.size() >= 22);
  for (const fs::path& file : files) {
    INFO(file.string());
    LoadedConfig loaded;
    std::vector<ConfigError> errors;
    CHECK(LoadExperimentFile(file.string(), &loaded, &errors));
    CHECK(FormatErrors(errors).empty());
    CHECK_FALSE(loaded.proto.name().empty());
  }
}

struct PaperSetting {
  const char* file;
  int robots;
  int targets;
  double length_seconds;
};

TEST_CASE("the paper configs are the settings of the paper's Table I", "[proto][configs]") {
  const PaperSetting settings[] = {
      {"scalability/%s_r4.textproto", 4, 1024, 120 * 60},
      {"scalability/%s_r8.textproto", 8, 1024, 60 * 60},
      {"scalability/%s_r16.textproto", 16, 1024, 30 * 60},
      {"scalability/%s_r32.textproto", 32, 1024, 15 * 60},
      {"scalability/%s_r64.textproto", 64, 1024, 7.5 * 60},
      {"adaptation/%s_t128.textproto", 32, 128, 5 * 60},
      {"adaptation/%s_t256.textproto", 32, 256, 8 * 60},
      {"adaptation/%s_t512.textproto", 32, 512, 10 * 60},
      {"adaptation/%s_t1024.textproto", 32, 1024, 12 * 60},
      {"adaptation/%s_t2048.textproto", 32, 2048, 30 * 60},
  };
  const std::pair<const char*, sim::Algorithm> algorithms[] = {{"cpfa", sim::Algorithm::kCpfa},
                                                               {"mpfa", sim::Algorithm::kMpfa}};
  const pb::ExperimentConfig defaults;
  for (const auto& [prefix, algorithm] : algorithms) {
    for (const PaperSetting& s : settings) {
      std::string file = s.file;
      file.replace(file.find("%s"), 2, prefix);
      INFO(file);
      const LoadedConfig loaded = LoadShipped("paper/" + file);
      CHECK(loaded.trial.algorithm == algorithm);
      CHECK(loaded.trial.robots == s.robots);
      CHECK(loaded.trial.targets == s.targets);
      CHECK(loaded.trial.length_seconds == s.length_seconds);
      CHECK(loaded.trial.distribution == sim::TargetDistribution::kPartiallyClustered);
      CHECK(loaded.trial.model.arena_size == 15.0);
      CHECK(loaded.trial.nest_positions.empty());
      if (algorithm == sim::Algorithm::kMpfa) CHECK(loaded.trial.nests == 4);
      CheckDefaultGenome(loaded.genome);
      // The GA and the model are the defaults (docs/ga.md, docs/model.md).
      CHECK(loaded.proto.ga().SerializeAsString() == defaults.ga().SerializeAsString());
      CHECK(loaded.proto.model().SerializeAsString() == defaults.model().SerializeAsString());
    }
  }
}

TEST_CASE("the demo config is a small MPFA run with a short evolution", "[proto][configs]") {
  const LoadedConfig loaded = LoadShipped("demo.textproto");
  CHECK(loaded.proto.name() == "demo");
  CHECK(loaded.trial.algorithm == sim::Algorithm::kMpfa);
  CHECK(loaded.trial.robots == 16);
  CHECK(loaded.trial.targets == 256);
  CHECK(loaded.trial.distribution == sim::TargetDistribution::kPartiallyClustered);
  CHECK(loaded.trial.length_seconds == 600);
  CheckDefaultGenome(loaded.genome);
  CHECK(loaded.proto.ga().population() < 50);
  CHECK(loaded.proto.ga().generations() < 100);
  CHECK(loaded.proto.ga().trials() < 8);
}

TEST_CASE("the paper-code example sets the constants of the paper's ARGoS code",
          "[proto][configs]") {
  const LoadedConfig loaded = LoadShipped("examples/paper_code_constants.textproto");
  const sim::ModelConstants& m = loaded.trial.model;
  CHECK(m.decision_interval == 5.0);
  CHECK(m.scan_interval == 0.5);
  CHECK(m.detection_radius == 0.06);
  CHECK(m.density_radius == 0.12);
  CHECK(m.search_step == 0.175);
  CHECK(m.turn_rate == 1.9);
  CHECK(m.target_radius == 0.02);
  CHECK(m.informed_search_rule == sim::InformedSearchRule::kAngleDecay);
  CHECK(m.arrival_tolerance == 0.1);
  CHECK(m.heading_tolerance == 0.2618);
  CHECK(loaded.trial.algorithm == sim::Algorithm::kMpfa);
  CHECK(loaded.trial.robots == 16);
  CHECK(loaded.trial.targets == 256);
}

}  // namespace
}  // namespace forage::proto
