// Input that would exhaust the machine: every config field that sizes memory
// or time is bounded, and the programs refuse what exceeds it with exit 2,
// naming the field, before they allocate anything large; the master and the
// worker (here forage-sim, which validates as the worker does) apply the same
// limits. Config files are read only when they are regular files.
#include <sys/resource.h>
#include <sys/stat.h>

#include <catch2/catch.hpp>
#include <string>
#include <vector>

#include "evolution_runs.h"

namespace forage::testing {
namespace {

// The largest resident set of any child process so far, in MB.
double LargestChildMb() {
  rusage usage{};
  getrusage(RUSAGE_CHILDREN, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

TEST_CASE("oversize config fields are refused with exit 2, naming the field, by master and sim",
          "[master][integration][bounds]") {
  struct Case {
    std::vector<std::string> sets;
    std::string field;
  };
  const Case cases[] = {
      {{"model.arena_size=5000"}, "model.arena_size"},
      {{"model.arena_size=1e300"}, "model.arena_size"},
      {{"ga.population=1000000000"}, "ga.population"},
      {{"ga.trials=1000000000"}, "ga.trials"},
      {{"ga.trials=200000"}, "ga.trials"},
      {{"trials=200000"}, "trials"},
      {{"ga.tournament_size=2000000000"}, "ga.tournament_size"},
      {{"ga.generations=2000000000"}, "ga.generations"},
      {{"length_seconds=10000000"}, "length_seconds"},
      {{"robots=100000", "length_seconds=1000000", "model.arena_size=400"}, "robots"},
  };
  TempDir tmp("bounds");
  int k = 0;
  for (const Case& c : cases) {
    std::vector<std::string> overrides;
    for (const std::string& s : c.sets) overrides.insert(overrides.end(), {"--set", s});
    const std::string dir = tmp / ("run" + std::to_string(k++));
    std::vector<std::string> evolve = {MasterBinary(),    "evolve", kTinyConfig, "--run-dir", dir,
                                       "--local-workers", "1"};
    evolve.insert(evolve.end(), overrides.begin(), overrides.end());
    std::vector<std::string> run = {BinaryPath("forage-sim"), "run", kTinyConfig};
    run.insert(run.end(), overrides.begin(), overrides.end());
    for (const auto& argv : {evolve, run}) {
      const RunOutput r = RunCommand(argv, tmp / "command");
      INFO(r.Describe());
      CHECK(r.code() == 2);
      CHECK(r.err.find("field '" + c.field + "'") != std::string::npos);
    }
    CHECK_FALSE(FileExists(dir + "/run.db"));  // nothing left to block the corrected command
  }
  // Refused before any grid, population or result buffer was sized by them.
  CHECK(LargestChildMb() < 400);
}

TEST_CASE("endpoints, seeds and security flags that cannot mean what they say are refused",
          "[master][integration][bounds]") {
  TempDir tmp("flags");
  const std::string keys = tmp / "keys";
  std::filesystem::create_directory(keys);
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::string dir = tmp / "run";
  const std::vector<Case> cases = {
      {{MasterBinary(), "evolve", kTinyConfig, "--run-dir", dir, "--bind", "tcp://127.0.0.1:99999"},
       "the port must be within 1-65535"},
      {{BinaryPath("forage-worker"), "--connect", "tcp://127.0.0.1:0"},
       "the port must be within 1-65535"},
      {{MasterBinary(), "evolve", kTinyConfig, "--run-dir", dir, "--bind", "127.0.0.1:5555"},
       "is not an endpoint"},
      {{MasterBinary(), "evolve", kTinyConfig, "--run-dir", dir, "--bind", "tcp://:5555"},
       "needs a host and a port"},
      {{MasterBinary(), "evolve", kTinyConfig, "--run-dir", dir, "--keys", keys, "--insecure"},
       "--keys excludes --insecure"},
      {{MasterBinary(), "evolve", kTinyConfig, "--run-dir", dir, "--seed", "-1"},
       "'-1' is not an unsigned decimal integer"},
      {{MasterBinary(), "evolve", kTinyConfig, "--run-dir", dir, "--seed", "18446744073709551616"},
       "is larger than 18446744073709551615"},
      {{BinaryPath("forage-worker"), "--connect", "tcp://127.0.0.1:65536"},
       "the port must be within 1-65535"},
      {{BinaryPath("forage-worker"), "--connect", "tcp://127.0.0.1:*"},
       "give the port the master listens on"},
      {{BinaryPath("forage-sim"), "run", kTinyConfig, "--seed", "-1"},
       "'-1' is not an unsigned decimal integer"},
  };
  for (const Case& c : cases) {
    const RunOutput r = RunCommand(c.args, tmp / "command");
    INFO(r.Describe());
    CHECK(r.code() == 2);
    CHECK(r.err.find(c.message) != std::string::npos);
    CHECK_FALSE(FileExists(dir + "/run.db"));
  }
}

TEST_CASE("a result larger than --max-message-bytes is refused before the run starts",
          "[master][integration][bounds]") {
  TempDir tmp("message-size");
  const std::string dir = tmp / "run";
  const RunOutput r = RunCommand({MasterBinary(), "evolve", kTinyConfig, "--run-dir", dir,
                                  "--local-workers", "1", "--max-message-bytes", "1024"},
                                 tmp / "evolve");
  INFO(r.Describe());
  CHECK(r.code() == 2);
  CHECK(r.err.find("more than --max-message-bytes 1024") != std::string::npos);
  CHECK_FALSE(FileExists(dir + "/run.db"));
}

TEST_CASE("configs that are not regular files, or that set nothing, are refused",
          "[master][integration][bounds]") {
  TempDir tmp("not-a-file");
  const std::string fifo = tmp / "fifo";
  REQUIRE(mkfifo(fifo.c_str(), 0600) == 0);
  const std::string empty = tmp / "empty.textproto";
  WriteFile(empty, "# only a comment\n");
  struct Case {
    std::string path, message;
  };
  for (const Case& c : {Case{"/dev/zero", "is not a regular file"},
                        Case{fifo, "is not a regular file"}, Case{empty, "sets no field"}}) {
    for (const std::vector<std::string>& argv :
         {std::vector<std::string>{MasterBinary(), "evolve", c.path, "--run-dir", tmp / "run"},
          std::vector<std::string>{BinaryPath("forage-sim"), "run", c.path}}) {
      const RunOutput r = RunCommand(argv, tmp / "command", kShortTimeout);
      INFO(r.Describe());
      CHECK(r.code() == 2);
      CHECK(r.err.find(c.message) != std::string::npos);
    }
  }
  CHECK_FALSE(FileExists(tmp / "run/run.db"));
}

}  // namespace
}  // namespace forage::testing
