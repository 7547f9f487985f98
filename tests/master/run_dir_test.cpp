// The run directory against its own users: a second master on a live run, a
// run.db copied without its WAL after kill -9, and readers that may not write.
#include <sqlite3.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <csignal>
#include <cstring>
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
  // A master that no longer listens leaves no endpoint to connect to.
  CHECK_FALSE(FileExists(dir + "/endpoint"));
  // Once the holder is gone, the run can be resumed.
  const RunOutput resumed =
      RunCommand({MasterBinary(), "resume", dir, "--local-workers", "1"}, tmp / "resumed");
  INFO(resumed.Describe());
  CHECK(resumed.code() == 0);
  CHECK_FALSE(FileExists(dir + "/endpoint"));
}

TEST_CASE(
    "after kill -9, run.db without its -wal file holds all but the last generation and resumes",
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

  // Only run.db is kept (as a user copying the "database" would). It holds
  // every generation whose checkpoint ran: all but at most the last, which
  // the kill can catch between its commit and the checkpoint (or a reader,
  // such as the polling above, can hold the checkpoint back); run.db-wal
  // holds that one meanwhile, and resume recomputes it.
  const std::string copy = tmp / "copy";
  fs::create_directories(copy);
  fs::copy_file(dir + "/run.db", copy + "/run.db");
  CHECK(CompleteGenerations(copy) >= complete - 1);
  const RunOutput resumed =
      RunCommand({MasterBinary(), "resume", copy, "--local-workers", "1"}, tmp / "resumed");
  INFO(resumed.Describe());
  REQUIRE(resumed.code() == 0);
  CheckSameOutcome(ReadOutcome(copy), reference);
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

// Runs `sql` on DIR/run.db as someone editing the file by hand would.
void EditStore(const std::string& dir, const std::string& sql) {
  sqlite3* db = nullptr;
  REQUIRE(sqlite3_open((dir + "/run.db").c_str(), &db) == SQLITE_OK);
  char* message = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &message);
  INFO(sql << ": " << (message ? message : ""));
  sqlite3_free(message);
  sqlite3_close(db);
  REQUIRE(rc == SQLITE_OK);
}

std::string FinishedTinyRun(const TempDir& tmp) {
  const std::string dir = tmp / "run";
  const RunOutput evolve =
      RunCommand({MasterBinary(), "evolve", kTinyConfig, "--run-dir", dir, "--local-workers", "1"},
                 tmp / "evolve");
  REQUIRE(evolve.code() == 0);
  return dir;
}

// resume and export of the run in DIR both refuse it for its integrity check
// (exit 1, nothing printed on stdout), naming `problem`.
void CheckResumeAndExportRefuse(const TempDir& tmp, const std::string& dir,
                                const std::string& problem) {
  for (const std::vector<std::string>& argv :
       {std::vector<std::string>{MasterBinary(), "resume", dir, "--local-workers", "1"},
        std::vector<std::string>{MasterBinary(), "export", dir, "--format", "json"}}) {
    const RunOutput r = RunCommand(argv, tmp / argv[1]);
    INFO(r.Describe());
    CHECK(r.code() == 1);
    CHECK(r.err.find("fails its integrity check") != std::string::npos);
    CHECK(r.err.find(problem) != std::string::npos);
    CHECK(r.out.empty());
  }
}

TEST_CASE("one flipped bit in a stored fitness is found by verify, resume and export",
          "[master][integration][store]") {
  TempDir tmp("flipped");
  const std::string dir = FinishedTinyRun(tmp);
  const RunOutput clean = RunCommand({MasterBinary(), "verify", dir}, tmp / "clean");
  INFO(clean.Describe());
  REQUIRE(clean.code() == 0);
  CHECK(clean.out.find("32 evaluations, 4 generations and 3 validations verified") !=
        std::string::npos);

  // The lowest mantissa bit of one fitness: a change SQLite's checks cannot see.
  double fitness = -1;
  for (const EvaluationRow& r : RunDb(dir).Rows(2)) {
    if (r.individual == 5) fitness = r.fitness;
  }
  REQUIRE(fitness >= 0);
  uint64_t bits;
  std::memcpy(&bits, &fitness, sizeof bits);
  bits ^= 1;
  std::memcpy(&fitness, &bits, sizeof bits);
  char sql[200];
  std::snprintf(sql, sizeof sql,
                "UPDATE evaluations SET fitness = %.17g WHERE generation = 2 AND individual = 5",
                fitness);
  EditStore(dir, sql);
  const std::string stored = ReadFile(dir + "/run.db");
  REQUIRE(std::string(ReadFile(dir + "/run.db-wal")).empty());

  const std::string row = "the evaluation of generation 2, individual 5";
  const RunOutput verify = RunCommand({MasterBinary(), "verify", dir}, tmp / "verify");
  INFO(verify.Describe());
  CHECK(verify.code() == 1);
  CHECK(verify.out.find(row + ": does not match its digest") != std::string::npos);
  CHECK(verify.out.find(row + ": stored fitness") != std::string::npos);
  CheckResumeAndExportRefuse(tmp, dir, row);
  CHECK(ReadFile(dir + "/run.db") == stored);  // nothing was "repaired" or changed
}

