// The run directory against its own users: a second master on a live run, a
// run.db copied without its WAL after kill -9, and readers that may not write.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <csignal>
#include <filesystem>
#include <string>
#include <vector>

#include "evolution_runs.h"

namespace forage::testing {
namespace {

namespace fs = std::filesystem;
constexpr fs::perms kAllWrite =
    fs::perms::owner_write | fs::perms::group_write | fs::perms::others_write;

int CompleteGenerations(const std::string& dir) {
  return QueryRunDb(
      dir, [](RunDb& db) { return db.Generations(); }, -1);
}

TEST_CASE("a second master on a live run directory is refused, naming the holder",
          "[master][integration][store]") {
  TempDir tmp("locked");
  const std::string dir = tmp / "run";
  // Waits for workers that never come.
  Process first(LoopbackEvolveArgs(dir, {"--local-workers", "0"}), tmp / "first");
  const std::string endpoint = WaitForEndpoint(dir, first);
  REQUIRE_FALSE(endpoint.empty());
  const std::string endpoint_file = ReadFile(dir + "/endpoint");

  const RunOutput second =
      RunCommand({MasterBinary(), "resume", dir, "--local-workers", "1"}, tmp / "second");
  INFO(second.Describe());
  CHECK(second.code() == 2);
  CHECK(second.err.find(dir + " is in use by another forage-master (pid " +
                        std::to_string(first.pid()) + " on ") != std::string::npos);
  CHECK(ReadFile(dir + "/endpoint") == endpoint_file);
  CHECK(first.Running());
  // Readers need no lock.
  const RunOutput status = RunCommand({MasterBinary(), "status", dir}, tmp / "status");
  CHECK(status.code() == 0);

  first.Signal(SIGTERM);
  REQUIRE(first.Wait());
  // Once the holder is gone, the run can be resumed.
  const RunOutput resumed =
      RunCommand({MasterBinary(), "resume", dir, "--local-workers", "1"}, tmp / "resumed");
  INFO(resumed.Describe());
  CHECK(resumed.code() == 0);
}

TEST_CASE("after kill -9, run.db without its -wal file still holds every completed generation",
          "[master][integration][store]") {
  TempDir tmp("no-wal");
  const RunOutcome reference = RunReference(tmp);
  const std::string dir = tmp / "run";
  Process master(LoopbackEvolveArgs(dir), tmp / "master");
  const std::string endpoint = WaitForEndpoint(dir, master);
  Process worker(WorkerArgs(endpoint, "slow", 60), tmp / "worker");
  REQUIRE(WaitFor([&] { return CompleteGenerations(dir) >= 2 || !master.Running(); }));
  master.KillNow();
  worker.Signal(SIGTERM);
  worker.Wait();
  const int complete = CompleteGenerations(dir);
  REQUIRE(complete >= 2);

  // Only run.db is kept (as a user copying the "database" would).
  const std::string copy = tmp / "copy";
  fs::create_directories(copy);
  fs::copy_file(dir + "/run.db", copy + "/run.db");
  CHECK(CompleteGenerations(copy) >= complete);
  const RunOutput resumed =
      RunCommand({MasterBinary(), "resume", copy, "--local-workers", "1"}, tmp / "resumed");
  INFO(resumed.Describe());
  REQUIRE(resumed.code() == 0);
  CheckSameOutcome(ReadOutcome(copy), reference);
}

// argv run as a user that may not write DIR: `nobody` when the tests run as
// root (who may write anything), else the caller with DIR made read-only.
std::vector<std::string> AsReader(const std::vector<std::string>& argv) {
  if (geteuid() != 0) return argv;
  std::vector<std::string> out = {"/usr/bin/setpriv", "--reuid=65534", "--regid=65534",
                                  "--clear-groups"};
  out.insert(out.end(), argv.begin(), argv.end());
  return out;
}

TEST_CASE("status and export work on a run directory the reader may not write",
          "[master][integration][store]") {
  TempDir tmp("read-only");
  const std::string dir = tmp / "run";
  const RunOutput evolve =
      RunCommand({MasterBinary(), "evolve", kTinyConfig, "--run-dir", dir, "--local-workers", "1"},
                 tmp / "evolve");
  REQUIRE(evolve.code() == 0);
  const std::string best = ReadFile(dir + "/best.json");
  fs::permissions(tmp.path(), fs::perms::others_read | fs::perms::others_exec,
                  fs::perm_options::add);
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    fs::permissions(entry.path(), kAllWrite, fs::perm_options::remove);
    fs::permissions(entry.path(), fs::perms::others_read, fs::perm_options::add);
  }
  fs::permissions(dir, kAllWrite, fs::perm_options::remove);
  fs::permissions(dir, fs::perms::others_read | fs::perms::others_exec, fs::perm_options::add);
  const auto before = fs::last_write_time(dir + "/run.db");

  const RunOutput status = RunCommand(AsReader({MasterBinary(), "status", dir}), tmp / "status");
  INFO(status.Describe());
  CHECK(status.code() == 0);
  CHECK(status.out.find("finished after generation 3") != std::string::npos);
  const RunOutput exported =
      RunCommand(AsReader({MasterBinary(), "export", dir, "--format", "json"}), tmp / "export");
  INFO(exported.Describe());
  CHECK(exported.code() == 0);
  CHECK(exported.out == best);
  CHECK(fs::last_write_time(dir + "/run.db") == before);
  CHECK_FALSE(FileExists(dir + "/run.db-shm"));
  fs::permissions(dir, fs::perms::owner_write, fs::perm_options::add);  // for the clean-up
}

}  // namespace
}  // namespace forage::testing
