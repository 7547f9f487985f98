// Reading a run while its master commits: status, verify and export see the
// store as of one moment, so a live run is never reported damaged, also by a
// reader that may not write the directory. Before each read held one
// transaction, about one read in two here met a generation's checkpoint
// without its evaluations (population 64, one trial per evaluation: a commit
// every few milliseconds), and a reader without write access read run.db as
// immutable and met it mid-checkpoint ("database disk image is malformed").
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
                  "length_seconds=60",
                  "--set",
                  "ga.population=64",
                  "--set",
                  "ga.generations=300",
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
  int rounds = 0;
  while (master.Running() && rounds < 20) {
    ++rounds;
    for (const auto& read : reads) {
      const RunOutput r = RunCommand(read, tmp / "read");
      INFO(r.Describe());
      CHECK(r.code() == 0);
    }
  }
  master.Signal(SIGTERM);
  master.Wait();
  // The run lasted long enough to be read while it grew.
  CHECK(rounds >= 5);
}

}  // namespace
}  // namespace forage::testing
