// Following a run from outside: `status --follow --json` prints the run's
// status as it grows and stops when the run has finished, and
// RUN_DIR/progress.jsonl holds one line per stored generation, both parsed as
// a dashboard would and checked against the store.
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>

#include <catch2/catch.hpp>
#include <string>
#include <vector>

#include "evolution_runs.h"

namespace forage::testing {
namespace {

google::protobuf::Struct ParseLine(const std::string& line) {
  google::protobuf::Struct parsed;
  const auto status = google::protobuf::util::JsonStringToMessage(line, &parsed);
  INFO(line << "\n" << status.ToString());
  REQUIRE(status.ok());
  return parsed;
}

const google::protobuf::Value& Get(const google::protobuf::Struct& s, const std::string& key) {
  INFO("key " << key);
  REQUIRE(s.fields().count(key) == 1);
  return s.fields().at(key);
}

TEST_CASE("status --follow --json follows a run to its end and progress.jsonl logs each generation",
          "[master][integration][status]") {
  TempDir tmp("follow");
  const std::string dir = tmp / "run";
  Process master(LoopbackEvolveArgs(dir), tmp / "master");
  const std::string endpoint = WaitForEndpoint(dir, master);
  REQUIRE(!endpoint.empty());
  // Results held 50 ms each: the run takes about 2 s, long enough to be followed.
  Process worker(WorkerArgs(endpoint, "slow", 50), tmp / "worker");
  Process follower({MasterBinary(), "status", dir, "--follow", "--json", "--poll", "0.05"},
                   tmp / "follower");

  const auto master_status = master.Wait();
  INFO(master.Output());
  REQUIRE(master_status);
  REQUIRE(master_status->ok());
  const auto follower_status = follower.Wait();
  INFO(follower.Output());
  REQUIRE(follower_status);
  REQUIRE(follower_status->ok());

  // Each line a whole status; the generations only grow; the last is final.
  const std::vector<std::string> lines = Split(follower.Stdout(), '\n');
  REQUIRE(!lines.empty());
  int previous = -1;
  for (const std::string& line : lines) {
    const google::protobuf::Struct s = ParseLine(line);
    CHECK(Get(s, "schema").string_value() == "forage.status/1");
    // A repeated field with no element is left out by protobuf's JSON mapping.
    const int generations =
        s.fields().count("generations") == 0 ? 0 : Get(s, "generations").list_value().values_size();
    // Each line says something new: another generation, or (after the last
    // one) another validated candidate, or the end.
    const int validated = s.fields().count("validation_stored") == 0
                              ? 0
                              : static_cast<int>(Get(s, "validation_stored").number_value());
    CHECK(generations * 1000 + validated > previous);
    previous = generations * 1000 + validated;
  }
  const google::protobuf::Struct last = ParseLine(lines.back());
  CHECK(Get(last, "finished").bool_value());
  CHECK(Get(last, "stop_reason").string_value() == "generation limit");
  const auto& generations = Get(last, "generations").list_value().values();
  REQUIRE(generations.size() == kTinyGenerations);
  CHECK(Get(last, "seed").string_value() == "7");  // a uint64: a string
  CHECK(Get(last, "selected_by").string_value() == "validation");
  CHECK(Get(last, "validation_stored").number_value() == kTinyValidationCandidates);

  // progress.jsonl: one line per generation, in order, agreeing with the store.
  const std::vector<std::string> progress = Split(ReadFile(dir + "/progress.jsonl"), '\n');
  REQUIRE(progress.size() == kTinyGenerations);
  for (int g = 0; g < kTinyGenerations; ++g) {
    INFO("generation " << g);
    const google::protobuf::Struct p = ParseLine(progress[static_cast<size_t>(g)]);
    CHECK(Get(p, "schema").string_value() == "forage.progress/1");
    CHECK(Get(p, "generation").number_value() == g);
    const google::protobuf::Struct& stored = generations[g].struct_value();
    CHECK(Get(p, "best").number_value() == Get(stored, "best").number_value());
    CHECK(Get(p, "mean").number_value() == Get(stored, "mean").number_value());
    CHECK(Get(p, "evaluated").number_value() == kTinyPopulation);
    CHECK(Get(p, "workers").number_value() >= 1);
    CHECK(Get(p, "evaluations_per_s").number_value() > 0);
    CHECK(Get(p, "elapsed_s").number_value() >= Get(p, "generation_s").number_value());
    CHECK(Get(p, "stop").string_value() == (g == kTinyGenerations - 1 ? "generation limit" : ""));
  }
}

TEST_CASE("status --follow of a run that no master is running stops and says so",
          "[master][integration][status]") {
  TempDir tmp("follow-orphan");
  const std::string dir = tmp / "run";
  // A run stopped part way: the master killed once a generation is stored
  // (results are held 100 ms each, so the run is far from its end).
  Process master(LoopbackEvolveArgs(dir), tmp / "master");
  const std::string endpoint = WaitForEndpoint(dir, master);
  REQUIRE(!endpoint.empty());
  Process worker(WorkerArgs(endpoint, "slow", 100), tmp / "worker");
  REQUIRE(WaitFor([&] {
    return QueryRunDb(
               dir, [](RunDb& db) { return db.Generations(); }, 0) >= 1 ||
           !master.Running();
  }));
  master.KillNow();
  worker.KillNow();
  const RunOutput follow =
      RunCommand({MasterBinary(), "status", dir, "--follow", "--poll", "0.05"}, tmp / "follow");
  INFO(follow.Describe());
  CHECK(follow.code() == 1);
  CHECK(follow.err.find("no master is running") != std::string::npos);
  // The state, once: nothing changed after the first read.
  CHECK(CountOccurrences(follow.out, "in progress") == 1);
  // Plain status says so too (it said "in progress" and nothing more).
  const RunOutput plain = RunCommand({MasterBinary(), "status", dir}, tmp / "plain");
  INFO(plain.Describe());
  CHECK(plain.code() == 0);
  CHECK(plain.out.find("in progress") != std::string::npos);
  CHECK(plain.out.find("no master is running it") != std::string::npos);
  CHECK(plain.out.find("forage-master resume " + dir) != std::string::npos);
}

TEST_CASE("status --follow of a directory without a run fails at once", "[master][status]") {
  TempDir tmp("follow-nothing");
  const RunOutput r =
      RunCommand({MasterBinary(), "status", tmp / "none", "--follow"}, tmp / "status");
  INFO(r.Describe());
  CHECK(r.code() == 2);
}

}  // namespace
}  // namespace forage::testing
