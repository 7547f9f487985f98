// Running whole evolutions of tests/data/tiny_evolution.textproto with the
// real forage-master and forage-worker binaries, and comparing their outcomes
// byte for byte (the determinism guarantee of docs/ga.md).
#ifndef FORAGE_TESTS_MASTER_EVOLUTION_RUNS_H_
#define FORAGE_TESTS_MASTER_EVOLUTION_RUNS_H_

#include <catch2/catch.hpp>
#include <set>
#include <string>
#include <vector>

#include "../common/process_util.h"
#include "run_db.h"

namespace forage::testing {

// MPFA, 8 robots, 32 targets, 180 s; population 8, generations 3 (4 in all), 2 trials;
// validation of 3 candidates on 4 trials.
inline const std::string kTinyConfig = SourcePath("tests/data/tiny_evolution.textproto");
// The same evolution bred by CMA-ES: 7 samples and the mean a generation,
// within a budget of 32 evaluations, so the same counts as the GA's.
inline const std::string kTinyCmaEsConfig = SourcePath("tests/data/tiny_cma_es.textproto");
inline constexpr int kTinyPopulation = 8;
inline constexpr int kTinyGenerations = 4;  // the initial one + 3
inline constexpr int kTinyTrials = 2;       // per evaluation
// Its validation step: the best 3 distinct genomes on 4 fresh placements.
inline constexpr size_t kTinyValidationCandidates = 3;
inline constexpr int kTinyValidationTrials = 4;

inline std::string MasterBinary() { return BinaryPath("forage-master"); }
inline std::string WorkerBinary() { return BinaryPath("forage-worker"); }

// What a finished run leaves: its three exports and every stored evaluation.
struct RunOutcome {
  std::string history_csv;
  std::string best_json;
  std::string best_argos;
  std::vector<EvaluationRow> rows;
  std::vector<EvaluationRow> validations;  // the validation step's rows
};

inline RunOutcome ReadOutcome(const std::string& run_dir) {
  RunOutcome o;
  o.history_csv = ReadFile(run_dir + "/history.csv");
  o.best_json = ReadFile(run_dir + "/best.json");
  o.best_argos = ReadFile(run_dir + "/best.argos.xml");
  RunDb db(run_dir);
  o.rows = db.Rows();
  o.validations = db.Rows(-1, "validations");
  return o;
}

// Checks that `actual` is bit-identical to `reference`: the exports as bytes,
// and every evaluation's genome, fitness and trials (not who computed it, or
// how long it took).
inline void CheckSameOutcome(const RunOutcome& actual, const RunOutcome& reference) {
  REQUIRE_FALSE(reference.history_csv.empty());
  CHECK(actual.history_csv == reference.history_csv);
  CHECK(actual.best_json == reference.best_json);
  CHECK(actual.best_argos == reference.best_argos);
  REQUIRE(actual.rows.size() == reference.rows.size());
  for (size_t i = 0; i < actual.rows.size(); ++i) {
    INFO("evaluation of generation " << reference.rows[i].generation << ", individual "
                                     << reference.rows[i].individual);
    CHECK(actual.rows[i].Outcome() == reference.rows[i].Outcome());
  }
  REQUIRE(reference.validations.size() == kTinyValidationCandidates);
  REQUIRE(actual.validations.size() == reference.validations.size());
  for (size_t i = 0; i < actual.validations.size(); ++i) {
    INFO("validation of generation " << reference.validations[i].generation << ", individual "
                                     << reference.validations[i].individual);
    CHECK(actual.validations[i].Outcome() == reference.validations[i].Outcome());
  }
}

// The distinct worker names in `rows`.
inline std::set<std::string> Workers(const std::vector<EvaluationRow>& rows) {
  std::set<std::string> names;
  for (const EvaluationRow& r : rows) names.insert(r.worker);
  return names;
}

// Runs the tiny evolution with one local worker (the embedded default) in
// DIR/reference and returns its outcome: the reference every other way of
// running the same evolution must reproduce.
inline RunOutcome RunReference(const TempDir& tmp, const std::string& config = kTinyConfig) {
  const std::string dir = tmp / "reference";
  const RunOutput r =
      RunCommand({MasterBinary(), "evolve", config, "--run-dir", dir, "--local-workers", "1"},
                 tmp / "reference-master");
  INFO(r.Describe());
  REQUIRE(r.code() == 0);
  RunOutcome o = ReadOutcome(dir);
  REQUIRE(static_cast<int>(o.rows.size()) == kTinyPopulation * kTinyGenerations);
  // Undisturbed, it loses no worker: they leave when told the run is over.
  const std::string log = ReadFile(dir + "/master.log");
  CHECK(log.find("workers lost 0,") != std::string::npos);
  CHECK(log.find("unreachable") == std::string::npos);
  return o;
}

// `forage-master evolve` of the tiny config into `run_dir`, bound to a free
// loopback port and with no local workers (the test brings its own), plus `extra`.
inline std::vector<std::string> LoopbackEvolveArgs(const std::string& run_dir,
                                                   const std::vector<std::string>& extra = {},
                                                   const std::string& config = kTinyConfig) {
  // --insecure: the tests' fake peers speak plain ZeroMQ (the CURVE tests
  // start their masters themselves).
  std::vector<std::string> args = {MasterBinary(),      "evolve",    config,
                                   "--run-dir",         run_dir,     "--bind",
                                   "tcp://127.0.0.1:*", "--insecure"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

// Waits for the master to write DIR/endpoint and returns the endpoint
// ("tcp://127.0.0.1:PORT"); empty when it did not (the master died, or hung).
inline std::string WaitForEndpoint(const std::string& run_dir, Process& master) {
  const std::string path = run_dir + "/endpoint";
  WaitFor([&] { return FileExists(path) || !master.Running(); });
  std::string text = ReadFile(path);
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  return text;
}

// The port of a "tcp://HOST:PORT" endpoint; 0 when there is none.
inline int PortOf(const std::string& endpoint) {
  const size_t colon = endpoint.rfind(':');
  if (colon == std::string::npos) return 0;
  return std::atoi(endpoint.c_str() + colon + 1);
}

// argv run as a user that may not write DIR: `nobody` when the tests run as
// root (who may write anything), else the caller with DIR made read-only.
inline std::vector<std::string> AsReader(const std::vector<std::string>& argv) {
  if (geteuid() != 0) return argv;
  std::vector<std::string> out = {"/usr/bin/setpriv", "--reuid=65534", "--regid=65534",
                                  "--clear-groups"};
  out.insert(out.end(), argv.begin(), argv.end());
  return out;
}

// An external forage-worker serving `endpoint` (1 thread), leaving when the master does.
inline std::vector<std::string> WorkerArgs(const std::string& endpoint, const std::string& name,
                                           int task_delay_ms) {
  return {WorkerBinary(),
          "--connect",
          endpoint,
          "--threads",
          "1",
          "--name",
          name,
          "--exit-when-done",
          "--task-delay-ms",
          std::to_string(task_delay_ms)};
}

}  // namespace forage::testing

#endif  // FORAGE_TESTS_MASTER_EVOLUTION_RUNS_H_
