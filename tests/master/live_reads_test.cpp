// Reading a run while its master commits: status, verify and export see the
// store as of one moment, so a live run is never reported damaged, also by a
// reader that may not write the directory. Before each read held one
// transaction, about one read in two here met a generation's checkpoint
// without its evaluations (population 64, one trial per evaluation: a commit
// every few milliseconds), and a reader without write access read run.db as
// immutable and met it mid-checkpoint ("database disk image is malformed");
// then, reading statement by statement through the master's WAL index, it
// was told "attempt to write a readonly database" or read the run table as
// incomplete when a statement began as the master changed the index.
#include <catch2/catch.hpp>
#include <string>
#include <vector>

#include "evolution_runs.h"

namespace forage::testing {
namespace {

TEST_CASE("status, verify and export of a live run never report it damaged",
          "[master][integration][live]") {
  TempDir tmp("live-reads");
  const std::string dir = tmp / "run";
  Process master({MasterBinary(),
                  "evolve",
                  kTinyConfig,
                  "--run-dir",
                  dir,
                  "--local-workers",
                  "2",
                  "--quiet",
                  "--set",
                  "robots=4",
                  "--set",
                  "length_seconds=600",
                  "--set",
                  "ga.population=64",
                  "--set",
                  "ga.generations=100000",  // ended by SIGTERM after the reads
                  "--set",
                  "ga.trials=1",
                  "--set",
                  "ga.diversity_threshold=0"},
                 tmp / "master");
  // From the first complete generation on, every read has something to show
  // (before it, export says that no generation is complete, as it should).
  REQUIRE(WaitFor([&] {
    return QueryRunDb(
               dir, [](RunDb& db) { return db.Generations(); }, 0) >= 1 ||
           !master.Running();
  }));
  // Readable by the reader of AsReader (nobody, when the tests run as root).
  std::filesystem::permissions(
      tmp.path(), std::filesystem::perms::others_read | std::filesystem::perms::others_exec,
      std::filesystem::perm_options::add);
  const std::vector<std::vector<std::string>> reads = {
      {MasterBinary(), "status", dir},
      {MasterBinary(), "verify", dir},
      {MasterBinary(), "export", dir, "--format", "csv"},
      {MasterBinary(), "export", dir, "--format", "evaluations"},
      AsReader({MasterBinary(), "status", dir}),
      AsReader({MasterBinary(), "verify", dir}),
  };
  // A run with no end of its own, its store kept small: each generation of
  // 600-s trials takes a while, the commits still come every few ms.
  constexpr int kRounds = 10;
  int rounds = 0;
  while (master.Running() && rounds < kRounds) {
    ++rounds;
    for (const auto& read : reads) {
      const RunOutput r = RunCommand(read, tmp / "read");
      INFO(r.Describe());
      CHECK(r.code() == 0);
    }
  }
  master.Signal(SIGTERM);
  master.Wait();
  // The master ran through every round of reads.
  CHECK(rounds == kRounds);
}

}  // namespace
}  // namespace forage::testing
