// The determinism guarantee (docs/ga.md, Randomness, checkpoints and resume)
// with real processes: the same evolution gives bit-identical results however
// it is run — one worker or two, one thread or two, a worker killed
// mid-generation, or the master killed and the run resumed; bred by the GA or
// by CMA-ES (tiny_cma_es.textproto). Real forage-master
// and forage-worker binaries, real tcp on 127.0.0.1, real SQLite, real signals.
#include <catch2/catch.hpp>
#include <regex>
#include <string>
#include <utility>

#include "evolution_runs.h"

namespace forage::testing {
namespace {

// The stats line the master logs at the end of a session.
int TasksSent(const std::string& log) {
  std::smatch m;
  if (!std::regex_search(log, m, std::regex(R"(tasks sent (\d+), results accepted)"))) return -1;
  return std::stoi(m[1]);
}

// The tiny config bred by the GA, or by CMA-ES.
std::string TinyConfig() {
  const std::string config = GENERATE(kTinyConfig, kTinyCmaEsConfig);
  UNSCOPED_INFO("config " << config);
  return config;
}

TEST_CASE("an evolution gives byte-identical results with one worker, two workers and two threads",
          "[master][integration][determinism]") {
  const std::string config = TinyConfig();
  TempDir tmp("workers");
  const RunOutcome reference = RunReference(tmp, config);

  SECTION("two external workers") {
    const std::string dir = tmp / "two-workers";
    Process master(LoopbackEvolveArgs(dir, {}, config), tmp / "master");
    const std::string endpoint = WaitForEndpoint(dir, master);
    INFO(master.Output());
    REQUIRE(PortOf(endpoint) > 0);
    // A small delay per result (50 ms), so that both workers take part even
    // though the whole run is short.
    Process a(WorkerArgs(endpoint, "worker-a", 50), tmp / "worker-a");
    Process b(WorkerArgs(endpoint, "worker-b", 50), tmp / "worker-b");
    const auto status = master.Wait();
    INFO(master.Output() << a.Output() << b.Output());
    REQUIRE(status);
    REQUIRE(status->ok());
    const auto sa = a.Wait(), sb = b.Wait();
    REQUIRE(sa);
    REQUIRE(sb);
    CHECK(sa->ok());
    CHECK(sb->ok());
    const RunOutcome two = ReadOutcome(dir);
    CHECK(Workers(two.rows) == std::set<std::string>{"worker-a", "worker-b"});
    CheckSameOutcome(two, reference);

    // The export command derives the same CSV bytes from the store.
    const RunOutput csv =
        RunCommand({MasterBinary(), "export", dir, "--format", "csv"}, tmp / "export");
    INFO(csv.Describe());
    REQUIRE(csv.code() == 0);
    CHECK(csv.out == reference.history_csv);
  }

  SECTION("two local workers") {
    const std::string dir = tmp / "two-local";
    const RunOutput r =
        RunCommand({MasterBinary(), "evolve", config, "--run-dir", dir, "--local-workers", "2"},
                   tmp / "two-local");
    INFO(r.Describe());
    REQUIRE(r.code() == 0);
    CheckSameOutcome(ReadOutcome(dir), reference);
  }

  SECTION("one local worker with two threads") {
    const std::string dir = tmp / "two-threads";
    const RunOutput r = RunCommand({MasterBinary(), "evolve", config, "--run-dir", dir,
                                    "--local-workers", "1", "--worker-threads", "2"},
                                   tmp / "two-threads");
    INFO(r.Describe());
    REQUIRE(r.code() == 0);
    CheckSameOutcome(ReadOutcome(dir), reference);
  }
}

TEST_CASE("an evolution whose worker is killed mid-generation completes with the reference result",
          "[master][integration][determinism][signals]") {
  const std::string config = TinyConfig();
  TempDir tmp("killed-worker");
  const RunOutcome reference = RunReference(tmp, config);

  const std::string dir = tmp / "run";
  Process master(LoopbackEvolveArgs(dir, {}, config), tmp / "master");
  const std::string endpoint = WaitForEndpoint(dir, master);
  INFO(master.Output());
  REQUIRE(PortOf(endpoint) > 0);
  // Each result is held 200 ms, so that a generation lasts long enough to be
  // caught in progress (about 400 ms with 1 to 4 of its 8 evaluations stored).
  Process victim(WorkerArgs(endpoint, "victim", 200), tmp / "victim");
  Process survivor(WorkerArgs(endpoint, "survivor", 200), tmp / "survivor");

  // SIGKILL the victim while generation 1 has at least one evaluation stored
  // and at most half of them, so that both workers still hold tasks of it.
  int stored_at_kill = -1;
  bool missed = false;
  REQUIRE(WaitFor(
      [&] {
        if (!master.Running()) return true;
        const int n = QueryRunDb(
            dir, [](RunDb& db) { return db.EvaluationsOf(1); }, 0);
        if (n >= 1 && n <= kTinyPopulation / 2) {
          victim.KillNow();
          stored_at_kill = n;
          return true;
        }
        missed = n > kTinyPopulation / 2;
        return missed;
      },
      kProcessTimeout, 1ms));
  INFO("generation 1 had " << stored_at_kill << " evaluation(s) stored at the kill");
  INFO(master.Output());
  REQUIRE_FALSE(missed);
  REQUIRE(stored_at_kill >= 1);

  const auto status = master.Wait();
  INFO(master.Output() << survivor.Output());
  REQUIRE(status);
  REQUIRE(status->ok());
  const auto survivor_status = survivor.Wait();
  REQUIRE(survivor_status);
  CHECK(survivor_status->ok());

  // The master noticed, and put the victim's unfinished tasks back in the queue.
  std::smatch m;
  const std::string log = master.Stderr();  // the master logs to stderr
  REQUIRE(std::regex_search(
      log, m, std::regex(R"(worker victim [^\n]*; (\d+) task\(s\) back in the queue)")));
  CHECK(std::stoi(m[1]) >= 1);

  const RunOutcome outcome = ReadOutcome(dir);
  CheckSameOutcome(outcome, reference);
  // Every generation after the kill was computed by the survivor alone.
  for (const EvaluationRow& r : outcome.rows) {
    if (r.generation >= 2) CHECK(r.worker == "survivor");
  }
}

TEST_CASE(
    "a master killed mid-generation resumes to the reference result without recomputing "
    "what it stored",
    "[master][integration][determinism][resume][signals]") {
  const std::string config = TinyConfig();
  TempDir tmp("killed-master");
  const RunOutcome reference = RunReference(tmp, config);

  const std::string dir = tmp / "run";
  std::vector<EvaluationRow> stored_before;
  int generation = -1;
  {
    Process master(LoopbackEvolveArgs(dir, {}, config), tmp / "first-master");
    const std::string endpoint = WaitForEndpoint(dir, master);
    INFO(master.Output());
    REQUIRE(PortOf(endpoint) > 0);
    // 150 ms per result: 1 to 4 of a generation's 8 evaluations are stored for 600 ms.
    Process worker(WorkerArgs(endpoint, "first-run-worker", 150), tmp / "first-worker");

    // SIGKILL the master once a generation after a checkpoint has some, but
    // at most half, of its evaluations stored.
    REQUIRE(WaitFor(
        [&] {
          if (!master.Running()) return true;
          const auto [checkpoints, stored] = QueryRunDb(
              dir,
              [](RunDb& db) {
                const int g = db.Generations();
                return std::pair<int, int>(g, db.EvaluationsOf(g));
              },
              std::pair<int, int>(0, 0));
          if (checkpoints >= 1 && stored >= 1 && stored <= kTinyPopulation / 2) {
            master.KillNow();
            return true;
          }
          return false;
        },
        kProcessTimeout, 1ms));
    INFO(master.Output() << worker.Output());
    const auto master_status = master.Wait(0ms);
    REQUIRE(master_status);
    REQUIRE_FALSE(master_status->exited);
    REQUIRE(master_status->signal == SIGKILL);

    // What the killed master left: the last checkpoint, and the generation in progress.
    RunDb db(dir);
    generation = db.Generations();
    stored_before = db.Rows(generation);
    REQUIRE(db.EvaluationsOf(generation + 1) == 0);

    // The orphaned worker leaves cleanly on SIGTERM.
    worker.Signal(SIGTERM);
    const auto worker_status = worker.Wait();
    INFO(worker.Output());
    REQUIRE(worker_status);
    CHECK(worker_status->ok());
  }
  const int reused = static_cast<int>(stored_before.size());
  INFO("killed in generation " << generation << " with " << reused << " evaluation(s) stored");
  REQUIRE(generation >= 1);
  REQUIRE(reused >= 1);
  REQUIRE(reused <= kTinyPopulation);
  for (const EvaluationRow& r : stored_before) CHECK(r.worker == "first-run-worker");

  const RunOutput resumed =
      RunCommand({MasterBinary(), "resume", dir, "--local-workers", "1"}, tmp / "resumed-master");
  INFO(resumed.Describe());
  REQUIRE(resumed.code() == 0);
  const std::string log = resumed.out + resumed.err;
  CHECK(log.find("generation " + std::to_string(generation) + ": reusing " +
                 std::to_string(reused) + " stored evaluation(s), dispatching " +
                 std::to_string(kTinyPopulation - reused)) != std::string::npos);
  // Only what was missing was sent: the rest of the generation in progress,
  // the generations after it and the validation step (one healthy worker, so
  // nothing was re-sent).
  CHECK(TasksSent(log) == (kTinyPopulation - reused) +
                              kTinyPopulation * (kTinyGenerations - 1 - generation) +
                              static_cast<int>(kTinyValidationCandidates));

  // The stored evaluations are untouched, byte for byte, worker name included.
  RunDb db(dir);
  const std::vector<EvaluationRow> after = db.Rows(generation);
  REQUIRE(static_cast<int>(after.size()) == kTinyPopulation);
  for (const EvaluationRow& before : stored_before) {
    INFO("individual " << before.individual);
    const EvaluationRow& now = after[static_cast<size_t>(before.individual)];
    CHECK(now.All() == before.All());
  }
  for (const EvaluationRow& r : after) {
    bool was_stored = false;
    for (const EvaluationRow& b : stored_before) was_stored |= b.individual == r.individual;
    if (!was_stored) CHECK(r.worker == "local-0");
  }
  CheckSameOutcome(ReadOutcome(dir), reference);
}

}  // namespace
}  // namespace forage::testing
