// Pinned golden digests of every config under configs/: trial 0 of
// `forage-sim run CONFIG` (the config's genome and seed, the evaluation seed
// domain), run to the end, digested with tests/common/world_digest.h.
//
// As with tests/sim_core/golden_test.cpp, an optimisation must leave these
// unchanged; an intended change of behaviour updates them in the same commit
// with the reason. A new config needs its digest added here (the test prints
// it). On a mismatch the test prints every config's actual digest.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "../common/world_digest.h"
#include "forage/proto/config_loader.h"
#include "forage/sim_core/rng.h"
#include "forage/sim_core/world.h"

namespace forage {
namespace {

namespace fs = std::filesystem;

const std::map<std::string, uint64_t>& PinnedDigests() {
  static const std::map<std::string, uint64_t> digests = {
      {"bench/long_run.textproto", 0x4cea73c4066dedad},
      {"bench/trivial_tasks.textproto", 0x4cea73c4066dedad},
      {"bench/worker_scaling.textproto", 0x4ba30d53cbefe6db},
      {"demo.textproto", 0x4ba30d53cbefe6db},
      {"examples/three_uneven_nests.textproto", 0x0c75f640aa612f65},
      // Profile CPFA_ARGOS (docs/fidelity.md), with its calibrated constants.
      // These changed when the profile took up CPFA-ARGoS's pheromone clock
      // and pickup order; without them it keeps its earlier digests (the
      // test below).
      {"fidelity/cpfa_argos_r16.textproto", 0x6f415762792f694d},
      {"fidelity/cpfa_argos_r64.textproto", 0x67c0e13a0a1cfb9d},
      // Profiles IANT_ARGOS_MPFA and IANT_ARGOS_CPFA (docs/fidelity.md). The
      // MPFA digest changed when its collision time began to leave out the
      // edge as that code measures it (from 7 m, not 7.5 m); only the
      // collision time differs. Both changed again when they began to pick
      // up the first-placed target in reach, as that code does (nearest
      // first: the test below).
      {"fidelity/iant_argos_cpfa.textproto", 0x9b81360f328b6602},
      {"fidelity/iant_argos_mpfa.textproto", 0x3dcb8c0ad5decfac},
      {"examples/paper_code_constants.textproto", 0xf1e4b669b8750031},
      {"paper/adaptation/cpfa_t1024.textproto", 0xadde8de2ade9d251},
      {"paper/adaptation/cpfa_t128.textproto", 0x37b5c54de790f334},
      {"paper/adaptation/cpfa_t2048.textproto", 0xa68a044f3a86dfba},
      {"paper/adaptation/cpfa_t256.textproto", 0xf4b2412e8630de80},
      {"paper/adaptation/cpfa_t512.textproto", 0x95ac0b28f27497d1},
      {"paper/adaptation/mpfa_t1024.textproto", 0x5ce116a01ff8a077},
      {"paper/adaptation/mpfa_t128.textproto", 0x5378100f9b55d547},
      {"paper/adaptation/mpfa_t2048.textproto", 0x0726d3ba081cd10f},
      {"paper/adaptation/mpfa_t256.textproto", 0x67bdeb53237f371a},
      {"paper/adaptation/mpfa_t512.textproto", 0x17957a6b89cbd872},
      {"paper/scalability/cpfa_r16.textproto", 0x1ac931bfd73a623e},
      {"paper/scalability/cpfa_r32.textproto", 0x9d3b2649d39ca0a1},
      {"paper/scalability/cpfa_r4.textproto", 0x85f9c1bc298a0818},
      {"paper/scalability/cpfa_r64.textproto", 0x3dea1cada06ba08f},
      {"paper/scalability/cpfa_r8.textproto", 0x48ef2939b6677c68},
      {"paper/scalability/mpfa_r16.textproto", 0xeb95d55c92255721},
      {"paper/scalability/mpfa_r32.textproto", 0x282615991119f1fd},
      {"paper/scalability/mpfa_r4.textproto", 0x9f89482c46f0dc90},
      {"paper/scalability/mpfa_r64.textproto", 0x1e53be11e0deb358},
      {"paper/scalability/mpfa_r8.textproto", 0xbb7edddac3a0d187},
  };
  return digests;
}

std::vector<std::string> ShippedConfigs() {
  const fs::path root = fs::path(FORAGE_SOURCE_DIR) / "configs";
  std::vector<std::string> files;
  for (const fs::directory_entry& entry : fs::recursive_directory_iterator(root)) {
    if (entry.is_regular_file() && entry.path().extension() == ".textproto") {
      files.push_back(fs::relative(entry.path(), root).generic_string());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

// `adjust` may change the loaded trial before it runs.
uint64_t DigestOfFirstTrial(const std::string& relative,
                            const std::function<void(sim::TrialConfig&)>& adjust = {}) {
  proto::LoadedConfig config;
  std::vector<proto::ConfigError> errors;
  const std::string path = (fs::path(FORAGE_SOURCE_DIR) / "configs" / relative).string();
  INFO(proto::FormatErrors(errors));
  REQUIRE(proto::LoadExperimentFile(path, &config, &errors));
  if (adjust) adjust(config.trial);
  const uint64_t seed = sim::TrialSeed(config.proto.seed(), sim::kEvaluationSeedDomain, 0);
  std::string error;
  const auto world = sim::World::Create(config.trial, config.genome, seed, &error);
  INFO(error);
  REQUIRE(world != nullptr);
  world->RunToEnd();
  return sim::testing::HashWorld(*world);
}

TEST_CASE("every shipped config's first trial reproduces its pinned digest",
          "[worker][golden][configs]") {
  const std::vector<std::string> files = ShippedConfigs();
  REQUIRE(files.size() >= 22);
  std::string table;
  bool all_match = true;
  for (const std::string& file : files) {
    const uint64_t actual = DigestOfFirstTrial(file);
    const auto pinned = PinnedDigests().find(file);
    const bool match = pinned != PinnedDigests().end() && pinned->second == actual;
    all_match = all_match && match;
    char line[200];
    std::snprintf(line, sizeof line, "      {\"%s\", 0x%016" PRIx64 "},%s\n", file.c_str(), actual,
                  match ? "" : "  // differs or new");
    table += line;
  }
  if (!all_match) FAIL("actual digests:\n" + table);
  // No stale entries: every pinned config still ships.
  for (const auto& [file, digest] : PinnedDigests()) {
    INFO(file);
    CHECK(std::find(files.begin(), files.end(), file) != files.end());
  }
}

// The CPFA-ARGoS bookkeeping modelled later (whole-second pheromone stamps,
// weights refreshed every half second, the first-placed target picked up) is
// made of options; with all three off the profile is the one calibrated
// before them, digest for digest.
TEST_CASE("CPFA_ARGOS without its pheromone clock and pickup order reproduces its earlier digests",
          "[worker][golden][configs]") {
  const auto without = [](sim::TrialConfig& trial) {
    trial.model.pheromone_stamp = 0.0;
    trial.model.pheromone_refresh = 0.0;
    trial.model.pickup_first_placed = false;
  };
  CHECK(DigestOfFirstTrial("fidelity/cpfa_argos_r16.textproto", without) == 0x49d4d7a165e42626);
  CHECK(DigestOfFirstTrial("fidelity/cpfa_argos_r64.textproto", without) == 0x302f521eaba7a09d);
}

// The same for the pickup order of the IANT_ARGOS_* profiles.
TEST_CASE("IANT_ARGOS_* picking up the nearest target reproduce their earlier digests",
          "[worker][golden][configs]") {
  const auto nearest = [](sim::TrialConfig& trial) { trial.model.pickup_first_placed = false; };
  CHECK(DigestOfFirstTrial("fidelity/iant_argos_cpfa.textproto", nearest) == 0x2122fc9ab0f6c612);
  CHECK(DigestOfFirstTrial("fidelity/iant_argos_mpfa.textproto", nearest) == 0x75d4a7679ac17700);
}

}  // namespace
}  // namespace forage