TEST_CASE("an edited stored config is found by verify, resume and export",
          "[master][integration][store]") {
  TempDir tmp("edited-config");
  const std::string dir = FinishedTinyRun(tmp);
  // A config that still parses and validates, with fewer robots: resuming it
  // would mix 8-robot and 4-robot evaluations in one run.
  EditStore(dir,
            "UPDATE run SET value = CAST(replace(CAST(value AS TEXT), 'robots: 8', 'robots: 4') "
            "AS BLOB) WHERE key = 'config_text'");
  const std::string stored = ReadFile(dir + "/run.db");
  const RunOutput verify = RunCommand({MasterBinary(), "verify", dir}, tmp / "verify");
  INFO(verify.Describe());
  CHECK(verify.code() == 1);
  CHECK(verify.out.find("does not match its stored config, seed and build id") !=
        std::string::npos);
  CheckResumeAndExportRefuse(tmp, dir, "does not match its stored config, seed and build id");
  CHECK(ReadFile(dir + "/run.db") == stored);
}

TEST_CASE("a version 1 store (no digests) is read as it is and upgraded by resume",
          "[master][integration][store]") {
  TempDir tmp("v1");
  const std::string dir = FinishedTinyRun(tmp);
  const std::string best = ReadFile(dir + "/best.json");
  // What a version 1 store lacks: the digests, the gene columns, the views and
  // the validations.
  std::string to_v1 =
      "DROP VIEW run_info; DROP VIEW generation_summary; DROP TABLE validations; "
      "ALTER TABLE evaluations DROP COLUMN "
      "digest; ALTER TABLE generations DROP COLUMN digest;";
  for (const char* gene : {"pss", "prn", "usv", "risd", "rsf", "rlp", "rpd"}) {
    to_v1 += std::string(" ALTER TABLE evaluations DROP COLUMN ") + gene + ";";
  }
  EditStore(dir, to_v1 + " PRAGMA user_version = 1;");
  const RunOutput v1 = RunCommand({MasterBinary(), "verify", dir}, tmp / "v1");
  INFO(v1.Describe());
  CHECK(v1.code() == 0);
  CHECK(v1.out.find("a version 1 store: no digests to check") != std::string::npos);
  // Read as it is: no validation yet, so the best by GA fitness.
  const RunOutput exported =
      RunCommand({MasterBinary(), "export", dir, "--format", "json"}, tmp / "export");
  CHECK(exported.code() == 0);
  CHECK(exported.out.find("\"selected_by\": \"fitness\"") != std::string::npos);
  // resume upgrades it to version 2; a run made before the validation step
  // keeps none, so its best stays the best by GA fitness.
  const RunOutput resumed =
      RunCommand({MasterBinary(), "resume", dir, "--local-workers", "1"}, tmp / "resumed");
  INFO(resumed.Describe());
  CHECK(resumed.code() == 0);
  CHECK(ReadFile(dir + "/best.json") == exported.out);
  const RunOutput v2 = RunCommand({MasterBinary(), "verify", dir}, tmp / "v2");
  CHECK(v2.code() == 0);
  CHECK(v2.out.find("every row matches its digest") != std::string::npos);
  CHECK(QueryRunDb(
            dir, [](RunDb& db) { return db.Integer("PRAGMA user_version"); }, int64_t{-1}) == 2);
  // The upgrade filled the gene columns and made the views.
  CHECK(QueryRunDb(
            dir,
            [](RunDb& db) {
              return db.Integer("SELECT COUNT(*) FROM generation_summary WHERE pss IS NOT NULL");
            },
            int64_t{-1}) == kTinyGenerations);
}

TEST_CASE("a version 2 store (made before the validation step) keeps no validation",
          "[master][integration][store]") {
  TempDir tmp("v2");
  const std::string dir = FinishedTinyRun(tmp);
  EditStore(dir, "DROP TABLE validations; PRAGMA user_version = 2;");
  const RunOutput verify = RunCommand({MasterBinary(), "verify", dir}, tmp / "verify");
  INFO(verify.Describe());
  CHECK(verify.code() == 0);
  CHECK(verify.out.find("0 validations verified") != std::string::npos);
  const RunOutput status = RunCommand({MasterBinary(), "status", dir, "--json"}, tmp / "status");
  INFO(status.Describe());
  CHECK(status.code() == 0);
  CHECK(status.out.find("\"finished\": true") != std::string::npos);
  CHECK(status.out.find("\"validation_trials\": 0") != std::string::npos);
  const RunOutput exported =
      RunCommand({MasterBinary(), "export", dir, "--format", "json"}, tmp / "export");
  CHECK(exported.out.find("\"selected_by\": \"fitness\"") != std::string::npos);
  CHECK(exported.out.find("validation_pending") == std::string::npos);
  const RunOutput resumed =
      RunCommand({MasterBinary(), "resume", dir, "--local-workers", "1"}, tmp / "resumed");
  INFO(resumed.Describe());
  CHECK(resumed.code() == 0);
  CHECK(ReadFile(dir + "/best.json") == exported.out);
  CHECK(QueryRunDb(
            dir, [](RunDb& db) { return db.Integer("PRAGMA user_version"); }, int64_t{-1}) == 2);
}

TEST_CASE("a resume refused for another build leaves an older store as it was",
          "[master][integration][store]") {
  TempDir tmp("refused");
  const std::string dir = FinishedTinyRun(tmp);
  EditStore(dir,
            "DROP TABLE validations; UPDATE run SET value = CAST('another-build' AS BLOB) WHERE "
            "key = 'build_id'; PRAGMA user_version = 2;");
  const std::string before = ReadFile(dir + "/run.db");
  const RunOutput resumed =
      RunCommand({MasterBinary(), "resume", dir, "--local-workers", "1"}, tmp / "resumed");
  INFO(resumed.Describe());
  CHECK(resumed.code() == 2);
  CHECK(resumed.err.find("another-build") != std::string::npos);
  CHECK(ReadFile(dir + "/run.db") == before);
}

TEST_CASE("a master killed while it makes the store leaves a run or nothing, never a stuck one",
          "[master][integration][store]") {
  TempDir tmp("killed-at-start");
  // The store is made within the first few milliseconds: kill around then.
  for (int delay_us = 0; delay_us <= 40000; delay_us += 2000) {
    const std::string dir = tmp / ("run" + std::to_string(delay_us));
    Process master({MasterBinary(), "evolve", kTinyConfig, "--run-dir", dir, "--local-workers", "1",
                    "--quiet"},
                   tmp / "master");
    std::this_thread::sleep_for(std::chrono::microseconds(delay_us));
    master.KillNow();
    INFO("killed after " << delay_us << " us");
    if (!FileExists(dir + "/run.db")) {
      // Nothing to refuse the same command with: it starts afresh.
      CHECK_FALSE(FileExists(dir + "/run.db-wal"));
      continue;
    }
    const RunOutput status = RunCommand({MasterBinary(), "status", dir}, tmp / "status");
    INFO(status.Describe());
    CHECK(status.code() == 0);
  }
  // A directory left with a store resumes to the run an undisturbed master makes.
  const std::string dir = tmp / "run40000";
  const std::vector<std::string> next =
      FileExists(dir + "/run.db")
          ? std::vector<std::string>{MasterBinary(), "resume", dir, "--local-workers", "1"}
          : std::vector<std::string>{MasterBinary(),    "evolve", kTinyConfig, "--run-dir", dir,
                                     "--local-workers", "1"};
  const RunOutput finish = RunCommand(next, tmp / "finish");
  INFO(finish.Describe());
  CHECK(finish.code() == 0);
  CheckSameOutcome(ReadOutcome(dir), RunReference(tmp));
}

}  // namespace
}  // namespace forage::testing
